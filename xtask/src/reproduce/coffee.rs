//! The make-coffee experiment of §IV-B: 202 trials from documented start situations, the
//! pipeline with the paper's coffee settings (DBSCAN ε = 0.9, min 5; ANOVA top-4 features), the
//! plan from the task's start, 100 simulated executions of it, and the same over 20 seeds of
//! data collection.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use domains::coffee::{self, Coffee, CoffeeParams, CoffeeSkill};
use pamdp_core::{Dataset, Environment, Plan, State, rng};
use parasym::pipeline::execute::{Start, run_closed_loop, run_open_loop, success_rate};
use parasym::pipeline::{Learned, Pipeline, Predicate};
use serde_json::{Value, json};

use super::runner::{self, Learnt, Planned};
use super::{Options, write, write_json};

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
    Ok(vec![
        Predicate::parse("button.pressed > 0.5")?,
        Predicate::parse(&format!("cup.area > {}", coffee::CUP_SEEN_AREA))?,
        Predicate::parse(&format!("cup.x > {}", coffee::CUP_IN_MACHINE_X))?,
    ])
}

fn reached(s: &State) -> bool {
    coffee::observed_goal(s).unwrap_or(false)
}

/// One seed of data collection, learned, planned and executed.
struct Outcome {
    data: Dataset,
    learned: Learned,
    learn_seconds: f64,
    /// The problem and plan from the task's start, with the plan time; or why there is none.
    planned: Planned,
    open_loop: Option<f64>,
    closed_loop: Option<f64>,
    /// The open-loop prediction from the images, from the runs' sampled starts.
    images_open: Option<f64>,
}

impl Outcome {
    fn plan(&self) -> Option<&Plan> {
        self.planned.plan()
    }

    /// The model's probability that the plan as it is reaches the goal.
    fn predicted_open(&self) -> Option<f64> {
        self.planned.result.as_ref().ok().map(|(problem, p)| {
            self.learned
                .model
                .open_loop_success(&problem.start, &problem.goal, p)
        })
    }

    /// Theorem 3's bound on the plan's θ choices.
    fn bound(&self) -> Option<f64> {
        self.plan().map(|p| self.learned.plan_bound(p).total)
    }

    fn skills(&self) -> Vec<CoffeeSkill> {
        self.plan().map_or_else(Vec::new, |p| {
            p.steps
                .iter()
                .filter_map(|s| CoffeeSkill::ALL.get(s.skill.index()).copied())
                .collect()
        })
    }

    fn is_paper_plan(&self) -> bool {
        self.skills() == PAPER_PLAN
    }

    /// Whether every parameterized step's θ range lies inside its skill's true window.
    fn ranges_inside(&self, p: &CoffeeParams) -> bool {
        self.plan().is_some_and(|plan| {
            plan.steps.iter().all(|s| match window(p, s.skill.index()) {
                Some([a, b]) => s.theta_range.lower()[0] >= a && s.theta_range.upper()[0] <= b,
                None => true,
            })
        })
    }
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
    let Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans,
    } = learn_and_plan(params, seed, opts)?;
    let planned = plans
        .into_iter()
        .next()
        .context("the experiment made no plan")?;
    let goal = goal()?;
    let (mut open_loop, mut closed_loop, mut images_open) = (None, None, None);
    if let Ok((problem, plan)) = &planned.result {
        let starts = super::image_starts(&env, &Start::Reset, seed)?;
        images_open = super::image_open_loop(&learned, problem, plan, &starts).map(|p| p.success);
        open_loop = Some(
            success_rate(&env, trials, seed ^ 0x0be1, &|e: &mut Coffee, s| {
                run_open_loop(e, &Start::Reset, plan, &reached, s)
            })?
            .0,
        );
        closed_loop = Some(
            success_rate(&env, trials, seed ^ 0xc105, &|e: &mut Coffee, s| {
                run_closed_loop(
                    e,
                    &Start::Reset,
                    &pipeline,
                    &learned,
                    &goal,
                    &reached,
                    2 * plan.steps.len() + 3,
                    s,
                )
            })?
            .0,
        );
    }
    Ok(Outcome {
        data,
        learned,
        learn_seconds,
        planned,
        open_loop,
        closed_loop,
        images_open,
    })
}

fn plan_text(o: &Outcome) -> String {
    let Some(plan) = o.plan() else {
        return "–".into();
    };
    plan.steps
        .iter()
        .map(|s| {
            let name = &o.learned.skills[s.skill.index()].name;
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
        plan.steps
            .iter()
            .map(|s| {
                json!({
                    "skill": o.learned.skills[s.skill.index()].name,
                    "theta_range": [s.theta_range.lower(), s.theta_range.upper()],
                    "operator": s.operator,
                })
            })
            .collect()
    })
}

fn fmt_rate(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.2}"))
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
    pamdp_core::io::write_msgpack(&main.data, &out.join("dataset.msgpack"))?;
    super::write_model(&out, &main.learned)?;
    if let Ok((problem, _)) = &main.planned.result {
        write(
            &out.join("problem.pddl"),
            &ppddl::write_problem(&main.learned.model, problem)?,
        )?;
    }
    let mut figures = super::figures::write(&main.learned, &out)?;
    if let Some(plan) = main.plan() {
        let along = [super::figures::PlanFigure {
            name: "make coffee",
            plan,
            goal: &reached,
        }];
        if super::figures::plan_steps(&main.learned, &main.data, &along, &out.join("theta.png"))? {
            figures.push("theta.png".into());
        }
    }
    if super::figures::cup_symbols(&main.learned, &out.join("cup.png"))? {
        figures.push("cup.png".into());
    }
    let windows = [
        ("UnlockCabinet", params.unlock_window),
        ("PickPlaceCup", params.pick_window),
    ];
    if super::figures::theta_ranges(
        &main.learned,
        &main.data,
        &windows,
        &out.join("theta-ranges.png"),
    )? {
        figures.push("theta-ranges.png".into());
    }

    // 2. Robustness: the same over 20 seeds of data collection.
    let n_seeds = if opts.quick { 5 } else { ROBUSTNESS_SEEDS };
    let mut rows = Vec::new();
    let mut table = String::new();
    let mut outcomes = Vec::new();
    let mut seed_times = Vec::new();
    for seed in opts.seed..opts.seed + n_seeds {
        eprintln!("robustness: seed {seed}");
        let o = if seed == opts.seed {
            None
        } else {
            Some(experiment(&params, seed, trials, opts)?)
        };
        let o = o.as_ref().unwrap_or(&main);
        let reaches = o.open_loop.is_some_and(|s| s >= 0.8);
        let _ = writeln!(
            table,
            "| {seed} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            o.plan().map_or("no".into(), |p| p.steps.len().to_string()),
            plan_text(o),
            if o.is_paper_plan() { "yes" } else { "no" },
            if o.ranges_inside(&params) {
                "yes"
            } else {
                "no"
            },
            o.images_open.map_or("–".into(), |p| format!("{p:.2}")),
            o.predicted_open().map_or("–".into(), |p| format!("{p:.2}")),
            o.plan().map_or("–".into(), |p| format!(
                "{:.2}",
                p.success_probability.get()
            )),
            o.bound().map_or("–".into(), |b| format!("{b:.2}")),
            fmt_rate(o.open_loop),
            fmt_rate(o.closed_loop),
            if reaches { "yes" } else { "no" },
        );
        rows.push(json!({
            "seed": seed,
            "plan": plan_json(o),
            "error": o.planned.result.as_ref().err(),
            "paper_plan": o.is_paper_plan(),
            "ranges_inside_windows": o.ranges_inside(&params),
            "predicted_success": o.plan().map(|p| p.success_probability.get()),
            "predicted_open_loop_success": o.predicted_open(),
            "predicted_open_loop_from_images": o.images_open,
            "theorem3_bound": o.bound(),
            "measured_success": {"open_loop": o.open_loop, "closed_loop": o.closed_loop},
            "reaches_goal": reaches,
            "symbols": o.learned.model.symbols.len(),
            "operators": o.learned.model.operators.len(),
        }));
        seed_times.push(json!({
            "seed": seed,
            "learn_seconds": o.learn_seconds,
            "plan_seconds": o.plan().map(|_| o.planned.seconds),
        }));
        outcomes.push(SeedSummary {
            length: o.plan().map(|p| p.steps.len()),
            paper_plan: o.is_paper_plan(),
            inside: o.ranges_inside(&params),
            reaches,
            predicted: o.predicted_open(),
            predicted_images: o.images_open,
            measured: o.open_loop,
            predicted_closed: o.plan().map(|p| p.success_probability.get()),
            measured_closed: o.closed_loop,
            bound: o.bound(),
        });
    }
    let n = outcomes.len();
    let count = |f: fn(&SeedSummary) -> bool| outcomes.iter().filter(|o| f(o)).count();
    let planned = count(|o| o.length.is_some());
    let paper = count(|o| o.paper_plan);
    let inside = count(|o| o.paper_plan && o.inside);
    let reaching = count(|o| o.reaches);
    let lengths: Vec<usize> = outcomes.iter().filter_map(|o| o.length).collect();
    let mean_of = |gaps: Vec<f64>| {
        if gaps.is_empty() {
            f64::NAN
        } else {
            gaps.iter().sum::<f64>() / gaps.len() as f64
        }
    };
    let mean_gap = mean_of(
        outcomes
            .iter()
            .filter_map(|o| Some((o.predicted? - o.measured?).abs()))
            .collect(),
    );
    let mean_gap_images = mean_of(
        outcomes
            .iter()
            .filter_map(|o| Some((o.predicted_images? - o.measured?).abs()))
            .collect(),
    );
    let mean_gap_closed = mean_of(
        outcomes
            .iter()
            .filter_map(|o| Some((o.predicted_closed? - o.measured_closed?).abs()))
            .collect(),
    );
    let within_images = count(|o| o.within().0);
    let within_open = count(|o| o.within().1);
    let within_closed = count(|o| o.within().2);
    let summary = json!({
        "seeds": n,
        "plans_found": planned,
        "paper_plans": paper,
        "paper_plans_with_ranges_inside_windows": inside,
        "goal_reaching_plans": reaching,
        "plan_lengths": lengths,
        "mean_abs_predicted_from_images_minus_measured": mean_gap_images,
        "within_bound_open_loop_from_images": within_images,
        "mean_abs_predicted_minus_measured": mean_gap,
        "mean_abs_predicted_minus_measured_closed_loop": mean_gap_closed,
        "within_bound_open_loop": within_open,
        "within_bound_closed_loop": within_closed,
    });

    // 3. The report.
    let (plan_seconds, predicted) = main.plan().map_or((None, None), |p| {
        (
            Some(main.planned.seconds),
            Some(p.success_probability.get()),
        )
    });
    let mut stage_seconds = serde_json::Map::new();
    for (stage, s) in &main.learned.stage_seconds.0 {
        stage_seconds.insert(stage.to_string(), json!(s));
    }
    let report = json!({
        "experiment": "coffee",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "transitions": main.data.len(),
        "partitions": main.learned.partitions.len(),
        "symbols": main.learned.model.symbols.len(),
        "operators": main.learned.model.operators.len(),
        "windows": {"UnlockCabinet": params.unlock_window, "PickPlaceCup": params.pick_window},
        "plan": plan_json(&main),
        "error": main.planned.result.as_ref().err(),
        "paper_plan": main.is_paper_plan(),
        "ranges_inside_windows": main.ranges_inside(&params),
        "predicted_success": predicted,
        "predicted_open_loop_success": main.predicted_open(),
        "predicted_open_loop_from_images": main.images_open,
        "theorem3_bound": main.bound(),
        "measured_success": {"open_loop": main.open_loop, "closed_loop": main.closed_loop},
        "trials": trials,
        "robustness": {"summary": summary, "seeds": rows},
        "figures": figures,
    });
    write_json(&out.join("report.json"), &report)?;
    let md = format!(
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
         | symbols | – | {sym} |\n| operators | – | {ops} |\n\n\
         ## Robustness over {n} seeds of data collection\n\n\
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
        seed = opts.seed,
        n_data = main.data.len(),
        quick = if opts.quick { " (quick)" } else { "" }.to_string() + &super::floor_note(opts),
        u = params.unlock_window,
        p = params.pick_window,
        plan = plan_text(&main),
        inside = if main.ranges_inside(&params) {
            "yes"
        } else {
            "no"
        },
        pred = predicted.map_or("–".into(), |p| format!("{p:.3}")),
        pred_open = main
            .predicted_open()
            .map_or("–".into(), |p| format!("{p:.3}")),
        open = fmt_rate(main.open_loop),
        closed = fmt_rate(main.closed_loop),
        paper_t = PAPER_PLAN_SECONDS,
        sym = main.learned.model.symbols.len(),
        ops = main.learned.model.operators.len(),
        inside_n = inside,
        gap = mean_gap,
        gap_images = mean_gap_images,
        pred_images = main.images_open.map_or("–".into(), |p| format!("{p:.3}")),
        gap_closed = mean_gap_closed,
        bound = main.bound().map_or("–".into(), |b| format!("{b:.3}")),
    );
    write(&out.join("report.md"), &md)?;
    println!("{md}");
    let timings = json!({
        "plan_seconds": plan_seconds,
        "paper_plan_seconds": PAPER_PLAN_SECONDS,
        "learn_seconds": main.learn_seconds,
        "stage_seconds": stage_seconds,
        "robustness": seed_times,
    });
    write_json(&out.join("timings.json"), &timings)?;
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
        learn = main.learn_seconds,
        mean_plan = mean("plan_seconds") * 1e3,
        mean_learn = mean("learn_seconds"),
        stages = serde_json::to_string(&stage_seconds)?,
    );
    write(&out.join("timings.md"), &tmd)?;
    println!("{tmd}");
    println!("wrote {}", out.display());
    Ok(())
}
