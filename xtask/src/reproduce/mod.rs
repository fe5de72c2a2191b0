//! `cargo xtask reproduce <experiment> [--seed N] [--quick]`.

pub mod catapult;
pub mod coffee;
mod figures;
pub mod runner;
pub mod treasure;

use anyhow::{Result, bail};

/// Options shared by the experiments.
#[derive(Debug, Clone)]
pub struct Options {
    /// Base seed of collection, learning and execution.
    pub seed: u64,
    /// A smaller dataset and fewer trials, for CI.
    pub quick: bool,
    /// With `--merge ks` or `--ks-floor D`: merge symbols by the paper's KS test, with the
    /// floor D on its statistic (`density::MergeParams::min_statistic`; 0 is the literal test).
    /// `None`, the default: the pipeline's merger, one symbol per situation at the clustering
    /// scale (`parasym::pipeline::SituationMerger`).
    pub ks_floor: Option<f64>,
}

impl Options {
    /// The builder with the symbol merger these options ask for.
    pub fn merger(
        &self,
        builder: parasym::pipeline::PipelineBuilder,
    ) -> parasym::pipeline::PipelineBuilder {
        match self.ks_floor {
            Some(floor) => builder.merger(parasym::pipeline::KsMerger {
                params: density::MergeParams {
                    min_statistic: floor,
                    ..density::MergeParams::default()
                },
            }),
            None => builder,
        }
    }
}

/// The value after option `flag`, at `args[i]`.
fn value<'a>(args: &'a [String], i: usize, flag: &str, what: &str) -> Result<&'a str> {
    match args.get(i) {
        Some(v) => Ok(v),
        None => bail!("{flag} needs {what}"),
    }
}

/// The start states an experiment's runs from `start` begin in, for the prediction from the
/// images: the one state, or 200 draws of `reset` (seeded apart from the runs' own).
pub fn image_starts<E: pamdp_core::Environment>(
    env: &E,
    start: &parasym::pipeline::execute::Start,
    seed: u64,
) -> Result<Vec<pamdp_core::State>> {
    use parasym::pipeline::execute::Start;
    Ok(match start {
        Start::State(s) => vec![env.clone().reset_to(s)?],
        Start::Reset => (0..200)
            .map(|i| {
                env.clone()
                    .reset(&mut pamdp_core::rng::task_rng(seed ^ 0x1_4a6e, i))
            })
            .collect(),
    })
}

/// The open-loop prediction from the images (`Learned::image_open_loop`, default settings) for
/// runs from `starts`.
pub fn image_open_loop(
    learned: &parasym::pipeline::Learned,
    problem: &pamdp_core::Problem,
    plan: &pamdp_core::Plan,
    starts: &[pamdp_core::State],
) -> Option<parasym::pipeline::images::ImagePrediction> {
    learned.image_open_loop(
        problem,
        plan,
        Some(starts),
        &parasym::pipeline::images::ImageParams::default(),
    )
}

/// Writes a text file atomically.
pub fn write(path: &std::path::Path, text: &str) -> Result<()> {
    Ok(pamdp_core::io::write_bytes_atomic(path, text.as_bytes())?)
}

/// A learned model's text files: `model.txt` (`parasym::inspect::describe`) and `domain.pddl`.
pub fn model_files(learned: &parasym::pipeline::Learned) -> Result<[(&'static str, String); 2]> {
    Ok([
        ("model.txt", parasym::inspect::describe(learned)),
        ("domain.pddl", ppddl::write_domain(&learned.model)?),
    ])
}

/// Writes a learned model's files into `out`: `model.msgpack`, `model.txt` and `domain.pddl`.
pub fn write_model(out: &std::path::Path, learned: &parasym::pipeline::Learned) -> Result<()> {
    parasym::model::save(learned, &out.join("model.msgpack"))?;
    for (name, text) in model_files(learned)? {
        write(&out.join(name), &text)?;
    }
    Ok(())
}

/// Writes a JSON value, pretty-printed with a final newline, atomically.
pub fn write_json(path: &std::path::Path, value: &serde_json::Value) -> Result<()> {
    write(path, &(serde_json::to_string_pretty(value)? + "\n"))
}

/// Words for the report's header: ` (quick)` for a quick run, then [`floor_note`].
pub fn quick_note(opts: &Options) -> String {
    if opts.quick { " (quick)" } else { "" }.to_string() + &floor_note(opts)
}

/// Words for the report's header when symbols are merged by the KS test.
pub fn floor_note(opts: &Options) -> String {
    match opts.ks_floor {
        Some(d) if d > 0.0 => {
            format!(", symbols merged by KS tests, statistics up to {d} not counted as differences")
        }
        Some(_) => ", symbols merged by the paper's KS test".to_string(),
        None => String::new(),
    }
}

pub fn run(args: &[String]) -> Result<()> {
    let Some(experiment) = args.first() else {
        bail!(
            "usage: cargo xtask reproduce <catapult|coffee|treasure> [--seed N] [--quick] [--merge ks] [--ks-floor D]"
        );
    };
    let mut opts = Options {
        seed: 1,
        quick: false,
        ks_floor: None,
    };
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--quick" => opts.quick = true,
            "--seed" => {
                i += 1;
                let v = value(args, i, "--seed", "a whole number")?;
                opts.seed = v
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--seed {v}: not a whole number"))?;
            }
            "--merge" => {
                i += 1;
                match value(args, i, "--merge", "`ks` or `situation`")? {
                    "ks" => opts.ks_floor = Some(opts.ks_floor.unwrap_or(0.0)),
                    "situation" => opts.ks_floor = None,
                    v => bail!("--merge {v}: not `ks` or `situation`"),
                }
            }
            "--ks-floor" => {
                i += 1;
                let v = value(args, i, "--ks-floor", "a number in [0, 1]")?;
                opts.ks_floor = Some(
                    v.parse()
                        .ok()
                        .filter(|d| (0.0..=1.0).contains(d))
                        .ok_or_else(|| anyhow::anyhow!("--ks-floor {v}: not a number in [0, 1]"))?,
                );
            }
            other => bail!("unknown option `{other}`"),
        }
        i += 1;
    }
    match experiment.as_str() {
        "catapult" => catapult::run(&opts),
        "coffee" => coffee::run(&opts),
        "treasure" => treasure::run(&opts),
        other => bail!("unknown experiment `{other}` (known: catapult, coffee, treasure)"),
    }
}
