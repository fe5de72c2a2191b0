//! Every bad-input path gives its error variant, with the position of the fault.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use ppddl::Error;

fn ground(text: &str) -> Result<pamdp_core::Task, Error> {
    let (d, p) = ppddl::select(ppddl::parse_str(text, "bad.pddl")?, None)?;
    ppddl::ground(&d, &p)
}

#[test]
fn syntax_errors_name_line_and_column() {
    let cases = [
        (
            "(define (domain d)\n  (:predicates (p))\n  (:action a :effect (p))",
            1,
            1,
        ),
        ("(define (domain d)\n  (:bogus))", 2, 3),
        (
            "(define (domain d) (:predicates (p))\n (:action a :effect (probabilistic 0.7 (p) 0.6 (p))))",
            2,
            21,
        ),
        ("(define (problem p))", 1, 1),
        ("(define (domain d) (:predicates (p ?x -)))", 1, 39),
        ("x", 1, 1),
    ];
    for (text, line, column) in cases {
        match ppddl::parse_str(text, "bad.pddl") {
            Err(Error::Syntax {
                line: l,
                column: c,
                file,
                ..
            }) => {
                assert_eq!((l, c), (line, column), "{text}");
                assert_eq!(file, "bad.pddl");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}

#[test]
fn unknown_names_are_reported() {
    let dom = "(define (domain d) (:types t) (:predicates (p ?x - t))
               (:action a :parameters (?x - t) :effect (p ?x)))";
    let cases = [
        ("(:objects o - t) (:init (q o)) (:goal (p o))", "predicate"),
        ("(:objects o - u) (:init) (:goal (p o))", "type"),
        ("(:objects o - t) (:init (p z)) (:goal (p o))", "object"),
        ("(:objects o - t) (:init) (:goal (p ?y))", "variable"),
    ];
    for (body, what) in cases {
        let text = format!("{dom} (define (problem p) (:domain d) {body})");
        match ground(&text) {
            Err(Error::Unknown { what: w, .. }) => assert_eq!(w, what, "{body}"),
            other => panic!("{body}: {other:?}"),
        }
    }
}

#[test]
fn unsupported_constructs_are_refused() {
    let text = "(define (domain d) (:predicates (p))
                (:action a :effect (and (p) (increase (fuel) 1))))
                (define (problem q) (:domain d) (:init) (:goal (p)))";
    assert!(matches!(
        ground(text),
        Err(Error::Unsupported { line: 2, .. })
    ));
    let text = "(define (domain d) (:predicates (p)) (:action a :effect (assign (reward) 1)))";
    assert!(matches!(
        ppddl::parse_str(text, "x"),
        Err(Error::Unsupported { .. })
    ));
}

#[test]
fn missing_domain_problem_and_file() {
    let text = "(define (problem q) (:domain d) (:init) (:goal (p)))";
    assert!(matches!(
        ground(text),
        Err(Error::WrongDomain {
            line: 1,
            column: 30,
            ..
        })
    ));
    let text = "(define (domain d) (:predicates (p)))";
    assert!(matches!(ground(text), Err(Error::Missing(_))));
    let missing = std::path::Path::new("no/such/file.pddl");
    assert!(matches!(ppddl::load(missing, None), Err(Error::Io { .. })));
}

#[test]
fn too_many_bindings_are_refused() {
    let objects: Vec<String> = (0..90).map(|i| format!("o{i}")).collect();
    let text = format!(
        "(define (domain d) (:predicates (p ?a ?b ?c ?d))
           (:action a :parameters (?a ?b ?c ?d) :effect (p ?a ?b ?c ?d)))
         (define (problem q) (:domain d) (:objects {}) (:init) (:goal (p o1 o1 o1 o1)))",
        objects.join(" ")
    );
    assert!(matches!(ground(&text), Err(Error::TooLarge { .. })));
}
