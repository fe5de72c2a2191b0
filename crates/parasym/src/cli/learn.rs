//! `parasym learn`: a dataset file and its manifest → a model, PPDDL and a description.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use parasym::pipeline::Pipeline;

/// Arguments of `parasym learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// The dataset: `.csv` or `.msgpack` (format in docs/dataset-format.md).
    pub data: PathBuf,
    /// The manifest naming the state variables and skills (JSON).
    #[arg(long)]
    pub manifest: PathBuf,
    /// Folder for `model.msgpack`, `domain.pddl` and `model.txt`.
    #[arg(long, default_value = "parasym-model")]
    pub out: PathBuf,
    /// DBSCAN radius ε of effect and start clustering (paper: 0.32 catapult, 0.9 coffee).
    #[arg(long, default_value_t = 0.32)]
    pub eps: f64,
    /// DBSCAN minimum samples (paper: 100 catapult, 5 coffee).
    #[arg(long, default_value_t = 100)]
    pub min_samples: usize,
    /// Partitions with fewer samples are left out.
    #[arg(long, default_value_t = 20)]
    pub min_partition_samples: usize,
    /// Fewer stability-selection resamples and a smaller SVM grid.
    #[arg(long)]
    pub fast: bool,
    /// The domain's name in PPDDL.
    #[arg(long, default_value = "learned")]
    pub name: String,
    /// Base seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Builds the pipeline the arguments describe.
///
/// # Errors
/// For settings a stage refuses.
pub fn pipeline(
    eps: f64,
    min_samples: usize,
    min_partition_samples: usize,
    fast: bool,
    name: &str,
    seed: u64,
) -> anyhow::Result<Pipeline> {
    let dbscan = partition::DbscanParams { eps, min_samples };
    let option = partition::OptionParams {
        effect: dbscan,
        start: dbscan,
        ..partition::OptionParams::catapult()
    };
    let partitioner = partition::PartitionParams {
        min_range_samples: min_samples.min(100),
        ..partition::PartitionParams::with_option(option)
    }
    .check()
    .context("partition settings")?;
    let classify_params = if fast {
        classify::Params::fast()
    } else {
        classify::Params::default()
    };
    let precondition =
        classify::SvmPreconditionLearner::new(classify_params).context("classifier settings")?;
    Ok(Pipeline::builder()?
        .name(name)
        .partitioner(partitioner)
        .precondition(precondition)
        .min_partition_samples(min_partition_samples)
        .seed(seed)
        .build()?)
}

/// Runs `parasym learn`.
///
/// # Errors
/// When a file cannot be read or a stage fails.
pub fn run(args: &LearnArgs) -> anyhow::Result<()> {
    let manifest = pamdp_core::io::Manifest::read(&args.manifest)?;
    let (space, skills) = manifest
        .spaces()
        .with_context(|| format!("manifest {}", args.manifest.display()))?;
    let data = match args.data.extension().and_then(|e| e.to_str()) {
        Some("msgpack") => pamdp_core::io::read_msgpack(&args.data)?,
        _ => pamdp_core::io::read_csv(&args.data, &space, &skills)?,
    };
    if data.state_space() != &space || data.skills() != skills.as_slice() {
        anyhow::bail!(
            "{}: the dataset's state variables or skills differ from the manifest's",
            args.data.display()
        );
    }
    let bar = ProgressBar::new(5).with_message(format!("learning from {} transitions", data.len()));
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    if args.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let shown = bar.clone();
    let pipe = pipeline(
        args.eps,
        args.min_samples,
        args.min_partition_samples,
        args.fast,
        &args.name,
        args.seed,
    )?
    .with_progress(move |stage, p| {
        shown.set_length(p.total as u64);
        shown.set_position(p.done as u64);
        shown.set_message(stage.to_string());
    });
    let learned = pipe.learn(&data);
    bar.finish_and_clear();
    let learned = learned?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    parasym::model::save(&learned, &args.out.join("model.msgpack"))?;
    super::write_text(
        &args.out.join("domain.pddl"),
        &ppddl::write_domain(&learned.model)?,
    )?;
    super::write_text(
        &args.out.join("model.txt"),
        &parasym::inspect::describe(&learned),
    )?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "transitions": data.len(),
                "partitions": learned.partitions.len(),
                "symbols": learned.model.symbols.len(),
                "operators": learned.model.operators.len(),
                "stage_seconds": learned.stage_seconds.0,
                "out": args.out,
            })
        );
    } else {
        println!(
            "learned {} symbols and {} operators from {} transitions ({} partitions) in {:.1} s; wrote {}",
            learned.model.symbols.len(),
            learned.model.operators.len(),
            data.len(),
            learned.partitions.len(),
            learned.stage_seconds.total(),
            args.out.display()
        );
    }
    Ok(())
}
