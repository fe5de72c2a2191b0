//! Solve times on a synthetic task: a robot on a ring of 2000 cells moves forward with
//! probability 0.8 (else stays), may jump 10 cells with probability 0.3 (else it breaks: a dead
//! end), and must reach the cell opposite its start. The IPPC comparison is
//! `cargo xtask bench planner`.

use criterion::{Criterion, criterion_group, criterion_main};
use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
use planner::{Algorithm, Heuristic, PlannerParams, solve};

const CELLS: u32 = 2000;

fn ring() -> Task {
    let broken = CELLS;
    let mut actions = Vec::new();
    for c in 0..CELLS {
        let next = (c + 1) % CELLS;
        let jump = (c + 10) % CELLS;
        actions.push(Action {
            name: format!("(step c{c})"),
            precondition: vec![Lit::pos(c), Lit::neg(broken)],
            effect: Effect::Probabilistic(vec![(
                0.8,
                Effect::And(vec![Effect::Del(c), Effect::Add(next)]),
            )]),
        });
        actions.push(Action {
            name: format!("(jump c{c})"),
            precondition: vec![Lit::pos(c), Lit::neg(broken)],
            effect: Effect::Probabilistic(vec![
                (0.3, Effect::And(vec![Effect::Del(c), Effect::Add(jump)])),
                (0.7, Effect::Add(broken)),
            ]),
        });
    }
    let mut atoms: Vec<String> = (0..CELLS).map(|c| format!("(at c{c})")).collect();
    atoms.push("(broken)".into());
    Task {
        name: "ring".into(),
        domain: "ring".into(),
        atoms,
        actions,
        init: vec![0],
        goal: Condition::Lit(Lit::pos(CELLS / 2)),
        goal_reward: None,
        metric: None,
    }
}

fn bench(c: &mut Criterion) {
    let task = ring();
    let mut group = c.benchmark_group("ring-2000");
    group.sample_size(10);
    for (name, algorithm, heuristic) in [
        ("lrtdp-zero", Algorithm::Lrtdp, Heuristic::Zero),
        ("lrtdp-min-min", Algorithm::Lrtdp, Heuristic::MinMin),
        (
            "value-iteration",
            Algorithm::ValueIteration,
            Heuristic::Zero,
        ),
    ] {
        let params = PlannerParams {
            algorithm,
            heuristic,
            ..PlannerParams::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                solve(&task, &params)
                    .map(|s| s.value_s0())
                    .unwrap_or(f64::NAN)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
