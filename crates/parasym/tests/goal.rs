//! Goals: predicates read from text, and mapped to the symbols whose samples satisfy them.

#![allow(clippy::unwrap_used)]

use ndarray::array;
use pamdp_core::grounding::Factor;
use pamdp_core::{Literal, StateSpace, SymbolId};
use parasym::pipeline::SymbolGrounding;
use parasym::pipeline::goal::{Comparison, GoalError, GoalFraction, Predicate, goal_literals};

#[test]
fn predicates_parse_and_bad_text_is_refused() {
    let p = Predicate::parse(" wall1.phi >= 1.2 ").unwrap();
    assert_eq!(
        (p.variable.as_str(), p.op, p.value),
        ("wall1.phi", Comparison::GreaterEq, 1.2)
    );
    assert_eq!(Predicate::parse("x<-3").unwrap().value, -3.0);
    let p = Predicate::parse("|phi| > 1.2").unwrap();
    assert!(p.abs && p.holds(-1.5) && !p.holds(1.0));
    for (text, why) in [
        ("a.x => 1", "`=>` is not a comparison; use <, <=, > or >="),
        ("a.x =< 1", "`=<` is not a comparison; use <, <=, > or >="),
        ("a.x == 1", "expected `variable < value` (or <=, >, >=)"),
        ("a.x >> 1", "`>>` is not a comparison; use <, <=, > or >="),
        ("a.x <=> 1", "`<=>` is not a comparison; use <, <=, > or >="),
        ("a.x != 1", "expected `variable < value` (or <=, >, >=)"),
        ("a.x !> 1", "`!>` is not a comparison; use <, <=, > or >="),
    ] {
        assert!(
            matches!(Predicate::parse(text), Err(GoalError(m)) if m == format!("`{text}`: {why}")),
            "{text}: {:?}",
            Predicate::parse(text)
        );
    }
    for bad in ["wall1.phi", "> 2", "x > y", "x < inf", "|| > 1", "|x > 1"] {
        assert!(matches!(Predicate::parse(bad), Err(GoalError(_))), "{bad}");
    }
}

#[test]
fn long_goals_are_cut_short_in_messages() {
    let long = format!("{} > 1", "x".repeat(200_000));
    let Err(GoalError(m)) = Predicate::parse(&format!("{long} > 2")) else {
        panic!("a double comparison parsed");
    };
    assert_eq!(m, format!("`{}…`: `1 > 2` is not a number", "x".repeat(40)));
    let p = Predicate::parse(&long).unwrap();
    let space = StateSpace::new((0..30).map(|i| format!("v{i}"))).unwrap();
    let Err(GoalError(m)) = p.holds_in(&space, &[0.0; 30]) else {
        panic!("an unknown variable was found");
    };
    assert_eq!(
        m,
        format!(
            "unknown goal variable `{}…`; the state variables are v0, v1, v2, v3, v4, v5, \
             v6, v7, v8, v9, v10, v11, … (30 in all)",
            "x".repeat(40)
        )
    );
}

#[test]
fn goals_map_to_satisfying_symbols() {
    let space = StateSpace::new(["x", "phi"]).unwrap();
    let factors = vec![Factor {
        variables: vec![0, 1],
    }];
    let g = |rows: ndarray::Array2<f64>| SymbolGrounding {
        factor: 0,
        samples: rows,
        sources: vec![],
    };
    // Symbol 0 stands (φ ≈ 0); symbols 1 and 2 lie (φ ≈ π/2) at two x.
    let symbols = vec![
        g(array![[5.0, 0.0], [5.1, 0.02]]),
        g(array![[6.0, 1.5], [6.2, 1.6]]),
        g(array![[9.0, 1.55], [9.1, 1.57]]),
    ];
    let down = [Predicate::parse("phi > 1.2").unwrap()];
    let lits = goal_literals(&down, &space, &factors, &symbols, GoalFraction::DEFAULT).unwrap();
    assert_eq!(lits, vec![Literal::neg(SymbolId(0))]);
    let near = [
        Predicate::parse("phi > 1.2").unwrap(),
        Predicate::parse("x < 7").unwrap(),
    ];
    assert_eq!(
        goal_literals(&near, &space, &factors, &symbols, GoalFraction::DEFAULT).unwrap(),
        vec![Literal::pos(SymbolId(1))]
    );
    let none = [Predicate::parse("phi < -1").unwrap()];
    assert!(
        matches!(goal_literals(&none, &space, &factors, &symbols, GoalFraction::DEFAULT), Err(GoalError(m)) if m.contains("no learned symbol satisfies"))
    );
    let unknown = [Predicate::parse("height > 1").unwrap()];
    assert!(
        matches!(goal_literals(&unknown, &space, &factors, &symbols, GoalFraction::DEFAULT), Err(GoalError(m)) if m == "unknown goal variable `height`; the state variables are x, phi")
    );
    assert!(
        matches!(unknown[0].holds_in(&space, &[0.0, 0.0]), Err(GoalError(m)) if m == "unknown goal variable `height`; the state variables are x, phi")
    );
}
