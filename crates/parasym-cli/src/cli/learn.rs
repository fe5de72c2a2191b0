//! `parasym learn`: a dataset file and its manifest → a model, PPDDL and a description.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::output::{OUTPUTS, OutputFolder};
use parasym::pipeline::Cuts;
use parasym::pipeline::{Overrides, Pipeline, Preset};

/// Arguments of `parasym learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// The dataset: `.csv`, or `.msgpack`/`.mpk` (in any case; format in
    /// docs/dataset-format.md).
    pub data: PathBuf,
    /// The manifest naming the state variables and skills (JSON).
    #[arg(long)]
    pub manifest: PathBuf,
    /// Folder for `model.msgpack`, `domain.pddl` and `model.txt` (and the marker
    /// `.parasym-model`). It is replaced whole, and only once learning succeeded: the files are
    /// written into a fresh folder beside it, which is swapped in under the lock file
    /// `.NAME.lock` beside it. Only a folder `learn` wrote (with the marker), an empty folder or
    /// a new path is accepted: a folder holding anything else at any depth, a read-only one and
    /// one holding the dataset or manifest are refused before learning.
    #[arg(long, default_value = "parasym-model")]
    pub out: PathBuf,
    /// The settings to start from: `auto` (the default: each variable's clustering scale
    /// chosen from the gaps between its values, DBSCAN min 5, the wrapper's variables, partitions of 3 or
    /// more; see docs/guide.md), or the paper's `catapult` (DBSCAN ε 0.32, min 100; stability
    /// selection; partitions of 20 or more) or `coffee` (ε 0.9, min 5; ANOVA top 4;
    /// partitions of 5 or more). The options below override them.
    #[arg(long, value_parser = preset_parser(), default_value_t = Preset::Auto)]
    pub preset: Preset,
    /// DBSCAN radius ε of effect, start-state and symbol clustering, in the state variables'
    /// units (paper: 0.32 catapult, 0.9 coffee). Default: the preset's; with `auto`, giving ε
    /// replaces the scale chosen from the data by this one for every variable.
    #[arg(long)]
    pub eps: Option<f64>,
    /// DBSCAN minimum samples (paper: 100 catapult, 5 coffee). Default: the preset's; the
    /// catapult preset's is 100 per 10,000 transitions (more on more data).
    #[arg(long)]
    pub min_samples: Option<usize>,
    /// Partitions with fewer samples are left out. Default: the preset's; the catapult
    /// preset's is 20 per 10,000 transitions (more on more data).
    #[arg(long)]
    pub min_partition_samples: Option<usize>,
    /// Fewer stability-selection resamples and a smaller SVM grid.
    #[arg(long)]
    pub fast: bool,
    /// Which θ cuts refine the partitions (docs/intersect.md): `both` (the default), `pairs`
    /// (where another partition's precondition accepts the image for some θ and not others),
    /// `outcomes` (where one of the partition's own outcomes is likely) or `none`.
    #[arg(long, value_parser = cuts_parser(), default_value_t = Cuts::Both)]
    pub cuts: Cuts,
    /// Lemma 1's ε (docs/guide.md, "Noise, ε and the bound"): every θ curve is sampled finely
    /// enough that its grid maximum lies within ε of the curve's, so each plan step's Theorem 3
    /// bound is at most ε. In (0, 1]. Default 0.01.
    #[arg(long)]
    pub theta_eps: Option<f64>,
    /// How Θ is cut into ranges before option partitioning (docs/guide.md, "Choosing
    /// settings"): `effect-clusters` (the default: where the dominant effect cluster changes
    /// along θ) or `regression` (at the ranges regression clustering of the changed variables
    /// on θ finds, for effects that vary smoothly with θ).
    #[arg(long, value_enum)]
    pub partition_cut: Option<PartitionCut>,
    /// The domain's name in PPDDL.
    #[arg(long, default_value = "learned")]
    pub name: String,
    /// Base seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Keep the rows whose readings are outliers (more than 20 robust spreads, 1.4826 × MAD,
    /// from their variable's median with no other reading near; see docs/dataset-format.md).
    /// By default they are left out of learning, each named in a warning.
    #[arg(long)]
    pub keep_outliers: bool,
    /// Print a JSON summary instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Builds the pipeline the arguments describe: the preset with the overrides given
/// ([`Preset::builder`]), the domain's name and the seed.
///
/// # Errors
/// For settings a stage refuses.
pub fn pipeline(args: &LearnArgs) -> anyhow::Result<Pipeline> {
    pipeline_with(args, &overrides(args))
}

/// The overrides the options give.
fn overrides(args: &LearnArgs) -> Overrides {
    Overrides {
        eps: args.eps,
        min_samples: args.min_samples,
        min_partition_samples: args.min_partition_samples,
        fast: args.fast,
        cuts: args.cuts,
        theta_epsilon: args.theta_eps,
        partition_cut: args.partition_cut.map(PartitionCut::method),
    }
}

/// The pipeline of `args` with `overrides` in place of the options' own.
fn pipeline_with(args: &LearnArgs, overrides: &Overrides) -> anyhow::Result<Pipeline> {
    Ok(args
        .preset
        .builder(overrides)?
        .name(&args.name)
        .seed(args.seed)
        .build()?)
}

/// `--partition-cut` of `parasym learn`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PartitionCut {
    /// Where the dominant effect cluster changes along θ.
    EffectClusters,
    /// At the ranges regression clustering finds.
    Regression,
}

impl PartitionCut {
    fn method(self) -> parasym::pipeline::CutMethod {
        match self {
            Self::EffectClusters => parasym::pipeline::CutMethod::EffectClusters,
            Self::Regression => parasym::pipeline::CutMethod::Regression,
        }
    }
}

/// Reads `--cuts`.
fn cuts_parser() -> impl clap::builder::TypedValueParser<Value = Cuts> {
    use clap::builder::{PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(Cuts::ALL.map(Cuts::name)).try_map(|s| s.parse::<Cuts>())
}

/// Reads `--preset`, listing the presets (with their settings) in the help.
pub(crate) fn preset_parser() -> impl clap::builder::TypedValueParser<Value = Preset> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(Preset::ALL.map(|p| PossibleValue::new(p.name()).help(p.summary())))
        .try_map(|s| s.parse::<Preset>())
}

/// Runs `parasym learn`.
///
/// Every option, the output folder and the input files are checked before learning. The
/// outputs are written into a fresh folder beside `--out`, which then replaces `--out` whole
/// (see [`OutputFolder`]), so a failed run leaves the previous model as it was and concurrent
/// runs into one folder each leave a whole, consistent set.
///
/// # Errors
/// When an option is refused, `--out` is a file or holds files `learn` did not write, a file
/// cannot be read, or a stage fails.
pub fn run(args: &LearnArgs) -> anyhow::Result<()> {
    // Everything that can be refused is refused before learning.
    let pipe = pipeline(args)?;
    check_domain_name(&args.name)?;
    let out = OutputFolder::check(&args.out, &[&args.data, &args.manifest])?;
    for said in &out.recovered {
        eprintln!("warning: {said}");
    }
    let manifest = pamdp_core::io::Manifest::read(&args.manifest)?;
    let (space, skills) = manifest
        .spaces()
        .with_context(|| format!("manifest {}", args.manifest.display()))?;
    let data = pamdp_core::io::read_dataset(&args.data, &space, &skills)?;
    let (data, data_warnings) = checked_data(args, data)?;
    // The preset's floors for this much data ([`Preset::for_data`]).
    let given = overrides(args);
    let floors = args.preset.for_data(&given, data.len());
    let pipe = if floors == given {
        pipe
    } else {
        if !args.json {
            eprintln!(
                "note: --preset {}: DBSCAN min {} and partitions of {} or more for {} transitions \
                 ({} and {} per {}; give --min-samples or --min-partition-samples to set them)",
                args.preset,
                floors.min_samples.unwrap_or(0),
                floors.min_partition_samples.unwrap_or(0),
                data.len(),
                args.preset.min_samples(),
                args.preset.min_partition_samples(),
                args.preset.floors_reference().unwrap_or(0),
            );
        }
        pipeline_with(args, &floors)?
    };
    if !args.json {
        for w in &data_warnings {
            eprintln!("warning: {w}");
        }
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
    let pipe = pipe.with_progress(move |stage, p| {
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
    // All outputs are made in memory before any file is written.
    let domain = ppddl::write_domain(&learned.model)?;
    let description = parasym::inspect::describe(&learned);
    out.replace_with(|dir| {
        parasym::model::save(&learned, &dir.join(OUTPUTS[0]))?;
        super::write_text(&dir.join(OUTPUTS[1]), &domain)?;
        super::write_text(&dir.join(OUTPUTS[2]), &description)
    })?;
    if args.json {
        super::emit(&format!(
            "{}\n",
            serde_json::json!({
                "transitions": data.len(),
                "min_samples": floors.min_samples.unwrap_or_else(|| args.preset.min_samples()),
                "min_partition_samples": pipe.min_partition_samples,
                "partitions": learned.partitions.len(),
                "symbols": learned.model.symbols.len(),
                "operators": learned.model.operators.len(),
                "warnings": data_warnings
                    .iter()
                    .cloned()
                    .chain(learned.warnings.iter().map(ToString::to_string))
                    .collect::<Vec<_>>(),
                "stage_seconds": learned.stage_seconds.0,
                "out": args.out,
            })
        ))?;
    } else {
        super::emit(&format!(
            "learned {} symbols and {} operators from {} transitions ({} partitions) in {:.1} s; wrote {}\n",
            learned.model.symbols.len(),
            learned.model.operators.len(),
            data.len(),
            learned.partitions.len(),
            learned.stage_seconds.total(),
            args.out.display()
        ))?;
    }
    Ok(())
}

/// The dataset as it is learned from, and what was found in it
/// ([`pamdp_core::audit::audit`]), each warning naming the file: rows whose readings are
/// outliers are left out unless `--keep-outliers` is given.
///
/// # Errors
/// When the dataset cannot give a model ([`pamdp_core::audit::cannot_learn`]), before or
/// after the outliers are left out.
fn checked_data(
    args: &LearnArgs,
    data: pamdp_core::Dataset,
) -> anyhow::Result<(pamdp_core::Dataset, Vec<String>)> {
    use pamdp_core::audit;
    let file = args.data.display();
    if let Some(why) = audit::cannot_learn(&data) {
        anyhow::bail!("{file}: the dataset cannot give a model: {why}");
    }
    let found = audit::audit(&data, &audit::AuditParams::default());
    let mut said: Vec<String> = found
        .warnings
        .iter()
        .map(|w| {
            let w = w.to_string();
            if args.keep_outliers {
                format!(
                    "{file}: {}",
                    w.replace("the row is left out of learning", "kept (--keep-outliers)")
                        .replace("are left out of learning", "are kept (--keep-outliers)")
                )
            } else {
                format!("{file}: {w}")
            }
        })
        .collect();
    if found.outlier_rows.is_empty() || args.keep_outliers {
        return Ok((data, said));
    }
    let kept = audit::without_rows(&data, &found.outlier_rows);
    for (k, skill) in data.skills().iter().enumerate() {
        let id = pamdp_core::SkillId(k as u32);
        let had = data.skill_ids().iter().filter(|&&s| s == id).count();
        let has = kept.skill_ids().iter().filter(|&&s| s == id).count();
        if had > 0 && has == 0 {
            said.push(format!(
                "{file}: skill `{}` has no row left once the outliers are left out",
                skill.name
            ));
        }
    }
    if let Some(why) = audit::cannot_learn(&kept) {
        anyhow::bail!(
            "{file}: the dataset cannot give a model once its {} row(s) with outliers are left \
             out: {why} (--keep-outliers keeps them)",
            found.outlier_rows.len()
        );
    }
    Ok((kept, said))
}

/// Refuses a `--name` that is no PPDDL name, with the PPDDL writer's own check.
fn check_domain_name(name: &str) -> anyhow::Result<()> {
    let empty = pamdp_core::SymbolicModel {
        name: name.into(),
        skills: Vec::new(),
        symbols: Vec::new(),
        operators: Vec::new(),
    };
    ppddl::write_domain(&empty)
        .map(|_| ())
        .with_context(|| format!("--name `{}`", pamdp_core::io::clip(name)))
}
