//! A skill that ran rarely keeps its rare outcome: with the scale chosen from the data
//! (`Preset::Auto`), a skill run fewer than ten times DBSCAN's minimum clusters its effects with
//! a minimum of a tenth of its executions (at least 3).
#![allow(clippy::unwrap_used)]

use pamdp_core::{Dataset, ParameterSpace, Skill, SkillId, StateSpace, Transition};
use parasym::pipeline::{LearnWarning, Overrides, Predicate, Preset};
use rand::RngExt;

/// `push()` ran 16 times from `box.x` ≈ 0: 12 times the box stopped at 1, 4 times at 3 (the
/// rare outcome). `wait()` ran 300 times and moved nothing; `noise` varies throughout.
fn dataset(runs_at_three: usize) -> Dataset {
    let space = StateSpace::new(["box.x", "noise"]).unwrap();
    let skills = vec![
        Skill::new("push", ParameterSpace::none()).unwrap(),
        Skill::new("wait", ParameterSpace::none()).unwrap(),
    ];
    let mut rng = pamdp_core::rng::rng(3);
    let mut jitter = |c: f64| c + rng.random_range(-0.01..0.01);
    let mut rows = Vec::new();
    let mut row = |skill: u32, to: f64, noise: [f64; 2]| {
        rows.push(Transition {
            episode: rows.len() as u64,
            step: 0,
            skill: SkillId(skill),
            theta: vec![],
            before: vec![jitter(0.0), noise[0]],
            after: vec![jitter(to), noise[1]],
            reward: 0.0,
            executed: true,
        });
    };
    for k in 0..16 {
        let to = if k < runs_at_three { 3.0 } else { 1.0 };
        row(0, to, [k as f64 / 16.0, (k as f64 + 0.5) / 16.0]);
    }
    for k in 0..300 {
        row(1, 0.0, [k as f64 / 300.0, (k as f64 + 0.5) / 300.0]);
    }
    Dataset::from_transitions(space, skills, &rows).unwrap()
}

/// `parasym learn`'s defaults.
fn pipeline() -> parasym::pipeline::Pipeline {
    Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .seed(1)
        .build()
        .unwrap()
}

#[test]
fn a_rare_skills_rare_outcome_is_an_effect_not_noise() {
    let pipe = pipeline();
    let learned = pipe.learn(&dataset(4)).unwrap();
    let described = parasym::inspect::describe(&learned);
    // Nothing of push's is noise: at DBSCAN's minimum of 5 the four stops at 3 would be.
    assert!(
        !learned
            .warnings
            .iter()
            .any(|w| matches!(w, LearnWarning::EffectNoise { skill, .. } if skill == "push")),
        "{described}"
    );
    let rare = learned
        .partitions
        .iter()
        .flat_map(|p| &p.partition.outcomes)
        .filter(|o| o.samples.len() == 4)
        .count();
    assert_eq!(rare, 1, "{described}");
    // The goal the rare outcome reaches is planned, with a prediction near its share.
    let goal = [Predicate::parse("box.x > 2").unwrap()];
    let (problem, plan) = pipe.plan(&learned, &goal, None).unwrap();
    assert_eq!(plan.steps.len(), 1);
    let open = learned
        .model
        .open_loop_success(&problem.start, &problem.goal, &plan);
    assert!(
        (0.15..=0.35).contains(&open),
        "predicted {open}\n{described}"
    );
    // So does Equation 2 through the data's own tries, from the data's start states.
    let images = learned
        .image_open_loop(
            &problem,
            &plan,
            None,
            &parasym::pipeline::images::ImageParams::default(),
        )
        .unwrap();
    assert!(
        (0.15..=0.35).contains(&images.success),
        "from the images {images:?}"
    );
}

#[test]
fn an_outcome_seen_once_stays_noise() {
    // A tenth of 16 runs is 2; the minimum stays at 3, so one stop at 3 is noise, said so.
    let pipe = pipeline();
    let learned = pipe.learn(&dataset(1)).unwrap();
    assert!(
        learned.warnings.iter().any(|w| matches!(
            w,
            LearnWarning::EffectNoise { skill, samples: 1, executed: 16 } if skill == "push"
        )),
        "{:?}",
        learned.warnings
    );
}
