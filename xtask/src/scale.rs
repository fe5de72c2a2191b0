//! `cargo xtask scale catapult [--shots 10000,30000,100000] [--seed N] [--preset catapult]`:
//! how the learned catapult model and its costs grow with the data.
//!
//! For each shot count it collects the paper's dataset (as `catapult_collect --shots N --seed
//! S`), learns with the preset (as `parasym learn --preset P --seed S`: the same
//! [`parasym::pipeline::Preset::builder`]), and plans "all walls down" from the data's start
//! symbols (as `parasym plan --goal '|wall1.phi| > 1.2' …`), all through the library, so it
//! times the code the commands run. It records symbols, operators, the PPDDL domain's size,
//! learning time with the stages' times, planning time and the predicted success, and writes
//! `target/reproduce/scale/report.md` and `report.json`, with each size's `domain.pddl`,
//! `problem.pddl` and `model.msgpack` under `target/reproduce/scale/<shots>/`.
//!
//! The targets at 100,000 shots: at most [`MAX_SYMBOLS`] symbols, a plan in at most
//! [`MAX_PLAN_MS`] ms and learning in at most [`MAX_LEARN_SECONDS`] s.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use domains::catapult::{self, Catapult, CatapultParams};
use pamdp_core::collect;
use parasym::pipeline::{Overrides, Predicate, Preset};
use serde_json::json;

use crate::reproduce::{write, write_json};

/// The most symbols the model may have.
pub const MAX_SYMBOLS: usize = 25;
/// The longest "all walls down" may take to plan, in milliseconds.
pub const MAX_PLAN_MS: f64 = 10.0;
/// The longest learning may take, in seconds.
pub const MAX_LEARN_SECONDS: f64 = 60.0;
/// How often the plan is made; the report gives the first time and the median.
const PLAN_REPEATS: usize = 5;

/// The options of `cargo xtask scale catapult`.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The shot counts, in order.
    pub shots: Vec<usize>,
    /// Seed of collection and learning.
    pub seed: u64,
    /// The settings learning starts from.
    pub preset: Preset,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            shots: vec![10_000, 30_000, 100_000],
            seed: 1,
            preset: Preset::Catapult,
        }
    }
}

const USAGE: &str = "usage: cargo xtask scale catapult [--shots 10000,30000,100000] [--seed N] [--preset auto|catapult|coffee]";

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
        let value = args
            .get(i + 1)
            .map(String::as_str)
            .with_context(|| format!("{flag} needs a value\n{USAGE}"));
        match flag {
            "--shots" => {
                let v = value?;
                opts.shots = v
                    .split(',')
                    .map(|s| {
                        s.trim()
                            .replace('_', "")
                            .parse::<usize>()
                            .ok()
                            .filter(|&n| n > 0)
                    })
                    .collect::<Option<Vec<_>>>()
                    .with_context(|| {
                        format!("--shots {v}: not positive whole numbers, comma-separated")
                    })?;
            }
            "--seed" => {
                let v = value?;
                opts.seed = v
                    .parse()
                    .with_context(|| format!("--seed {v}: not a whole number"))?;
            }
            "--preset" => opts.preset = value?.parse().map_err(|e: String| anyhow::anyhow!(e))?,
            other => bail!("unknown option `{other}`\n{USAGE}"),
        }
        i += 2;
    }
    Ok(opts)
}

/// The plan for "all walls down" at one size.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRow {
    /// Steps of the plan.
    pub steps: usize,
    /// The planner's probability of reaching the goal.
    pub predicted_success: f64,
    /// Seconds of the first plan: goal to symbols, then planning.
    pub first_seconds: f64,
    /// The median of [`PLAN_REPEATS`] plans.
    pub median_seconds: f64,
}

/// The measurements at one shot count.
#[derive(Debug, Clone, PartialEq)]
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
    /// Wall-clock seconds of [`parasym::pipeline::Pipeline::learn`].
    pub learn_seconds: f64,
    /// The stages' own seconds, in order.
    pub stage_seconds: Vec<(String, f64)>,
    /// The plan, or why there is none.
    pub plan: Result<PlanRow, String>,
    /// The 1-, 5- and 15-minute load averages when learning started.
    pub load: Option<[f64; 3]>,
}

impl Row {
    /// Whether this size meets the targets.
    pub fn within_targets(&self) -> bool {
        self.symbols <= MAX_SYMBOLS
            && self.learn_seconds <= MAX_LEARN_SECONDS
            && self
                .plan
                .as_ref()
                .is_ok_and(|p| p.median_seconds * 1e3 <= MAX_PLAN_MS)
    }

    fn json(&self) -> serde_json::Value {
        json!({
            "shots": self.shots,
            "episodes": self.episodes,
            "collect_seconds": self.collect_seconds,
            "partitions": self.partitions,
            "symbols": self.symbols,
            "operators": self.operators,
            "domain_bytes": self.domain_bytes,
            "learn_seconds": self.learn_seconds,
            "stage_seconds": self.stage_seconds.iter().map(|(s, t)| json!([s, t])).collect::<Vec<_>>(),
            "plan": match &self.plan {
                Ok(p) => json!({
                    "steps": p.steps,
                    "predicted_success": p.predicted_success,
                    "first_seconds": p.first_seconds,
                    "median_seconds": p.median_seconds,
                }),
                Err(e) => json!({"error": e}),
            },
            "load_average": self.load,
            "within_targets": self.within_targets(),
        })
    }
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

/// `1.6 MB`, `812 kB`.
fn bytes(n: usize) -> String {
    #[allow(clippy::cast_precision_loss)]
    let x = n as f64;
    if x >= 1e6 {
        format!("{:.1} MB", x / 1e6)
    } else {
        format!("{:.0} kB", x / 1e3)
    }
}

/// The report in Markdown: the setting, one table row per size, the stage times, and whether
/// each size meets the targets.
pub fn report_md(setting: &Setting, rows: &[Row]) -> String {
    let o = &setting.options;
    let mut md = format!(
        "# Catapult at scale\n\n`cargo xtask scale catapult --shots {} --seed {} --preset {}`: \
         the paper's collection, `--preset {}` learning (seed {}), and a plan for all walls \
         down (`|wallN.phi| > 1.2`, N = 1, 2, 3) from the data's start symbols. Profile \
         `{}`, {} threads available{}.\n\n",
        o.shots
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(","),
        o.seed,
        o.preset,
        o.preset,
        o.seed,
        setting.profile,
        setting.threads,
        setting
            .rayon_threads
            .as_ref()
            .map_or_else(String::new, |t| format!(", RAYON_NUM_THREADS={t}")),
    );
    md.push_str(
        "| shots | episodes | partitions | symbols | operators | PPDDL domain | learn | plan (first, median of 5) | plan steps | predicted success | load average at learning |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let (plan, steps, success) = match &r.plan {
            Ok(p) => (
                format!(
                    "{:.2} ms, {:.2} ms",
                    p.first_seconds * 1e3,
                    p.median_seconds * 1e3
                ),
                p.steps.to_string(),
                format!("{:.3}", p.predicted_success),
            ),
            Err(e) => (format!("no plan: {e}"), "–".into(), "–".into()),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {:.1} s | {plan} | {steps} | {success} | {} |",
            thousands(r.shots),
            thousands(r.episodes),
            r.partitions,
            r.symbols,
            thousands(r.operators),
            bytes(r.domain_bytes),
            r.learn_seconds,
            r.load.map_or_else(
                || "–".into(),
                |l| format!("{:.2}, {:.2}, {:.2}", l[0], l[1], l[2])
            ),
        );
    }
    md.push_str("\nStages (s) and collection:\n\n");
    for r in rows {
        let stages: Vec<String> = r
            .stage_seconds
            .iter()
            .map(|(s, t)| format!("{s} {t:.2}"))
            .collect();
        let _ = writeln!(
            md,
            "- {} shots: {}; collection {:.1} s",
            thousands(r.shots),
            stages.join(", "),
            r.collect_seconds
        );
    }
    let _ = write!(
        md,
        "\nTargets (for 100,000 shots): at most {MAX_SYMBOLS} symbols, a plan in at \
         most {MAX_PLAN_MS} ms (median), learning in at most {MAX_LEARN_SECONDS} s.\n\n"
    );
    for r in rows {
        let _ = writeln!(
            md,
            "- {} shots: {}",
            thousands(r.shots),
            if r.within_targets() {
                "within the targets".to_string()
            } else {
                let mut over = Vec::new();
                if r.symbols > MAX_SYMBOLS {
                    over.push(format!("{} symbols", r.symbols));
                }
                if r.learn_seconds > MAX_LEARN_SECONDS {
                    over.push(format!("learning {:.1} s", r.learn_seconds));
                }
                match &r.plan {
                    Ok(p) if p.median_seconds * 1e3 > MAX_PLAN_MS => {
                        over.push(format!("planning {:.2} ms", p.median_seconds * 1e3));
                    }
                    Ok(_) => {}
                    Err(_) => over.push("no plan".into()),
                }
                format!("over: {}", over.join(", "))
            }
        );
    }
    md
}

/// The report as JSON.
pub fn report_json(setting: &Setting, rows: &[Row]) -> serde_json::Value {
    json!({
        "domain": "catapult",
        "shots": setting.options.shots,
        "seed": setting.options.seed,
        "preset": setting.options.preset.to_string(),
        "profile": setting.profile,
        "threads": setting.threads,
        "rayon_threads": setting.rayon_threads,
        "targets": {
            "max_symbols": MAX_SYMBOLS,
            "max_plan_ms": MAX_PLAN_MS,
            "max_learn_seconds": MAX_LEARN_SECONDS,
        },
        "rows": rows.iter().map(Row::json).collect::<Vec<_>>(),
    })
}

/// The load averages (`/proc/loadavg`), where the system has them.
fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut f = text.split_whitespace().map(|x| x.parse::<f64>().ok());
    Some([f.next()??, f.next()??, f.next()??])
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs.get(xs.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Measures one shot count, writing its files into `dir`.
fn measure(opts: &Options, shots: usize, dir: &Path) -> Result<Row> {
    let env = Catapult::new(CatapultParams::default())?;
    let mut params = env.paper_collect_params(opts.seed);
    params.transitions = shots;
    eprintln!("{shots} shots: collecting …");
    let t = Instant::now();
    let data = collect(&env, &params, &|_| {})?;
    let collect_seconds = t.elapsed().as_secs_f64();
    let episodes = data
        .episodes()
        .last()
        .map_or(0, |&e| usize::try_from(e + 1).unwrap_or(usize::MAX));

    eprintln!("{shots} shots: learning with --preset {} …", opts.preset);
    let pipeline = opts
        .preset
        .builder(&Overrides::default())?
        .name("catapult")
        .seed(opts.seed)
        .build()?;
    let load = load_average();
    let t = Instant::now();
    let learned = pipeline.learn(&data)?;
    let learn_seconds = t.elapsed().as_secs_f64();
    let domain = ppddl::write_domain(&learned.model)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write(&dir.join("domain.pddl"), &domain)?;
    parasym::model::save(&learned, &dir.join("model.msgpack"))?;

    eprintln!("{shots} shots: planning …");
    let goal = (1..=3)
        .map(|i| Predicate::parse(&format!("|wall{i}.phi| > {}", catapult::goals::DOWN_PHI)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut times = Vec::new();
    let mut plan = Err(String::new());
    for _ in 0..PLAN_REPEATS {
        let t = Instant::now();
        let planned = pipeline.plan(&learned, &goal, None);
        times.push(t.elapsed().as_secs_f64());
        match planned {
            Ok((problem, p)) => {
                if plan.is_err() {
                    write(
                        &dir.join("problem.pddl"),
                        &ppddl::write_problem(&learned.model, &problem)?,
                    )?;
                }
                plan = Ok(p);
            }
            Err(e) => {
                plan = Err(e.to_string());
                break;
            }
        }
    }
    let plan = plan.map(|p| PlanRow {
        steps: p.steps.len(),
        predicted_success: p.success_probability.get(),
        first_seconds: times[0],
        median_seconds: median(times),
    });
    Ok(Row {
        shots,
        episodes,
        collect_seconds,
        partitions: learned.partitions.len(),
        symbols: learned.model.symbols.len(),
        operators: learned.model.operators.len(),
        domain_bytes: domain.len(),
        learn_seconds,
        stage_seconds: learned
            .stage_seconds
            .0
            .iter()
            .map(|(stage, s)| (stage.to_string(), *s))
            .collect(),
        plan,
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
    let out = PathBuf::from("target/reproduce/scale");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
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
    let mut rows = Vec::new();
    for &shots in &setting.options.shots {
        rows.push(measure(
            &setting.options,
            shots,
            &out.join(shots.to_string()),
        )?);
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
            "catapult --shots 1000,2_000 --seed 7 --preset coffee",
        ))?;
        assert_eq!(o.shots, vec![1000, 2000]);
        assert_eq!((o.seed, o.preset), (7, Preset::Coffee));
        for bad in [
            "",
            "coffee",
            "catapult --shots",
            "catapult --shots 0",
            "catapult --shots 10,x",
            "catapult --preset catapults",
            "catapult --quick",
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad}");
        }
        Ok(())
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
            learn_seconds: 4.7,
            stage_seconds: vec![("partition".into(), 1.5), ("preconditions".into(), 3.2)],
            plan,
            load: Some([1.2, 1.6, 1.5]),
        }
    }

    #[test]
    fn the_report_has_a_row_per_size_and_says_what_is_over() {
        let setting = Setting {
            options: Options::default(),
            profile: "dev",
            threads: 2,
            rayon_threads: None,
        };
        let rows = [
            row(
                10_000,
                20,
                Ok(PlanRow {
                    steps: 3,
                    predicted_success: 0.9876,
                    first_seconds: 0.0123,
                    median_seconds: 0.004,
                }),
            ),
            row(100_000, 52, Err("unreachable".into())),
        ];
        let md = report_md(&setting, &rows);
        assert!(md.contains("--shots 10000,30000,100000 --seed 1 --preset catapult"));
        assert!(md.contains(
            "| 10,000 | 1,250 | 30 | 20 | 1,958 | 1.6 MB | 4.7 s | 12.30 ms, 4.00 ms | 3 | 0.988 | 1.20, 1.60, 1.50 |"
        ));
        assert!(md.contains("| 100,000 | 12,500 | 30 | 52 |"));
        assert!(md.contains("no plan: unreachable"));
        assert!(md.contains("- 10,000 shots: within the targets"));
        assert!(md.contains("- 100,000 shots: over: 52 symbols, no plan"));
        assert!(md.contains("partition 1.50, preconditions 3.20; collection 5.0 s"));
        assert!(md.contains("Profile `dev`, 2 threads"));

        let j = report_json(&setting, &rows);
        assert_eq!(j["preset"], "catapult");
        assert_eq!(j["rows"][0]["plan"]["steps"], 3);
        assert_eq!(j["rows"][0]["within_targets"], true);
        assert_eq!(j["rows"][1]["plan"]["error"], "unreachable");
        assert_eq!(j["rows"][1]["stage_seconds"][1][0], "preconditions");
        assert_eq!(j["targets"]["max_symbols"], 25);
    }

    #[test]
    fn numbers_are_written_for_reading() {
        assert_eq!(thousands(100_000), "100,000");
        assert_eq!(thousands(999), "999");
        assert_eq!(bytes(812_345), "812 kB");
        assert_eq!(bytes(7_400_000), "7.4 MB");
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
    }
}
