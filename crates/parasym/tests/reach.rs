//! Goal operators (`parasym::pipeline::reach`) on the cannon: a goal that no learned symbol
//! says is planned for from the data's tries that reached it, with a θ box inside the window
//! and a probability that a run in the world bears out: the box is judged by tries that did
//! not choose it, so a goal reached half the time is predicted near ½, not at the luckiest
//! spot's 0.7 (the figure before that held-out judging).
//!
//! The cannon's target lands at x + 1 ± 0.05 from x = 5 ± 0.05, so its landing spots spread
//! over [5.9, 6.1] and one symbol holds them all; `target.x > 6.0` is half of it (by symmetry,
//! a knocked-down target lies beyond 6.0 with probability ½).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use parasym::pipeline::execute::{Start, run_open_loop, success_rate};
use parasym::pipeline::reach::{ReachParams, reach_goal};
use parasym::pipeline::{Error, Predicate};

fn beyond() -> Vec<Predicate> {
    vec![Predicate::parse("target.x > 6.0").unwrap()]
}

#[test]
fn a_goal_inside_a_symbol_is_planned_through_goal_operators_and_the_prediction_holds() {
    let data = common::dataset(3_000, 5);
    let pipe = common::pipeline(5);
    let learned = pipe.learn(&data).unwrap();
    // The learned symbols cannot say the goal.
    assert!(matches!(
        pipe.plan(&learned, &beyond(), None),
        Err(Error::Goal(_))
    ));
    let planned = pipe.plan_goal(&learned, &beyond(), None).unwrap();
    let reach = planned.reach.as_ref().expect("goal operators");
    assert!(!reach.operators.is_empty());
    // The learned model itself is not changed; the extended one has the goal symbol on top.
    assert_eq!(
        reach.learned.model.symbols.len(),
        learned.model.symbols.len() + 1
    );
    assert_eq!(
        reach.learned.model.operators.len(),
        learned.model.operators.len() + reach.operators.len()
    );
    assert_eq!(planned.plan.steps.len(), 1, "{:?}", planned.plan);
    let step = &planned.plan.steps[0];
    assert_eq!(learned.skills[step.skill.index()].name, "fire");
    assert!(
        reach.operators.contains(&step.operator),
        "{}",
        step.operator
    );
    // The box lies inside the window where the target falls at all, to a grid step.
    let (lo, hi) = (step.theta_range.lower()[0], step.theta_range.upper()[0]);
    assert!(
        lo >= 0.38 && hi <= 0.62 && hi - lo > 0.02,
        "θ range [{lo}, {hi}]"
    );

    // About half of the tries inside the window reach x > 6: the operator says so.
    let op = planned
        .model(&learned)
        .model
        .operators
        .iter()
        .find(|o| o.name == step.operator)
        .unwrap();
    let p = op.outcomes[0].probability.get();
    assert!((0.3..=0.7).contains(&p), "P(goal) = {p}");
    assert!(op.tries >= 20, "{} tries", op.tries);

    let env = common::Cannon::new();
    let is_goal = |s: &Vec<f64>| s[0] > 6.0;
    let (measured, _) = success_rate(&env, 200, 21, &|e: &mut common::Cannon, seed| {
        run_open_loop(e, &Start::Reset, &planned.plan, &is_goal, seed)
    })
    .unwrap();
    assert!(
        (measured - p).abs() < 0.15,
        "measured {measured}, predicted {p}"
    );
    // The report's top line, from the images judged by the goal's predicates, agrees.
    let report = parasym::report::PlanReport::for_goal(&learned, &planned, None, &beyond());
    assert_eq!(report.goal_operators, reach.operators);
    assert!(
        (measured - report.predicted_success).abs() < 0.15,
        "measured {measured}, reported {}",
        report.predicted_success
    );
}

#[test]
fn goal_operators_need_tries_that_reached_the_goal() {
    let data = common::dataset(1_500, 6);
    let learned = common::pipeline(6).learn(&data).unwrap();
    // No try ever left the target beyond 7.
    let far = [Predicate::parse("target.x > 7.0").unwrap()];
    assert!(
        reach_goal(&learned, &far, &ReachParams::default())
            .unwrap()
            .is_none()
    );
    // A model without its kept tries makes none either.
    let mut bare = learned.clone();
    bare.images = None;
    assert!(
        reach_goal(&bare, &beyond(), &ReachParams::default())
            .unwrap()
            .is_none()
    );
}

#[test]
fn a_goal_over_an_unknown_variable_is_refused_by_name() {
    let data = common::dataset(1_500, 7);
    let learned = common::pipeline(7).learn(&data).unwrap();
    let bad = [Predicate::parse("target.y > 1.0").unwrap()];
    let err = reach_goal(&learned, &bad, &ReachParams::default()).unwrap_err();
    assert!(err.to_string().contains("target.y"), "{err}");
}

#[test]
fn bad_goal_operator_settings_are_refused_by_name() {
    let data = common::dataset(1_500, 7);
    let learned = common::pipeline(7).learn(&data).unwrap();
    let cases = [
        (
            ReachParams {
                min_hits: 0,
                ..ReachParams::default()
            },
            "min_hits = 0",
        ),
        (
            ReachParams {
                min_probability: 1.5,
                ..ReachParams::default()
            },
            "min_probability = 1.5",
        ),
        (
            ReachParams {
                min_probability: f64::NAN,
                ..ReachParams::default()
            },
            "min_probability = NaN",
        ),
        (ReachParams::default().with_epsilon(0.0), "epsilon"),
    ];
    for (params, needle) in cases {
        let err = reach_goal(&learned, &beyond(), &params).unwrap_err();
        assert!(matches!(err, Error::Params(_)), "{err}");
        assert!(err.to_string().contains(needle), "{needle}: {err}");
        // The same settings are refused when the pipeline is built, before any learning.
        let built = parasym::pipeline::Pipeline::builder()
            .unwrap()
            .subgoal_operators(Some(params))
            .build();
        let err = built.expect_err("bad subgoal settings must be refused");
        assert!(err.to_string().contains(needle), "{needle}: {err}");
    }
}
