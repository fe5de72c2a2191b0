//! Many objects, few of them touched: a PPDDL problem with 200,000 objects (3.8 MB of text)
//! whose 200,000 `touch` actions pass the grounder's relaxed reachability (it assumes the two
//! exclusive flags `a` and `b` can hold together) but never apply, parsed, grounded and solved
//! by LRTDP. Memory must grow with the problem's size, not with objects × atoms: before the
//! planner kept its precondition and effect masks sparse, 20,000 objects took 212 MB and
//! 200,000 would take about 20 GB. At the end the bench prints the process's peak resident
//! memory (`VmHWM`) and fails above 1 GiB.

#![allow(clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use planner::{PlannerParams, solve};

const OBJECTS: usize = 200_000;

/// The domain and problem as one PPDDL text.
fn many_objects(n: usize) -> String {
    use std::fmt::Write as _;
    let mut t = String::from(
        "(define (domain many)
  (:requirements :strips :typing :negative-preconditions :probabilistic-effects)
  (:types thing)
  (:predicates (p ?x - thing) (a) (b) (done))
  (:action seta :parameters () :precondition (not (b)) :effect (a))
  (:action setb :parameters () :precondition (not (a)) :effect (b))
  (:action touch :parameters (?x - thing) :precondition (and (a) (b) (p ?x))
    :effect (not (p ?x)))
  (:action finish :parameters () :precondition (a) :effect (probabilistic 0.8 (done))))
(define (problem many-1) (:domain many)
  (:objects",
    );
    for i in 0..n {
        let _ = write!(t, " o{i}");
    }
    t.push_str(" - thing)\n  (:init");
    for i in 0..n {
        let _ = write!(t, " (p o{i})");
    }
    t.push_str(")\n  (:goal (done)))\n");
    t
}

fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

fn bench(c: &mut Criterion) {
    let text = many_objects(OBJECTS);
    let mut group = c.benchmark_group("objects-200000");
    group.sample_size(10);
    group.bench_function("parse-ground-lrtdp", |b| {
        b.iter(|| {
            let defs = ppddl::parse_str(&text, "many.pddl").expect("parses");
            let (d, p) = ppddl::select(defs, None).expect("selects");
            let task = ppddl::ground(&d, &p).expect("grounds");
            drop((d, p));
            let mut sol = solve(&task, &PlannerParams::default()).expect("solves");
            let eval = sol.evaluate();
            assert!((eval.goal_probability - 1.0).abs() < 1e-6);
            task.atoms.len()
        });
    });
    group.finish();
    if let Some(mib) = peak_mib() {
        println!("objects-200000: peak resident memory {mib:.1} MiB (VmHWM)");
        assert!(
            mib <= 1024.0,
            "peak resident memory {mib:.1} MiB is over 1 GiB"
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
