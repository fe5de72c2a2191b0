//! `parasym solve` on bad or unsolvable PPDDL: an exit code and one clear line, never a crash
//! or a 0-step plan.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

/// Runs `parasym solve ARGS` with backtraces off: (exit code, stdout, stderr).
fn solve(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_parasym"))
        .arg("solve")
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .env("RUST_LIB_BACKTRACE", "0")
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parasym-solve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const ONE_WAY: &str = "(define (domain one-way) (:requirements :negative-preconditions)
  (:predicates (p) (q) (r))
  (:action leave :precondition (p) :effect (and (not (p)) (q)))
  (:action mark :precondition (q) :effect (r)))";

#[test]
fn an_unreachable_goal_exits_1_with_one_line() {
    // (r) and (p) are each reachable, never together: the relaxed grounding keeps the goal,
    // the search proves it unreachable.
    for (goal, objective) in [("(and (p) (r))", "cost"), ("(s)", "maxprob")] {
        let domain = ONE_WAY.replace("(q) (r))", "(q) (r) (s))");
        let file = write(
            "one-way.pddl",
            &format!(
                "{domain}\n(define (problem stuck) (:domain one-way) (:init (p)) (:goal {goal}))"
            ),
        );
        let (code, stdout, stderr) = solve(&[file.to_str().unwrap(), "--objective", objective]);
        assert_eq!(code, Some(1), "{goal}: {stdout}{stderr}");
        assert_eq!(stdout, "", "{goal}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.starts_with("error: goal unreachable") && stderr.contains("`stuck`"),
            "{stderr}"
        );
    }
}

#[test]
fn a_reachable_goal_keeps_its_json() {
    let file = write(
        "reachable.pddl",
        &format!("{ONE_WAY}\n(define (problem ok) (:domain one-way) (:init (p)) (:goal (r)))"),
    );
    let (code, stdout, stderr) = solve(&[file.to_str().unwrap(), "--json"]);
    assert_eq!(code, Some(0), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["plan"], serde_json::json!(["(leave)", "(mark)"]));
    assert_eq!(v["goal_probability"], 1.0);
    for key in [
        "domain",
        "problem",
        "atoms",
        "actions",
        "value_s0",
        "expected_cost",
        "states_seen",
        "states_stored",
        "bytes_per_state",
        "iterations",
        "heuristic_expansions",
        "ground_seconds",
        "solve_seconds",
        "simulation",
    ] {
        assert!(v.get(key).is_some(), "{key} missing from {v}");
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let n = 10_000;
    let text = format!(
        "(define (domain d) (:predicates (p)) (:action a :precondition {}(p){} :effect (p)))",
        "(and ".repeat(n),
        ")".repeat(n)
    );
    let file = write("deep.pddl", &text);
    let (code, _, stderr) = solve(&[file.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stderr}");
    // `(define`, `(:action`, then 998 `(and `: the next opens level 1001.
    let column =
        1 + "(define (domain d) (:predicates (p)) (:action a :precondition ".len() + 998 * 5;
    assert!(
        stderr.contains(&format!(
            "{}:1:{column}: lists nested deeper than 1000 levels",
            file.display()
        )),
        "{stderr}"
    );
}

#[test]
fn a_wrong_argument_type_is_an_error_naming_the_file() {
    let domain = write(
        "robo.pddl",
        "(define (domain robo) (:types room box)
  (:predicates (at ?b - box ?r - room))
  (:action push :parameters (?b - box ?from ?to - room)
    :precondition (at ?from ?b) :effect (and (at ?b ?to) (not (at ?b ?from)))))",
    );
    let problem = write(
        "p1.pddl",
        "(define (problem p1) (:domain robo) (:objects r1 r2 - room b - box) (:init (at b r1)) (:goal (at b r2)))",
    );
    let (code, stdout, stderr) = solve(&[domain.to_str().unwrap(), problem.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stdout}");
    assert!(
        stderr.contains(&format!(
            "{}:4:19: argument 1 of `at` is `?from` of type `room`, where `box` is expected",
            domain.display()
        )),
        "{stderr}"
    );
}
