//! The exploration loop on chain worlds: its stopping rule, resuming after an interruption, and
//! the typed errors of bad settings and bad files.

use std::path::PathBuf;

use domains::chain::{ChainEnv, ChainWorld};
use explore::{Control, Exploration, ExploreError, ExploreParams, Goal, StopReason, state_path};
use pamdp_core::State;
use parasym::pipeline::{Overrides, Pipeline, Predicate, Preset};

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// A chain world, its environment and its goal.
struct World {
    world: ChainWorld,
    env: ChainEnv,
    goal: Vec<Predicate>,
}

fn world(seed: u64, sensors: bool) -> Result<World, Box<dyn std::error::Error>> {
    let world = ChainWorld::new(seed, sensors);
    let env = ChainEnv::new(world.clone())?;
    let goal = world
        .goal_predicates()
        .iter()
        .map(|p| Predicate::parse(p))
        .collect::<Result<_, _>>()?;
    Ok(World { world, env, goal })
}

/// `parasym learn`'s defaults, as the chain worlds are learned elsewhere.
fn pipeline() -> Result<Pipeline, Box<dyn std::error::Error>> {
    Ok(Preset::Auto
        .builder(&Overrides::default())?
        .seed(0)
        .build()?)
}

fn params(w: &World, budget: usize, target: f64) -> ExploreParams {
    ExploreParams {
        budget,
        target,
        initial_transitions: 1_000,
        round_transitions: 500,
        measure_runs: 50,
        max_steps_per_episode: w.env.collect_params(1).max_steps_per_episode,
        seed: 7,
        ..ExploreParams::default()
    }
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> Result<PathBuf, std::io::Error> {
    let dir = std::env::temp_dir().join(format!("explore-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

fn run_with(
    w: &World,
    p: ExploreParams,
    reached: &(dyn Fn(&State) -> bool + Sync),
    stop_after: Option<usize>,
) -> Result<Exploration, Box<dyn std::error::Error>> {
    let pipe = pipeline()?;
    let goal = Goal {
        predicates: &w.goal,
        reached,
    };
    Ok(p.check()?.run(&w.env, &pipe, goal, |r| {
        eprintln!("{r:?}");
        if stop_after == Some(r.round) {
            Control::Stop
        } else {
            Control::Continue
        }
    })?)
}

#[test]
fn it_stops_as_soon_as_measured_success_reaches_the_target() -> TestResult {
    let w = world(11, false)?;
    let reached = |s: &State| w.world.goal_reached(s).unwrap_or(false);
    let run = run_with(&w, params(&w, 20_000, 0.9), &reached, None)?;
    assert_eq!(run.stop, StopReason::TargetReached, "{:#?}", run.rounds);
    let (last, before) = run.rounds.split_last().ok_or("no round")?;
    assert!(last.measured_success.is_some_and(|m| m >= 0.9), "{last:?}");
    // The round that reached it collected nothing more than its measuring runs.
    assert_eq!(last.probe_transitions + last.random_transitions, 0);
    assert_eq!(last.measure_runs, 50);
    for r in before {
        assert!(r.measured_success.is_none_or(|m| m < 0.9), "{r:?}");
        // All 50 measuring runs, or the first 6 failures (0.1 × 50 = 5 are allowed) end them.
        if let Some(m) = r.measured_success {
            let failed = (r.measure_runs as f64 * (1.0 - m)).round() as usize;
            assert!(r.measure_runs == 50 || failed == 6, "{r:?}");
        }
    }
    assert_eq!(run.dataset.len(), last.transitions);
    Ok(())
}

#[test]
fn closed_loop_measuring_runs_follow_the_policy() -> TestResult {
    let w = world(11, false)?;
    let reached = |s: &State| w.world.goal_reached(s).unwrap_or(false);
    let p = ExploreParams {
        closed_loop: true,
        ..params(&w, 20_000, 0.9)
    };
    let run = run_with(&w, p, &reached, None)?;
    assert_eq!(run.stop, StopReason::TargetReached, "{:#?}", run.rounds);
    for r in &run.rounds {
        // A closed-loop run takes at most 2 × the plan's steps + 3 steps.
        let cap = r.measure_runs * (2 * r.plan_steps.unwrap_or(0) + 3);
        assert!(r.measured_transitions <= cap, "{r:?}");
    }
    assert!(
        run.rounds
            .last()
            .is_some_and(|r| r.measured_success >= Some(0.9))
    );
    Ok(())
}

#[test]
fn with_an_unreachable_target_it_stops_at_the_budget() -> TestResult {
    let w = world(11, false)?;
    // Nothing counts as the goal, so no measured success reaches the target.
    let never = |_: &State| false;
    let budget = 3_000;
    let run = run_with(&w, params(&w, budget, 0.95), &never, None)?;
    assert_eq!(run.stop, StopReason::BudgetSpent);
    let (last, before) = run.rounds.split_last().ok_or("no round")?;
    // Only the last round's measuring runs may go over: 3 runs × the plan's steps.
    let overshoot = 3 * last.plan_steps.unwrap_or(0);
    assert!(
        last.transitions <= budget + overshoot,
        "{} > {budget} + {overshoot}",
        last.transitions
    );
    assert_eq!(last.probe_transitions + last.random_transitions, 0);
    for r in &run.rounds {
        assert!(
            r.round == 0 || r.transitions <= budget || r == last,
            "{r:?}"
        );
        // Every run fails, so the measuring stops at the third (0.05 × 50 = 2 are allowed).
        if r.plan_steps.is_some() {
            assert_eq!(
                (r.measure_runs, r.measured_success),
                (3, Some(0.0)),
                "{r:?}"
            );
        }
    }
    // The round before the last spent the budget exactly.
    assert_eq!(before.last().map(|r| r.transitions), Some(budget));
    assert!(run.rounds.iter().any(|r| r.probe_transitions > 0));
    Ok(())
}

#[test]
fn a_resumed_run_ends_with_the_same_dataset_file_as_an_uninterrupted_one() -> TestResult {
    let w = world(28, false)?;
    let never = |_: &State| false;
    let dir = scratch("resume")?;
    let (whole, cut) = (dir.join("whole.msgpack"), dir.join("cut.msgpack"));
    let with_file = |path: &PathBuf| ExploreParams {
        dataset: Some(path.clone()),
        ..params(&w, 3_500, 0.95)
    };
    let one = run_with(&w, with_file(&whole), &never, None)?;
    assert_eq!(one.stop, StopReason::BudgetSpent);
    assert!(one.rounds.len() >= 4, "{:#?}", one.rounds);

    // Interrupted after round 1, on one thread; then resumed from the file, on the default pool.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let first =
        pool.install(|| run_with(&w, with_file(&cut), &never, Some(1)).map_err(|e| e.to_string()))?;
    assert_eq!(first.stop, StopReason::Interrupted);
    assert_eq!(first.rounds.len(), 2);
    let rest = run_with(&w, with_file(&cut), &never, None)?;
    assert_eq!(rest.stop, StopReason::BudgetSpent);
    assert_eq!(std::fs::read(&whole)?, std::fs::read(&cut)?);
    assert_eq!(rest.dataset, one.dataset);
    // Every round's report agrees but for the seconds it took.
    let rounds = |e: &Exploration| -> Vec<_> {
        e.rounds
            .iter()
            .map(|r| explore::RoundReport {
                learn_seconds: 0.0,
                plan_seconds: 0.0,
                ..r.clone()
            })
            .collect()
    };
    assert_eq!(rounds(&rest), rounds(&one));
    // A finished file resumes to nothing more.
    let again = run_with(&w, with_file(&cut), &never, None)?;
    assert_eq!(again.rounds.len(), one.rounds.len());
    assert_eq!(std::fs::read(&whole)?, std::fs::read(&cut)?);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

#[test]
fn bad_settings_are_refused_by_name() {
    let base = ExploreParams::default();
    let cases: Vec<(&str, ExploreParams)> = vec![
        (
            "budget",
            ExploreParams {
                budget: 0,
                ..base.clone()
            },
        ),
        (
            "target",
            ExploreParams {
                target: 0.0,
                ..base.clone()
            },
        ),
        (
            "target",
            ExploreParams {
                target: 1.5,
                ..base.clone()
            },
        ),
        (
            "target",
            ExploreParams {
                target: f64::NAN,
                ..base.clone()
            },
        ),
        (
            "initial_transitions",
            ExploreParams {
                initial_transitions: 0,
                ..base.clone()
            },
        ),
        (
            "round_transitions",
            ExploreParams {
                round_transitions: 0,
                ..base.clone()
            },
        ),
        (
            "growth",
            ExploreParams {
                growth: 0.5,
                ..base.clone()
            },
        ),
        (
            "growth",
            ExploreParams {
                growth: f64::INFINITY,
                ..base.clone()
            },
        ),
        (
            "measure_runs",
            ExploreParams {
                measure_runs: 0,
                ..base.clone()
            },
        ),
        (
            "random_share",
            ExploreParams {
                random_share: -0.1,
                ..base.clone()
            },
        ),
        (
            "box_share",
            ExploreParams {
                box_share: 2.0,
                ..base.clone()
            },
        ),
        (
            "frontier_share",
            ExploreParams {
                frontier_share: 1.5,
                ..base.clone()
            },
        ),
        (
            "frontier",
            ExploreParams {
                frontier: 0,
                ..base.clone()
            },
        ),
        (
            "widen",
            ExploreParams {
                widen: f64::NAN,
                ..base.clone()
            },
        ),
        (
            "widen",
            ExploreParams {
                widen: -1.0,
                ..base.clone()
            },
        ),
        (
            "max_steps_per_episode",
            ExploreParams {
                max_steps_per_episode: 0,
                ..base.clone()
            },
        ),
        (
            "batch",
            ExploreParams {
                batch: 0,
                ..base.clone()
            },
        ),
    ];
    for (name, p) in cases {
        match p.check() {
            Err(ExploreError::Setting { setting, value, .. }) => {
                assert_eq!(setting, name);
                let e = ExploreError::Setting {
                    setting,
                    value: value.clone(),
                    reason: "",
                };
                assert!(
                    e.to_string().contains(&format!("`{name}` = {value}")),
                    "{e}"
                );
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(base.check().is_ok());
}

#[test]
fn bad_dataset_files_are_refused_with_typed_errors() -> TestResult {
    let w = world(11, false)?;
    let dir = scratch("bad-files")?;
    let path = dir.join("data.msgpack");
    let with_file = ExploreParams {
        dataset: Some(path.clone()),
        ..params(&w, 2_000, 0.95)
    };
    let never = |_: &State| false;

    // Not a dataset at all.
    std::fs::write(&path, b"not a dataset")?;
    let e = run_with(&w, with_file.clone(), &never, None)
        .err()
        .ok_or("accepted")?;
    let e = e.downcast::<ExploreError>()?;
    assert!(matches!(*e, ExploreError::Dataset { .. }), "{e}");
    assert!(e.to_string().contains("data.msgpack"), "{e}");

    // A dataset of another world.
    let other = world(12, true)?;
    let data = pamdp_core::collect(&other.env, &other.env.collect_params(50), &|_| {})?;
    pamdp_core::io::write_msgpack(&data, &path)?;
    let e = run_with(&w, with_file.clone(), &never, None)
        .err()
        .ok_or("accepted")?;
    let e = e.downcast::<ExploreError>()?;
    assert!(matches!(*e, ExploreError::DatasetMismatch { .. }), "{e}");

    // A dataset of this world with a round state written under another seed.
    std::fs::remove_file(&path)?;
    let first = ExploreParams {
        budget: 1,
        ..with_file.clone()
    };
    run_with(&w, first, &never, None)?;
    assert!(state_path(&path).exists());
    let reseeded = ExploreParams {
        seed: 8,
        ..with_file.clone()
    };
    let e = run_with(&w, reseeded, &never, None)
        .err()
        .ok_or("accepted")?;
    let e = e.downcast::<ExploreError>()?;
    assert!(matches!(*e, ExploreError::RoundState { .. }), "{e}");
    assert!(e.to_string().contains("`seed`"), "{e}");

    // A round state that is not one.
    std::fs::write(state_path(&path), "{}")?;
    let e = run_with(&w, with_file, &never, None)
        .err()
        .ok_or("accepted")?;
    let e = e.downcast::<ExploreError>()?;
    assert!(matches!(*e, ExploreError::RoundState { .. }), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
