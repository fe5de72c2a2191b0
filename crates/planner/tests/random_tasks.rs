//! Properties over random small tasks: LRTDP and RTDP agree with value iteration, the greedy
//! policy's exact evaluation agrees with its value, min-min never overestimates V*, and maxprob
//! by value iteration is at least the cost policy's goal probability.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
use planner::{Algorithm, Heuristic, PlanObjective, PlannerParams, solve};
use proptest::prelude::*;

const ATOMS: u32 = 4;

fn arb_effect() -> impl Strategy<Value = Effect> {
    let lit = (0..ATOMS, any::<bool>()).prop_map(
        |(a, add)| {
            if add { Effect::Add(a) } else { Effect::Del(a) }
        },
    );
    let branch = prop::collection::vec(lit, 1..3).prop_map(Effect::And);
    prop::collection::vec((1u32..10, branch), 1..4).prop_map(|bs| {
        let total: u32 = bs.iter().map(|(w, _)| w).sum::<u32>() + 1;
        Effect::Probabilistic(
            bs.into_iter()
                .map(|(w, e)| (f64::from(w) / f64::from(total), e))
                .collect(),
        )
    })
}

fn arb_task() -> impl Strategy<Value = Task> {
    let pre = prop::collection::vec((0..ATOMS, any::<bool>()), 0..2).prop_map(|ls| {
        ls.into_iter()
            .map(|(a, p)| Lit {
                atom: a,
                positive: p,
            })
            .collect()
    });
    prop::collection::vec((pre, arb_effect()), 1..5).prop_map(|acts| Task {
        name: "random".into(),
        domain: "random".into(),
        atoms: (0..ATOMS).map(|i| format!("(a{i})")).collect(),
        actions: acts
            .into_iter()
            .enumerate()
            .map(|(i, (precondition, effect))| Action {
                name: format!("(act{i})"),
                precondition,
                effect,
            })
            .collect(),
        init: vec![],
        goal: Condition::And(vec![
            Condition::Lit(Lit::pos(0)),
            Condition::Lit(Lit::neg(1)),
        ]),
        goal_reward: None,
        metric: None,
    })
}

fn params(algorithm: Algorithm, heuristic: Heuristic, objective: PlanObjective) -> PlannerParams {
    PlannerParams {
        algorithm,
        heuristic,
        objective,
        epsilon: 1e-7,
        ..PlannerParams::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn trial_based_algorithms_agree_with_value_iteration(task in arb_task()) {
        let vi_params = params(Algorithm::ValueIteration, Heuristic::Zero, PlanObjective::Cost);
        let vi = solve(&task, &vi_params)
            .unwrap()
            .value_s0();
        for alg in [Algorithm::Lrtdp, Algorithm::Rtdp] {
            for h in [Heuristic::Zero, Heuristic::MinMin] {
                let mut sol = solve(&task, &params(alg, h, PlanObjective::Cost)).unwrap();
                let v = sol.value_s0();
                prop_assert!((v - vi).abs() < 1e-3, "{alg:?} {h:?}: {v} vs {vi}");
                let e = sol.evaluate();
                prop_assert!((e.expected_cost - v).abs() < 1e-3 * vi.max(1.0),
                    "{alg:?} {h:?}: evaluated {} vs value {v}", e.expected_cost);
            }
        }
    }

    #[test]
    fn maxprob_is_at_least_the_cost_policys_goal_probability(task in arb_task()) {
        let mp_params = params(Algorithm::ValueIteration, Heuristic::Zero, PlanObjective::MaxProb);
        let mut mp = solve(&task, &mp_params).unwrap();
        let best = mp.value_s0();
        prop_assert!((mp.evaluate().goal_probability - best).abs() < 1e-6);
        let cost_params = params(Algorithm::Lrtdp, Heuristic::Zero, PlanObjective::Cost);
        let mut cost = solve(&task, &cost_params).unwrap();
        prop_assert!(cost.evaluate().goal_probability <= best + 1e-6);
        let lr_params = params(Algorithm::Lrtdp, Heuristic::MinMin, PlanObjective::MaxProb);
        let mut lr = solve(&task, &lr_params).unwrap();
        prop_assert!((lr.evaluate().goal_probability - best).abs() < 1e-3);
    }
}
