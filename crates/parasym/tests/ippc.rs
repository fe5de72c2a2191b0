//! End to end on IPPC fixtures: PPDDL file → grounded task → values, against value iteration,
//! the known exact values and the reference planner's figures.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use planner::{Algorithm, Heuristic, PlanObjective, PlannerParams, solve};

fn task(file: &str) -> pamdp_core::Task {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/ppddl")
        .join(file);
    let (d, p) = ppddl::load(&path, None).unwrap();
    ppddl::ground(&d, &p).unwrap()
}

fn value(t: &pamdp_core::Task, algorithm: Algorithm, heuristic: Heuristic) -> f64 {
    let params = PlannerParams {
        algorithm,
        heuristic,
        objective: PlanObjective::Cost,
        epsilon: 1e-4,
        ..PlannerParams::default()
    };
    solve(t, &params).unwrap().value_s0()
}

#[test]
fn lrtdp_matches_value_iteration_and_the_reference_values() {
    // (file, value iteration's / the reference's V(s0))
    let cases = [
        ("triangle-tireworld/p01.pddl", 6.25),
        ("tireworld/p01.pddl", 387.622),
        ("elevators/p01.pddl", 13.0),
        ("ex-blocksworld/p02.pddl", 4.0),
    ];
    for (file, expected) in cases {
        let t = task(file);
        let vi = value(&t, Algorithm::ValueIteration, Heuristic::Zero);
        assert!((vi - expected).abs() < 1e-3, "{file}: VI {vi}");
        for h in [Heuristic::Zero, Heuristic::MinMin] {
            let v = value(&t, Algorithm::Lrtdp, h);
            assert!((v - vi).abs() < 1e-3, "{file} {h:?}: {v} vs VI {vi}");
        }
    }
}

#[test]
fn search_and_rescue_is_solved() {
    // mini-gpt values the start state as a dead end (500); it is not.
    let t = task("search-and-rescue/p01-z4.pddl");
    let vi = value(&t, Algorithm::ValueIteration, Heuristic::Zero);
    assert!(vi < 500.0);
    for h in [Heuristic::Zero, Heuristic::MinMin] {
        let params = PlannerParams {
            heuristic: h,
            epsilon: 1e-4,
            ..PlannerParams::default()
        };
        let mut sol = solve(&t, &params).unwrap();
        assert!((sol.value_s0() - vi).abs() < 1e-3, "{h:?}");
        let e = sol.evaluate();
        assert!((e.goal_probability - 1.0).abs() < 1e-9);
        // The only rescue: fly out, explore, land, pick up, fly home, land, end.
        let plan = sol.most_likely_plan(100);
        assert_eq!(
            t.actions[*plan.last().unwrap() as usize].name,
            "(end-mission)"
        );
    }
}

#[test]
fn tireworld_goal_probability_is_exact() {
    // Maxprob by value iteration: the policy's evaluated goal probability equals V(s0).
    let t = task("tireworld/p01.pddl");
    let params = PlannerParams {
        algorithm: Algorithm::ValueIteration,
        objective: PlanObjective::MaxProb,
        ..PlannerParams::default()
    };
    let mut sol = solve(&t, &params).unwrap();
    let p = sol.value_s0();
    assert!((sol.evaluate().goal_probability - p).abs() < 1e-9);
    // The cost policy reaches the goal with 0.23328 (mini-gpt's 387.622 = 500 − 0.23328·…);
    // maximizing the probability can only do at least as well.
    assert!(p >= 0.23328 - 1e-9);
}
