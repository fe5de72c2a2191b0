//! Times the whole precondition learner on 5,000 × 9 input with two informative variables,
//! with `SvmLearnerParams::default()` and `SvmLearnerParams::fast()`:
//!
//! ```text
//! cargo run -p classify --example learner_time
//! ```
#![allow(clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use classify::{SvmLearnerParams, SvmPreconditionLearner};
use pamdp_core::PreconditionModel;

fn main() {
    let (x, y) = common::sparse_problem(5000, 9, 1);
    let (pos, neg) = common::split(&x, &y);
    for (name, params) in [
        ("default", SvmLearnerParams::default()),
        ("fast", SvmLearnerParams::fast()),
    ] {
        let t = std::time::Instant::now();
        let model = SvmPreconditionLearner::new(params)
            .unwrap()
            .fit(pos.view(), neg.view(), 1)
            .unwrap();
        println!(
            "{name}: {:.3} s, variables {:?}",
            t.elapsed().as_secs_f64(),
            model.variables()
        );
    }
}
