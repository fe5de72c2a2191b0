//! Grounding semantics against hand-computed outcome distributions (mdpsim's semantics).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::task::{Task, get};

fn task(domain_body: &str, problem_body: &str) -> Task {
    let text = format!(
        "(define (domain d) (:requirements :probabilistic-effects :conditional-effects \
         :negative-preconditions :equality :typing) {domain_body})
         (define (problem p) (:domain d) {problem_body})"
    );
    let (d, p) = ppddl::select(ppddl::parse_str(&text, "test.pddl").unwrap(), None).unwrap();
    ppddl::ground(&d, &p).unwrap()
}

/// Whether atom `name` holds in `state`; atoms grounding pruned (never reached) are false.
fn holds(t: &Task, state: &[u64], name: &str) -> bool {
    t.atoms
        .iter()
        .position(|a| a == name)
        .is_some_and(|i| get(state, i as u32))
}

/// The probability that action `action` in the initial state leads to a state where each
/// `(atom, value)` of `facts` holds.
fn prob(t: &Task, action: &str, facts: &[(&str, bool)]) -> f64 {
    let a = t.actions.iter().find(|a| a.name == action).unwrap();
    let s0 = t.initial_state();
    assert!(a.applicable(&s0), "{action} not applicable");
    let succ = t.successors(a, &s0);
    let total: f64 = succ.iter().map(|s| s.probability).sum();
    assert!((total - 1.0).abs() < 1e-12, "successors sum to {total}");
    succ.iter()
        .filter(|s| facts.iter().all(|(n, v)| holds(t, &s.state, n) == *v))
        .map(|s| s.probability)
        .sum()
}

const PQR: &str = "(:predicates (p) (q) (r))";

#[test]
fn conditions_are_read_in_the_state_before_the_action() {
    let t = task(
        &format!("{PQR} (:action a :effect (and (p) (when (p) (q)) (when (not (p)) (r))))"),
        "(:init) (:goal (q))",
    );
    assert_eq!(
        prob(&t, "(a)", &[("(p)", true), ("(q)", false), ("(r)", true)]),
        1.0
    );
}

#[test]
fn an_add_beats_a_delete_of_the_same_atom() {
    let t = task(
        &format!("{PQR} (:action a :effect (and (not (p)) (p) (q)))"),
        "(:init (p)) (:goal (q))",
    );
    assert_eq!(prob(&t, "(a)", &[("(p)", true), ("(q)", true)]), 1.0);
    // The search-and-rescue pattern: a forall/when delete shadows the add of the same atom.
    let t = task(
        "(:types loc) (:predicates (at ?l - loc) (moved))
         (:action goto :parameters (?l - loc)
           :effect (and (forall (?x - loc) (when (at ?x) (not (at ?x)))) (at ?l) (moved)))",
        "(:objects a b - loc) (:init (at a)) (:goal (moved))",
    );
    assert_eq!(
        prob(&t, "(goto a)", &[("(at a)", true), ("(at b)", false)]),
        1.0
    );
    assert_eq!(
        prob(&t, "(goto b)", &[("(at a)", false), ("(at b)", true)]),
        1.0
    );
}

#[test]
fn nested_probabilities_multiply_and_the_rest_is_nothing_happens() {
    let t = task(
        &format!("{PQR} (:action a :effect (probabilistic 0.5 (probabilistic 0.5 (p)) 0.3 (q)))"),
        "(:init) (:goal (q))",
    );
    assert!((prob(&t, "(a)", &[("(p)", true)]) - 0.25).abs() < 1e-12);
    assert!((prob(&t, "(a)", &[("(q)", true)]) - 0.3).abs() < 1e-12);
    // Nothing happens with 0.5·0.5 + (1 − 0.5 − 0.3) = 0.45.
    assert!((prob(&t, "(a)", &[("(p)", false), ("(q)", false)]) - 0.45).abs() < 1e-12);
}

#[test]
fn when_inside_probabilistic_and_probabilistic_inside_when() {
    let t = task(
        &format!(
            "{PQR} (:action a :effect (probabilistic 0.6 (when (r) (p)) 0.4 (when (not (r)) (q))))
             (:action b :effect (when (r) (and (probabilistic 0.3 (p)))))"
        ),
        "(:init (r)) (:goal (q))",
    );
    assert!((prob(&t, "(a)", &[("(p)", true)]) - 0.6).abs() < 1e-12);
    assert_eq!(prob(&t, "(a)", &[("(q)", true)]), 0.0);
    // The remaining 0.7 of the inner probabilistic is kept: nothing happens.
    assert!((prob(&t, "(b)", &[("(p)", true)]) - 0.3).abs() < 1e-12);
    assert!((prob(&t, "(b)", &[("(p)", false)]) - 0.7).abs() < 1e-12);
}

#[test]
fn rewards_are_kept_as_expected_increments() {
    let t = task(
        &format!(
            "{PQR} (:action a :effect (and (decrease (reward) 10) \
             (probabilistic 0.5 (and (p) (increase (reward) 100)))))"
        ),
        "(:init) (:goal (p)) (:goal-reward 7) (:metric maximize (reward))",
    );
    let a = &t.actions[0];
    let succ = t.successors(a, &t.initial_state());
    let expected: f64 = succ.iter().map(|s| s.probability * s.reward).sum();
    assert!((expected - 40.0).abs() < 1e-12);
    assert_eq!(t.goal_reward, Some(7.0));
    assert_eq!(t.metric.as_ref().unwrap().expression, "(reward)");
}

#[test]
fn negative_goals_disjunctions_quantifiers_and_equality() {
    let t = task(
        "(:types loc) (:constants home - loc) (:predicates (at ?l - loc) (p))
         (:action go :parameters (?l - loc)
            :precondition (and (not (at ?l)) (imply (not (= ?l home)) (p)))
            :effect (and (at ?l)))",
        "(:objects a b - loc) (:init (at a))
         (:goal (and (not (p)) (exists (?l - loc) (and (at ?l) (= ?l home)))))",
    );
    let s0 = t.initial_state();
    assert!(!t.is_goal(&s0));
    // (go b) needs (p), which no action adds: it is pruned by reachability; (go home) stays.
    let names: Vec<&str> = t.actions.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["(go home)"]);
    let succ = t.successors(&t.actions[0], &s0);
    assert!(t.is_goal(&succ[0].state));
}

#[test]
fn types_are_inherited_and_static_facts_evaluated_away() {
    let t = task(
        "(:types vehicle - object car - vehicle) (:predicates (road ?c - car) (moved ?v - vehicle))
         (:action drive :parameters (?v - vehicle) :precondition (road ?v) :effect (moved ?v))",
        "(:objects c1 c2 - car v - vehicle) (:init (road c1)) (:goal (moved c1))",
    );
    // `road` is static: only c1 may drive; the atom `road` is not in the task.
    assert_eq!(t.actions.len(), 1);
    assert_eq!(t.actions[0].name, "(drive c1)");
    assert!(t.actions[0].precondition.is_empty());
    assert_eq!(t.atoms, ["(moved c1)"]);
}
