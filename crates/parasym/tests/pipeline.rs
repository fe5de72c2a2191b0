//! The pipeline end to end on the cannon: learned symbols plan, the plan's θ range lies in the
//! true window, plans work when run back, and a seed gives the same model whatever the thread
//! count.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use parasym::pipeline::execute::{Policy, Start, run_closed_loop, run_open_loop, success_rate};
use parasym::pipeline::{Error, Predicate, Stage};

fn goal() -> Vec<Predicate> {
    vec![Predicate::parse("target.down > 0.5").unwrap()]
}

#[test]
fn learned_symbols_plan_the_one_shot_and_it_works_when_run() {
    let data = common::dataset(1_500, 3);
    let pipe = common::pipeline(3);
    let learned = pipe.learn(&data).unwrap();
    // Standing and down are distinct symbols on the target's factor(s).
    assert!(
        learned.model.symbols.len() >= 2,
        "{}",
        parasym::inspect::describe(&learned)
    );
    let (problem, plan) = pipe.plan(&learned, &goal(), None).unwrap();
    assert!(!problem.goal.is_empty());
    assert_eq!(plan.steps.len(), 1, "{plan:?}");
    let step = &plan.steps[0];
    assert_eq!(learned.skills[step.skill.index()].name, "fire");
    // The operator's θ range lies inside the true window [0.4, 0.6] (to the grid's resolution).
    let (lo, hi) = (step.theta_range.lower()[0], step.theta_range.upper()[0]);
    assert!(lo >= 0.38 && hi <= 0.62 && hi > lo, "θ range [{lo}, {hi}]");
    assert!(
        plan.success_probability.get() > 0.5,
        "{}",
        plan.success_probability
    );

    let env = common::Cannon::new();
    let is_goal = |s: &Vec<f64>| s[1] > 0.5;
    let (open, _) = success_rate(&env, 50, 11, &|e: &mut common::Cannon, seed| {
        run_open_loop(e, &Start::Reset, &plan, &is_goal, seed)
    })
    .unwrap();
    assert!(open >= 0.9, "open-loop success {open}");
    let (closed, runs) = success_rate(&env, 50, 12, &|e: &mut common::Cannon, seed| {
        let policy = Policy {
            pipeline: &pipe,
            learned: &learned,
            goal_predicates: &goal(),
            max_steps: 4,
        };
        run_closed_loop(e, &Start::Reset, &policy, &is_goal, seed)
    })
    .unwrap();
    assert!(closed >= 0.9, "closed-loop success {closed}");
    assert!(runs.iter().all(|r| {
        r.thetas
            .iter()
            .all(|t| step.theta_range.contains(t) || !r.success)
    }));
}

#[test]
fn a_seed_gives_byte_identical_ppddl_and_models_with_one_and_two_threads() {
    let data = common::dataset(1_200, 5);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let learned = common::pipeline(5).learn(&data).unwrap();
            let mut bytes =
                rmp_serde::to_vec(&(&learned.model, &learned.groundings, &learned.partitions))
                    .unwrap();
            bytes.extend(ppddl::write_domain(&learned.model).unwrap().into_bytes());
            bytes
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn goals_that_cannot_be_mapped_are_errors() {
    let data = common::dataset(1_200, 7);
    let pipe = common::pipeline(7);
    let learned = pipe.learn(&data).unwrap();
    let unknown = [Predicate::parse("target.height > 1").unwrap()];
    assert!(
        matches!(pipe.plan(&learned, &unknown, None), Err(Error::Goal(m)) if m.contains("unknown goal variable `target.height`"))
    );
    let unsatisfiable = [Predicate::parse("target.down > 5").unwrap()];
    assert!(
        matches!(pipe.plan(&learned, &unsatisfiable, None), Err(Error::Goal(m)) if m.contains("no learned symbol satisfies"))
    );
}

#[test]
fn model_files_round_trip_and_foreign_files_are_refused() {
    let data = common::dataset(1_200, 9);
    let learned = common::pipeline(9).learn(&data).unwrap();
    let dir = std::env::temp_dir().join(format!("parasym-model-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("model.msgpack");
    parasym::model::save(&learned, &path).unwrap();
    assert_eq!(parasym::model::load(&path).unwrap(), learned);
    std::fs::write(&path, rmp_serde::to_vec_named(&("not a model", 1)).unwrap()).unwrap();
    assert!(matches!(
        parasym::model::load(&path),
        Err(Error::Core(pamdp_core::Error::Encoding { .. }))
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_empty_dataset_is_refused() {
    let env = common::Cannon::new();
    let data = pamdp_core::Dataset::new(
        pamdp_core::Environment::state_space(&env).clone(),
        pamdp_core::Environment::skills(&env).to_vec(),
    );
    assert!(common::pipeline(1).learn(&data).is_err());
}

#[test]
fn learning_reports_each_stage_in_order() {
    let data = common::dataset(1_200, 5);
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let log = seen.clone();
    let pipe = common::pipeline(5).with_progress(move |stage, p| {
        log.lock()
            .unwrap()
            .push((stage.to_string(), p.done, p.total))
    });
    let learned = pipe.learn(&data).unwrap();
    // The times name every stage once, in order, and are written as the stages' names.
    let timed: Vec<Stage> = learned.stage_seconds.0.iter().map(|(s, _)| *s).collect();
    assert_eq!(timed, Stage::ALL);
    let json = serde_json::to_string(&learned.stage_seconds).unwrap();
    assert!(json.starts_with("[[\"partition\","), "{json}");
    let back: parasym::pipeline::StageTimes = serde_json::from_str(&json).unwrap();
    assert_eq!(back, learned.stage_seconds);
    let seen = seen.lock().unwrap();
    let stages: Vec<(String, usize)> = seen
        .iter()
        .filter(|(_, _, t)| *t == 6)
        .map(|(s, d, _)| (s.clone(), *d))
        .collect();
    let expected: Vec<(String, usize)> = [
        "partition",
        "preconditions",
        "intersection",
        "effects",
        "theta_search",
        "operators",
    ]
    .iter()
    .enumerate()
    .map(|(i, s)| (s.to_string(), i + 1))
    .collect();
    assert_eq!(stages, expected);
    let per_partition = seen
        .iter()
        .filter(|(s, _, _)| s == "preconditions (partitions)")
        .count();
    assert!(per_partition >= 1);
}

#[test]
fn a_bad_dbscan_setting_is_refused_by_the_builder() {
    for (eps, min_samples, field) in [
        (0.0, 5, "eps"),
        (f64::NAN, 5, "eps"),
        (0.3, 0, "min_samples"),
    ] {
        let err = parasym::pipeline::Pipeline::builder()
            .unwrap()
            .dbscan(partition::DbscanParams { eps, min_samples })
            .unwrap_err();
        assert!(
            matches!(&err, Error::Params(m) if m.contains(field)),
            "{eps}, {min_samples}: {err}"
        );
    }
}

/// A precondition learner that refuses every fit, as a user's own learner might.
#[derive(Debug)]
struct Refusing;

impl pamdp_core::PreconditionLearner for Refusing {
    fn learn(
        &self,
        _positives: ndarray::ArrayView2<'_, f64>,
        _negatives: ndarray::ArrayView2<'_, f64>,
        _seed: u64,
    ) -> pamdp_core::Result<Box<dyn pamdp_core::PreconditionModel>> {
        Err(pamdp_core::Error::InvalidParameter {
            name: "kernel".into(),
            value: "\"sigmoid\"".into(),
            reason: "not supported".into(),
        })
    }
}

#[test]
fn a_stage_failure_keeps_the_error_of_the_crate_it_called() {
    let data = common::dataset(600, 3);
    let pipe = parasym::pipeline::Pipeline::builder()
        .unwrap()
        .dbscan(partition::DbscanParams {
            eps: 0.3,
            min_samples: 10,
        })
        .unwrap()
        .precondition(Refusing)
        .seed(1)
        .build()
        .unwrap();
    let err = pipe.learn(&data).unwrap_err();
    let Error::StageFailed { stage, context, .. } = &err else {
        panic!("expected a stage failure, got {err:?}");
    };
    assert_eq!(*stage, Stage::Preconditions);
    assert!(context.starts_with("partition "), "{context}");
    // The learner's own error is the source, whole: a caller can match on it.
    let source = std::error::Error::source(&err).expect("a source");
    let core = source
        .downcast_ref::<pamdp_core::Error>()
        .expect("the learner's pamdp_core::Error");
    assert!(
        matches!(core, pamdp_core::Error::InvalidParameter { name, .. } if name == "kernel"),
        "{core:?}"
    );
    // The message names the stage; the chain adds the source's.
    assert_eq!(err.to_string(), format!("preconditions: {context}"));
    assert!(
        err.chain()
            .ends_with("invalid parameter `kernel` = \"sigmoid\": not supported"),
        "{}",
        err.chain()
    );
}
