//! `cargo xtask golden [--bless]`: the golden outputs under `fixtures/golden/`, one folder per
//! case, each holding the learned model's PPDDL domain (`domain.pddl`), its description
//! (`model.txt`, `parasym::inspect::describe`) and its plan with what the model predicts of it
//! (`plan.json`, `parasym::report::PlanReport`; `plan-1.json`, `plan-2.json` for the
//! catapult's two goals; `{"error": …}` where there is no plan).
//!
//! The catapult, coffee and Treasure Game cases are what `cargo xtask reproduce <name> --quick
//! --seed N` learns and plans: the same functions make them. The chain worlds are collected
//! from `domains::chain` and learned as `parasym learn` does with no options.
//!
//! Without `--bless` the files are made and compared byte for byte with those in the tree; a
//! difference names the file and its first differing line. `--bless` writes them (each
//! atomically) and removes files of the cases no case makes any more. The rule: behaviour
//! changes only in commits that regenerate the goldens and say why (`fixtures/golden/README.md`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use domains::chain::{ChainEnv, ChainWorld};
use parasym::pipeline::{Overrides, Predicate, Preset};

use crate::reproduce::runner::{self, Learnt};
use crate::reproduce::{Options, catapult, coffee, model_files, treasure};

/// The goldens' folder in the workspace.
pub const DIR: &str = "fixtures/golden";

/// The command that regenerates the goldens.
pub const BLESS: &str = "cargo xtask golden --bless";

/// Rows collected from each chain world.
pub const CHAIN_ROWS: usize = 10_000;

/// The chain worlds kept: (seed, sensors). Plain 11, 28, 105, 211; with sensors 106, 110, 116
/// and 148, which plan, and 131, where no learned symbol satisfies the goal.
pub const CHAIN_WORLDS: [(u64, bool); 9] = [
    (11, false),
    (28, false),
    (105, false),
    (211, false),
    (106, true),
    (110, true),
    (116, true),
    (148, true),
    (131, true),
];

/// One golden case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// `cargo xtask reproduce catapult --quick --seed N`.
    Catapult(u64),
    /// `cargo xtask reproduce coffee --quick --seed N`, its first seed.
    Coffee(u64),
    /// `cargo xtask reproduce treasure --quick --seed N`.
    Treasure(u64),
    /// A chain world (seed, sensors), [`CHAIN_ROWS`] rows, `parasym learn`'s defaults.
    Chain(u64, bool),
}

impl Case {
    /// Every case, in the order they are made.
    pub fn all() -> Vec<Case> {
        let mut cases = vec![
            Case::Catapult(1),
            Case::Catapult(7),
            Case::Coffee(1),
            Case::Coffee(7),
            Case::Treasure(1),
        ];
        cases.extend(CHAIN_WORLDS.map(|(seed, sensors)| Case::Chain(seed, sensors)));
        cases
    }

    /// The case's folder name under `fixtures/golden/`.
    pub fn name(self) -> String {
        match self {
            Case::Catapult(seed) => format!("catapult-{seed}"),
            Case::Coffee(seed) => format!("coffee-{seed}"),
            Case::Treasure(seed) => format!("treasure-{seed}"),
            Case::Chain(seed, false) => format!("chain-{seed}"),
            Case::Chain(seed, true) => format!("chain-sensors-{seed}"),
        }
    }

    /// The model and plans the case keeps.
    fn learn(self) -> Result<Learnt> {
        let quick = |seed| Options {
            seed,
            quick: true,
            ks_floor: None,
        };
        match self {
            Case::Catapult(seed) => Ok(catapult::learn_and_plan(&quick(seed))?.0),
            Case::Coffee(seed) => coffee::learn_and_plan(&Default::default(), seed, &quick(seed)),
            Case::Treasure(seed) => {
                let opts = quick(seed);
                treasure::learn_and_plan(treasure::collect(&opts)?, &opts)?
                    .map_err(|e| anyhow::anyhow!("learning failed: {e}"))
            }
            Case::Chain(seed, sensors) => chain(seed, sensors),
        }
    }

    /// The case's files: name within its folder, and contents.
    pub fn files(self) -> Result<Vec<(String, String)>> {
        let learnt = self.learn()?;
        let mut files: Vec<(String, String)> = model_files(&learnt.learned)?
            .map(|(name, text)| (name.to_string(), text))
            .into();
        let many = learnt.plans.len() > 1;
        for (i, planned) in learnt.plans.iter().enumerate() {
            let name = if many {
                format!("plan-{}.json", i + 1)
            } else {
                "plan.json".into()
            };
            // The report in its own field order, as `parasym plan --json` prints it.
            let text = match (planned.report(&learnt.learned), planned.parts()) {
                (Some(report), _) => serde_json::to_string_pretty(&report)?,
                (None, Err(e)) => serde_json::to_string_pretty(&serde_json::json!({ "error": e }))?,
                (None, Ok(_)) => bail!("{}: a plan without a report", self.name()),
            };
            files.push((name, text + "\n"));
        }
        Ok(files)
    }
}

/// A chain world collected and learned as with `chain_world collect` and `parasym learn`
/// without options (preset `auto`, name `learned`, seed 0), planned for its goal as `parasym
/// plan` does, from the data's start symbols.
fn chain(seed: u64, sensors: bool) -> Result<Learnt> {
    let world = ChainWorld::new(seed, sensors);
    let goal = world
        .goal_predicates()
        .iter()
        .map(|p| Predicate::parse(p))
        .collect::<Result<Vec<_>, _>>()?;
    let env = ChainEnv::new(world)?;
    let data = pamdp_core::collect(&env, &env.collect_params(CHAIN_ROWS), &|_| {})?;
    let pipeline = Preset::Auto
        .builder(&Overrides::default())?
        .name("learned")
        .seed(0)
        .build()?;
    let (learned, learn_seconds) = runner::learn(&pipeline, &data)?;
    let plans = vec![runner::plan(&pipeline, &learned, &goal, None)];
    Ok(Learnt {
        data,
        pipeline,
        learned,
        learn_seconds,
        plans,
    })
}

/// Every golden file, by its path under `fixtures/golden/`.
///
/// # Errors
/// The first case that fails to learn or write.
pub fn generate() -> Result<BTreeMap<PathBuf, String>> {
    let mut out = BTreeMap::new();
    for case in Case::all() {
        eprintln!("golden: {}", case.name());
        for (file, text) in case.files().with_context(|| case.name())? {
            out.insert(Path::new(&case.name()).join(file), text);
        }
    }
    Ok(out)
}

/// The folder of the goldens in this checkout.
pub fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(DIR)
}

/// The files under the case folders of `dir` (the README beside them is not a golden).
fn present(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    if !dir.exists() {
        return Ok(out);
    }
    for case in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let case = case?.path();
        if !case.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&case)? {
            let file = file?.path();
            out.push(file.strip_prefix(dir)?.to_path_buf());
        }
    }
    out.sort();
    Ok(out)
}

/// What differs between the files made and those in `dir`, one message per file, each naming
/// the file (as under [`DIR`]) and, for a changed file, its first differing line.
///
/// # Errors
/// A folder or file that cannot be read.
pub fn compare(dir: &Path, made: &BTreeMap<PathBuf, String>) -> Result<Vec<String>> {
    let shown = |path: &Path| Path::new(DIR).join(path).display().to_string();
    let mut out = Vec::new();
    for (path, text) in made {
        let full = dir.join(path);
        match std::fs::read(&full) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                out.push(format!(
                    "{}: missing (made now, not in the tree)",
                    shown(path)
                ));
            }
            Err(e) => return Err(e).with_context(|| format!("reading {}", full.display())),
            Ok(bytes) if bytes != text.as_bytes() => {
                let golden = String::from_utf8_lossy(&bytes);
                out.push(first_difference(&shown(path), &golden, text));
            }
            Ok(_) => {}
        }
    }
    for path in present(dir)? {
        if !made.contains_key(&path) {
            out.push(format!("{}: no case makes it any more", shown(&path)));
        }
    }
    Ok(out)
}

/// `path: line N differs`, with the golden line and the line made now.
fn first_difference(path: &str, golden: &str, made: &str) -> String {
    let (mut g, mut m) = (golden.split_inclusive('\n'), made.split_inclusive('\n'));
    let mut line = 1;
    loop {
        match (g.next(), m.next()) {
            (Some(a), Some(b)) if a == b => line += 1,
            (a, b) => {
                let show = |x: Option<&str>| {
                    x.map_or_else(
                        || "(end of file)".to_string(),
                        |l| format!("{:?}", l.trim_end_matches('\n')),
                    )
                };
                return format!(
                    "{path}: line {line} differs\n  golden: {}\n  now:    {}",
                    show(a),
                    show(b)
                );
            }
        }
    }
}

/// Writes the files made into `dir`, each atomically, and removes the files no case makes.
///
/// # Errors
/// A file that cannot be written or removed.
pub fn bless(dir: &Path, made: &BTreeMap<PathBuf, String>) -> Result<()> {
    for path in present(dir)? {
        if !made.contains_key(&path) {
            std::fs::remove_file(dir.join(&path))?;
        }
    }
    for (path, text) in made {
        let full = dir.join(path);
        if let Some(parent) = full.parent() {
            std::fs::create_dir_all(parent)?;
        }
        pamdp_core::io::write_bytes_atomic(&full, text.as_bytes())?;
    }
    Ok(())
}

/// `cargo xtask golden [--bless]`.
///
/// # Errors
/// With a list of the differences when the files made differ from the tree's.
pub fn run(args: &[String]) -> Result<()> {
    let bless_them = match args {
        [] => false,
        [flag] if flag == "--bless" => true,
        _ => bail!("usage: cargo xtask golden [--bless]"),
    };
    let made = generate()?;
    let dir = dir();
    if bless_them {
        bless(&dir, &made)?;
        println!("wrote {} golden files under {DIR}", made.len());
        return Ok(());
    }
    let diffs = compare(&dir, &made)?;
    if diffs.is_empty() {
        println!("{} golden files match", made.len());
        return Ok(());
    }
    bail!("{}", mismatch_report(&diffs))
}

/// The message for differences: each of them, then how to regenerate.
pub fn mismatch_report(diffs: &[String]) -> String {
    format!(
        "{} golden file(s) differ:\n{}\nIf the change in behaviour is intended, regenerate them \
         with `{BLESS}` and say why in the commit.",
        diffs.len(),
        diffs.join("\n")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_difference_names_the_line() {
        let d = first_difference("a.txt", "x\ny\nz\n", "x\ny\nw\n");
        assert_eq!(d, "a.txt: line 3 differs\n  golden: \"z\"\n  now:    \"w\"");
        let d = first_difference("a.txt", "x\n", "x\ny\n");
        assert!(d.contains("line 2") && d.contains("(end of file)"), "{d}");
    }

    #[test]
    fn case_names_are_distinct() {
        let names: std::collections::BTreeSet<String> =
            Case::all().into_iter().map(Case::name).collect();
        assert_eq!(names.len(), Case::all().len());
    }

    /// The goldens in the tree are what the code makes now, byte for byte.
    #[test]
    fn goldens_match() -> Result<()> {
        let made = generate()?;
        let diffs = compare(&dir(), &made)?;
        assert!(diffs.is_empty(), "{}", mismatch_report(&diffs));
        Ok(())
    }
}
