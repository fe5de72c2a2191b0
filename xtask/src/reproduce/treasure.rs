//! The Treasure Game of JAIR 2018 (§6.2) through our learner: the JAIR data collection (40
//! episodes × 1,000 options drawn uniformly among those that can run; quick: 10 × 300), the
//! pipeline with the settings `parasym learn` uses on a dataset of one's own
//! (`PipelineBuilder::auto`: the clustering scale chosen from the data), a plan from the game's start to "the
//! coin collected and back on the top row", and 100 simulated runs of it, open and closed loop.
//! Should the learner find no plan, the report says so with its error and the command still
//! succeeds.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use domains::treasure::{self, GOAL_PREDICATES, Treasure, TreasureOption};
use pamdp_core::{Dataset, Environment, State, rng};
use parasym::pipeline::execute::{Start, run_closed_loop, run_open_loop, success_rate};
use parasym::pipeline::{Learned, Pipeline, Predicate};
use serde_json::{Value, json};

use super::runner::{self, Learnt, Planned};
use super::{Options, write, write_json};

/// The sizes of the collection: (episodes, options per episode, simulated runs of the plan).
fn sizes(quick: bool) -> (usize, usize, usize) {
    if quick {
        (10, 300, 20)
    } else {
        (40, 1000, 100)
    }
}

fn goal() -> Result<Vec<Predicate>> {
    GOAL_PREDICATES
        .iter()
        .map(|p| Ok(Predicate::parse(p)?))
        .collect()
}

fn reached(s: &State) -> bool {
    treasure::goal_reached(s).unwrap_or(false)
}

/// How often the rare effects happened among the executed rows.
fn effect_counts(data: &Dataset) -> Value {
    let mut executed = [0usize; 9];
    let (mut key, mut bolt, mut gold, mut goal) = (0, 0, 0, 0);
    for ((s, sp), (&skill, &ran)) in data
        .before()
        .outer_iter()
        .zip(data.after().outer_iter())
        .zip(data.skill_ids().iter().zip(data.executed()))
    {
        if !ran {
            continue;
        }
        executed[skill.index()] += 1;
        // The key and the coin jump to the bag on the bottom row when picked up.
        key += usize::from(s[5] > 0.0 && s[5] < 0.9 && sp[5] > 0.9);
        bolt += usize::from(s[6] > 0.5 && sp[6] < 0.5);
        gold += usize::from(s[8] < 0.9 && sp[8] > 0.9);
        goal += usize::from(reached(&sp.to_vec()));
    }
    let per_option: serde_json::Map<String, Value> = TreasureOption::ALL
        .iter()
        .map(|o| (o.name().to_string(), json!(executed[o.id().index()])))
        .collect();
    json!({
        "executed": per_option,
        "key_picked_up": key,
        "bolt_opened": bolt,
        "coin_picked_up": gold,
        "goal_reached": goal,
    })
}

/// What came of learning and planning.
struct Outcome {
    learned: Learned,
    learn_seconds: f64,
    planned: Planned,
    open_loop: Option<f64>,
    closed_loop: Option<f64>,
    /// The open-loop prediction from the images, from the runs' starts.
    images: Option<parasym::pipeline::images::ImagePrediction>,
}

/// The model and plan from `data`: the settings `parasym learn` uses on a dataset of one's own
/// (docs/guide.md), and the plan from the game's start as `reset` draws it. The inner error is
/// why learning failed.
pub fn learn_and_plan(
    data: Dataset,
    opts: &Options,
) -> Result<std::result::Result<Learnt, String>> {
    let env = Treasure::new()?;
    let pipeline = opts
        .merger(Pipeline::builder()?.auto()?)
        .name("treasure")
        .seed(opts.seed)
        .build()?;
    let (learned, learn_seconds) = match runner::learn(&pipeline, &data) {
        Ok(l) => l,
        Err(e) => return Ok(Err(e.to_string())),
    };
    let start = env.clone().reset(&mut rng::task_rng(opts.seed, 0x57a7));
    let planned = runner::plan(&pipeline, &learned, &goal()?, Some(start));
    Ok(Ok(Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans: vec![planned],
    }))
}

/// The data of the experiment: the JAIR collection at the sizes of `opts`.
pub fn collect(opts: &Options) -> Result<Dataset> {
    let (episodes, per_episode, _) = sizes(opts.quick);
    Ok(treasure::collect(episodes, per_episode, opts.seed)?)
}

fn learn_plan_and_run(
    data: Dataset,
    opts: &Options,
    trials: usize,
) -> Result<std::result::Result<Outcome, String>> {
    let env = Treasure::new()?;
    let Learnt {
        pipeline,
        learned,
        learn_seconds,
        plans,
        ..
    } = match learn_and_plan(data, opts)? {
        Ok(l) => l,
        Err(e) => return Ok(Err(e)),
    };
    let planned = plans
        .into_iter()
        .next()
        .context("the experiment made no plan")?;
    let goal = goal()?;
    let (mut open_loop, mut closed_loop, mut images) = (None, None, None);
    if let Ok((problem, plan)) = &planned.result {
        let starts = super::image_starts(&env, &Start::Reset, opts.seed)?;
        images = super::image_open_loop(&learned, problem, plan, &starts);
        let open = |e: &mut Treasure, s| run_open_loop(e, &Start::Reset, plan, &reached, s);
        open_loop = Some(success_rate(&env, trials, opts.seed ^ 0x0be1, &open)?.0);
        let closed = |e: &mut Treasure, s| {
            let steps = 2 * plan.steps.len() + 3;
            run_closed_loop(
                e,
                &Start::Reset,
                &pipeline,
                &learned,
                &goal,
                &reached,
                steps,
                s,
            )
        };
        closed_loop = Some(success_rate(&env, trials, opts.seed ^ 0xc105, &closed)?.0);
    }
    Ok(Ok(Outcome {
        learned,
        learn_seconds,
        planned,
        open_loop,
        closed_loop,
        images,
    }))
}

fn plan_names(o: &Outcome) -> Option<Vec<String>> {
    let plan = o.planned.plan()?;
    Some(
        plan.steps
            .iter()
            .map(|s| o.learned.skills[s.skill.index()].name.clone())
            .collect(),
    )
}

fn fmt_rate(x: Option<f64>) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.2}"))
}

pub fn run(opts: &Options) -> Result<()> {
    let out = PathBuf::from("target/reproduce/treasure");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let (episodes, per_episode, trials) = sizes(opts.quick);
    eprintln!(
        "seed {}: collecting {episodes} × {per_episode} options …",
        opts.seed
    );
    let t = Instant::now();
    let data = collect(opts)?;
    let collect_seconds = t.elapsed().as_secs_f64();
    let executed = data.executed().iter().filter(|&&e| e).count();
    let effects = effect_counts(&data);
    eprintln!("learning from {} rows ({executed} executed) …", data.len());
    let n_rows = data.len();
    let outcome = learn_plan_and_run(data, opts, trials)?;

    // Files of the model, when there is one; stale ones from an earlier run are removed so
    // that what is in the directory is what this report describes.
    for f in ["model.msgpack", "model.txt", "domain.pddl", "problem.pddl"] {
        let _ = std::fs::remove_file(out.join(f));
    }
    if let Ok(o) = &outcome {
        super::write_model(&out, &o.learned)?;
        if let Ok((problem, _)) = &o.planned.result {
            write(
                &out.join("problem.pddl"),
                &ppddl::write_problem(&o.learned.model, problem)?,
            )?;
        }
    }

    let (learn_error, plan_error) = match &outcome {
        Err(e) => (Some(e.clone()), None),
        Ok(o) => (None, o.planned.result.as_ref().err().cloned()),
    };
    let ok = outcome.as_ref().ok();
    let plan = ok.and_then(plan_names);
    let predicted = ok.and_then(|o| o.planned.plan().map(|p| p.success_probability.get()));
    let predicted_open = ok.and_then(|o| {
        o.planned.result.as_ref().ok().map(|(problem, p)| {
            o.learned
                .model
                .open_loop_success(&problem.start, &problem.goal, p)
        })
    });
    let images = ok.and_then(|o| o.images.clone());
    let bound = ok.and_then(|o| o.planned.plan().map(|p| o.learned.plan_bound(p).total));
    let count = |f: fn(&Learned) -> usize| ok.map(|o| f(&o.learned));
    let partitions = count(|l| l.partitions.len());
    let symbols = count(|l| l.model.symbols.len());
    let operators = count(|l| l.model.operators.len());
    let report = json!({
        "experiment": "treasure",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "episodes": episodes,
        "options_per_episode": per_episode,
        "rows": n_rows,
        "executed_rows": executed,
        "effects": effects,
        "settings": "PipelineBuilder::auto",
        "resolution": ok.and_then(|o| o.learned.resolution.clone()),
        "goal": GOAL_PREDICATES,
        "partitions": partitions,
        "symbols": symbols,
        "operators": operators,
        "learn_error": learn_error,
        "plan_found": plan.is_some(),
        "plan": plan,
        "plan_error": plan_error,
        "predicted_success": predicted,
        "predicted_open_loop_success": predicted_open,
        "predicted_open_loop_from_images": images.as_ref().map(|p| p.success),
        "images_per_step": images.as_ref().map(|p| p.per_step.clone()),
        "theorem3_bound": bound,
        "measured_success": {
            "runs": trials,
            "open_loop": ok.and_then(|o| o.open_loop),
            "closed_loop": ok.and_then(|o| o.closed_loop),
        },
    });
    write_json(&out.join("report.json"), &report)?;

    let n = |x: Option<usize>| x.map_or("–".into(), |v| v.to_string());
    let plan_line = match (&plan, &learn_error, &plan_error) {
        (Some(p), _, _) => format!("{} steps: {}", p.len(), p.join(", ")),
        (None, Some(e), _) => format!("not learned: {e}"),
        (None, None, Some(e)) => format!("**not found**: {e}"),
        (None, None, None) => "–".into(),
    };
    let e = &report["effects"];
    let md = format!(
        "# The Treasure Game (JAIR 2018, §6.2)\n\n\
         seed {seed}, {episodes} episodes × {per_episode} options{quick}: {rows} rows, \
         {executed} of them executed options (the other rows are options that could not run)\n\n\
         Effects among the executed options: key picked up {key}, bolt opened {bolt}, coin \
         picked up {gold}, goal reached {goals}.\n\n\
         Learner: `parasym learn`'s own defaults (`PipelineBuilder::auto`): each variable's \
         clustering scale chosen from the data, DBSCAN min 5, partitions of 3 samples or more \
         kept, preconditions on the variables the drop-one/add-one wrapper keeps.\n\n\
         | quantity | value |\n|---|---|\n\
         | partitions | {parts} |\n| symbols | {sym} |\n| operators | {ops} |\n\
         | goal | `{goal}` |\n\
         | plan from the game's start | {plan_line} |\n\
         | predicted success, closed loop (the policy, planning again after every option) | {pred} |\n\
         | predicted success, open loop, from the images (Equation 2, 1,000 particles) | {pred_images} |\n\
         | predicted success, open loop, by the symbolic model | {pred_open} |\n\
         | Theorem 3 bound on the θ choices | {bound} |\n\
         | measured success, {trials} runs, open loop | {open} |\n\
         | measured success, {trials} runs, closed loop | {closed} |\n\n\
         Timings are in `timings.md`: they vary from run to run, while this report is the same \
         for a seed whatever the thread count.\n",
        seed = opts.seed,
        quick = if opts.quick { " (quick)" } else { "" }.to_string() + &super::floor_note(opts),
        rows = n_rows,
        key = e["key_picked_up"],
        bolt = e["bolt_opened"],
        gold = e["coin_picked_up"],
        goals = e["goal_reached"],
        parts = n(partitions),
        sym = n(symbols),
        ops = n(operators),
        goal = GOAL_PREDICATES.join(" ∧ "),
        pred = predicted.map_or("–".into(), |p| format!("{p:.3}")),
        pred_open = predicted_open.map_or("–".into(), |p| format!("{p:.3}")),
        pred_images = images
            .as_ref()
            .map_or("–".into(), |p| format!("{:.3}", p.success)),
        bound = bound.map_or("–".into(), |b| format!("{b:.3}")),
        open = fmt_rate(ok.and_then(|o| o.open_loop)),
        closed = fmt_rate(ok.and_then(|o| o.closed_loop)),
    );
    write(&out.join("report.md"), &md)?;
    println!("{md}");

    let mut stage_seconds = serde_json::Map::new();
    if let Some(o) = ok {
        for (stage, s) in &o.learned.stage_seconds.0 {
            stage_seconds.insert(stage.to_string(), json!(s));
        }
    }
    let learn_seconds = ok.map(|o| o.learn_seconds);
    let plan_seconds = ok.and_then(|o| o.planned.plan().map(|_| o.planned.seconds));
    write_json(
        &out.join("timings.json"),
        &json!({
            "collect_seconds": collect_seconds,
            "learn_seconds": learn_seconds,
            "plan_seconds": plan_seconds,
            "stage_seconds": stage_seconds,
        }),
    )?;
    let secs = |x: Option<f64>| x.map_or("–".into(), |t| format!("{t:.3} s"));
    let tmd = format!(
        "# The Treasure Game: timings\n\nseed {seed}\n\n| quantity | ours |\n|---|---|\n\
         | collection | {collect:.3} s |\n| learning | {learn} |\n| planning | {plan} |\n\n\
         Stages (s): {stages}\n",
        seed = opts.seed,
        collect = collect_seconds,
        learn = secs(learn_seconds),
        plan = secs(plan_seconds),
        stages = serde_json::to_string(&stage_seconds)?,
    );
    write(&out.join("timings.md"), &tmd)?;
    println!("{tmd}");
    println!("wrote {}", out.display());
    Ok(())
}
