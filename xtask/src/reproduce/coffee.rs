//! The make-coffee experiment of §IV-B: 202 trials from documented start situations, the
//! pipeline with the paper's coffee settings (DBSCAN ε = 0.9, min 5; ANOVA top-4 features), the
//! plan from the task's start, 100 simulated executions of it, and the same over 20 seeds of
//! data collection.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use domains::coffee::{self, Coffee, CoffeeParams, CoffeeSkill};
use pamdp_core::{Environment, State, rng};
use parasym::pipeline::execute::Start;
use parasym::pipeline::{Pipeline, Predicate};
use serde_json::{Value, json};

use super::runner::{self, Learnt, Outcome, Runs};
use super::{Options, write};

/// The paper's plan, skill by skill.
const PAPER_PLAN: [CoffeeSkill; 4] = [
    CoffeeSkill::UnlockCabinet,
    CoffeeSkill::OpenCabinet,
    CoffeeSkill::PickPlaceCup,
    CoffeeSkill::PressButton,
];

/// The paper's plan time on its robot's computer (§IV-B3).
const PAPER_PLAN_SECONDS: f64 = 0.22;

/// Seeds of the robustness table.
const ROBUSTNESS_SEEDS: u64 = 20;

/// The goal as predicates on the robot's features: the switch pressed and the cup's blob seen
/// in the machine (the observed goal test of `domains::coffee::observed_goal`).
fn goal() -> Result<Vec<Predicate>> {
    coffee::goal_predicates()
        .iter()
        .map(|p| Ok(Predicate::parse(p)?))
        .collect()
}

fn reached(s: &State) -> bool {
    coffee::observed_goal(s).unwrap_or(false)
}

/// The skills of an outcome's plan, in order.
fn plan_skills(o: &Outcome) -> Vec<CoffeeSkill> {
    o.plan().map_or_else(Vec::new, |p| {
        p.steps
            .iter()
            .filter_map(|s| CoffeeSkill::ALL.get(s.skill.index()).copied())
            .collect()
    })
}

/// Whether an outcome's plan is the paper's.
fn is_paper_plan(o: &Outcome) -> bool {
    plan_skills(o) == PAPER_PLAN
}

/// Whether every parameterized step's θ range lies inside its skill's true window.
fn ranges_inside(o: &Outcome, p: &CoffeeParams) -> bool {
    o.plan().is_some_and(|plan| {
        plan.steps.iter().all(|s| match window(p, s.skill.index()) {
            Some([a, b]) => s.theta_range.lower()[0] >= a && s.theta_range.upper()[0] <= b,
            None => true,
        })
    })
}

/// One row of the robustness table, for its summary line.
struct SeedSummary {
    length: Option<usize>,
    paper_plan: bool,
    inside: bool,
    reaches: bool,
    /// Predicted (by the symbolic model, and from the images) and measured, open loop.
    predicted: Option<f64>,
    predicted_images: Option<f64>,
    measured: Option<f64>,
    /// Predicted (the policy's) and measured, closed loop.
    predicted_closed: Option<f64>,
    measured_closed: Option<f64>,
    /// Theorem 3's bound on the plan.
    bound: Option<f64>,
}

impl SeedSummary {
    /// Whether |predicted − measured| is at most max(0.05, the bound): open loop from the
    /// images, open loop by the symbolic model, and closed loop.
    fn within(&self) -> (bool, bool, bool) {
        let tol = self.bound.unwrap_or(0.0).max(0.05);
        let ok =
            |p: Option<f64>, m: Option<f64>| p.zip(m).is_some_and(|(p, m)| (p - m).abs() <= tol);
        (
            ok(self.predicted_images, self.measured),
            ok(self.predicted, self.measured),
            ok(self.predicted_closed, self.measured_closed),
        )
    }
}

fn window(p: &CoffeeParams, skill: usize) -> Option<[f64; 2]> {
    match CoffeeSkill::ALL.get(skill) {
        Some(CoffeeSkill::UnlockCabinet) => Some(p.unlock_window),
        Some(CoffeeSkill::PickPlaceCup) => Some(p.pick_window),
        _ => None,
    }
}

/// One seed's data, model and plan: the paper's 202 trials, the pipeline with the paper's
/// coffee settings, the plan from the task's start (cabinet closed and locked, the cup inside,
/// as the robot sees it).
pub fn learn_and_plan(params: &CoffeeParams, seed: u64, opts: &Options) -> Result<Learnt> {
    let env = Coffee::new(params.clone())?;
    let data = coffee::paper_dataset_with(params, seed)?;
    let pipeline = opts
        .merger(Pipeline::builder()?.coffee()?)
        .seed(seed)
        .build()?;
    let (learned, learn_seconds) = runner::learn(&pipeline, &data)?;
    let start = env.clone().reset(&mut rng::task_rng(seed, 0x57a7));
    let planned = runner::plan(&pipeline, &learned, &goal()?, Some(start));
    Ok(Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans: vec![planned],
    })
}

fn experiment(params: &CoffeeParams, seed: u64, trials: usize, opts: &Options) -> Result<Outcome> {
    let env = Coffee::new(params.clone())?;
    let learnt = learn_and_plan(params, seed, opts)?;
    anyhow::ensure!(learnt.plans.len() == 1, "one plan expected");
    let goal = goal()?;
    let runs = Runs {
        env: &env,
        goal: &goal,
        reached: &reached,
        trials,
        seed,
    };
    let measured = match learnt.plans[0].parts() {
        Ok((problem, plan)) => {
            Some(runs.measure(&learnt, &learnt.plans[0], (problem, plan), &Start::Reset)?)
        }
        Err(_) => None,
    };
    Ok(Outcome { learnt, measured })
}

fn plan_text(o: &Outcome) -> String {
    let Some(plan) = o.plan() else {
        return "–".into();
    };
    plan.steps
        .iter()
        .map(|s| {
            let name = &o.learnt.learned.skills[s.skill.index()].name;
            if s.theta_range.dim() == 0 {
                format!("{name}()")
            } else {
                format!(
                    "{name}({:.1}–{:.1})",
                    s.theta_range.lower()[0],
                    s.theta_range.upper()[0]
                )
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn plan_json(o: &Outcome) -> Value {
    o.plan().map_or(Value::Null, |plan| {
        runner::plan_json(&o.learnt.learned, plan)
    })
}

fn fmt_rate(x: Option<f64>) -> String {
    runner::fmt_or_dash(x, 2)
}

pub fn run(opts: &Options) -> Result<()> {
    let out = PathBuf::from("target/reproduce/coffee");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let params = CoffeeParams::default();
    let trials = if opts.quick { 20 } else { 100 };

    // 1. The default seed: data, model, plan, executions, figures.
    eprintln!(
        "seed {}: collecting 202 trials, learning, planning …",
        opts.seed
    );
    let main = experiment(&params, opts.seed, trials, opts)?;
    let figures = write_main(&main, &params, &out)?;

    // 2. Robustness: the same over 20 seeds of data collection.
    let n_seeds = if opts.quick { 5 } else { ROBUSTNESS_SEEDS };
    let mut seeds = Robustness::default();
    for seed in opts.seed..opts.seed + n_seeds {
        eprintln!("robustness: seed {seed}");
        let o = if seed == opts.seed {
            None
        } else {
            Some(experiment(&params, seed, trials, opts)?)
        };
        seeds.add(seed, o.as_ref().unwrap_or(&main), &params);
    }

    // 3. The report.
    let summary = Summary::of(&seeds.outcomes);
    report(
        opts, &params, trials, &main, &seeds, &summary, figures, &out,
    )?;
    timings(opts, &main, &seeds.times, &out)
}

/// The default seed's files: data, model, problem and figures; returns the figures' names.
fn write_main(main: &Outcome, params: &CoffeeParams, out: &Path) -> Result<Vec<String>> {
    let (data, learned) = (&main.learnt.data, &main.learnt.learned);
    pamdp_core::io::write_msgpack(data, &out.join("dataset.msgpack"))?;
    super::write_model(out, learned)?;
    if let Ok((problem, _)) = main.planned().parts() {
        write(
            &out.join("problem.pddl"),
            &ppddl::write_problem(&learned.model, problem)?,
        )?;
    }
    let mut figures = super::figures::write(learned, out)?;
    if let Some(plan) = main.plan() {
        let along = [super::figures::PlanFigure {
            name: "make coffee",
            plan,
            goal: &reached,
        }];
        if super::figures::plan_steps(learned, data, &along, &out.join("theta.png"))? {
            figures.push("theta.png".into());
        }
    }
    if super::figures::cup_symbols(learned, &out.join("cup.png"))? {
        figures.push("cup.png".into());
    }
    let windows = [
        ("UnlockCabinet", params.unlock_window),
        ("PickPlaceCup", params.pick_window),
    ];
    let path = out.join("theta-ranges.png");
    if super::figures::theta_ranges(learned, data, &windows, &path)? {
        figures.push("theta-ranges.png".into());
    }
    Ok(figures)
}

/// The robustness table as it grows: Markdown rows, JSON rows, summaries and times per seed.
#[derive(Default)]
struct Robustness {
    table: String,
    rows: Vec<Value>,
    outcomes: Vec<SeedSummary>,
    times: Vec<Value>,
}

impl Robustness {
    fn add(&mut self, seed: u64, o: &Outcome, params: &CoffeeParams) {
        let reaches = o.open_loop().is_some_and(|s| s >= 0.8);
        let yes = |b: bool| if b { "yes" } else { "no" };
        let closed = o.plan().map(|p| p.success_probability.get());
        let _ = writeln!(
            self.table,
            "| {seed} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.plan().map_or("no".into(), |p| p.steps.len().to_string()),
            plan_text(o),
            yes(is_paper_plan(o)),
            yes(ranges_inside(o, params)),
            fmt_rate(o.images_open()),
            fmt_rate(o.predicted_open()),
            fmt_rate(closed),
            fmt_rate(o.bound()),
            fmt_rate(o.open_loop()),
            fmt_rate(o.closed_loop()),
            yes(reaches),
        );
        self.rows.push(json!({
            "seed": seed,
            "plan": plan_json(o),
            "error": o.planned().parts().err(),
            "paper_plan": is_paper_plan(o),
            "ranges_inside_windows": ranges_inside(o, params),
            "predicted_closed_loop": closed,
            "predicted_open_loop_symbolic": o.predicted_open(),
            "predicted_open_loop_from_images": o.images_open(),
            "theorem3_bound": o.bound(),
            "measured_success": {"open_loop": o.open_loop(), "closed_loop": o.closed_loop()},
            "reaches_goal": reaches,
            "symbols": o.learnt.learned.model.symbols.len(),
            "operators": o.learnt.learned.model.operators.len(),
        }));
        self.times.push(json!({
            "seed": seed,
            "learn_seconds": o.learnt.learn_seconds,
            "plan_seconds": o.plan().map(|_| o.planned().seconds),
        }));
        self.outcomes.push(SeedSummary {
            length: o.plan().map(|p| p.steps.len()),
            paper_plan: is_paper_plan(o),
            inside: ranges_inside(o, params),
            reaches,
            predicted: o.predicted_open(),
            predicted_images: o.images_open(),
            measured: o.open_loop(),
            predicted_closed: closed,
            measured_closed: o.closed_loop(),
            bound: o.bound(),
        });
    }
}

/// The robustness table's summary line.
struct Summary {
    n: usize,
    planned: usize,
    paper: usize,
    inside: usize,
    reaching: usize,
    lengths: Vec<usize>,
    gap: f64,
    gap_images: f64,
    gap_closed: f64,
    within_images: usize,
    within_open: usize,
    within_closed: usize,
}

impl Summary {
    fn of(outcomes: &[SeedSummary]) -> Self {
        let count = |f: fn(&SeedSummary) -> bool| outcomes.iter().filter(|o| f(o)).count();
        let mean_gap = |f: fn(&SeedSummary) -> Option<f64>| {
            let gaps: Vec<f64> = outcomes.iter().filter_map(f).collect();
            if gaps.is_empty() {
                f64::NAN
            } else {
                gaps.iter().sum::<f64>() / gaps.len() as f64
            }
        };
        Self {
            n: outcomes.len(),
            planned: count(|o| o.length.is_some()),
            paper: count(|o| o.paper_plan),
            inside: count(|o| o.paper_plan && o.inside),
            reaching: count(|o| o.reaches),
            lengths: outcomes.iter().filter_map(|o| o.length).collect(),
            gap: mean_gap(|o| Some((o.predicted? - o.measured?).abs())),
            gap_images: mean_gap(|o| Some((o.predicted_images? - o.measured?).abs())),
            gap_closed: mean_gap(|o| Some((o.predicted_closed? - o.measured_closed?).abs())),
            within_images: count(|o| o.within().0),
            within_open: count(|o| o.within().1),
            within_closed: count(|o| o.within().2),
        }
    }

    fn json(&self) -> Value {
        json!({
            "seeds": self.n,
            "plans_found": self.planned,
            "paper_plans": self.paper,
            "paper_plans_with_ranges_inside_windows": self.inside,
            "goal_reaching_plans": self.reaching,
            "plan_lengths": self.lengths,
            "mean_abs_predicted_from_images_minus_measured": self.gap_images,
            "within_bound_open_loop_from_images": self.within_images,
            "mean_abs_predicted_minus_measured": self.gap,
            "mean_abs_predicted_minus_measured_closed_loop": self.gap_closed,
            "within_bound_open_loop": self.within_open,
            "within_bound_closed_loop": self.within_closed,
        })
    }
}

/// `report.json` and `report.md`.
#[allow(clippy::too_many_arguments)]
fn report(
    opts: &Options,
    params: &CoffeeParams,
    trials: usize,
    main: &Outcome,
    seeds: &Robustness,
    summary: &Summary,
    figures: Vec<String>,
    out: &Path,
) -> Result<()> {
    let learned = &main.learnt.learned;
    let report = json!({
        "experiment": "coffee",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "transitions": main.learnt.data.len(),
        "partitions": learned.partitions.len(),
        "symbols": learned.model.symbols.len(),
        "operators": learned.model.operators.len(),
        "windows": {"UnlockCabinet": params.unlock_window, "PickPlaceCup": params.pick_window},
        "plan": plan_json(main),
        "error": main.planned().parts().err(),
        "paper_plan": is_paper_plan(main),
        "ranges_inside_windows": ranges_inside(main, params),
        "predicted_closed_loop": main.plan().map(|p| p.success_probability.get()),
        "predicted_open_loop_symbolic": main.predicted_open(),
        "predicted_open_loop_from_images": main.images_open(),
        "theorem3_bound": main.bound(),
        "measured_success": {"open_loop": main.open_loop(), "closed_loop": main.closed_loop()},
        "trials": trials,
        "robustness": {"summary": summary.json(), "seeds": seeds.rows},
        "figures": figures,
    });
    let md = report_head(opts, params, trials, main) + &report_robustness(trials, seeds, summary);
    runner::write_report(out, &report, &md)
}

/// The report's title and the default seed's table.
fn report_head(opts: &Options, params: &CoffeeParams, trials: usize, main: &Outcome) -> String {
    let learned = &main.learnt.learned;
    let predicted = main.plan().map(|p| p.success_probability.get());
    format!(
        "# Make coffee (paper §IV-B)\n\nseed {seed}, {n_data} trials{quick}; true windows: \
         UnlockCabinet {u:?}, PickPlaceCup {p:?}\n\n\
         | quantity | paper | ours |\n|---|---|---|\n\
         | plan | UnlockCabinet(66–72), OpenCabinet(), PickPlaceCup(−15–12), PressButton() | {plan} |\n\
         | ranges inside the true windows | – | {inside} |\n\
         | predicted success, open loop, from the images (Equation 2) | – | {pred_images} |\n\
         | predicted success, open loop, by the symbolic model | – | {pred_open} |\n\
         | predicted success, closed loop (the policy) | – | {pred} |\n\
         | Theorem 3 bound on the θ choices | – | {bound} |\n\
         | measured success, {trials} runs, open loop | – | {open} |\n\
         | measured success, {trials} runs, closed loop | – | {closed} |\n\
         | symbols | – | {sym} |\n| operators | – | {ops} |\n\n",
        seed = opts.seed,
        n_data = main.learnt.data.len(),
        quick = super::quick_note(opts),
        u = params.unlock_window,
        p = params.pick_window,
        plan = plan_text(main),
        inside = if ranges_inside(main, params) {
            "yes"
        } else {
            "no"
        },
        pred_images = runner::fmt_or_dash(main.images_open(), 3),
        pred_open = runner::fmt_or_dash(main.predicted_open(), 3),
        pred = runner::fmt_or_dash(predicted, 3),
        bound = runner::fmt_or_dash(main.bound(), 3),
        open = fmt_rate(main.open_loop()),
        closed = fmt_rate(main.closed_loop()),
        sym = learned.model.symbols.len(),
        ops = learned.model.operators.len(),
    )
}

/// The report's robustness table and its summary.
fn report_robustness(trials: usize, seeds: &Robustness, s: &Summary) -> String {
    format!(
        "## Robustness over {n} seeds of data collection\n\n\
         A plan reaches the goal when at least 80 % of its {trials} open-loop executions from \
         sampled starts do.\n\n\
         | seed | plan length | plan | paper's plan | ranges inside windows | predicted, open loop, images | predicted, open loop, symbols | predicted, closed loop | Theorem 3 bound | open loop | closed loop | reaches goal |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n{table}\n\
         Plans found for {planned} of {n} seeds; the paper's four-step plan for {paper} \
         ({inside_n} with both ranges inside the true windows); goal-reaching plans for \
         {reaching} of {n}; mean |predicted − measured| open loop {gap_images:.3} from the \
         images and {gap:.3} by the symbolic model, {gap_closed:.3} closed loop; \
         |predicted − measured| at most max(0.05, the Theorem 3 bound) for {within_images} of \
         {planned} plans open loop from the images, {within_open} by the symbolic model, \
         {within_closed} closed loop.\n\n\
         Timings, and the plan time beside the paper's {paper_t} s, are in `timings.md`: they \
         vary from run to run, while this report is the same for a seed whatever the thread \
         count.\n",
        n = s.n,
        table = seeds.table,
        planned = s.planned,
        paper = s.paper,
        inside_n = s.inside,
        reaching = s.reaching,
        gap_images = s.gap_images,
        gap = s.gap,
        gap_closed = s.gap_closed,
        within_images = s.within_images,
        within_open = s.within_open,
        within_closed = s.within_closed,
        paper_t = PAPER_PLAN_SECONDS,
    )
}

/// `timings.json` and `timings.md`.
fn timings(opts: &Options, main: &Outcome, seed_times: &[Value], out: &Path) -> Result<()> {
    let stage_seconds = runner::stage_seconds(&main.learnt.learned);
    let plan_seconds = main.plan().map(|_| main.planned().seconds);
    let timings = json!({
        "plan_seconds": plan_seconds,
        "paper_plan_seconds": PAPER_PLAN_SECONDS,
        "learn_seconds": main.learnt.learn_seconds,
        "stage_seconds": stage_seconds,
        "robustness": seed_times,
    });
    let mean = |key: &str| {
        let v: Vec<f64> = seed_times.iter().filter_map(|t| t[key].as_f64()).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let tmd = format!(
        "# Make coffee: timings\n\nseed {seed}\n\n| quantity | paper | ours |\n|---|---|---|\n\
         | plan time | {paper_t} s | {plan_t} |\n| learning time | – | {learn:.3} s |\n\
         | mean plan time over {n} seeds | – | {mean_plan:.2} ms |\n\
         | mean learning time over {n} seeds | – | {mean_learn:.3} s |\n\n\
         Stages, seed {seed} (s): {stages}\n",
        seed = opts.seed,
        paper_t = PAPER_PLAN_SECONDS,
        plan_t = plan_seconds.map_or("–".into(), |t| format!("{:.2} ms", t * 1e3)),
        learn = main.learnt.learn_seconds,
        n = seed_times.len(),
        mean_plan = mean("plan_seconds") * 1e3,
        mean_learn = mean("learn_seconds"),
        stages = serde_json::to_string(&stage_seconds)?,
    );
    runner::write_timings(out, &timings, &tmd)
}
