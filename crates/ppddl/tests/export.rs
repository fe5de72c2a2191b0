//! The symbolic-model writer: readable, stable output that our parser (and mdpsim) reads back
//! to the model's own transitions; printed probabilities never sum past 1.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::task::get;
use pamdp_core::{
    Literal, Operator, Outcome, Probability, Problem, SkillId, Symbol, SymbolId, SymbolKind,
    SymbolicModel, ThetaRange,
};
use proptest::prelude::*;

fn symbol(i: u32, name: &str) -> Symbol {
    Symbol {
        id: SymbolId(i),
        name: name.into(),
        kind: SymbolKind::Distributional,
        variables: vec![0],
        description: format!("symbol {name}"),
    }
}

fn model() -> SymbolicModel {
    let third = Probability::new(1.0 / 3.0).unwrap();
    SymbolicModel {
        name: "catapult".into(),
        skills: vec!["throw".into()],
        symbols: vec![symbol(0, "ready"), symbol(1, "hit")],
        operators: vec![Operator {
            name: "throw-0".into(),
            skill: SkillId(0),
            theta_range: ThetaRange::interval(0.25, 0.5).unwrap(),
            precondition: vec![Literal::pos(SymbolId(0)), Literal::neg(SymbolId(1))],
            outcomes: vec![
                Outcome {
                    probability: third,
                    add: vec![SymbolId(1)],
                    delete: vec![SymbolId(0)],
                    reward: -1.0,
                },
                Outcome {
                    probability: third,
                    add: vec![],
                    delete: vec![SymbolId(0)],
                    reward: 0.0,
                },
                Outcome {
                    probability: third,
                    add: vec![],
                    delete: vec![],
                    reward: 0.0,
                },
            ],
            partitions: vec![0],
            tries: 0,
        }],
    }
}

#[test]
fn the_written_model_reads_back_to_its_transitions() {
    let m = model();
    let problem = Problem {
        name: "hit-it".into(),
        start: vec![SymbolId(0)],
        goal: vec![Literal::pos(SymbolId(1))],
    };
    let dom = ppddl::write_domain(&m).unwrap();
    assert!(dom.contains("; skill throw, theta in [0.25, 0.5]"), "{dom}");
    assert!(
        dom.contains("0.333334 (and (hit) (not (ready)) (decrease (reward) 1.0))"),
        "{dom}"
    );
    let prob = ppddl::write_problem(&m, &problem).unwrap();
    let text = format!("{dom}\n{prob}");
    let (d, p) = ppddl::select(ppddl::parse_str(&text, "catapult.pddl").unwrap(), None).unwrap();
    let task = ppddl::ground(&d, &p).unwrap();
    assert_eq!(task.atoms, ["(ready)", "(hit)"]);
    let s0 = task.initial_state();
    let succ = task.successors(&task.actions[0], &s0);
    let p_hit: f64 = succ
        .iter()
        .filter(|s| get(&s.state, 1))
        .map(|s| s.probability)
        .sum();
    assert!((p_hit - 0.333334).abs() < 1e-12);
    let total: f64 = succ.iter().map(|s| s.probability).sum();
    assert!((total - 1.0).abs() < 1e-12);
    // Stable: writing twice gives the same text.
    assert_eq!(ppddl::write_domain(&m).unwrap(), dom);
}

#[test]
fn names_that_are_not_ppddl_are_refused() {
    let mut m = model();
    m.symbols[1].name = "hit target".into();
    assert!(matches!(
        ppddl::write_domain(&m),
        Err(ppddl::Error::Model { .. })
    ));
    let mut m = model();
    m.operators[0].outcomes[0].add = vec![SymbolId(9)];
    assert!(matches!(
        ppddl::write_domain(&m),
        Err(ppddl::Error::Model { .. })
    ));
    let mut m = model();
    m.operators[0].skill = SkillId(3);
    assert!(matches!(
        ppddl::write_domain(&m),
        Err(ppddl::Error::Model { .. })
    ));
}

fn units(s: &str) -> u64 {
    let (a, b) = s.split_once('.').unwrap();
    a.parse::<u64>().unwrap() * 1_000_000 + b.parse::<u64>().unwrap()
}

proptest! {
    #[test]
    fn printed_probabilities_never_sum_past_one(raw in prop::collection::vec(0.0f64..1.0, 1..12)) {
        // Normalize to a distribution (as learned outcome frequencies are), sometimes short of 1.
        let sum: f64 = raw.iter().sum();
        let ps: Vec<f64> = raw.iter().map(|p| if sum > 0.0 { p / sum } else { 0.0 }).collect();
        let printed = ppddl::format_probabilities(&ps);
        let total: u64 = printed.iter().map(|s| units(s)).sum();
        prop_assert!(total <= 1_000_000);
        for (p, s) in ps.iter().zip(&printed) {
            prop_assert!((units(s) as f64 / 1e6 - p).abs() <= 1e-6 * ps.len() as f64 + 1e-9);
        }
        // Sums of exactly 1 print as exactly 1.
        if sum > 0.0 { prop_assert_eq!(total, 1_000_000); }
    }

    #[test]
    fn printed_subdistributions_stay_below_their_sum(raw in prop::collection::vec(0.0f64..0.2, 1..5)) {
        let printed = ppddl::format_probabilities(&raw);
        let total: u64 = printed.iter().map(|s| units(s)).sum();
        let sum: f64 = raw.iter().sum();
        prop_assert!(total as f64 / 1e6 <= sum + 5e-7);
    }
}

#[test]
fn rewards_are_written_as_finite_decimals_or_refused() {
    // A huge finite reward is written as a plain decimal that reads back exactly.
    let mut m = model();
    m.operators[0].outcomes[0].reward = 1e308;
    let dom = ppddl::write_domain(&m).unwrap();
    assert!(!dom.contains("inf") && !dom.contains("e308"), "{dom}");
    let defs = ppddl::parse_str(&dom, "learned.pddl").unwrap();
    let ppddl::Definition::Domain(d) = &defs[0] else {
        panic!("a domain expected")
    };
    let ppddl::ast::Eff::Probabilistic(branches) = &d.actions[0].effect else {
        panic!("{:?}", d.actions[0].effect)
    };
    let ppddl::ast::Eff::And(parts) = &branches[0].1 else {
        panic!("{:?}", branches[0].1)
    };
    assert!(
        parts.iter().any(
            |e| matches!(e, ppddl::ast::Eff::Increase(f, v, _) if f == "reward" && *v == 1e308)
        ),
        "{parts:?}"
    );
    // Non-finite rewards are refused at write time.
    for r in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
        m.operators[0].outcomes[0].reward = r;
        assert!(
            matches!(ppddl::write_domain(&m), Err(ppddl::Error::Model { .. })),
            "{r}"
        );
    }
}
