//! `cargo xtask scale catapult [--shots 10000,100000,1000000] [--seed N] [--preset catapult]
//! [--runs 200] [--keep-data] [--min-samples N] [--min-partition-samples N]`: how the learned
//! catapult model, its plan and its costs grow with the data.
//!
//! For each shot count it collects the paper's dataset (as `catapult_collect --shots N --seed
//! S`), learns with the preset (as `parasym learn --preset P --seed S`: the same
//! [`parasym::pipeline::Preset::builder`]), saves the model and loads it back (as `parasym plan`
//! does), and plans "all walls down" from the data's start symbols (as `parasym plan --goal
//! '|wall1.phi| > 1.2' …`, goal operators included), all through the library, so it times the
//! code the commands run. The plan is then run open loop in the simulator from start states
//! drawn from the start distribution, `--runs` times, beside the model's own predictions of it
//! (from the images, by the symbols, and Theorem 3's bound).
//!
//! Each size runs in its own process (this program, called again with `--child`), so the peak
//! memory recorded for a size (the process's high-water mark, `VmHWM`) is that size's alone.
//! It writes `target/scale/catapult/report.md` and `report.json` after each size, and per size
//! `target/scale/catapult/<shots>/` with `domain.pddl`, `problem.pddl`, `model.msgpack` and
//! `row.json`.
//!
//! The targets (issue-level figures the report checks, per size): at most [`MAX_SYMBOLS`]
//! symbols; a measured open-loop success of at least [`MIN_MEASURED`], within [`MAX_GAP`] of the
//! images' prediction, never below a smaller size's; a plan in at most [`MAX_PLAN_MS`] ms and a
//! model load in at most [`MAX_LOAD_SECONDS`] s; learning in at most [`Targets::learn_seconds`]
//! (60 s up to 100,000 shots, 120 s beyond); and at 1,000,000 shots or more, collection in at
//! most [`MAX_COLLECT_SECONDS`] s and a peak of at most [`MAX_PEAK_BYTES`] bytes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use domains::catapult::{self, Catapult, CatapultParams};
use pamdp_core::collect;
use parasym::pipeline::execute::{Start, run_open_loop, success_rate};
use parasym::pipeline::{Overrides, Predicate, Preset};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::reproduce::runner;
use crate::reproduce::{write, write_json};

/// The most symbols the model may have.
pub const MAX_SYMBOLS: usize = 25;
/// The longest "all walls down" may take to plan (median of [`PLAN_REPEATS`]), in milliseconds.
pub const MAX_PLAN_MS: f64 = 10.0;
/// The least measured open-loop success of the plan.
pub const MIN_MEASURED: f64 = 0.99;
/// The most the images' prediction may lie from the measured success.
pub const MAX_GAP: f64 = 0.05;
/// The longest loading the saved model may take, in seconds.
pub const MAX_LOAD_SECONDS: f64 = 0.5;
/// The longest collection may take at 1,000,000 shots or more, in seconds.
pub const MAX_COLLECT_SECONDS: f64 = 200.0;
/// The most memory a size may use at its peak, in bytes, at 1,000,000 shots or more.
pub const MAX_PEAK_BYTES: u64 = 1_000_000_000;
/// How often the plan is made; the report gives the first time and the median.
const PLAN_REPEATS: usize = 5;

/// The limits that apply at one size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// The longest learning may take, in seconds.
    pub learn_seconds: f64,
    /// The longest collection may take, if limited at this size.
    pub collect_seconds: Option<f64>,
    /// The most memory at the peak, if limited at this size.
    pub peak_bytes: Option<u64>,
}

impl Targets {
    /// The limits at `shots`.
    pub fn at(shots: usize) -> Self {
        let large = shots >= 1_000_000;
        Self {
            learn_seconds: if shots <= 100_000 { 60.0 } else { 120.0 },
            collect_seconds: large.then_some(MAX_COLLECT_SECONDS),
            peak_bytes: large.then_some(MAX_PEAK_BYTES),
        }
    }
}

/// The options of `cargo xtask scale catapult`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The shot counts, in order.
    pub shots: Vec<usize>,
    /// Seed of collection, learning and the runs.
    pub seed: u64,
    /// The settings learning starts from.
    pub preset: Preset,
    /// Open-loop runs of each size's plan.
    pub runs: usize,
    /// Measure the one size given and write its `row.json` (how the parent calls each size).
    pub child: bool,
    /// Keep each size's collection in its folder and reuse it when the same size and seed
    /// are measured again (for measuring a change to learning or planning without collecting
    /// again).
    pub keep_data: bool,
    /// `--min-samples`, as `parasym learn`'s.
    pub min_samples: Option<usize>,
    /// `--min-partition-samples`, as `parasym learn`'s.
    pub min_partition_samples: Option<usize>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            shots: vec![10_000, 100_000, 1_000_000],
            seed: 1,
            preset: Preset::Catapult,
            runs: 200,
            child: false,
            keep_data: false,
            min_samples: None,
            min_partition_samples: None,
        }
    }
}

impl Options {
    /// The learning overrides as command-line arguments, in order (none without any): what
    /// the parent passes each size's process, and what the report's command line shows.
    pub fn learn_args(&self) -> Vec<String> {
        let flag = |name: &str, v: Option<usize>| v.map(|n| [name.to_string(), n.to_string()]);
        flag("--min-samples", self.min_samples)
            .into_iter()
            .chain(flag("--min-partition-samples", self.min_partition_samples))
            .flatten()
            .collect()
    }
}

const USAGE: &str = "usage: cargo xtask scale catapult [--shots 10000,100000,1000000] [--seed N] [--preset auto|catapult|coffee] [--runs 200] [--keep-data] [--min-samples N] [--min-partition-samples N]";

/// Reads the options after `scale`.
///
/// # Errors
/// For another domain than `catapult`, an unknown option or a value that cannot be read.
pub fn parse(args: &[String]) -> Result<Options> {
    match args.first().map(String::as_str) {
        Some("catapult") => {}
        Some(other) => bail!("unknown domain `{other}` (known: catapult)\n{USAGE}"),
        None => bail!("{USAGE}"),
    }
    let mut opts = Options::default();
    let mut i = 1;
    while i < args.len() {
        let flag = args[i].as_str();
        if flag == "--child" || flag == "--keep-data" {
            opts.child |= flag == "--child";
            opts.keep_data |= flag == "--keep-data";
            i += 1;
            continue;
        }
        let value = args
            .get(i + 1)
            .map(String::as_str)
            .with_context(|| format!("{flag} needs a value\n{USAGE}"));
        match flag {
            "--shots" => opts.shots = parse_shots(value?)?,
            "--seed" => {
                let v = value?;
                opts.seed = v
                    .parse()
                    .with_context(|| format!("--seed {v}: not a whole number"))?;
            }
            "--runs" => opts.runs = positive(flag, value?)?,
            "--preset" => opts.preset = value?.parse().map_err(|e: String| anyhow::anyhow!(e))?,
            "--min-samples" => opts.min_samples = Some(positive(flag, value?)?),
            "--min-partition-samples" => {
                opts.min_partition_samples = Some(positive(flag, value?)?);
            }
            other => bail!("unknown option `{other}`\n{USAGE}"),
        }
        i += 2;
    }
    if opts.child && opts.shots.len() != 1 {
        bail!(
            "--child measures one size; --shots gave {}",
            opts.shots.len()
        );
    }
    Ok(opts)
}

/// A positive whole number given to `flag`.
fn positive(flag: &str, v: &str) -> Result<usize> {
    v.parse()
        .ok()
        .filter(|&n| n > 0)
        .with_context(|| format!("{flag} {v}: not a positive whole number"))
}

/// The shot counts of `--shots`: positive whole numbers, comma-separated (an `_` in them is
/// ignored, as in `1_000_000`).
fn parse_shots(v: &str) -> Result<Vec<usize>> {
    v.split(',')
        .map(|s| {
            s.trim()
                .replace('_', "")
                .parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
        })
        .collect::<Option<Vec<_>>>()
        .with_context(|| format!("--shots {v}: not positive whole numbers, comma-separated"))
}

/// The plan for "all walls down" at one size, its predictions and its runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanRow {
    /// Steps of the plan.
    pub steps: usize,
    /// Whether the plan goes through goal operators (no learned symbol says the goal).
    pub goal_operators: bool,
    /// The planner's probability of reaching the goal, planning again after every step.
    pub predicted_closed_loop: f64,
    /// The symbolic model's probability that the plan as printed reaches the goal.
    pub predicted_symbolic: f64,
    /// Equation 2 from the images, from the runs' start distribution.
    pub predicted_images: Option<f64>,
    /// Theorem 3's bound, summed over the steps.
    pub bound: f64,
    /// The share of the open-loop runs that knocked all walls down.
    pub measured: f64,
    /// Open-loop runs.
    pub runs: usize,
    /// Seconds of the first plan: goal to symbols, then planning.
    pub first_seconds: f64,
    /// The median of [`PLAN_REPEATS`] plans.
    pub median_seconds: f64,
}

impl PlanRow {
    /// |images − measured|, or `None` without a prediction from the images.
    pub fn gap(&self) -> Option<f64> {
        self.predicted_images.map(|p| (p - self.measured).abs())
    }
}

/// The measurements at one shot count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Shots asked for.
    pub shots: usize,
    /// Episodes they took.
    pub episodes: usize,
    /// Seconds of collection.
    pub collect_seconds: f64,
    /// Partitions of the model.
    pub partitions: usize,
    /// Symbols of the model.
    pub symbols: usize,
    /// Operators of the model.
    pub operators: usize,
    /// Bytes of the PPDDL domain.
    pub domain_bytes: usize,
    /// Bytes of the saved model.
    pub model_bytes: u64,
    /// Seconds loading the saved model took.
    pub load_seconds: f64,
    /// Wall-clock seconds of [`parasym::pipeline::Pipeline::learn`].
    pub learn_seconds: f64,
    /// The stages' own seconds, in order.
    pub stage_seconds: Vec<(String, f64)>,
    /// The plan, or why there is none.
    pub plan: Result<PlanRow, String>,
    /// The process's peak resident memory, in bytes, where the system tells it.
    pub peak_bytes: Option<u64>,
    /// The 1-, 5- and 15-minute load averages when learning started.
    pub load: Option<[f64; 3]>,
}

impl Row {
    /// What this size misses of its targets, in words; empty when it meets them all.
    /// `smaller` is the measured success of the sizes before it.
    pub fn over(&self, smaller: &[f64]) -> Vec<String> {
        let t = Targets::at(self.shots);
        let mut over = Vec::new();
        if self.symbols > MAX_SYMBOLS {
            over.push(format!("{} symbols", self.symbols));
        }
        if self.learn_seconds > t.learn_seconds {
            over.push(format!("learning {:.1} s", self.learn_seconds));
        }
        if t.collect_seconds.is_some_and(|c| self.collect_seconds > c) {
            over.push(format!("collection {:.0} s", self.collect_seconds));
        }
        if let (Some(limit), Some(peak)) = (t.peak_bytes, self.peak_bytes)
            && peak > limit
        {
            over.push(format!("peak memory {}", bytes(peak)));
        }
        if self.load_seconds > MAX_LOAD_SECONDS {
            over.push(format!("model load {:.2} s", self.load_seconds));
        }
        match &self.plan {
            Err(_) => over.push("no plan".into()),
            Ok(p) => {
                if p.median_seconds * 1e3 > MAX_PLAN_MS {
                    over.push(format!("planning {:.2} ms", p.median_seconds * 1e3));
                }
                if p.measured < MIN_MEASURED {
                    over.push(format!("measured {:.3}", p.measured));
                }
                match p.gap() {
                    Some(g) if g > MAX_GAP => {
                        over.push(format!("images predict {g:.3} off the measured success"));
                    }
                    None => over.push("no prediction from the images".into()),
                    Some(_) => {}
                }
                if smaller.iter().any(|&m| p.measured < m) {
                    over.push("measured below a smaller size's".into());
                }
            }
        }
        over
    }

    fn json(&self, smaller: &[f64]) -> serde_json::Value {
        let over = self.over(smaller);
        json!({
            "shots": self.shots,
            "episodes": self.episodes,
            "collect_seconds": self.collect_seconds,
            "partitions": self.partitions,
            "symbols": self.symbols,
            "operators": self.operators,
            "domain_bytes": self.domain_bytes,
            "model_bytes": self.model_bytes,
            "load_seconds": self.load_seconds,
            "learn_seconds": self.learn_seconds,
            "stage_seconds": self.stage_seconds.iter().map(|(s, t)| json!([s, t])).collect::<Vec<_>>(),
            "plan": match &self.plan {
                Ok(p) => json!({
                    "steps": p.steps,
                    "goal_operators": p.goal_operators,
                    "predicted_closed_loop": p.predicted_closed_loop,
                    "predicted_open_loop_symbolic": p.predicted_symbolic,
                    "predicted_open_loop_from_images": p.predicted_images,
                    "theorem3_bound": p.bound,
                    "measured_open_loop": p.measured,
                    "runs": p.runs,
                    "first_seconds": p.first_seconds,
                    "median_seconds": p.median_seconds,
                }),
                Err(e) => json!({"error": e}),
            },
            "peak_memory_bytes": self.peak_bytes,
            "load_average": self.load,
            "within_targets": over.is_empty(),
            "over": over,
        })
    }
}

/// The measured successes of `rows`, in order (0 for a size without a plan).
fn measured(rows: &[Row]) -> Vec<f64> {
    rows.iter()
        .map(|r| r.plan.as_ref().map_or(0.0, |p| p.measured))
        .collect()
}

/// Where and how the measurement ran.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The options.
    pub options: Options,
    /// `dev` or `release`.
    pub profile: &'static str,
    /// Threads available to the process.
    pub threads: usize,
    /// `RAYON_NUM_THREADS`, if set.
    pub rayon_threads: Option<String>,
}

/// `12,345`.
fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// `1.2 GB`, `1.6 MB`, `812 kB`.
fn bytes(n: u64) -> String {
    #[allow(clippy::cast_precision_loss)]
    let x = n as f64;
    if x >= 1e9 {
        format!("{:.1} GB", x / 1e9)
    } else if x >= 1e6 {
        format!("{:.1} MB", x / 1e6)
    } else {
        format!("{:.0} kB", x / 1e3)
    }
}

/// The report in Markdown: the setting, one table row per size, the stage times, and what
/// each size misses of its targets.
pub fn report_md(setting: &Setting, rows: &[Row]) -> String {
    let mut md = setting_md(setting);
    md.push_str(
        "| shots | collect | learn | peak memory | partitions / symbols / operators | model, load | plan (first, median of 5) | steps | measured, open loop | predicted: images / symbols / closed loop | Theorem 3 bound |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {:.1} s | {:.1} s | {} | {} / {} / {} | {}, {:.2} s | {} |",
            thousands(r.shots),
            r.collect_seconds,
            r.learn_seconds,
            r.peak_bytes.map_or_else(|| "–".into(), bytes),
            r.partitions,
            r.symbols,
            thousands(r.operators),
            bytes(r.model_bytes),
            r.load_seconds,
            plan_cells(&r.plan),
        );
    }
    md.push_str("\nStages (s) and the load average when learning started:\n\n");
    for r in rows {
        let stages: Vec<String> = r
            .stage_seconds
            .iter()
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        let _ = writeln!(
            md,
            "- {} shots: {}; load {}",
            thousands(r.shots),
            stages.join(", "),
            r.load.map_or_else(
                || "–".into(),
                |l| format!("{:.2}, {:.2}, {:.2}", l[0], l[1], l[2])
            ),
        );
    }
    md.push_str(&targets_md(rows));
    md
}

/// The report's opening: its title, the command and what it measures, and where it ran.
fn setting_md(setting: &Setting) -> String {
    let o = &setting.options;
    format!(
        "# Catapult at scale\n\n`cargo xtask scale catapult --shots {} --seed {} --preset {} \
         --runs {}{}`: the paper's collection, `--preset {}` learning (seed {}), the model saved \
         and loaded back, and a plan for all walls down (`|wallN.phi| > 1.2`, N = 1, 2, 3) from \
         the data's start symbols, run open loop from start states drawn from the start \
         distribution. Profile `{}`, {} threads available{}; each size in its own process.\n\n",
        o.shots
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(","),
        o.seed,
        o.preset,
        o.runs,
        o.learn_args()
            .iter()
            .map(|a| format!(" {a}"))
            .collect::<String>(),
        o.preset,
        o.seed,
        setting.profile,
        setting.threads,
        setting
            .rayon_threads
            .as_ref()
            .map_or_else(String::new, |t| format!(", RAYON_NUM_THREADS={t}")),
    )
}

/// A size's plan columns of the report's table: plan times, steps, measured success,
/// predictions and bound, or why there is no plan.
fn plan_cells(plan: &Result<PlanRow, String>) -> String {
    match plan {
        Ok(p) => format!(
            "{:.2} ms, {:.2} ms | {}{} | {:.3} ({} runs) | {} / {:.3} / {:.3} | {:.3}",
            p.first_seconds * 1e3,
            p.median_seconds * 1e3,
            p.steps,
            if p.goal_operators {
                " (goal operators)"
            } else {
                ""
            },
            p.measured,
            p.runs,
            runner::fmt_or_dash(p.predicted_images, 3),
            p.predicted_symbolic,
            p.predicted_closed_loop,
            p.bound,
        ),
        Err(e) => format!("no plan: {e} | – | – | – | –"),
    }
}

/// The report's closing: the targets, and per size whether it is within them or what it is
/// over.
fn targets_md(rows: &[Row]) -> String {
    let mut md = String::new();
    let _ = write!(
        md,
        "\nTargets: at most {MAX_SYMBOLS} symbols; measured open-loop success at least \
         {MIN_MEASURED}, within {MAX_GAP} of the images' prediction and never below a smaller \
         size's; a plan in at most {MAX_PLAN_MS} ms (median) and a model load in at most \
         {MAX_LOAD_SECONDS} s; learning in at most 60 s up to 100,000 shots and 120 s beyond; at \
         1,000,000 shots or more, collection in at most {MAX_COLLECT_SECONDS} s and a peak of at \
         most {}.\n\n",
        bytes(MAX_PEAK_BYTES)
    );
    let all = measured(rows);
    for (i, r) in rows.iter().enumerate() {
        let over = r.over(&all[..i]);
        let _ = writeln!(
            md,
            "- {} shots: {}",
            thousands(r.shots),
            if over.is_empty() {
                "within the targets".to_string()
            } else {
                format!("over: {}", over.join(", "))
            }
        );
    }
    md
}

/// The report as JSON.
pub fn report_json(setting: &Setting, rows: &[Row]) -> serde_json::Value {
    let all = measured(rows);
    json!({
        "domain": "catapult",
        "shots": setting.options.shots,
        "seed": setting.options.seed,
        "preset": setting.options.preset.to_string(),
        "runs": setting.options.runs,
        "min_samples": setting.options.min_samples,
        "min_partition_samples": setting.options.min_partition_samples,
        "profile": setting.profile,
        "threads": setting.threads,
        "rayon_threads": setting.rayon_threads,
        "targets": {
            "max_symbols": MAX_SYMBOLS,
            "min_measured": MIN_MEASURED,
            "max_gap": MAX_GAP,
            "max_plan_ms": MAX_PLAN_MS,
            "max_load_seconds": MAX_LOAD_SECONDS,
            "max_learn_seconds": {"up_to_100000": 60.0, "beyond": 120.0},
            "at_1000000": {"max_collect_seconds": MAX_COLLECT_SECONDS, "max_peak_bytes": MAX_PEAK_BYTES},
        },
        "rows": rows.iter().enumerate().map(|(i, r)| r.json(&all[..i])).collect::<Vec<_>>(),
    })
}

/// The load averages (`/proc/loadavg`), where the system has them.
fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut f = text.split_whitespace().map(|x| x.parse::<f64>().ok());
    Some([f.next()??, f.next()??, f.next()??])
}

/// This process's peak resident memory (`VmHWM` of `/proc/self/status`), where the system
/// has it.
fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs.get(xs.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The plan for all walls down over `learned`, its predictions and its runs in `env`.
fn plan_and_run(
    opts: &Options,
    env: &Catapult,
    pipeline: &parasym::pipeline::Pipeline,
    learned: &parasym::pipeline::Learned,
    dir: &Path,
) -> Result<Result<PlanRow, String>> {
    let goal = (1..=3)
        .map(|i| Predicate::parse(&format!("|wall{i}.phi| > {}", catapult::goals::DOWN_PHI)))
        .collect::<Result<Vec<_>, _>>()?;
    // The first plan, then timed again; a planner error needs no repeats.
    let planned = runner::plan(pipeline, learned, &goal, None);
    let mut times = vec![planned.seconds];
    if planned.result.is_ok() {
        times.extend(
            (1..PLAN_REPEATS).map(|_| runner::plan(pipeline, learned, &goal, None).seconds),
        );
    }
    let (problem, plan) = match planned.parts() {
        Ok(x) => x,
        Err(e) => return Ok(Err(e.clone())),
    };
    let model = planned.model(learned);
    write(
        &dir.join("problem.pddl"),
        &ppddl::write_problem(&model.model, problem)?,
    )?;
    let starts = crate::reproduce::image_starts(env, &Start::Reset, opts.seed)?;
    let images = runner::image_prediction(learned, &planned, (problem, plan), &starts);
    let predicted = runner::predicted(model, problem, plan);
    let reached = |s: &pamdp_core::State| catapult::all_walls_down(s).unwrap_or(false);
    let open = |e: &mut Catapult, s| run_open_loop(e, &Start::Reset, plan, &reached, s);
    let measured = success_rate(env, opts.runs, opts.seed ^ 0x0be1, &open)?.0;
    Ok(Ok(PlanRow {
        steps: plan.steps.len(),
        goal_operators: planned.reach().is_some(),
        predicted_closed_loop: predicted.closed,
        predicted_symbolic: predicted.open,
        predicted_images: images.map(|p| p.success),
        bound: predicted.bound.total,
        measured,
        runs: opts.runs,
        first_seconds: times[0],
        median_seconds: median(times),
    }))
}

/// The data collected at one size, how long collecting took and how many episodes it took.
struct Collected {
    data: pamdp_core::Dataset,
    seconds: f64,
    episodes: usize,
}

/// What `--keep-data` records beside a kept collection (`collect-seed-S.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct KeptCollection {
    /// Shots collected.
    shots: usize,
    /// The collection's seed.
    seed: u64,
    /// Seconds the collection took.
    seconds: f64,
    /// Episodes it took.
    episodes: usize,
}

/// Collects the paper's dataset of `shots` shots in `env`, with `opts.seed`. With
/// `opts.keep_data` the collection is kept in `dir` (`data-seed-S.msgpack`, and its seconds
/// and episodes in `collect-seed-S.json`) and read back from there when both files exist.
fn collect_shots(env: &Catapult, opts: &Options, shots: usize, dir: &Path) -> Result<Collected> {
    let data_path = dir.join(format!("data-seed-{}.msgpack", opts.seed));
    let about_path = dir.join(format!("collect-seed-{}.json", opts.seed));
    if opts.keep_data && data_path.exists() && about_path.exists() {
        eprintln!(
            "{shots} shots: reading the kept collection {} …",
            data_path.display()
        );
        let text = std::fs::read_to_string(&about_path)
            .with_context(|| format!("reading {}", about_path.display()))?;
        let about: KeptCollection = serde_json::from_str(&text)
            .with_context(|| format!("reading {}", about_path.display()))?;
        if (about.shots, about.seed) != (shots, opts.seed) {
            bail!(
                "{} describes {} shots of seed {}, not {shots} of seed {}",
                about_path.display(),
                about.shots,
                about.seed,
                opts.seed
            );
        }
        let data = pamdp_core::io::read_msgpack(&data_path)?;
        if data.len() != shots {
            bail!(
                "{} holds {} shots, not {shots}",
                data_path.display(),
                data.len()
            );
        }
        return Ok(Collected {
            data,
            seconds: about.seconds,
            episodes: about.episodes,
        });
    }
    let mut params = env.paper_collect_params(opts.seed);
    params.transitions = shots;
    eprintln!("{shots} shots: collecting …");
    let t = Instant::now();
    let data = collect(env, &params, &|_| {})?;
    let seconds = t.elapsed().as_secs_f64();
    let episodes = data
        .episodes()
        .last()
        .map_or(0, |&e| usize::try_from(e + 1).unwrap_or(usize::MAX));
    if opts.keep_data {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        pamdp_core::io::write_msgpack(&data, &data_path)?;
        let about = KeptCollection {
            shots,
            seed: opts.seed,
            seconds,
            episodes,
        };
        write_json(&about_path, &serde_json::to_value(&about)?)?;
    }
    Ok(Collected {
        data,
        seconds,
        episodes,
    })
}

/// What a size's learned model leaves once saved: its PPDDL domain's size, the saved model's
/// path and size, its partition count and its stages' seconds.
struct Saved {
    domain_bytes: usize,
    model_path: PathBuf,
    model_bytes: u64,
    partitions: usize,
    stage_seconds: Vec<(String, f64)>,
}

/// Writes `learned`'s `domain.pddl` and `model.msgpack` into `dir`.
fn save_model(learned: &parasym::pipeline::Learned, dir: &Path) -> Result<Saved> {
    let domain = ppddl::write_domain(&learned.model)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write(&dir.join("domain.pddl"), &domain)?;
    let model_path = dir.join("model.msgpack");
    parasym::model::save(learned, &model_path)?;
    let model_bytes = std::fs::metadata(&model_path)
        .with_context(|| format!("reading {}", model_path.display()))?
        .len();
    Ok(Saved {
        domain_bytes: domain.len(),
        model_path,
        model_bytes,
        partitions: learned.partitions.len(),
        stage_seconds: learned
            .stage_seconds
            .0
            .iter()
            .map(|(stage, s)| (stage.to_string(), *s))
            .collect(),
    })
}

/// Measures one shot count, writing its files into `dir`.
fn measure(opts: &Options, shots: usize, dir: &Path) -> Result<Row> {
    let env = Catapult::new(CatapultParams::default())?;
    let Collected {
        data,
        seconds: collect_seconds,
        episodes,
    } = collect_shots(&env, opts, shots, dir)?;

    eprintln!("{shots} shots: learning with --preset {} …", opts.preset);
    // The preset's floors for this much data, as `parasym learn` sets them.
    let overrides = opts.preset.for_data(
        &Overrides {
            min_samples: opts.min_samples,
            min_partition_samples: opts.min_partition_samples,
            ..Overrides::default()
        },
        data.len(),
    );
    let pipeline = opts
        .preset
        .builder(&overrides)?
        .name("catapult")
        .seed(opts.seed)
        .build()?;
    let load = load_average();
    let t = Instant::now();
    let learned = pipeline.learn(&data)?;
    let learn_seconds = t.elapsed().as_secs_f64();
    drop(data);
    let saved = save_model(&learned, dir)?;
    drop(learned);

    // Plan from the saved model, as `parasym plan` does.
    let t = Instant::now();
    let learned = parasym::model::load(&saved.model_path)?;
    let load_seconds = t.elapsed().as_secs_f64();
    eprintln!(
        "{shots} shots: planning and running the plan {} times …",
        opts.runs
    );
    let plan = plan_and_run(opts, &env, &pipeline, &learned, dir)?;
    Ok(Row {
        shots,
        episodes,
        collect_seconds,
        partitions: saved.partitions,
        symbols: learned.model.symbols.len(),
        operators: learned.model.operators.len(),
        domain_bytes: saved.domain_bytes,
        model_bytes: saved.model_bytes,
        load_seconds,
        learn_seconds,
        stage_seconds: saved.stage_seconds,
        plan,
        peak_bytes: peak_memory(),
        load,
    })
}

/// Runs `cargo xtask scale`.
///
/// # Errors
/// For bad options, or a size where collecting or learning fails (a size without a plan is
/// reported, not an error).
pub fn run(args: &[String]) -> Result<()> {
    let options = parse(args)?;
    let out = PathBuf::from("target/scale/catapult");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    if options.child {
        let shots = options.shots[0];
        let dir = out.join(shots.to_string());
        let row = measure(&options, shots, &dir)?;
        return write_json(&dir.join("row.json"), &serde_json::to_value(&row)?);
    }
    let setting = Setting {
        profile: if cfg!(debug_assertions) {
            "dev"
        } else {
            "release"
        },
        threads: std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        rayon_threads: std::env::var("RAYON_NUM_THREADS").ok(),
        options,
    };
    let me = std::env::current_exe().context("finding this program to measure each size")?;
    let mut rows = Vec::new();
    for &shots in &setting.options.shots {
        let o = &setting.options;
        let dir = out.join(shots.to_string());
        let row_path = dir.join("row.json");
        // A row left by an earlier run must not stand in for this one.
        match std::fs::remove_file(&row_path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e).with_context(|| format!("removing {}", row_path.display()));
            }
            _ => {}
        }
        let status = Command::new(&me)
            .args(["scale", "catapult", "--child", "--shots"])
            .arg(shots.to_string())
            .args(["--seed", &o.seed.to_string()])
            .args(["--preset", &o.preset.to_string()])
            .args(["--runs", &o.runs.to_string()])
            .args(o.keep_data.then_some("--keep-data"))
            .args(o.learn_args())
            .status()
            .with_context(|| format!("running {}", me.display()))?;
        if !status.success() {
            bail!("measuring {shots} shots failed ({status})");
        }
        let text = std::fs::read_to_string(&row_path)
            .with_context(|| format!("reading {}", row_path.display()))?;
        rows.push(
            serde_json::from_str(&text)
                .with_context(|| format!("reading {}", row_path.display()))?,
        );
        // Written after each size, so a long run leaves what it measured.
        write_json(&out.join("report.json"), &report_json(&setting, &rows))?;
        write(&out.join("report.md"), &report_md(&setting, &rows))?;
    }
    println!("{}", report_md(&setting, &rows));
    println!("wrote {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn options_are_read() -> Result<()> {
        assert_eq!(parse(&args("catapult"))?, Options::default());
        let o = parse(&args(
            "catapult --shots 1000,2_000 --seed 7 --preset coffee --runs 50",
        ))?;
        assert_eq!(o.shots, vec![1000, 2000]);
        assert_eq!(
            (o.seed, o.preset, o.runs, o.child),
            (7, Preset::Coffee, 50, false)
        );
        assert!(parse(&args("catapult --child --shots 1000"))?.child);
        let o = parse(&args(
            "catapult --keep-data --min-samples 1000 --min-partition-samples 200",
        ))?;
        assert_eq!(
            (o.keep_data, o.min_samples, o.min_partition_samples),
            (true, Some(1000), Some(200))
        );
        assert_eq!(
            o.learn_args()
                .iter()
                .map(|a| format!(" {a}"))
                .collect::<String>(),
            " --min-samples 1000 --min-partition-samples 200"
        );
        for bad in [
            "",
            "coffee",
            "catapult --shots",
            "catapult --shots 0",
            "catapult --shots 10,x",
            "catapult --preset catapults",
            "catapult --runs 0",
            "catapult --quick",
            "catapult --child --shots 10,20",
            "catapult --min-samples 0",
            "catapult --min-partition-samples x",
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad}");
        }
        Ok(())
    }

    fn plan(measured: f64, images: Option<f64>) -> PlanRow {
        PlanRow {
            steps: 3,
            goal_operators: false,
            predicted_closed_loop: 0.9999,
            predicted_symbolic: 0.9876,
            predicted_images: images,
            bound: 0.02,
            measured,
            runs: 200,
            first_seconds: 0.0123,
            median_seconds: 0.004,
        }
    }

    fn row(shots: usize, symbols: usize, plan: Result<PlanRow, String>) -> Row {
        Row {
            shots,
            episodes: shots / 8,
            collect_seconds: 5.0,
            partitions: 30,
            symbols,
            operators: 1958,
            domain_bytes: 1_600_000,
            model_bytes: 2_500_000,
            load_seconds: 0.05,
            learn_seconds: 4.7,
            stage_seconds: vec![("partition".into(), 1.5), ("preconditions".into(), 3.2)],
            plan,
            peak_bytes: Some(300_000_000),
            load: Some([1.2, 1.6, 1.5]),
        }
    }

    fn setting() -> Setting {
        Setting {
            options: Options::default(),
            profile: "dev",
            threads: 2,
            rayon_threads: None,
        }
    }

    #[test]
    fn the_report_has_a_row_per_size_and_says_what_is_over() {
        let rows = [
            row(10_000, 20, Ok(plan(1.0, Some(0.99)))),
            row(100_000, 52, Err("unreachable".into())),
        ];
        let md = report_md(&setting(), &rows);
        assert!(md.contains("--shots 10000,100000,1000000 --seed 1 --preset catapult --runs 200"));
        assert!(md.contains(
            "| 10,000 | 5.0 s | 4.7 s | 300.0 MB | 30 / 20 / 1,958 | 2.5 MB, 0.05 s | 12.30 ms, 4.00 ms | 3 | 1.000 (200 runs) | 0.990 / 0.988 / 1.000 | 0.020 |"
        ), "{md}");
        assert!(md.contains("| 100,000 | 5.0 s | 4.7 s |"));
        assert!(md.contains("no plan: unreachable"));
        assert!(md.contains("- 10,000 shots: within the targets"));
        assert!(md.contains("- 100,000 shots: over: 52 symbols, no plan"));
        assert!(md.contains("partition 1.50, preconditions 3.20; load 1.20, 1.60, 1.50"));
        assert!(md.contains("Profile `dev`, 2 threads"));

        let j = report_json(&setting(), &rows);
        assert_eq!(j["preset"], "catapult");
        assert_eq!(j["rows"][0]["plan"]["steps"], 3);
        assert_eq!(j["rows"][0]["plan"]["measured_open_loop"], 1.0);
        assert_eq!(j["rows"][0]["within_targets"], true);
        assert_eq!(j["rows"][1]["plan"]["error"], "unreachable");
        assert_eq!(j["rows"][1]["stage_seconds"][1][0], "preconditions");
        assert_eq!(j["targets"]["max_symbols"], 25);
    }

    #[test]
    fn each_target_is_checked_where_it_applies() {
        // A plan that fails, predicted far off, measured below the smaller size's.
        let r = row(100_000, 20, Ok(plan(0.27, Some(0.9))));
        assert_eq!(
            r.over(&[1.0]),
            [
                "measured 0.270",
                "images predict 0.630 off the measured success",
                "measured below a smaller size's"
            ]
        );
        // Collection and memory count only from 1,000,000 shots; learning gets 120 s beyond
        // 100,000.
        let mut big = row(1_000_000, 20, Ok(plan(1.0, Some(1.0))));
        big.collect_seconds = 397.0;
        big.peak_bytes = Some(1_200_000_000);
        big.learn_seconds = 100.0;
        assert_eq!(big.over(&[]), ["collection 397 s", "peak memory 1.2 GB"]);
        let mut small = row(10_000, 20, Ok(plan(1.0, None)));
        small.collect_seconds = 397.0;
        small.learn_seconds = 61.0;
        small.load_seconds = 0.6;
        assert_eq!(
            small.over(&[]),
            [
                "learning 61.0 s",
                "model load 0.60 s",
                "no prediction from the images"
            ]
        );
    }

    #[test]
    fn a_row_survives_the_trip_between_processes() -> Result<()> {
        let r = row(10_000, 20, Ok(plan(1.0, Some(0.99))));
        let back: Row = serde_json::from_value(serde_json::to_value(&r)?)?;
        assert_eq!(back, r);
        let e = row(10_000, 20, Err("unreachable".into()));
        let back: Row = serde_json::from_value(serde_json::to_value(&e)?)?;
        assert_eq!(back, e);
        Ok(())
    }

    #[test]
    fn numbers_are_written_for_reading() {
        assert_eq!(thousands(100_000), "100,000");
        assert_eq!(thousands(999), "999");
        assert_eq!(bytes(812_345), "812 kB");
        assert_eq!(bytes(7_400_000), "7.4 MB");
        assert_eq!(bytes(1_000_000_000), "1.0 GB");
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }

    #[test]
    fn a_kept_collection_is_read_back_and_a_mismatched_one_refused() -> Result<()> {
        let dir = std::env::temp_dir().join(format!("parasym-scale-kept-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let env = Catapult::new(CatapultParams::default())?;
        let opts = Options {
            keep_data: true,
            seed: 5,
            ..Options::default()
        };
        let first = collect_shots(&env, &opts, 30, &dir)?;
        let again = collect_shots(&env, &opts, 30, &dir)?;
        assert_eq!(again.data, first.data);
        assert_eq!(
            (again.seconds, again.episodes),
            (first.seconds, first.episodes)
        );
        // A record of another seed, and a file of another size, are refused by name.
        let about = dir.join("collect-seed-5.json");
        let text = std::fs::read_to_string(&about)?.replace("\"seed\": 5", "\"seed\": 6");
        std::fs::write(&about, text)?;
        let e = collect_shots(&env, &opts, 30, &dir)
            .err()
            .context("a wrong seed")?;
        assert!(e.to_string().contains("collect-seed-5.json"), "{e}");
        assert!(e.to_string().contains("seed 6"), "{e}");
        let e = collect_shots(&env, &opts, 40, &dir)
            .err()
            .context("a wrong size")?;
        assert!(e.to_string().contains("30 shots"), "{e}");
        std::fs::write(&about, "{")?;
        let e = collect_shots(&env, &opts, 30, &dir)
            .err()
            .context("bad JSON")?;
        assert!(e.to_string().contains("collect-seed-5.json"), "{e}");
        std::fs::remove_dir_all(&dir)?;
        Ok(())
    }
}
