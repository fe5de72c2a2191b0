//! `parasym explore`: the exploration loop (the `explore` crate) on a built-in domain, its data
//! kept in a dataset file that a later call resumes.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use explore::{Control, ExploreParams, Goal, RoundReport};
use indicatif::{ProgressBar, ProgressStyle};
use pamdp_core::{Environment, State};
use parasym::pipeline::{Overrides, Pipeline, Predicate, Preset};

/// The built-in domains `parasym explore` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Domain {
    /// The paper's catapult (§IV-A); goal: all three walls down.
    Catapult,
    /// The simulated make-coffee task (§IV-B); goal: the button pressed with the cup in the
    /// machine.
    Coffee,
    /// The Treasure Game (JAIR 2018); goal: the coin brought back to the top.
    Treasure,
}

impl Domain {
    /// The domain's name, as the command line spells it.
    fn name(self) -> &'static str {
        match self {
            Self::Catapult => "catapult",
            Self::Coffee => "coffee",
            Self::Treasure => "treasure",
        }
    }

    /// The domain's goal when `--goal` is not given.
    fn default_goal(self) -> Vec<String> {
        use domains::{catapult, coffee, treasure};
        match self {
            Self::Catapult => catapult::goals::all_walls_down_predicates(),
            Self::Coffee => coffee::goal_predicates(),
            Self::Treasure => treasure::GOAL_PREDICATES.map(String::from).to_vec(),
        }
    }

    /// Steps per random episode, as the domain collects its data.
    fn episode_steps(self) -> u32 {
        match self {
            Self::Catapult => domains::catapult::CatapultParams::default().max_shots,
            Self::Coffee => 20,
            Self::Treasure => 1_000,
        }
    }
}

/// Arguments of `parasym explore`.
#[derive(Debug, Args)]
pub struct ExploreArgs {
    /// The domain.
    #[arg(value_enum)]
    pub domain: Domain,
    /// A goal predicate over the state variables (`"|wall1.phi| > 1.2"`), repeated for a
    /// conjunction. Default: the domain's goal (see the domains above).
    #[arg(long = "goal")]
    pub goal: Vec<String>,
    /// The dataset file (MessagePack): written whole after every round, atomically, with its
    /// round state beside it (`NAME.explore.json`); when it exists, the run resumes from it.
    /// Its manifest is written beside it as `NAME.manifest.json`, for `parasym learn`.
    /// Default: `explore-DOMAIN.msgpack`.
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// Stop once the dataset holds this many transitions.
    #[arg(long, default_value_t = ExploreParams::default().budget)]
    pub budget: usize,
    /// Stop once the plan's measured success is at least this share.
    #[arg(long, default_value_t = ExploreParams::default().target)]
    pub target: f64,
    /// Random transitions of round 0.
    #[arg(long, default_value_t = ExploreParams::default().initial_transitions)]
    pub initial: usize,
    /// Transitions of round 1; later rounds grow by `--growth`.
    #[arg(long, default_value_t = ExploreParams::default().round_transitions)]
    pub round: usize,
    /// Each round after the first collects this many times the one before.
    #[arg(long, default_value_t = ExploreParams::default().growth)]
    pub growth: f64,
    /// Open-loop runs that measure the plan each round (fewer once so many failed that the
    /// target is out of reach).
    #[arg(long, default_value_t = ExploreParams::default().measure_runs)]
    pub measure_runs: usize,
    /// Measure the plan closed loop (the model's policy, choosing again after every step)
    /// instead of open loop, as the Treasure Game needs.
    #[arg(long)]
    pub closed_loop: bool,
    /// The share of each round's collection spent on random episodes; the rest is spent
    /// where the model is unsure (docs/explore.md).
    #[arg(long, default_value_t = ExploreParams::default().random_share)]
    pub random_share: f64,
    /// The learning settings to start from, as `parasym learn --preset`.
    #[arg(long, value_parser = super::learn::preset_parser(), default_value_t = Preset::Auto)]
    pub preset: Preset,
    /// Fewer stability-selection resamples and a smaller SVM grid, as `parasym learn --fast`.
    #[arg(long)]
    pub fast: bool,
    /// Base seed of the loop and of learning: the same seed gives the same dataset file.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary (the stop reason and every round) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One line per round, for people.
fn round_line(r: &RoundReport) -> String {
    let share = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.2}"));
    let mut line = format!(
        "round {}: {} transitions, {} symbols, {} operators",
        r.round, r.transitions, r.symbols, r.operators
    );
    match r.plan_steps {
        Some(n) => line.push_str(&format!(
            ", plan of {n} step(s): predicted {}, measured {} over {} run(s)",
            share(r.predicted_success),
            share(r.measured_success),
            r.measure_runs
        )),
        None => line.push_str(", no plan"),
    }
    line.push_str(&format!(" (learn {:.1} s)", r.learn_seconds));
    if let Some(note) = &r.note {
        line.push_str(&format!("; {note}"));
    }
    line
}

/// The manifest's path beside the dataset: `NAME.manifest.json`.
pub fn manifest_path(dataset: &Path) -> PathBuf {
    dataset.with_extension("manifest.json")
}

/// Runs `parasym explore`.
///
/// # Errors
/// When a setting or goal is refused, the dataset file cannot be resumed or written, or the
/// domain fails.
pub fn run(args: &ExploreArgs) -> anyhow::Result<()> {
    use domains::{catapult, coffee, treasure};
    match args.domain {
        Domain::Catapult => go(
            args,
            &catapult::Catapult::new(catapult::CatapultParams::default())?,
        ),
        Domain::Coffee => go(args, &coffee::Coffee::new(coffee::CoffeeParams::default())?),
        Domain::Treasure => go(args, &treasure::Treasure::new()?),
    }
}

fn go<E: Environment>(args: &ExploreArgs, env: &E) -> anyhow::Result<()> {
    let goal_text = if args.goal.is_empty() {
        args.domain.default_goal()
    } else {
        args.goal.clone()
    };
    let space = env.state_space();
    let goal: Vec<Predicate> = goal_text
        .iter()
        .map(|g| {
            let p = Predicate::parse(g).with_context(|| format!("--goal `{g}`"))?;
            p.index_in(space).with_context(|| format!("--goal `{g}`"))?;
            Ok(p)
        })
        .collect::<anyhow::Result<_>>()?;
    let dataset = args
        .dataset
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("explore-{}.msgpack", args.domain.name())));
    let params = ExploreParams {
        budget: args.budget,
        target: args.target,
        initial_transitions: args.initial,
        round_transitions: args.round,
        growth: args.growth,
        measure_runs: args.measure_runs,
        closed_loop: args.closed_loop,
        random_share: args.random_share,
        max_steps_per_episode: args.domain.episode_steps(),
        seed: args.seed,
        dataset: Some(dataset.clone()),
        ..ExploreParams::default()
    }
    .check()?;
    let pipe: Pipeline = args
        .preset
        .builder(&Overrides {
            fast: args.fast,
            ..Overrides::default()
        })?
        .name(args.domain.name())
        .seed(args.seed)
        .build()?;
    // The manifest is written once the first round is saved: a run refused before (a dataset
    // file of another domain, say) leaves the files beside it as they were.
    let manifest = pamdp_core::io::Manifest::new(env.state_space(), env.skills());
    let mut manifest_error: Option<pamdp_core::Error> = None;
    let mut manifest_written = false;

    let bar = ProgressBar::new(args.budget as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} transitions {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let reached = |s: &State| parasym::pipeline::goal::all_hold(&goal, space, s);
    let run = params.run(
        env,
        &pipe,
        Goal {
            predicates: &goal,
            reached: &reached,
        },
        |r| {
            if !manifest_written {
                manifest_written = true;
                if let Err(e) = manifest.write(&manifest_path(&dataset)) {
                    manifest_error = Some(e);
                    return Control::Stop;
                }
            }
            bar.set_position(r.transitions.min(args.budget) as u64);
            bar.set_message(format!("round {}", r.round + 1));
            if !args.json {
                bar.suspend(|| eprintln!("{}", round_line(r)));
            }
            Control::Continue
        },
    );
    bar.finish_and_clear();
    let run = run?;
    if let Some(e) = manifest_error {
        return Err(e.into());
    }
    if !manifest_written {
        // A finished file resumed: no round ran, and its manifest is the domain's.
        manifest.write(&manifest_path(&dataset))?;
    }
    let stop = run.stop.name();
    if args.json {
        return super::emit(&format!(
            "{}\n",
            serde_json::json!({
                "domain": args.domain.name(),
                "goal": goal_text,
                "stop": stop,
                "transitions": run.dataset.len(),
                "dataset": dataset.display().to_string(),
                "manifest": manifest_path(&dataset).display().to_string(),
                "rounds": run.rounds,
            })
        ));
    }
    let measured = run.rounds.last().and_then(|r| r.measured_success);
    super::emit(&format!(
        "{stop}: {} transitions in {} round(s), measured success {}\ndataset {} (manifest {})\n",
        run.dataset.len(),
        run.rounds.len(),
        measured.map_or("-".into(), |m| format!("{m:.2}")),
        dataset.display(),
        manifest_path(&dataset).display(),
    ))
}
