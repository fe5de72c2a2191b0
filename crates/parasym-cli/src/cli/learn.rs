//! `parasym learn`: a dataset file and its manifest → a model, PPDDL and a description.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use parasym::pipeline::intersection::Cuts;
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
    /// Folder for `model.msgpack`, `domain.pddl` and `model.txt`. It is replaced whole, and only
    /// once learning succeeded: the files are written into a fresh folder beside it, which is
    /// swapped in under the lock file `.NAME.lock` beside it. A folder holding any other file
    /// is refused.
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
    /// DBSCAN minimum samples (paper: 100 catapult, 5 coffee). Default: the preset's.
    #[arg(long)]
    pub min_samples: Option<usize>,
    /// Partitions with fewer samples are left out. Default: the preset's.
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

/// Builds the pipeline the arguments describe: the preset with the overrides given
/// ([`Preset::builder`]), the domain's name and the seed.
///
/// # Errors
/// For settings a stage refuses.
pub fn pipeline(args: &LearnArgs) -> anyhow::Result<Pipeline> {
    let overrides = Overrides {
        eps: args.eps,
        min_samples: args.min_samples,
        min_partition_samples: args.min_partition_samples,
        fast: args.fast,
        cuts: args.cuts,
    };
    Ok(args
        .preset
        .builder(&overrides)?
        .name(&args.name)
        .seed(args.seed)
        .build()?)
}

/// Reads `--cuts`.
fn cuts_parser() -> impl clap::builder::TypedValueParser<Value = Cuts> {
    use clap::builder::{PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(Cuts::ALL.map(Cuts::name)).try_map(|s| s.parse::<Cuts>())
}

/// Reads `--preset`, listing the presets (with their settings) in the help.
fn preset_parser() -> impl clap::builder::TypedValueParser<Value = Preset> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser as _};
    PossibleValuesParser::new(Preset::ALL.map(|p| PossibleValue::new(p.name()).help(p.summary())))
        .try_map(|s| s.parse::<Preset>())
}

/// The files `parasym learn` writes into its output folder.
pub const OUTPUTS: [&str; 3] = ["model.msgpack", "domain.pddl", "model.txt"];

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
    let out = OutputFolder::check(&args.out)?;
    let manifest = pamdp_core::io::Manifest::read(&args.manifest)?;
    let (space, skills) = manifest
        .spaces()
        .with_context(|| format!("manifest {}", args.manifest.display()))?;
    let data = pamdp_core::io::read_dataset(&args.data, &space, &skills)?;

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
                "partitions": learned.partitions.len(),
                "symbols": learned.model.symbols.len(),
                "operators": learned.model.operators.len(),
                "warnings": learned.warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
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

/// The output folder of `parasym learn`, replaced whole.
///
/// The outputs are written into a fresh folder `.NAME.new-PID-N` beside `--out` (so on the same
/// file system). Then, holding an exclusive lock on the file `.NAME.lock` beside `--out` (left
/// in place, it is empty), the old folder is renamed aside to `.NAME.old-PID-N`, the new one is
/// renamed to `--out`, and the old one is removed. The lock serializes concurrent runs into one
/// folder, so each leaves a whole set; between the two renames (microseconds) `--out` does not
/// exist. If the process dies there, the old model is in `.NAME.old-PID-N`. On any error the
/// new folder is removed and the old one stays (or is put back).
#[derive(Debug)]
pub struct OutputFolder {
    path: PathBuf,
    parent: PathBuf,
    name: String,
}

impl OutputFolder {
    /// Checks `--out`: it must be a folder holding only files `learn` writes, or not exist
    /// (its parent folder is created).
    ///
    /// # Errors
    /// For a file, a folder holding other files, or a folder that cannot be read or created.
    pub fn check(path: &Path) -> anyhow::Result<Self> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| n != "..")
            .with_context(|| format!("--out {}: not a folder name", path.display()))?;
        let parent = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)
            .with_context(|| format!("--out {}: creating {}", path.display(), parent.display()))?;
        let out = Self {
            path: path.to_path_buf(),
            parent,
            name,
        };
        out.check_contents()?;
        Ok(out)
    }

    fn check_contents(&self) -> anyhow::Result<()> {
        let path = &self.path;
        let meta = match std::fs::symlink_metadata(path) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => {
                return Err(e).with_context(|| format!("--out {}", path.display()));
            }
        };
        if meta.file_type().is_symlink() {
            anyhow::bail!(
                "--out {} is a symbolic link; the folder is replaced whole, so name the folder \
                 itself",
                path.display()
            );
        }
        if !meta.is_dir() {
            anyhow::bail!(
                "--out {} is a file, not a folder; choose a folder for {}",
                path.display(),
                OUTPUTS.join(", ")
            );
        }
        let entries =
            std::fs::read_dir(path).with_context(|| format!("--out {}", path.display()))?;
        for entry in entries {
            let entry = entry.with_context(|| format!("--out {}", path.display()))?;
            let file = entry.file_name();
            if !OUTPUTS.iter().any(|o| file == *o) {
                anyhow::bail!(
                    "--out {} holds `{}`, which `parasym learn` does not write; the folder is                      replaced whole, so choose another --out or move that file away",
                    path.display(),
                    file.to_string_lossy()
                );
            }
        }
        Ok(())
    }

    fn sibling(&self, kind: &str) -> PathBuf {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        self.parent.join(format!(
            ".{}.{kind}-{}-{}",
            self.name,
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ))
    }

    /// Writes the outputs with `write` into a fresh folder, then puts it in place of `--out`.
    ///
    /// # Errors
    /// `write`'s errors, or when the folders cannot be created, locked or renamed; `--out` is
    /// then left as it was.
    pub fn replace_with(
        &self,
        write: impl FnOnce(&Path) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let fresh = self.sibling("new");
        std::fs::create_dir(&fresh).with_context(|| format!("creating {}", fresh.display()))?;
        let result = write(&fresh).and_then(|()| self.swap_in(&fresh));
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&fresh);
        }
        result
    }

    fn swap_in(&self, fresh: &Path) -> anyhow::Result<()> {
        let lock_path = self.parent.join(format!(".{}.lock", self.name));
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .with_context(|| format!("opening {}", lock_path.display()))?;
        lock.lock()
            .with_context(|| format!("locking {}", lock_path.display()))?;
        // Another run may have changed the folder since it was checked.
        self.check_contents()?;
        let aside = self.sibling("old");
        let had_old = match std::fs::rename(&self.path, &aside) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
            Err(e) => {
                return Err(e).with_context(|| format!("moving {} aside", self.path.display()));
            }
        };
        if let Err(e) = std::fs::rename(fresh, &self.path) {
            if had_old {
                let _ = std::fs::rename(&aside, &self.path);
            }
            return Err(e)
                .with_context(|| format!("moving the new model to {}", self.path.display()));
        }
        drop(lock);
        if had_old {
            std::fs::remove_dir_all(&aside).with_context(|| {
                format!(
                    "the new model is in {}, but the old one could not be removed from {}",
                    self.path.display(),
                    aside.display()
                )
            })?;
        }
        Ok(())
    }
}
