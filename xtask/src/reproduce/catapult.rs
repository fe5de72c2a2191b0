//! The catapult experiment of §IV-A: collect 10,000 shots, learn the symbols, plan for the
//! paper's two goals from the canonical start and from start states drawn from the start
//! distribution, and run each plan in the simulator.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use domains::catapult::{self, Catapult, CatapultParams};
use pamdp_core::{State, collect};
use parasym::pipeline::execute::{Start, run_closed_loop, run_open_loop, success_rate};
use parasym::pipeline::{Pipeline, Predicate};
use serde_json::json;

use super::runner::{self, Learnt};
use super::{Options, write, write_json};

struct Goal {
    name: &'static str,
    predicates: Vec<Predicate>,
    test: Box<dyn Fn(&State) -> bool + Sync>,
}

fn goals(p: &CatapultParams) -> Result<Vec<Goal>> {
    let down = catapult::goals::DOWN_PHI;
    let all_down = (1..=3)
        .map(|i| Predicate::parse(&format!("|wall{i}.phi| > {down}")))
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
    let mut stage_seconds = serde_json::Map::new();

    // 1.–2. Collect and learn (§IV-A1–3), plan for each goal.
    let (learnt, collect_seconds) = learn_and_plan(opts)?;
    let Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans: planned_goals,
    } = &learnt;
    let learn_seconds = *learn_seconds;
    stage_seconds.insert("collect".into(), json!(collect_seconds));
    pamdp_core::io::write_msgpack(data, &out.join("dataset.msgpack"))?;
    for (stage, s) in &learned.stage_seconds.0 {
        stage_seconds.insert(stage.to_string(), json!(s));
    }
    super::write_model(&out, learned)?;
    let mut figures = super::figures::write(learned, &out)?;

    // 3. Run each plan (§IV-A4–5).
    let trials = if opts.quick { 20 } else { 100 };
    let mut goal_rows = Vec::new();
    let mut plan_times = Vec::new();
    let mut table = String::new();
    let goal_list = goals(&params)?;
    let mut plans = Vec::new();
    for (g, (goal, planned)) in goal_list.iter().zip(planned_goals).enumerate() {
        plan_times.push(json!({"name": goal.name, "plan_seconds": planned.seconds}));
        let (problem, plan) = match &planned.result {
            Ok(x) => x,
            Err(e) => {
                eprintln!("goal `{}`: no plan: {e}", goal.name);
                goal_rows.push(json!({"name": goal.name, "error": e}));
                continue;
            }
        };
        let predicted_open = learned
            .model
            .open_loop_success(&problem.start, &problem.goal, plan);
        let bound = learned.plan_bound(plan);
        let file = format!("problem-{}.pddl", g + 1);
        let picture = format!("plan-{}.png", g + 1);
        super::figures::plan_shots(&params, plan, opts.seed, &out.join(&picture))?;
        figures.push(picture);
        plans.push((g, plan.clone()));
        write(
            &out.join(&file),
            &ppddl::write_problem(&learned.model, problem)?,
        )?;
        let steps: Vec<_> = plan
            .steps
            .iter()
            .map(|s| json!({"skill": learned.skills[s.skill.index()].name, "theta_range": [s.theta_range.lower(), s.theta_range.upper()], "operator": s.operator}))
            .collect();
        for (start_name, start) in [
            (
                "canonical",
                Start::State(env.clone().reset_canonical(params.wall_x[0])),
            ),
            ("sampled", Start::Reset),
        ] {
            let starts = super::image_starts(&env, &start, opts.seed)?;
            let predicted_images =
                super::image_open_loop(learned, problem, plan, &starts).map(|p| p.success);
            let open = success_rate(
                &env,
                trials,
                opts.seed ^ 0x0be1,
                &|e: &mut Catapult, seed| run_open_loop(e, &start, plan, goal.test.as_ref(), seed),
            )?
            .0;
            let closed = success_rate(
                &env,
                trials,
                opts.seed ^ 0xc105,
                &|e: &mut Catapult, seed| {
                    run_closed_loop(
                        e,
                        &start,
                        pipeline,
                        learned,
                        &goal.predicates,
                        goal.test.as_ref(),
                        2 * plan.steps.len() + 3,
                        seed,
                    )
                },
            )?
            .0;
            let _ = writeln!(
                table,
                "| {} | {start_name} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                goal.name,
                plan.steps.len(),
                predicted_images.map_or("–".into(), |p| format!("{p:.3}")),
                predicted_open,
                plan.success_probability.get(),
                bound.total,
                open,
                closed,
            );
            goal_rows.push(json!({
                "name": goal.name,
                "start": start_name,
                "plan": steps,
                "predicted_success": plan.success_probability.get(),
                "predicted_open_loop_success": predicted_open,
                "predicted_open_loop_from_images": predicted_images,
                "theorem3_bound": bound.total,
                "step_bounds": bound.steps,
                "measured_success": {"open_loop": open, "closed_loop": closed},
                "trials": trials,
            }));
        }
    }
    let along: Vec<super::figures::PlanFigure<'_>> = plans
        .iter()
        .map(|(g, plan)| super::figures::PlanFigure {
            name: goal_list[*g].name,
            plan,
            goal: &*goal_list[*g].test,
        })
        .collect();
    if super::figures::plan_steps(learned, data, &along, &out.join("theta.png"))? {
        figures.push("theta.png".into());
    }

    let wall1_probability = wall1_operator_probability(learned, &params);
    let report = json!({
        "experiment": "catapult",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "transitions": data.len(),
        "partitions": learned.partitions.len(),
        "symbols": learned.model.symbols.len(),
        "operators": learned.model.operators.len(),
        "wall1_operator_probability": wall1_probability,
        "goals": goal_rows,
        "figures": figures,
    });
    write_json(&out.join("report.json"), &report)?;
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
        n = data.len(),
        quick = if opts.quick { " (quick)" } else { "" }.to_string() + &super::floor_note(opts),
        sym = learned.model.symbols.len(),
        ops = learned.model.operators.len(),
        w1 = wall1_probability.map_or("–".to_string(), |p| format!("{p:.3}")),
    );
    write(&out.join("report.md"), &md)?;
    println!("{md}");
    let timings = json!({
        "learn_seconds": learn_seconds,
        "stage_seconds": stage_seconds,
        "paper_plan_seconds": 4.5e-3,
        "plans": plan_times,
    });
    write_json(&out.join("timings.json"), &timings)?;
    let rows: String = plan_times
        .iter()
        .map(|p| {
            format!(
                "| plan time, {} | 4.5 ms | {:.2} ms |\n",
                p["name"].as_str().unwrap_or("?"),
                p["plan_seconds"].as_f64().unwrap_or(f64::NAN) * 1e3
            )
        })
        .collect();
    let tmd = format!(
        "# Catapult: timings\n\nseed {seed}{quick}\n\n| quantity | paper | ours |\n|---|---|---|\n\
         | learning time | – | {learn:.1} s |\n{rows}\nStages (s): {stages}\n",
        seed = opts.seed,
        quick = if opts.quick { " (quick)" } else { "" },
        learn = learn_seconds,
        stages = serde_json::to_string(&stage_seconds)?,
    );
    write(&out.join("timings.md"), &tmd)?;
    println!("{tmd}");
    println!("wrote {}", out.display());
    Ok(())
}

/// The highest probability of an outcome that knocks wall 1 down from the canonical start.
fn wall1_operator_probability(
    learned: &parasym::pipeline::Learned,
    p: &CatapultParams,
) -> Option<f64> {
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
