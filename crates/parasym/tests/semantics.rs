//! PPDDL text to values, against hand computation: negative goals, dead ends, `when` inside
//! `probabilistic` and the reverse, the remaining probability mass, and conditions read in the
//! state before the action.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use planner::{Algorithm, PlanObjective, PlannerParams, solve};

fn values(text: &str) -> (f64, f64) {
    let (d, p) = ppddl::select(ppddl::parse_str(text, "test.pddl").unwrap(), None).unwrap();
    let task = ppddl::ground(&d, &p).unwrap();
    let cost = PlannerParams {
        epsilon: 1e-9,
        ..PlannerParams::default()
    };
    let vi = PlannerParams {
        algorithm: Algorithm::ValueIteration,
        ..cost.clone()
    };
    let v = solve(&task, &cost).unwrap().value_s0();
    let v_vi = solve(&task, &vi).unwrap().value_s0();
    assert!((v - v_vi).abs() < 1e-6, "LRTDP {v} vs VI {v_vi}");
    let mp = PlannerParams {
        objective: PlanObjective::MaxProb,
        ..PlannerParams::default()
    };
    (v, solve(&task, &mp).unwrap().value_s0())
}

#[test]
fn a_negative_goal_with_a_dead_end() {
    // try: 0.5 (not p) reaches the goal, 0.5 breaks (no action applies): V = 1 + 0.5·500.
    let (v, p) = values(
        "(define (domain d) (:requirements :probabilistic-effects :negative-preconditions)
           (:predicates (p) (broken))
           (:action try :precondition (not (broken))
              :effect (probabilistic 0.5 (not (p)) 0.5 (broken))))
         (define (problem q) (:domain d) (:init (p)) (:goal (not (p))))",
    );
    assert!((v - 251.0).abs() < 1e-6, "{v}");
    assert!((p - 0.5).abs() < 1e-9, "{p}");
}

#[test]
fn probabilistic_inside_when_keeps_its_remaining_mass() {
    // (when (armed) (and (probabilistic 0.25 (goal)))): each try succeeds with 1/4, else
    // nothing happens, so V = 4 (mini-gpt drops the remaining mass and gets 1).
    let (v, p) = values(
        "(define (domain d) (:requirements :probabilistic-effects :conditional-effects)
           (:predicates (armed) (goal))
           (:action try :effect (when (armed) (and (probabilistic 0.25 (goal))))))
         (define (problem q) (:domain d) (:init (armed)) (:goal (goal)))",
    );
    assert!((v - 4.0).abs() < 1e-6, "{v}");
    assert!((p - 1.0).abs() < 1e-6, "{p}");
}

#[test]
fn when_inside_probabilistic_reads_the_state_before() {
    // flip: with 0.5 it sets (a) and, *if (a) held before*, the goal. From ¬a the goal needs
    // two successes: V = 2 + 2 = 4 (reading the partly updated state would give 2).
    let (v, _) = values(
        "(define (domain d) (:requirements :probabilistic-effects :conditional-effects)
           (:predicates (a) (goal))
           (:action flip :effect (probabilistic 0.5 (and (a) (when (a) (goal))))))
         (define (problem q) (:domain d) (:init) (:goal (goal)))",
    );
    assert!((v - 4.0).abs() < 1e-6, "{v}");
}

#[test]
fn an_add_beats_a_delete_so_the_loop_is_escaped() {
    // go: deletes every (at x) that holds and adds (at target); moving to where one already is
    // keeps (at target). reach needs (at b) then ends the mission: V = 2.
    let (v, _) = values(
        "(define (domain d) (:requirements :typing :conditional-effects :equality)
           (:types loc) (:predicates (at ?l - loc) (done))
           (:action go :parameters (?l - loc)
              :effect (and (forall (?x - loc) (when (at ?x) (not (at ?x)))) (at ?l)))
           (:action finish :precondition (at b) :effect (done)))
         (define (problem q) (:domain d) (:objects a b - loc) (:init (at a)) (:goal (done)))",
    );
    assert!((v - 2.0).abs() < 1e-6, "{v}");
}
