//! Planning on learned catapult models: all three walls down (`|wallN.phi| > 1.2`) from the
//! data's start states, the whole plan ([`Pipeline::plan_goal`]: the goal's symbols, the
//! model's and the cautious model's solves side by side, the candidates' open-loop reading)
//! and each of the two solves alone, with their states and sweeps printed first.
//!
//! The models are files written by `parasym learn` (`model.msgpack`), named in
//! `PARASYM_PLAN_MODELS` (separated by commas); without it the bench says so and stops. Run with
//! `PARASYM_PLAN_MODELS=a.msgpack,b.msgpack cargo bench -p parasym --bench plan_model` (or
//! `cargo xtask bench plan`).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use parasym::pipeline::{Pipeline, Predicate};
use planner::{Algorithm, PlanObjective, PlannerParams, cautious_model, model_task, solve};

fn bench(c: &mut Criterion) {
    let Ok(models) = std::env::var("PARASYM_PLAN_MODELS") else {
        println!("plan_model: set PARASYM_PLAN_MODELS to model files (comma-separated); skipping");
        return;
    };
    let goal: Vec<Predicate> = (1..=3)
        .map(|i| Predicate::parse(&format!("|wall{i}.phi| > 1.2")).unwrap())
        .collect();
    let params = PlannerParams {
        objective: PlanObjective::MaxProb,
        algorithm: Algorithm::ValueIteration,
        ..PlannerParams::default()
    };
    for path in models.split(',').filter(|p| !p.is_empty()) {
        let learned = parasym::model::load(Path::new(path)).unwrap();
        let pipe = Pipeline::builder()
            .unwrap()
            .name(learned.model.name.clone())
            .build()
            .unwrap();
        let planned = pipe.plan_goal(&learned, &goal, None).unwrap();
        let model = &planned.model(&learned).model;
        // The file's stem, or its folder's name for a `model.msgpack`.
        let file = Path::new(path);
        let name = match file.file_stem().and_then(|s| s.to_str()) {
            Some("model") | None => file.parent().and_then(Path::file_name),
            Some(_) => file.file_stem(),
        }
        .map_or_else(|| path.to_string(), |d| d.to_string_lossy().into_owned());
        let cautious = cautious_model(model, 1.0);
        let tasks = [
            ("model", model_task(model, &planned.problem).unwrap()),
            ("cautious", model_task(&cautious, &planned.problem).unwrap()),
        ];
        println!(
            "{path}: {} symbols, {} operators, plan of {} steps",
            model.symbols.len(),
            model.operators.len(),
            planned.plan.steps.len()
        );
        for (which, task) in &tasks {
            let sol = solve(task, &params).unwrap();
            let stats = sol.stats();
            println!(
                "  {which}: goal probability {:.6}, {} states, {} sweeps",
                sol.value_s0(),
                stats.states_stored,
                stats.iterations
            );
        }
        let mut group = c.benchmark_group(format!("plan-{name}"));
        group.sample_size(20);
        group.bench_function("plan_goal", |b| {
            b.iter(|| pipe.plan_goal(&learned, &goal, None).unwrap())
        });
        for (which, task) in &tasks {
            group.bench_function(format!("solve-{which}"), |b| {
                b.iter(|| solve(task, &params).unwrap().value_s0())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
