//! `parasym learn`: a dataset file and its manifest → a model, PPDDL and a description.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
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
    /// The settings to start from: `auto` (the default: each variable's clustering scale
    /// chosen from the gaps between its values, DBSCAN min 5, ANOVA top 4, partitions of 3 or
    /// more; see docs/guide.md), or the paper's `catapult` (DBSCAN ε 0.32, min 100; stability
    /// selection; partitions of 20 or more) or `coffee` (ε 0.9, min 5; ANOVA top 4;
    /// partitions of 5 or more). The options below override them.
    #[arg(long, value_enum, default_value_t = Preset::Auto)]
    pub preset: Preset,
    /// DBSCAN radius ε of effect, start-state and symbol clustering, in the state variables'
    /// units (paper: 0.32 catapult, 0.9 coffee). Default: the preset's; with `auto`, giving ε
    /// replaces the scale chosen from the data by this one for every variable.
    #[arg(long)]
    pub eps: Option<f64>,
    /// DBSCAN minimum samples (paper: 100 catapult, 5 coffee). Default: the preset's.
    #[arg(long)]
    pub min_samples: Option<usize>,
    /// Partitions with fewer samples are left out. Default: the preset's.
    #[arg(long)]
    pub min_partition_samples: Option<usize>,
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

/// The paper's settings a `parasym learn` run starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// The clustering scale from the data ([`parasym::pipeline::AutoScale`]), the coffee
    /// task's classifier settings.
    Auto,
    /// §IV-A: [`Pipeline::builder`].
    Catapult,
    /// §IV-B: [`parasym::pipeline::PipelineBuilder::coffee`].
    Coffee,
}

/// Builds the pipeline the arguments describe: the preset, with the DBSCAN settings (of the
/// partitioner and of the start states alike), the smallest partition and the smaller
/// classifier search overridden where given.
///
/// # Errors
/// For settings a stage refuses.
pub fn pipeline(args: &LearnArgs) -> anyhow::Result<Pipeline> {
    let (mut part, mut classify_params, min_partition) = match args.preset {
        Preset::Catapult => (
            partition::PartitionParams::catapult(),
            classify::Params::default(),
            20,
        ),
        Preset::Coffee => (
            partition::PartitionParams::coffee(),
            classify::Params::coffee(),
            5,
        ),
        // Rare effects (a goal reached ten times in 20,000 rows) keep partitions of 3.
        Preset::Auto => (
            partition::PartitionParams::coffee(),
            classify::Params::coffee(),
            3,
        ),
    };
    if args.preset == Preset::Auto {
        // The coffee preset's thresholds for a few samples per effect, at a DBSCAN min of 5.
        part.option.effect.min_samples = 5;
        part.min_range_samples = 5;
    }
    let mut dbscan = part.option.effect;
    if let Some(eps) = args.eps {
        dbscan.eps = eps;
    }
    if let Some(min) = args.min_samples {
        dbscan.min_samples = min;
        part.min_range_samples = min.min(100);
    }
    part.option.effect = dbscan;
    part.option.start = dbscan;
    let partitioner = part.check().context("partition settings")?;
    if args.fast {
        classify_params = classify::Params {
            selection: match classify_params.selection {
                classify::Selection::Stability(_) => classify::Params::fast().selection,
                other => other,
            },
            ..classify::Params::fast()
        };
    }
    let precondition =
        classify::SvmPreconditionLearner::new(classify_params).context("classifier settings")?;
    let mut builder = Pipeline::builder()?;
    if args.preset == Preset::Coffee {
        builder = builder.coffee()?;
    }
    if args.preset == Preset::Auto && args.eps.is_none() {
        builder = builder.auto_scale(parasym::pipeline::AutoScale {
            min_samples: args.min_samples.unwrap_or(5),
            ..parasym::pipeline::AutoScale::default()
        })?;
    }
    Ok(builder
        .name(&args.name)
        .partitioner(partitioner)
        .precondition(precondition)
        .min_partition_samples(args.min_partition_samples.unwrap_or(min_partition))
        .merger(parasym::pipeline::SituationMerger::new(dbscan.eps)?)
        .start_clusters(dbscan)
        .seed(args.seed)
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
    let pipe = pipeline(args)?.with_progress(move |stage, p| {
        shown.set_length(p.total as u64);
        shown.set_position(p.done as u64);
        shown.set_message(stage.to_string());
    });
    let learned = pipe.learn(&data);
    bar.finish_and_clear();
    let learned = learned?;
    if !args.json {
        for w in &learned.warnings {
            eprintln!("warning: {w}");
        }
    }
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
                "warnings": learned.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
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
