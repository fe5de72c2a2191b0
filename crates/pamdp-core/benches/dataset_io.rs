//! Read speed of dataset files: CSV and MessagePack on a generated 1,000,000-row dataset with 20
//! state variables and a 1-D θ. Run with `cargo bench -p pamdp-core --bench dataset_io` (or
//! `cargo xtask bench dataset`); criterion prints rows per second as "elem/s".
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pamdp_core::io::{read_csv, read_msgpack, write_csv, write_msgpack};
use pamdp_core::{DatasetBuilder, ParameterSpace, Skill, SkillId, StateSpace, Transition, rng};
use rand::RngExt;

const ROWS: usize = 1_000_000;
const VARS: usize = 20;

fn dataset() -> pamdp_core::Dataset {
    let space = StateSpace::new((0..VARS).map(|i| format!("v{i}"))).unwrap();
    let skills = vec![
        Skill::new("move", ParameterSpace::new([("theta", 0.0, 1.57)]).unwrap()).unwrap(),
        Skill::new("wait", ParameterSpace::none()).unwrap(),
    ];
    let mut r = rng::rng(1);
    let mut b = DatasetBuilder::new(space, skills, ROWS);
    for i in 0..ROWS {
        let skill = SkillId(u32::from(i % 4 == 0));
        let before: Vec<f64> = (0..VARS).map(|_| r.random_range(-5.0..5.0)).collect();
        let after: Vec<f64> = before
            .iter()
            .map(|v| v + r.random_range(-0.1..0.1))
            .collect();
        b.push(&Transition {
            episode: (i / 10) as u64,
            step: (i % 10) as u32,
            skill,
            theta: if skill.0 == 0 {
                vec![r.random_range(0.0..1.57)]
            } else {
                vec![]
            },
            before,
            after,
            reward: -1.0,
            executed: true,
        })
        .unwrap();
    }
    b.finish()
}

fn bench(c: &mut Criterion) {
    let data = dataset();
    let dir = std::env::temp_dir().join(format!("parasym-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv_path, mp_path) = (dir.join("bench.csv"), dir.join("bench.msgpack"));
    write_csv(&data, &csv_path).unwrap();
    write_msgpack(&data, &mp_path).unwrap();
    let (space, skills) = (data.state_space().clone(), data.skills().to_vec());

    // Files are read from the page cache: this measures parsing and checking, not the disk.
    let mut g = c.benchmark_group("dataset_read_1M_rows_20_vars");
    g.sample_size(10)
        .throughput(Throughput::Elements(ROWS as u64));
    g.bench_function("csv", |b| {
        b.iter(|| read_csv(&csv_path, &space, &skills).unwrap())
    });
    g.bench_function("msgpack", |b| b.iter(|| read_msgpack(&mp_path).unwrap()));
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
