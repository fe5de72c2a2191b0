//! Bad input gives a typed error naming the file, line and column at fault; never a crash, and
//! never a task that silently differs from what the file says.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ppddl::Error;
use ppddl::sexp::MAX_DEPTH;
use proptest::prelude::*;

fn load_str(text: &str) -> Result<(ppddl::Domain, ppddl::ProblemDef), Error> {
    ppddl::select(ppddl::parse_str(text, "bad.pddl")?, None)
}

/// The 1-based column of the `(` that opens nesting level `MAX_DEPTH + 1` of one-line `text`.
fn too_deep_column(text: &str) -> u32 {
    let mut depth = 0;
    for (i, c) in text.chars().enumerate() {
        match c {
            '(' => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return i as u32 + 1;
                }
            }
            ')' => depth -= 1,
            _ => {}
        }
    }
    panic!("not too deep")
}

const DOMAIN: &str = "(define (domain d) (:requirements :probabilistic-effects) (:predicates (p)) (:action a :effect (p)))";

fn nested(open: &str, core: &str, n: usize) -> String {
    format!("{}{core}{}", open.repeat(n), ")".repeat(n))
}

/// Each construct nested `n` levels deep, as one line.
fn deep_files(n: usize) -> Vec<(&'static str, String)> {
    let problem = |goal: &str| format!("(define (problem q) (:domain d) (:init) (:goal {goal}))");
    vec![
        (
            "goal",
            format!("{DOMAIN} {}", problem(&nested("(and ", "(p)", n))),
        ),
        (
            "not",
            format!("{DOMAIN} {}", problem(&nested("(not ", "(p)", n))),
        ),
        (
            "precondition",
            format!(
                "(define (domain d) (:predicates (p)) (:action a :precondition {} :effect (p))) {}",
                nested("(and ", "(not (p))", n),
                problem("(p)")
            ),
        ),
        (
            "probabilistic",
            format!(
                "(define (domain d) (:predicates (p)) (:action a :effect {})) {}",
                nested("(probabilistic 0.5 ", "(p)", n),
                problem("(p)")
            ),
        ),
        ("parentheses", nested("(", "", n)),
    ]
}

#[test]
fn nesting_past_the_limit_is_refused_where_it_starts() {
    for n in [MAX_DEPTH + 1, 10_000, 100_000] {
        for (what, text) in deep_files(n) {
            match ppddl::parse_str(&text, "deep.pddl") {
                Err(Error::TooDeep {
                    file,
                    line,
                    column,
                    limit,
                }) => {
                    assert_eq!(file, "deep.pddl");
                    assert_eq!((line, column), (1, too_deep_column(&text)), "{what} {n}");
                    assert_eq!(limit, MAX_DEPTH);
                }
                other => panic!("{what} {n}: {other:?}"),
            }
        }
    }
}

#[test]
fn nesting_at_the_limit_is_read_and_grounded() {
    // The test thread's stack (2 MiB) is smaller than the main thread's: the limit leaves room.
    for (what, text) in deep_files(MAX_DEPTH - 4) {
        if what == "parentheses" {
            continue;
        }
        let (d, p) = load_str(&text).unwrap_or_else(|e| panic!("{what}: {e}"));
        let task = ppddl::ground(&d, &p).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(task.atoms, ["(p)"], "{what}");
        let _ = ppddl::domain_text(&d);
        let _ = ppddl::problem_text(&p);
    }
}

#[test]
fn megabytes_of_open_parentheses_are_refused_at_the_limit() {
    let text = "(".repeat(5_000_000);
    assert!(matches!(
        ppddl::parse_str(&text, "big.pddl"),
        Err(Error::TooDeep { line: 1, column, .. }) if column as usize == MAX_DEPTH + 1
    ));
}

const ROBOT: &str = "(define (domain robo) (:requirements :typing)
  (:types room box - object)
  (:predicates (at ?b - box ?r - room) (open ?r - room))
  (:action push :parameters (?b - box ?from ?to - room)
    :precondition (and (at ?b ?from) (open ?to))
    :effect (and (at ?b ?to) (not (at ?b ?from)))))";

fn robot_problem(init: &str, goal: &str) -> String {
    format!(
        "{ROBOT}\n(define (problem p1) (:domain robo) (:objects r1 r2 - room b1 - box)\n  (:init {init})\n  (:goal {goal}))"
    )
}

#[test]
fn arguments_of_the_wrong_type_are_refused() {
    // (text, line, column, predicate, argument index, argument, found, expected)
    let bad_action = ROBOT.replace("(at ?b ?from) (open", "(at ?from ?b) (open");
    let bad_effect = ROBOT.replace("(and (at ?b ?to)", "(and (at ?b ?b)");
    let cases = [
        (
            format!(
                "{bad_action}\n(define (problem p1) (:domain robo) (:objects r1 - room b1 - box) (:init) (:goal (open r1)))"
            ),
            5,
            24,
            "?from",
            1,
            "room",
            "box",
        ),
        (
            format!(
                "{bad_effect}\n(define (problem p1) (:domain robo) (:objects r1 - room b1 - box) (:init) (:goal (open r1)))"
            ),
            6,
            18,
            "?b",
            2,
            "box",
            "room",
        ),
        (
            robot_problem("(at b1 r1)", "(at r2 b1)"),
            9,
            10,
            "r2",
            1,
            "room",
            "box",
        ),
        (
            robot_problem("(at b1 b1) (open r2)", "(at b1 r2)"),
            8,
            10,
            "b1",
            2,
            "box",
            "room",
        ),
    ];
    for (text, line, column, argument, index, found, expected) in cases {
        match load_str(&text) {
            Err(Error::Type(t)) => {
                let ppddl::error::TypeMismatch {
                    file,
                    line: l,
                    column: c,
                    predicate,
                    index: i,
                    argument: a,
                    found: f,
                    expected: e,
                } = *t;
                assert_eq!(file, "bad.pddl");
                assert_eq!((l, c), (line, column), "{argument}");
                assert_eq!(predicate, "at");
                assert_eq!((i, a.as_str()), (index, argument));
                assert_eq!((f.as_str(), e.as_str()), (found, expected));
            }
            other => panic!("{argument}: {other:?}"),
        }
    }
    // The well-typed problem loads and its goal can be reached.
    let (d, p) = load_str(&robot_problem("(at b1 r1) (open r2)", "(at b1 r2)")).unwrap();
    let task = ppddl::ground(&d, &p).unwrap();
    assert!(!task.actions.is_empty());
}

#[test]
fn subtypes_fit_their_supertypes_and_not_the_reverse_for_objects() {
    let domain = "(define (domain v) (:types vehicle - object car - vehicle)
      (:constants c0 - car)
      (:predicates (moved ?v - vehicle) (road ?c - car))
      (:action go :parameters (?c - car) :effect (moved ?c)))";
    let ok = format!(
        "{domain} (define (problem q) (:domain v) (:objects c1 - car) (:init (moved c0)) (:goal (moved c1)))"
    );
    assert!(load_str(&ok).is_ok());
    let bad = format!(
        "{domain} (define (problem q) (:domain v) (:objects v1 - vehicle) (:init) (:goal (road v1)))"
    );
    assert!(matches!(
        load_str(&bad),
        Err(Error::Type(t)) if t.index == 1 && t.found == "vehicle" && t.expected == "car"
    ));
}

#[test]
fn unknown_requirements_are_refused() {
    for (text, column) in [
        (
            "(define (domain d) (:requirements :strips :quantum-effects) (:predicates (p)))",
            43,
        ),
        (
            "(define (domain d) (:requirements :durative-actions) (:predicates (p)))",
            35,
        ),
    ] {
        match ppddl::parse_str(text, "req.pddl") {
            Err(Error::Requirement {
                file,
                line: 1,
                column: c,
                name,
            }) => {
                assert_eq!(file, "req.pddl");
                assert_eq!(c, column);
                assert!(name.starts_with(':'));
            }
            other => panic!("{other:?}"),
        }
    }
    let text = format!(
        "{DOMAIN}\n(define (problem q) (:domain d) (:requirements :quantum) (:init) (:goal (p)))"
    );
    assert!(matches!(
        ppddl::parse_str(&text, "req.pddl"),
        Err(Error::Requirement { line: 2, column: 48, ref name, .. }) if name == ":quantum"
    ));
}

#[test]
fn a_problem_without_a_goal_is_refused() {
    let text = format!("{DOMAIN}\n  (define (problem q) (:domain d) (:init (p)))");
    match ppddl::parse_str(&text, "nogoal.pddl") {
        Err(Error::NoGoal {
            file,
            line,
            column,
            problem,
        }) => {
            assert_eq!((file.as_str(), line, column), ("nogoal.pddl", 2, 3));
            assert_eq!(problem, "q");
        }
        other => panic!("{other:?}"),
    }
    let twice = format!("{DOMAIN}\n(define (problem q) (:domain d) (:goal (p)) (:goal (p)))");
    assert!(matches!(
        ppddl::parse_str(&twice, "x"),
        Err(Error::Duplicate {
            what: "section",
            line: 2,
            column: 45,
            ..
        })
    ));
}

#[test]
fn names_declared_twice_are_refused() {
    let cases = [
        (
            robot_problem("", "(open r1)").replace("r1 r2 - room", "r1 r1 - room"),
            "object",
            "r1",
            7,
            50,
        ),
        (
            "(define (domain d) (:constants k) (:predicates (p ?x)))\n(define (problem q) (:domain d) (:objects k) (:init) (:goal (p k)))".to_string(),
            "object",
            "k",
            2,
            43,
        ),
        (
            "(define (domain d) (:constants k k) (:predicates (p ?x)))\n(define (problem q) (:domain d) (:init) (:goal (p k)))".to_string(),
            "constant",
            "k",
            1,
            34,
        ),
        (
            "(define (domain d) (:types t t) (:predicates (p)))\n(define (problem q) (:domain d) (:init) (:goal (p)))".to_string(),
            "type",
            "t",
            1,
            30,
        ),
        (
            "(define (domain d) (:predicates (p) (p)))\n(define (problem q) (:domain d) (:init) (:goal (p)))".to_string(),
            "predicate",
            "p",
            1,
            37,
        ),
        (
            "(define (domain d) (:predicates (p)) (:action a :effect (p)) (:action a :effect (p)))\n(define (problem q) (:domain d) (:init) (:goal (p)))".to_string(),
            "action",
            "a",
            1,
            62,
        ),
        (
            "(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x ?x) :effect (p ?x)))\n(define (problem q) (:domain d) (:objects o) (:init) (:goal (p o)))".to_string(),
            "parameter",
            "?x",
            1,
            68,
        ),
    ];
    for (text, what, name, line, column) in cases {
        match load_str(&text) {
            Err(Error::Duplicate {
                file,
                line: l,
                column: c,
                what: w,
                name: n,
            }) => {
                assert_eq!(file, "bad.pddl");
                assert_eq!((w, n.as_str()), (what, name));
                assert_eq!((l, c), (line, column), "{what}");
            }
            other => panic!("{what}: {other:?}"),
        }
    }
}

#[test]
fn numbers_that_are_not_finite_are_refused() {
    for bad in ["inf", "nan", "1e400", "1/0", "1e300/1e-300", "infinity"] {
        let texts = [
            format!(
                "(define (domain d) (:predicates (p)) (:action a :effect (probabilistic {bad} (p))))"
            ),
            format!(
                "(define (domain d) (:predicates (p)) (:action a :effect (increase (reward) {bad})))"
            ),
            format!("(define (problem q) (:domain d) (:init (= (reward) {bad})) (:goal (p)))"),
            format!("(define (problem q) (:domain d) (:init) (:goal (p)) (:goal-reward {bad}))"),
        ];
        for text in texts {
            let column = text.find(bad).unwrap() as u32 + 1;
            match ppddl::parse_str(&text, "num.pddl") {
                Err(Error::BadNumber {
                    file,
                    line: 1,
                    column: c,
                    text: t,
                }) => {
                    assert_eq!(file, "num.pddl");
                    assert_eq!((c, t.as_str()), (column, bad));
                }
                other => panic!("{text}: {other:?}"),
            }
        }
    }
    // Large finite numbers are numbers.
    let text =
        "(define (domain d) (:predicates (p)) (:action a :effect (increase (reward) 1e308)))";
    assert!(ppddl::parse_str(text, "num.pddl").is_ok());
}

#[test]
fn arity_errors_say_what_was_declared_and_given() {
    let text = robot_problem("(open r1 r2)", "(open r1)");
    let err = load_str(&text).unwrap_err();
    assert!(matches!(
        err,
        Error::Arity { line: 8, column: 10, ref predicate, expected: 1, found: 2, .. } if predicate == "open"
    ));
    assert_eq!(
        err.to_string(),
        "bad.pddl:8:10: predicate `open` has 1 parameters, but 2 arguments are given"
    );
}

/// Writes `files` to a fresh directory and returns their paths.
fn write_files(name: &str, files: &[(&str, &str)]) -> Vec<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("ppddl-robust-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    files
        .iter()
        .map(|(n, text)| {
            let p = dir.join(n);
            std::fs::write(&p, text).unwrap();
            p
        })
        .collect()
}

#[test]
fn errors_name_the_file_at_fault() {
    let problem = "(define (problem p1) (:domain robo)\n  (:objects r1 r2 - room b1 - box)\n  (:init (at b1 r1))\n  (:goal (at r2 b1)))";
    let paths = write_files("files", &[("domain.pddl", ROBOT), ("p1.pddl", problem)]);
    let (dom, prob) = (&paths[0], &paths[1]);
    // A type error in the problem names the problem file.
    match ppddl::load(dom, Some(prob)) {
        Err(Error::Type(t)) => assert_eq!(
            (t.file, t.line, t.column),
            (prob.display().to_string(), 4, 10)
        ),
        other => panic!("{other:?}"),
    }
    // The problem alone finds `domain.pddl` beside it; the error is the same.
    assert!(matches!(
        ppddl::load(prob, None),
        Err(Error::Type(ref t)) if t.file == prob.display().to_string()
    ));
    // A type error in the domain names the domain file.
    let bad_domain = ROBOT.replace("(at ?b ?from) (open", "(at ?from ?b) (open");
    let ok_problem = problem.replace("(at r2 b1)", "(at b1 r2)");
    let paths = write_files(
        "domain",
        &[("domain.pddl", &bad_domain), ("p1.pddl", &ok_problem)],
    );
    match ppddl::load(&paths[0], Some(&paths[1])) {
        Err(Error::Type(t)) => assert_eq!(
            (t.file, t.line, t.column),
            (paths[0].display().to_string(), 5, 24)
        ),
        other => panic!("{other:?}"),
    }
    // A problem naming another domain is the problem's fault.
    let other = ok_problem.replace("(:domain robo)", "(:domain rob)");
    let paths = write_files("wrong", &[("domain.pddl", ROBOT), ("p1.pddl", &other)]);
    match ppddl::load(&paths[0], Some(&paths[1])) {
        Err(Error::WrongDomain {
            file,
            line,
            column,
            problem,
            wanted,
            given,
        }) => {
            assert_eq!(
                (file, line, column),
                (paths[1].display().to_string(), 1, 31)
            );
            assert_eq!((problem.as_str(), wanted.as_str()), ("p1", "rob"));
            assert!(given.contains("`robo`"), "{given}");
        }
        other => panic!("{other:?}"),
    }
    // Syntax errors name the file too, not a domain or problem name.
    let paths = write_files(
        "syntax",
        &[("domain.pddl", ROBOT), ("p1.pddl", "(define (problem p1)")],
    );
    assert!(matches!(
        ppddl::load(&paths[0], Some(&paths[1])),
        Err(Error::Syntax { ref file, line: 1, column: 1, .. }) if *file == paths[1].display().to_string()
    ));
    let _ = std::fs::remove_dir_all(paths[0].parent().unwrap());
}

#[test]
fn undeclared_names_in_the_problem_name_the_problem_file() {
    let cases = [
        (
            robot_problem("(at b9 r1)", "(open r1)"),
            "object",
            "b9",
            8,
            10,
        ),
        (
            robot_problem("(shut r1)", "(open r1)"),
            "predicate",
            "shut",
            8,
            10,
        ),
        (
            robot_problem("(open ?r)", "(open r1)"),
            "variable",
            "?r",
            8,
            10,
        ),
        (
            robot_problem("", "(exists (?r - room) (open ?q))"),
            "variable",
            "?q",
            9,
            30,
        ),
        (
            robot_problem("", "(exists (?r - hall) (open ?r))"),
            "type",
            "hall",
            9,
            19,
        ),
    ];
    for (text, what, name, line, column) in cases {
        match load_str(&text) {
            Err(Error::Unknown {
                file,
                line: l,
                column: c,
                what: w,
                name: n,
            }) => {
                assert_eq!(file, "bad.pddl");
                assert_eq!((w, n.as_str()), (what, name));
                assert_eq!((l, c), (line, column), "{name}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any mix of nested goal constructs is read when it is at most `MAX_DEPTH` deep and refused
    /// with `TooDeep` when deeper.
    #[test]
    fn depth_decides_acceptance(layers in prop::collection::vec(0usize..4, 1..1400)) {
        let opens = ["(and ", "(or ", "(not ", "(imply (and) "];
        let mut goal = String::new();
        for &l in &layers {
            goal.push_str(opens[l]);
        }
        goal.push_str("(p)");
        goal.push_str(&")".repeat(layers.len()));
        let text = format!("{DOMAIN} (define (problem q) (:domain d) (:init) (:goal {goal}))");
        // `(define` and `(:goal` are two levels.
        let deep = layers.len() + 3 > MAX_DEPTH;
        match load_str(&text) {
            Ok(_) => prop_assert!(!deep),
            Err(Error::TooDeep { column, .. }) => {
                prop_assert!(deep);
                prop_assert_eq!(column, too_deep_column(&text));
            }
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}

#[test]
fn actions_may_name_the_problems_objects_with_their_types() {
    let domain = "(define (domain d) (:types loc) (:predicates (at ?l - loc) (done))
      (:action finish :precondition (at b) :effect (done)))";
    let ok = format!(
        "{domain} (define (problem q) (:domain d) (:objects a b - loc) (:init (at a)) (:goal (done)))"
    );
    assert!(load_str(&ok).is_ok());
    let untyped = format!(
        "{domain} (define (problem q) (:domain d) (:objects a - loc b) (:init (at a)) (:goal (done)))"
    );
    assert!(matches!(
        load_str(&untyped),
        Err(Error::Type(t)) if t.line == 2 && t.argument == "b" && t.found == "object"
    ));
}
