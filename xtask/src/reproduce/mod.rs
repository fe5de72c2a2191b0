//! `cargo xtask reproduce <experiment> [--seed N] [--quick]`.

mod catapult;
mod coffee;
mod figures;

use anyhow::{Result, bail};

/// Options shared by the experiments.
#[derive(Debug, Clone)]
pub struct Options {
    /// Base seed of collection, learning and execution.
    pub seed: u64,
    /// A smaller dataset and fewer trials, for CI.
    pub quick: bool,
}

pub fn run(args: &[String]) -> Result<()> {
    let Some(experiment) = args.first() else {
        bail!("usage: cargo xtask reproduce <catapult|coffee> [--seed N] [--quick]");
    };
    let mut opts = Options {
        seed: 1,
        quick: false,
    };
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--quick" => opts.quick = true,
            "--seed" => {
                i += 1;
                let Some(v) = args.get(i) else {
                    bail!("--seed needs a number")
                };
                opts.seed = v
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--seed {v}: not a whole number"))?;
            }
            other => bail!("unknown option `{other}`"),
        }
        i += 1;
    }
    match experiment.as_str() {
        "catapult" => catapult::run(&opts),
        "coffee" => coffee::run(&opts),
        other => bail!("unknown experiment `{other}` (known: catapult, coffee)"),
    }
}
