//! Values against hand computation, the three algorithms against each other, and the
//! pipeline's Planner on a small symbolic model.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
use pamdp_core::{
    Literal, Operator, Outcome, Planner as _, Probability, Problem, SkillId, Symbol, SymbolId,
    SymbolKind, SymbolicModel, ThetaRange,
};
use planner::{Algorithm, Error, Heuristic, PlanObjective, PlannerParams, SymbolicPlanner, solve};

fn action(name: &str, pre: Vec<Lit>, effect: Effect) -> Action {
    Action {
        name: name.into(),
        precondition: pre,
        effect,
    }
}

/// Atoms: 0 goal, 1 broken (a dead end: nothing applies), 2 half-way.
/// `risky`: 0.5 goal, 0.5 broken. `safe`: 0.9 half-way (else nothing), then `finish` reaches
/// the goal.
fn task() -> Task {
    let ok = vec![Lit::neg(1), Lit::neg(0)];
    Task {
        name: "t".into(),
        domain: "d".into(),
        atoms: vec!["(goal)".into(), "(broken)".into(), "(half)".into()],
        actions: vec![
            action(
                "(risky)",
                ok.clone(),
                Effect::Probabilistic(vec![(0.5, Effect::Add(0)), (0.5, Effect::Add(1))]),
            ),
            action(
                "(safe)",
                vec![Lit::neg(1), Lit::neg(2), Lit::neg(0)],
                Effect::Probabilistic(vec![(0.9, Effect::Add(2))]),
            ),
            action("(finish)", vec![Lit::pos(2)], Effect::Add(0)),
        ],
        init: vec![],
        goal: Condition::Lit(Lit::pos(0)),
        goal_reward: None,
        metric: None,
    }
}

fn params(algorithm: Algorithm, heuristic: Heuristic, objective: PlanObjective) -> PlannerParams {
    PlannerParams {
        algorithm,
        heuristic,
        objective,
        epsilon: 1e-6,
        ..PlannerParams::default()
    }
}

#[test]
fn cost_objective_matches_hand_computation() {
    // safe: V = 1/0.9 + 1 = 2.111…; risky: 1 + 0.5·500 = 251.
    let t = task();
    for alg in [Algorithm::Lrtdp, Algorithm::Rtdp, Algorithm::ValueIteration] {
        for h in [Heuristic::Zero, Heuristic::MinMin] {
            let mut sol = solve(&t, &params(alg, h, PlanObjective::Cost)).unwrap();
            assert!(
                (sol.value_s0() - (1.0 / 0.9 + 1.0)).abs() < 1e-4,
                "{alg:?} {h:?}"
            );
            let e = sol.evaluate();
            assert!((e.goal_probability - 1.0).abs() < 1e-9);
            assert!((e.expected_cost - (1.0 / 0.9 + 1.0)).abs() < 1e-9);
            let plan: Vec<&str> = sol
                .most_likely_plan(10)
                .iter()
                .map(|&a| t.actions[a as usize].name.as_str())
                .collect();
            assert_eq!(plan, ["(safe)", "(finish)"]);
        }
    }
}

#[test]
fn a_dead_end_costs_its_penalty() {
    let mut t = task();
    t.actions.remove(1); // only the risky action is left
    let mut sol = solve(
        &t,
        &params(Algorithm::Lrtdp, Heuristic::Zero, PlanObjective::Cost),
    )
    .unwrap();
    assert!((sol.value_s0() - 251.0).abs() < 1e-6);
    let e = sol.evaluate();
    assert!((e.goal_probability - 0.5).abs() < 1e-12);
    assert!((e.expected_cost - 251.0).abs() < 1e-9);
    let mut vi = solve(
        &t,
        &params(
            Algorithm::ValueIteration,
            Heuristic::Zero,
            PlanObjective::MaxProb,
        ),
    )
    .unwrap();
    assert!((vi.value_s0() - 0.5).abs() < 1e-12);
    assert!((vi.evaluate().goal_probability - 0.5).abs() < 1e-12);
}

#[test]
fn maxprob_prefers_certainty_over_speed() {
    let t = task();
    for alg in [Algorithm::Lrtdp, Algorithm::ValueIteration] {
        let mut sol = solve(&t, &params(alg, Heuristic::Zero, PlanObjective::MaxProb)).unwrap();
        assert!(
            (sol.evaluate().goal_probability - 1.0).abs() < 1e-9,
            "{alg:?}"
        );
        assert_eq!(
            t.actions[sol.most_likely_plan(5)[0] as usize].name,
            "(safe)"
        );
    }
}

#[test]
fn simulation_is_seeded_and_agrees_with_evaluation() {
    let mut t = task();
    t.actions.remove(1);
    let mut sol = solve(
        &t,
        &params(Algorithm::Lrtdp, Heuristic::Zero, PlanObjective::Cost),
    )
    .unwrap();
    let a = sol.simulate(2000, 100, 5);
    let b = sol.simulate(2000, 100, 5);
    assert_eq!(a, b);
    // 2000 Bernoulli(0.5) runs: within 5 standard deviations (≈ 0.056).
    assert!((a.successes as f64 / 2000.0 - 0.5).abs() < 0.056);
}

#[test]
fn min_min_is_admissible() {
    // With ε tiny, min-min and zero LRTDP agree with value iteration; min-min's first guess at
    // s₀ (2 steps: safe then finish) never exceeds V*.
    let t = task();
    let vi = solve(
        &t,
        &params(
            Algorithm::ValueIteration,
            Heuristic::Zero,
            PlanObjective::Cost,
        ),
    )
    .unwrap()
    .value_s0();
    let mm = solve(
        &t,
        &params(Algorithm::Lrtdp, Heuristic::MinMin, PlanObjective::Cost),
    )
    .unwrap()
    .value_s0();
    assert!((vi - mm).abs() < 1e-5);
    assert!(1.0 <= vi);
}

#[test]
fn bad_params_are_refused() {
    let t = task();
    let bad = [
        PlannerParams {
            epsilon: 0.0,
            ..PlannerParams::default()
        },
        PlannerParams {
            epsilon: f64::NAN,
            ..PlannerParams::default()
        },
        PlannerParams {
            dead_end: -1.0,
            ..PlannerParams::default()
        },
        PlannerParams {
            vi_epsilon: 0.0,
            ..PlannerParams::default()
        },
        PlannerParams {
            max_states: 0,
            ..PlannerParams::default()
        },
        PlannerParams {
            max_trials: 0,
            ..PlannerParams::default()
        },
    ];
    for p in bad {
        assert!(matches!(solve(&t, &p), Err(Error::Params { .. })), "{p:?}");
    }
    let tiny = PlannerParams {
        max_states: 2,
        algorithm: Algorithm::ValueIteration,
        ..PlannerParams::default()
    };
    assert!(matches!(solve(&t, &tiny), Err(Error::TooManyStates { .. })));
}

fn sym(i: u32, name: &str) -> Symbol {
    Symbol {
        id: SymbolId(i),
        name: name.into(),
        kind: SymbolKind::Distributional,
        variables: vec![0],
        description: String::new(),
    }
}

fn outcome(p: f64, add: Vec<u32>, delete: Vec<u32>) -> Outcome {
    Outcome {
        probability: Probability::new(p).unwrap(),
        add: add.into_iter().map(SymbolId).collect(),
        delete: delete.into_iter().map(SymbolId).collect(),
        reward: 0.0,
    }
}

fn op(name: &str, skill: u32, lo: f64, pre: Vec<Literal>, outcomes: Vec<Outcome>) -> Operator {
    Operator {
        name: name.into(),
        skill: SkillId(skill),
        theta_range: ThetaRange::interval(lo, lo + 0.1).unwrap(),
        precondition: pre,
        outcomes,
        partitions: vec![],
        tries: 0,
    }
}

#[test]
fn the_symbolic_planner_returns_the_most_likely_skill_plan() {
    // Symbols: 0 at-start, 1 aimed, 2 hit. aim (0.8) then throw (0.9) beats a blind throw (0.5).
    let model = SymbolicModel {
        name: "m".into(),
        skills: vec!["aim".into(), "throw".into()],
        symbols: vec![sym(0, "start"), sym(1, "aimed"), sym(2, "hit")],
        operators: vec![
            op(
                "blind",
                1,
                0.0,
                vec![Literal::pos(SymbolId(0))],
                vec![
                    outcome(0.5, vec![2], vec![0]),
                    outcome(0.5, vec![], vec![0]),
                ],
            ),
            op(
                "aim",
                0,
                0.3,
                vec![Literal::pos(SymbolId(0))],
                vec![
                    outcome(0.8, vec![1], vec![0]),
                    outcome(0.2, vec![], vec![0]),
                ],
            ),
            op(
                "throw",
                1,
                0.6,
                vec![Literal::pos(SymbolId(1))],
                vec![
                    outcome(0.9, vec![2], vec![1]),
                    outcome(0.1, vec![], vec![1]),
                ],
            ),
        ],
    };
    let problem = Problem {
        name: "p".into(),
        start: vec![SymbolId(0)],
        goal: vec![Literal::pos(SymbolId(2))],
    };
    let plan = SymbolicPlanner::default().plan(&model, &problem).unwrap();
    let names: Vec<&str> = plan.steps.iter().map(|s| s.operator.as_str()).collect();
    assert_eq!(names, ["aim", "throw"]);
    assert_eq!(plan.steps[1].skill, SkillId(1));
    assert_eq!(
        plan.steps[1].theta_range,
        ThetaRange::interval(0.6, 0.7).unwrap()
    );
    assert!((plan.success_probability.get() - 0.72).abs() < 1e-9);

    let unreachable = Problem {
        goal: vec![Literal::pos(SymbolId(2)), Literal::pos(SymbolId(0))],
        ..problem.clone()
    };
    assert!(matches!(
        SymbolicPlanner::default().plan_task(&model, &unreachable),
        Err(Error::Unreachable { .. })
    ));
    let bad = Problem {
        start: vec![SymbolId(7)],
        ..problem
    };
    assert!(matches!(
        SymbolicPlanner::default().plan_task(&model, &bad),
        Err(Error::Model { .. })
    ));
}

#[test]
fn running_out_of_trials_is_an_error() {
    let t = task();
    let p = PlannerParams {
        max_trials: 1,
        epsilon: 1e-9,
        ..PlannerParams::default()
    };
    assert!(matches!(
        solve(&t, &p),
        Err(Error::NotConverged { trials: 1, .. })
    ));
}

/// `open` works with probability 0.3 (else nothing happens), then `press` reaches the goal
/// with probability 0.4. The policy retries each until it works, so its plan is
/// open, press — although each action's most likely outcome is to change nothing.
#[test]
fn most_likely_plan_skips_retries_of_unlikely_successes() {
    let t = Task {
        name: "t".into(),
        domain: "d".into(),
        atoms: vec!["(goal)".into(), "(open)".into()],
        actions: vec![
            action(
                "(open)",
                vec![Lit::neg(1)],
                Effect::Probabilistic(vec![(0.3, Effect::Add(1))]),
            ),
            action(
                "(press)",
                vec![Lit::pos(1), Lit::neg(0)],
                Effect::Probabilistic(vec![(0.4, Effect::Add(0))]),
            ),
        ],
        init: vec![],
        goal: Condition::Lit(Lit::pos(0)),
        goal_reward: None,
        metric: None,
    };
    for alg in [Algorithm::Lrtdp, Algorithm::ValueIteration] {
        let mut sol = solve(&t, &params(alg, Heuristic::Zero, PlanObjective::Cost)).unwrap();
        // Expected cost: 1/0.3 + 1/0.4.
        assert!(
            (sol.value_s0() - (1.0 / 0.3 + 1.0 / 0.4)).abs() < 1e-4,
            "{alg:?}"
        );
        let plan: Vec<&str> = sol
            .most_likely_plan(10)
            .iter()
            .map(|&a| t.actions[a as usize].name.as_str())
            .collect();
        assert_eq!(plan, ["(open)", "(press)"], "{alg:?}");
        // Within one step no goal is reachable: the walk of most likely outcomes instead.
        assert_eq!(sol.most_likely_plan(1).len(), 1, "{alg:?}");
    }
}

/// A chain of `n` steps: `step-i` moves from atom `i` to atom `i + 1` (the goal is atom `n`)
/// through one of `ps.len()` outcomes that differ only in a side atom, so the successors are
/// distinct states (when `distinct`) or all the same state (merged into one successor).
fn chain(n: u32, ps: &[f64], distinct: bool) -> Task {
    let side = n + 1;
    let mut actions = Vec::new();
    for i in 0..n {
        let branches = ps
            .iter()
            .enumerate()
            .map(|(j, &p)| {
                let mut parts = vec![Effect::Del(i), Effect::Add(i + 1)];
                for k in 0..ps.len() as u32 {
                    if distinct && k == j as u32 {
                        parts.push(Effect::Add(side + k));
                    } else {
                        parts.push(Effect::Del(side + k));
                    }
                }
                (p, Effect::And(parts))
            })
            .collect();
        actions.push(action(
            &format!("(step-{i})"),
            vec![Lit::pos(i)],
            Effect::Probabilistic(branches),
        ));
    }
    Task {
        name: "chain".into(),
        domain: "chain".into(),
        atoms: (0..side + ps.len() as u32)
            .map(|i| format!("(a{i})"))
            .collect(),
        actions,
        init: vec![0],
        goal: Condition::Lit(Lit::pos(n)),
        goal_reward: None,
        metric: None,
    }
}

#[test]
fn goal_probabilities_stay_in_the_unit_interval_despite_rounding() {
    // Each triple sums to exactly 1 in decimal. In binary the first sums (left to right) to
    // 1.0000000000000002, and products along the chain compound it; 0.1 + 0.2 + 0.7 happens
    // to round to 1 but must give the same answer.
    let triples: [[f64; 3]; 2] = [[0.60728, 0.306086, 0.086634], [0.1, 0.2, 0.7]];
    let sum = |ps: &[f64]| ps.iter().fold(0.0, |acc, p| acc + p);
    assert!(sum(&triples[0]) > 1.0, "the rounding this test is about");
    for ps in triples {
        for distinct in [false, true] {
            let t = chain(300, &ps, distinct);
            for (algorithm, objective) in [
                (Algorithm::ValueIteration, PlanObjective::MaxProb),
                (Algorithm::ValueIteration, PlanObjective::Cost),
                (Algorithm::Lrtdp, PlanObjective::Cost),
            ] {
                let p = params(algorithm, Heuristic::Zero, objective);
                let mut sol = solve(&t, &p).unwrap();
                let e = sol.evaluate();
                assert!(e.goal_probability <= 1.0, "{ps:?} {distinct}: {e:?}");
                assert!(e.goal_probability >= 1.0 - 1e-9, "{ps:?} {distinct}: {e:?}");
                assert!((e.expected_cost - 300.0).abs() < 1e-6, "{e:?}");
                if objective == PlanObjective::MaxProb {
                    let v = sol.value_s0();
                    assert!((1.0 - 1e-9..=1.0).contains(&v), "{ps:?} {distinct}: {v}");
                }
            }
        }
    }
}

#[test]
fn clamp_probability_keeps_the_unit_interval() {
    use planner::clamp_probability;
    assert_eq!(clamp_probability(1.0000000000000004), 1.0);
    assert_eq!(clamp_probability(-1e-17), 0.0);
    assert_eq!(clamp_probability(0.25), 0.25);
    assert!(clamp_probability(f64::NAN).is_nan());
}

/// A chain of `n` links, each action a coin flip between the next state and staying put (a
/// self-loop) or, with `fall_back`, going back to the start.
fn coin_chain(n: u32, fall_back: bool) -> Task {
    let actions = (0..n)
        .map(|i| {
            let here = if i == 0 {
                vec![Lit::neg(0)]
            } else {
                vec![Lit::pos(i - 1), Lit::neg(i)]
            };
            let miss = if fall_back && i > 0 {
                Effect::And((0..i).map(Effect::Del).collect())
            } else {
                Effect::And(vec![])
            };
            action(
                &format!("(step{i})"),
                here,
                Effect::Probabilistic(vec![(0.5, Effect::Add(i)), (0.5, miss)]),
            )
        })
        .collect();
    Task {
        name: "chain".into(),
        domain: "chain".into(),
        atoms: (0..n).map(|i| format!("(at{i})")).collect(),
        actions,
        init: vec![],
        goal: Condition::Lit(Lit::pos(n - 1)),
        goal_reward: None,
        metric: None,
    }
}

#[test]
fn value_iteration_solves_self_loops_in_one_backup() {
    // 2 expected steps a link, exactly: each backup solves the self-loop, so the sweeps only
    // carry values back along the chain (one link a sweep, from the start's end), instead of
    // halving each state's residual about 30 times to reach ε = 1e-9.
    let n = 40;
    let p = params(
        Algorithm::ValueIteration,
        Heuristic::Zero,
        PlanObjective::Cost,
    );
    let task = coin_chain(n, false);
    let mut sol = solve(&task, &p).unwrap();
    assert!(
        (sol.value_s0() - 2.0 * f64::from(n)).abs() < 1e-9,
        "{}",
        sol.value_s0()
    );
    let stats = sol.stats();
    assert_eq!(stats.states_seen, n as usize + 1);
    assert!(stats.iterations <= u64::from(n) + 2, "{stats:?}");
    assert!((sol.evaluate().expected_cost - 2.0 * f64::from(n)).abs() < 1e-6);
    let p = params(
        Algorithm::ValueIteration,
        Heuristic::Zero,
        PlanObjective::MaxProb,
    );
    assert!((solve(&task, &p).unwrap().value_s0() - 1.0).abs() < 1e-12);

    // A miss back to the start: 2^(n+1) − 2 expected steps for n links, by value iteration
    // and by LRTDP alike.
    let back = coin_chain(6, true);
    let p = params(
        Algorithm::ValueIteration,
        Heuristic::Zero,
        PlanObjective::Cost,
    );
    let vi = solve(&back, &p).unwrap().value_s0();
    let lrtdp = solve(
        &back,
        &params(Algorithm::Lrtdp, Heuristic::Zero, PlanObjective::Cost),
    )
    .unwrap()
    .value_s0();
    assert!((vi - 126.0).abs() < 1e-6, "{vi}");
    assert!((vi - lrtdp).abs() < 0.5, "{vi} {lrtdp}");
}

/// Atoms: 0 goal, 1 half-way, 2 wrecked (a dead end). `gamble`: 0.75 the goal, else
/// half-way and wrecked at once, from where `mend` still reaches the goal; `first` and `then`
/// reach it surely, one after the other.
fn gamble_or_two_sure_steps() -> Task {
    Task {
        name: "gamble".into(),
        domain: "gamble".into(),
        atoms: vec!["(goal)".into(), "(half)".into(), "(wrecked)".into()],
        actions: vec![
            action(
                "(gamble)",
                vec![Lit::neg(0), Lit::neg(1)],
                Effect::Probabilistic(vec![
                    (0.75, Effect::Add(0)),
                    (0.25, Effect::And(vec![Effect::Add(1), Effect::Add(2)])),
                ]),
            ),
            action("(mend)", vec![Lit::pos(2), Lit::neg(0)], Effect::Add(0)),
            action("(first)", vec![Lit::neg(1), Lit::neg(0)], Effect::Add(1)),
            action(
                "(then)",
                vec![Lit::pos(1), Lit::neg(2), Lit::neg(0)],
                Effect::Add(0),
            ),
        ],
        init: vec![],
        goal: Condition::Lit(Lit::pos(0)),
        goal_reward: None,
        metric: None,
    }
}

#[test]
fn the_most_probable_path_searches_every_action_not_the_policys_gamble() {
    // With a step after a miss, the gamble reaches the goal surely in 1.25 expected steps, the
    // sure pair in 2: the policy gambles, and its most likely path is [gamble], probability
    // 0.75. Over every action, [first, then] has probability 1.
    let t = gamble_or_two_sure_steps();
    let names = |plan: Vec<u32>| -> Vec<String> {
        plan.iter()
            .map(|&a| t.actions[a as usize].name.clone())
            .collect()
    };
    for alg in [Algorithm::ValueIteration, Algorithm::Lrtdp] {
        let mut sol = solve(&t, &params(alg, Heuristic::Zero, PlanObjective::MaxProb)).unwrap();
        assert!((sol.value_s0() - 1.0).abs() < 1e-9, "{alg:?}");
        assert_eq!(names(sol.most_likely_plan(10)), ["(gamble)"], "{alg:?}");
        let path = sol.most_probable_path(10).unwrap();
        assert_eq!(names(path), ["(first)", "(then)"], "{alg:?}");
        // Within one step only the gamble reaches the goal.
        assert_eq!(names(sol.most_probable_path(1).unwrap()), ["(gamble)"]);
    }
}

/// The same world as a symbolic model. Symbols: 0 goal, 1 half-way, 2 wrecked, 3 fresh.
fn gamble_model(gamble_p: f64) -> (SymbolicModel, Problem) {
    let model = SymbolicModel {
        name: "m".into(),
        skills: vec!["shoot".into()],
        symbols: vec![
            sym(0, "goal"),
            sym(1, "half"),
            sym(2, "wrecked"),
            sym(3, "fresh"),
        ],
        operators: vec![
            op(
                "gamble",
                0,
                0.0,
                vec![Literal::pos(SymbolId(3))],
                vec![
                    outcome(gamble_p, vec![0], vec![3]),
                    outcome(1.0 - gamble_p, vec![1, 2], vec![3]),
                ],
            ),
            op(
                "mend",
                0,
                0.2,
                vec![Literal::pos(SymbolId(2))],
                vec![outcome(1.0, vec![0], vec![2])],
            ),
            op(
                "first",
                0,
                0.4,
                vec![Literal::pos(SymbolId(3))],
                vec![outcome(1.0, vec![1], vec![3])],
            ),
            op(
                "then",
                0,
                0.6,
                vec![Literal::pos(SymbolId(1)), Literal::neg(SymbolId(2))],
                vec![outcome(1.0, vec![0], vec![1])],
            ),
        ],
    };
    let problem = Problem {
        name: "p".into(),
        start: vec![SymbolId(3)],
        goal: vec![Literal::pos(SymbolId(0))],
    };
    (model, problem)
}

#[test]
fn the_printed_plan_is_the_one_that_succeeds_more_often_run_as_printed() {
    let (model, problem) = gamble_model(0.75);
    let plan = SymbolicPlanner::default().plan(&model, &problem).unwrap();
    let names: Vec<&str> = plan.steps.iter().map(|s| s.operator.as_str()).collect();
    assert_eq!(names, ["first", "then"]);
    assert!((model.open_loop_success(&problem.start, &problem.goal, &plan) - 1.0).abs() < 1e-12);
    // The policy's own probability, closed loop: the gamble's miss is mended.
    assert!((plan.success_probability.get() - 1.0).abs() < 1e-9);
    // A sure gamble ties the pair run as printed and is the policy's choice: it stays.
    let (sure, problem) = gamble_model(1.0);
    let plan = SymbolicPlanner::default().plan(&sure, &problem).unwrap();
    let names: Vec<&str> = plan.steps.iter().map(|s| s.operator.as_str()).collect();
    assert_eq!(names, ["gamble"]);
}
