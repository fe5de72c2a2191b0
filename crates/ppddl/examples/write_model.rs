//! Prints a small learned symbolic model and problem as PPDDL (to check them with a PPDDL
//! tool such as mdpsim): `cargo run -p ppddl --example write_model > model.pddl`.

use pamdp_core::{
    Literal, Operator, Outcome, Probability, Problem, SkillId, Symbol, SymbolId, SymbolKind,
    SymbolicModel, ThetaRange,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let third = Probability::new(1.0 / 3.0)?;
    let symbol = |i: u32, name: &str| Symbol {
        id: SymbolId(i),
        name: name.into(),
        kind: SymbolKind::Distributional,
        variables: vec![0],
        description: format!("the {name} region"),
    };
    let outcome = |add: Vec<u32>, delete: Vec<u32>, reward: f64| Outcome {
        probability: third,
        add: add.into_iter().map(SymbolId).collect(),
        delete: delete.into_iter().map(SymbolId).collect(),
        reward,
    };
    let model = SymbolicModel {
        name: "catapult".into(),
        skills: vec!["throw".into(), "reload".into()],
        symbols: vec![symbol(0, "loaded"), symbol(1, "hit")],
        operators: vec![
            Operator {
                name: "throw-0".into(),
                skill: SkillId(0),
                theta_range: ThetaRange::new(vec![0.25, -1.0], vec![0.5, 1.0])?,
                precondition: vec![Literal::pos(SymbolId(0)), Literal::neg(SymbolId(1))],
                outcomes: vec![
                    outcome(vec![1], vec![0], -1.0),
                    outcome(vec![], vec![0], -1.0),
                    outcome(vec![], vec![], 0.0),
                ],
                partitions: vec![0],
                tries: 0,
            },
            Operator {
                name: "reload-0".into(),
                skill: SkillId(1),
                theta_range: ThetaRange::empty(),
                precondition: vec![Literal::neg(SymbolId(0))],
                outcomes: vec![Outcome {
                    probability: Probability::ONE,
                    add: vec![SymbolId(0)],
                    delete: vec![],
                    reward: 0.0,
                }],
                partitions: vec![1],
                tries: 0,
            },
        ],
    };
    let problem = Problem {
        name: "hit-it".into(),
        start: vec![SymbolId(0)],
        goal: vec![Literal::pos(SymbolId(1))],
    };
    print!("{}", ppddl::write_domain(&model)?);
    print!("{}", ppddl::write_problem(&model, &problem)?);
    Ok(())
}
