//! Shared helpers: building a `SkillData` from matrices.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use ndarray::{Array1, Array2};
use pamdp_core::{SkillData, SkillId};

/// A `SkillData` of skill 0 with every row executed.
pub fn skill_data(theta: Array2<f64>, before: Array2<f64>, after: Array2<f64>) -> SkillData {
    let n = before.nrows();
    SkillData {
        skill: SkillId(0),
        rows: (0..n).collect(),
        episode: (0..n as u64).collect(),
        theta,
        before,
        after,
        reward: Array1::zeros(n),
        executed: vec![true; n],
        noise: Vec::new(),
    }
}

/// Rows of equal width as a matrix.
pub fn matrix(rows: &[Vec<f64>], width: usize) -> Array2<f64> {
    Array2::from_shape_vec((rows.len(), width), rows.concat()).unwrap()
}

/// `job` run on a rayon pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, job: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(job)
}
