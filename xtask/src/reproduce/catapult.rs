//! The catapult experiment of §IV-A: collect 10,000 shots, learn the symbols, plan for the
//! paper's two goals from the canonical start and from start states drawn from the start
//! distribution, and run each plan in the simulator.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use domains::catapult::{self, Catapult, CatapultParams};
use pamdp_core::{Plan, Problem, State, collect};
use parasym::pipeline::execute::Start;
use parasym::pipeline::{Learned, Pipeline, Predicate};
use serde_json::json;

use super::runner::{self, Learnt, Runs};
use super::{Options, write};

struct Goal {
    name: &'static str,
    predicates: Vec<Predicate>,
    test: Box<dyn Fn(&State) -> bool + Sync>,
}

fn goals(p: &CatapultParams) -> Result<Vec<Goal>> {
    let down = catapult::goals::DOWN_PHI;
    let all_down = catapult::goals::all_walls_down_predicates()
        .iter()
        .map(|p| Predicate::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    // Wall 1's centre when its far face touches obstacle 1's near face, less the tolerance.
    let against_x = p.obstacle_x(0)
        - p.obstacle_width / 2.0
        - p.wall_width / 2.0
        - catapult::goals::AGAINST_TOLERANCE;
    let against = vec![
        Predicate::parse(&format!("|wall1.phi| < {down}"))?,
        Predicate::parse(&format!("wall1.x > {against_x:.4}"))?,
    ];
    let params = p.clone();
    Ok(vec![
        Goal {
            name: "all walls down",
            predicates: all_down,
            test: Box::new(|s| catapult::all_walls_down(s).unwrap_or(false)),
        },
        Goal {
            name: "wall 1 against obstacle 1, standing",
            predicates: against,
            test: Box::new(move |s| catapult::wall1_against_obstacle1(s, &params).unwrap_or(false)),
        },
    ])
}

/// The experiment's data, model and plans: θ uniform on [0, 1.57] until 10,000 shots (3,000
/// quick, §IV-A1), learned with the paper's settings (§IV-A2–3), one plan per goal from the
/// data's start symbols. Also the seconds collection took.
pub fn learn_and_plan(opts: &Options) -> Result<(Learnt, f64)> {
    let params = CatapultParams::default();
    let env = Catapult::new(params.clone())?;
    let t = Instant::now();
    let mut collect_params = env.paper_collect_params(opts.seed);
    if opts.quick {
        collect_params.transitions = 3_000;
    }
    eprintln!("collecting {} shots …", collect_params.transitions);
    let data = collect(&env, &collect_params, &|_| {})?;
    let collect_seconds = t.elapsed().as_secs_f64();
    eprintln!("learning …");
    let pipeline = opts
        .merger(Pipeline::builder()?)
        .name("catapult")
        .seed(opts.seed)
        .build()?;
    let (learned, learn_seconds) = runner::learn(&pipeline, &data)?;
    let plans = goals(&params)?
        .iter()
        .map(|g| runner::plan(&pipeline, &learned, &g.predicates, None))
        .collect();
    let learnt = Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans,
    };
    Ok((learnt, collect_seconds))
}

pub fn run(opts: &Options) -> Result<()> {
    let out = PathBuf::from("target/reproduce/catapult");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let params = CatapultParams::default();
    let env = Catapult::new(params.clone())?;

    // 1.–2. Collect and learn (§IV-A1–3), plan for each goal.
    let (learnt, collect_seconds) = learn_and_plan(opts)?;
    pamdp_core::io::write_msgpack(&learnt.data, &out.join("dataset.msgpack"))?;
    super::write_model(&out, &learnt.learned)?;
    let mut figures = super::figures::write(&learnt.learned, &out)?;

    // 3. Run each plan (§IV-A4–5).
    let goal_list = goals(&params)?;
    let rows = measure_goals(opts, &env, &learnt, &goal_list, &out, &mut figures)?;
    let along: Vec<super::figures::PlanFigure<'_>> = goal_list
        .iter()
        .zip(&learnt.plans)
        .filter_map(|(goal, planned)| {
            Some(super::figures::PlanFigure {
                name: goal.name,
                plan: planned.plan()?,
                goal: &*goal.test,
            })
        })
        .collect();
    let theta = out.join("theta.png");
    if super::figures::plan_steps(&learnt.learned, &learnt.data, &along, &theta)? {
        figures.push("theta.png".into());
    }
    report(opts, &params, &learnt, &rows, figures, &out)?;
    timings(opts, &learnt, &goal_list, collect_seconds, &out)
}

/// The report's goal table (Markdown rows) and its goal entries (JSON).
#[derive(Default)]
struct GoalRows {
    table: String,
    json: Vec<serde_json::Value>,
}

impl GoalRows {
    /// The row of a goal's plan run from one start.
    fn add(
        &mut self,
        goal: &str,
        start: &str,
        learned: &Learned,
        (problem, plan): (&Problem, &Plan),
        m: &runner::Measured,
        trials: usize,
    ) {
        let p = runner::predicted(learned, problem, plan);
        let images = m.images.as_ref().map(|p| p.success);
        let _ = writeln!(
            self.table,
            "| {goal} | {start} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
            plan.steps.len(),
            runner::fmt_or_dash(images, 3),
            p.open,
            p.closed,
            p.bound.total,
            m.open_loop,
            m.closed_loop,
        );
        self.json.push(json!({
            "name": goal,
            "start": start,
            "plan": runner::plan_json(learned, plan),
            "predicted_closed_loop": p.closed,
            "predicted_open_loop_symbolic": p.open,
            "predicted_open_loop_from_images": images,
            "theorem3_bound": p.bound.total,
            "step_bounds": p.bound.steps,
            "measured_success": {"open_loop": m.open_loop, "closed_loop": m.closed_loop},
            "trials": trials,
        }));
    }
}

/// Each goal's plan run from the canonical start and from sampled starts; the plan's problem
/// and a picture of its shots are written beside the report.
fn measure_goals(
    opts: &Options,
    env: &Catapult,
    learnt: &Learnt,
    goal_list: &[Goal],
    out: &Path,
    figures: &mut Vec<String>,
) -> Result<GoalRows> {
    let trials = if opts.quick { 20 } else { 100 };
    let canonical = env.clone().reset_canonical(env.params().wall_x[0]);
    let mut rows = GoalRows::default();
    for (g, (goal, planned)) in goal_list.iter().zip(&learnt.plans).enumerate() {
        let (problem, plan) = match planned.parts() {
            Ok(x) => x,
            Err(e) => {
                eprintln!("goal `{}`: no plan: {e}", goal.name);
                rows.json.push(json!({"name": goal.name, "error": e}));
                continue;
            }
        };
        let picture = format!("plan-{}.png", g + 1);
        super::figures::plan_shots(env.params(), plan, opts.seed, &out.join(&picture))?;
        figures.push(picture);
        let model = planned.model(&learnt.learned);
        let pddl = ppddl::write_problem(&model.model, problem)?;
        write(&out.join(format!("problem-{}.pddl", g + 1)), &pddl)?;
        let runs = Runs {
            env,
            goal: &goal.predicates,
            reached: goal.test.as_ref(),
            trials,
            seed: opts.seed,
        };
        let starts = [
            ("canonical", Start::State(canonical.clone())),
            ("sampled", Start::Reset),
        ];
        for (start_name, start) in starts {
            let m = runs.measure(learnt, planned, (problem, plan), &start)?;
            rows.add(goal.name, start_name, model, (problem, plan), &m, trials);
        }
    }
    Ok(rows)
}

/// `report.json` and `report.md`: the model's size, the wall-1 operator, the goal table.
fn report(
    opts: &Options,
    params: &CatapultParams,
    learnt: &Learnt,
    rows: &GoalRows,
    figures: Vec<String>,
    out: &Path,
) -> Result<()> {
    let learned = &learnt.learned;
    let wall1_probability = wall1_operator_probability(learned, params);
    let report = json!({
        "experiment": "catapult",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "transitions": learnt.data.len(),
        "partitions": learned.partitions.len(),
        "symbols": learned.model.symbols.len(),
        "operators": learned.model.operators.len(),
        "wall1_operator_probability": wall1_probability,
        "goals": rows.json,
        "figures": figures,
    });
    let md = format!(
        "# Catapult (paper §IV-A)\n\nseed {seed}, {n} shots{quick}\n\n| quantity | paper | ours |\n|---|---|---|\n\
         | symbols | 16 | {sym} |\n| operators | – | {ops} |\n| wall-1 operator probability | 0.96 | {w1} |\n\
         \n| goal | start | plan length | predicted, open loop, images | predicted, open loop, symbols | predicted, closed loop | Theorem 3 bound | open loop | closed loop |\n|---|---|---|---|---|---|---|---|---|\n{table}\n\
         *Predicted, open loop, images* is Equation 2 carried through the data's images from \
         the runs' start states (`Learned::image_open_loop`, 1,000 particles); *symbols* the \
         symbolic model's probability that the plan as it is reaches the goal \
         (`SymbolicModel::open_loop_success`); *predicted, closed loop* the policy's, \
         planning again after every shot; *Theorem 3 bound* is Σ √d·K·Δ/2 over the plan's \
         steps, how far its θ choices may lie below the best on their grids \
         (`Learned::plan_bound`); the last two columns are the measured shares of the \
         simulator runs.\n\n\
         Timings, and the plan times beside the paper's 4.5 ms, are in `timings.md`: they vary \
         from run to run, while this report is the same for a seed whatever the thread count.\n",
        seed = opts.seed,
        n = learnt.data.len(),
        quick = super::quick_note(opts),
        sym = learned.model.symbols.len(),
        ops = learned.model.operators.len(),
        w1 = runner::fmt_or_dash(wall1_probability, 3),
        table = rows.table,
    );
    runner::write_report(out, &report, &md)
}

/// `timings.json` and `timings.md`: collection, learning and plan times.
fn timings(
    opts: &Options,
    learnt: &Learnt,
    goal_list: &[Goal],
    collect_seconds: f64,
    out: &Path,
) -> Result<()> {
    let mut stage_seconds = runner::stage_seconds(&learnt.learned);
    stage_seconds.insert("collect".into(), json!(collect_seconds));
    let plan_times: Vec<(&str, f64)> = goal_list
        .iter()
        .zip(&learnt.plans)
        .map(|(g, p)| (g.name, p.seconds))
        .collect();
    let timings = json!({
        "learn_seconds": learnt.learn_seconds,
        "stage_seconds": stage_seconds,
        "paper_plan_seconds": 4.5e-3,
        "plans": plan_times
            .iter()
            .map(|(name, s)| json!({"name": name, "plan_seconds": s}))
            .collect::<Vec<_>>(),
    });
    let rows: String = plan_times
        .iter()
        .map(|(name, s)| format!("| plan time, {name} | 4.5 ms | {:.2} ms |\n", s * 1e3))
        .collect();
    let tmd = format!(
        "# Catapult: timings\n\nseed {seed}{quick}\n\n| quantity | paper | ours |\n|---|---|---|\n\
         | learning time | – | {learn:.1} s |\n{rows}\nStages (s): {stages}\n",
        seed = opts.seed,
        quick = if opts.quick { " (quick)" } else { "" },
        learn = learnt.learn_seconds,
        stages = serde_json::to_string(&stage_seconds)?,
    );
    runner::write_timings(out, &timings, &tmd)
}

/// The highest probability of an outcome that knocks wall 1 down from the canonical start.
fn wall1_operator_probability(learned: &Learned, p: &CatapultParams) -> Option<f64> {
    let start = {
        let mut env = Catapult::new(p.clone()).ok()?;
        env.reset_canonical(p.wall_x[0])
    };
    let start_symbols = parasym::pipeline::execute::state_symbols(learned, &start);
    let phi = learned.state_space.index("wall1.phi").ok()?;
    learned
        .model
        .operators
        .iter()
        .filter(|op| {
            op.precondition
                .iter()
                .all(|l| start_symbols.contains(&l.symbol) == l.positive)
        })
        .flat_map(|op| op.outcomes.iter())
        .filter(|o| {
            o.add.iter().any(|s| {
                let g = &learned.groundings[s.index()];
                let f = &learned.factors[g.factor];
                f.variables.iter().position(|&v| v == phi).is_some_and(|c| {
                    g.samples
                        .column(c)
                        .iter()
                        .filter(|x| x.abs() > catapult::goals::DOWN_PHI)
                        .count()
                        * 10
                        >= 9 * g.samples.nrows()
                })
            })
        })
        .map(|o| o.probability.get())
        .reduce(f64::max)
}
