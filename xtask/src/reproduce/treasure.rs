//! The Treasure Game of JAIR 2018 (§6.2) through our learner: the JAIR data collection (40
//! episodes × 1,000 options drawn uniformly among those that can run; quick: 10 × 300), the
//! pipeline with the settings `parasym learn` uses on a dataset of one's own
//! (`PipelineBuilder::auto`: the clustering scale chosen from the data), a plan from the game's start to "the
//! coin collected and back on the top row", and 100 simulated runs of it, open and closed loop.
//! Should the learner find no plan, the report says so with its error and the command still
//! succeeds.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use domains::treasure::{self, GOAL_PREDICATES, Treasure, TreasureOption};
use pamdp_core::{Dataset, Environment, State, rng};
use parasym::pipeline::execute::Start;
use parasym::pipeline::{Learned, Pipeline, Predicate};
use serde_json::{Value, json};

use super::runner::{self, Learnt, Outcome, Runs};
use super::{Options, write};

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
    let learnt = match learn_and_plan(data, opts)? {
        Ok(l) => l,
        Err(e) => return Ok(Err(e)),
    };
    anyhow::ensure!(learnt.plans.len() == 1, "one plan expected");
    let goal = goal()?;
    let runs = Runs {
        env: &env,
        goal: &goal,
        reached: &reached,
        trials,
        seed: opts.seed,
    };
    let measured = match learnt.plans[0].parts() {
        Ok((problem, plan)) => {
            Some(runs.measure(&learnt, &learnt.plans[0], (problem, plan), &Start::Reset)?)
        }
        Err(_) => None,
    };
    Ok(Ok(Outcome { learnt, measured }))
}

fn plan_names(o: &Outcome) -> Option<Vec<String>> {
    let plan = o.planned().plan()?;
    Some(
        plan.steps
            .iter()
            .map(|s| o.learnt.learned.skills[s.skill.index()].name.clone())
            .collect(),
    )
}

fn fmt_rate(x: Option<f64>) -> String {
    runner::fmt_or_dash(x, 2)
}

/// The data the report is about.
struct Collected {
    episodes: usize,
    per_episode: usize,
    rows: usize,
    executed: usize,
    effects: Value,
    seconds: f64,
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
    let collected = Collected {
        episodes,
        per_episode,
        rows: data.len(),
        executed: data.executed().iter().filter(|&&e| e).count(),
        effects: effect_counts(&data),
        seconds: t.elapsed().as_secs_f64(),
    };
    eprintln!(
        "learning from {} rows ({} executed) …",
        collected.rows, collected.executed
    );
    let outcome = learn_plan_and_run(data, opts, trials)?;
    write_model(&outcome, &out)?;
    let findings = Findings::of(&outcome);
    let report = report_json(opts, &collected, trials, &outcome, &findings);
    let md = report_md(opts, &collected, trials, &findings);
    runner::write_report(&out, &report, &md)?;
    timings(opts, &collected, outcome.as_ref().ok(), &out)
}

/// Files of the model, when there is one; stale ones from an earlier run are removed so that
/// what is in the directory is what this report describes.
fn write_model(outcome: &std::result::Result<Outcome, String>, out: &Path) -> Result<()> {
    for f in ["model.msgpack", "model.txt", "domain.pddl", "problem.pddl"] {
        let _ = std::fs::remove_file(out.join(f));
    }
    if let Ok(o) = outcome {
        super::write_model(out, &o.learnt.learned)?;
        if let Ok((problem, _)) = o.planned().parts() {
            write(
                &out.join("problem.pddl"),
                &ppddl::write_problem(&o.learnt.learned.model, problem)?,
            )?;
        }
    }
    Ok(())
}

/// What the report says of the model and its plan; `None` where learning or planning failed.
struct Findings {
    learn_error: Option<String>,
    plan_error: Option<String>,
    plan: Option<Vec<String>>,
    predicted: Option<runner::Predicted>,
    images: Option<parasym::pipeline::images::ImagePrediction>,
    partitions: Option<usize>,
    symbols: Option<usize>,
    operators: Option<usize>,
    open_loop: Option<f64>,
    closed_loop: Option<f64>,
}

impl Findings {
    fn of(outcome: &std::result::Result<Outcome, String>) -> Self {
        let ok = outcome.as_ref().ok();
        let count = |f: fn(&Learned) -> usize| ok.map(|o| f(&o.learnt.learned));
        let measured = ok.and_then(|o| o.measured.as_ref());
        Self {
            learn_error: outcome.as_ref().err().cloned(),
            plan_error: ok.and_then(|o| o.planned().parts().err().cloned()),
            plan: ok.and_then(plan_names),
            predicted: ok.and_then(Outcome::predicted),
            images: measured.and_then(|m| m.images.clone()),
            partitions: count(|l| l.partitions.len()),
            symbols: count(|l| l.model.symbols.len()),
            operators: count(|l| l.model.operators.len()),
            open_loop: measured.map(|m| m.open_loop),
            closed_loop: measured.map(|m| m.closed_loop),
        }
    }
}

fn report_json(
    opts: &Options,
    c: &Collected,
    trials: usize,
    outcome: &std::result::Result<Outcome, String>,
    f: &Findings,
) -> Value {
    let resolution = outcome
        .as_ref()
        .ok()
        .and_then(|o| o.learnt.learned.resolution.clone());
    let p = f.predicted.as_ref();
    json!({
        "experiment": "treasure",
        "seed": opts.seed,
        "quick": opts.quick,
        "ks_floor": opts.ks_floor,
        "episodes": c.episodes,
        "options_per_episode": c.per_episode,
        "rows": c.rows,
        "executed_rows": c.executed,
        "effects": c.effects,
        "settings": "PipelineBuilder::auto",
        "resolution": resolution,
        "goal": GOAL_PREDICATES,
        "partitions": f.partitions,
        "symbols": f.symbols,
        "operators": f.operators,
        "learn_error": f.learn_error,
        "plan_found": f.plan.is_some(),
        "plan": f.plan,
        "plan_error": f.plan_error,
        "predicted_closed_loop": p.map(|p| p.closed),
        "predicted_open_loop_symbolic": p.map(|p| p.open),
        "predicted_open_loop_from_images": f.images.as_ref().map(|p| p.success),
        "images_per_step": f.images.as_ref().map(|p| p.per_step.clone()),
        "theorem3_bound": p.map(|p| p.bound.total),
        "measured_success": {
            "runs": trials,
            "open_loop": f.open_loop,
            "closed_loop": f.closed_loop,
        },
    })
}

fn report_md(opts: &Options, c: &Collected, trials: usize, f: &Findings) -> String {
    let n = |x: Option<usize>| x.map_or("–".into(), |v| v.to_string());
    let plan_line = match (&f.plan, &f.learn_error, &f.plan_error) {
        (Some(p), _, _) => format!("{} steps: {}", p.len(), p.join(", ")),
        (None, Some(e), _) => format!("not learned: {e}"),
        (None, None, Some(e)) => format!("**not found**: {e}"),
        (None, None, None) => "–".into(),
    };
    let (e, p) = (&c.effects, f.predicted.as_ref());
    format!(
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
        episodes = c.episodes,
        per_episode = c.per_episode,
        quick = super::quick_note(opts),
        rows = c.rows,
        executed = c.executed,
        key = e["key_picked_up"],
        bolt = e["bolt_opened"],
        gold = e["coin_picked_up"],
        goals = e["goal_reached"],
        parts = n(f.partitions),
        sym = n(f.symbols),
        ops = n(f.operators),
        goal = GOAL_PREDICATES.join(" ∧ "),
        pred = runner::fmt_or_dash(p.map(|p| p.closed), 3),
        pred_open = runner::fmt_or_dash(p.map(|p| p.open), 3),
        pred_images = runner::fmt_or_dash(f.images.as_ref().map(|p| p.success), 3),
        bound = runner::fmt_or_dash(p.map(|p| p.bound.total), 3),
        open = fmt_rate(f.open_loop),
        closed = fmt_rate(f.closed_loop),
    )
}

/// `timings.json` and `timings.md`: collection, learning and planning.
fn timings(opts: &Options, c: &Collected, ok: Option<&Outcome>, out: &Path) -> Result<()> {
    let stage_seconds = ok.map_or_else(Default::default, |o| {
        runner::stage_seconds(&o.learnt.learned)
    });
    let learn_seconds = ok.map(|o| o.learnt.learn_seconds);
    let plan_seconds = ok.and_then(|o| o.planned().plan().map(|_| o.planned().seconds));
    let timings = json!({
        "collect_seconds": c.seconds,
        "learn_seconds": learn_seconds,
        "plan_seconds": plan_seconds,
        "stage_seconds": stage_seconds,
    });
    let secs = |x: Option<f64>| x.map_or("–".into(), |t| format!("{t:.3} s"));
    let tmd = format!(
        "# The Treasure Game: timings\n\nseed {seed}\n\n| quantity | ours |\n|---|---|\n\
         | collection | {collect:.3} s |\n| learning | {learn} |\n| planning | {plan} |\n\n\
         Stages (s): {stages}\n",
        seed = opts.seed,
        collect = c.seconds,
        learn = secs(learn_seconds),
        plan = secs(plan_seconds),
        stages = serde_json::to_string(&stage_seconds)?,
    );
    runner::write_timings(out, &timings, &tmd)
}
