//! Where the commands write, checked before any work is done.
//!
//! - [`OutputFile`] (`plan --problem`): a regular file or a path that does not exist. A
//!   symbolic link is written through (its target is replaced, the link stays). A folder, a
//!   device, a FIFO or a socket, a read-only file, a dangling link and a file the same command
//!   reads (the model, through any name) are refused.
//! - [`OutputFolder`] (`learn --out`): a folder parasym wrote (it holds the marker file
//!   [`MARKER`] and only the files `learn` writes), an empty folder, or a path that does not
//!   exist. Anything else in it, at any depth, a read-only folder or file, a symbolic link,
//!   `.`, `..`, and a folder holding an input of the same command are refused. Left-overs of a
//!   run that was stopped (`.NAME.new-PID-N`, `.NAME.old-PID-N` beside the folder) are cleaned
//!   up, or the model in them put back, and each is reported.

use std::path::{Component, Path, PathBuf};

use anyhow::{Context, bail};

/// The files `parasym learn` writes into its output folder.
pub const OUTPUTS: [&str; 3] = ["model.msgpack", "domain.pddl", "model.txt"];

/// The marker file `parasym learn` writes into its output folder: a folder holding it was
/// written by `parasym learn`, which may replace it.
pub const MARKER: &str = ".parasym-model";

const MARKER_TEXT: &str = "This folder was written by `parasym learn`. Its next run into this \
                           folder replaces it whole; a folder without this file is never \
                           replaced.\n";

/// Whether two paths name one file (the same device and inode).
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    a.dev() == b.dev() && a.ino() == b.ino()
}

/// A file a command writes (atomically: a temporary file beside it, then a rename), checked
/// before the command does its work.
#[derive(Debug)]
pub struct OutputFile {
    /// As given, for messages.
    given: PathBuf,
    /// Where the bytes go: the path, or the target of the link it is.
    target: PathBuf,
}

impl OutputFile {
    /// Checks the path given to option `what` (`--problem`) against the rule in the module
    /// docs; `inputs` are the files the same command reads.
    ///
    /// # Errors
    /// A message naming the option, the path and why it is refused.
    pub fn check(path: &Path, what: &str, inputs: &[&Path]) -> anyhow::Result<Self> {
        let shown = path.display();
        if path.file_name().is_none() {
            bail!("{what} {shown}: not a file name");
        }
        let target = match std::fs::symlink_metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => path.to_path_buf(),
            Err(e) => return Err(e).with_context(|| format!("{what} {shown}")),
            Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).map_err(|_| {
                anyhow::anyhow!(
                    "{what} {shown} is a symbolic link to a file that does not exist, or through \
                     a folder that does not; name the file itself"
                )
            })?,
            Ok(_) => path.to_path_buf(),
        };
        match std::fs::metadata(&target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                let parent = match target.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                if !std::fs::metadata(parent).is_ok_and(|m| m.is_dir()) {
                    bail!(
                        "{what} {shown}: the folder {} does not exist",
                        parent.display()
                    );
                }
            }
            Err(e) => return Err(e).with_context(|| format!("{what} {shown}")),
            Ok(meta) if !meta.is_file() => bail!(
                "{what} {shown} is {}; it is written only to a regular file or a new path",
                pamdp_core::io::file_kind(&meta)
            ),
            Ok(meta) => {
                for input in inputs {
                    if std::fs::metadata(input).is_ok_and(|m| same_file(&m, &meta)) {
                        bail!(
                            "{what} {shown} is the file this command reads ({}); choose another path",
                            input.display()
                        );
                    }
                }
                if meta.permissions().readonly() {
                    bail!("{what} {shown} is read-only; it is left as it is");
                }
            }
        }
        Ok(Self {
            given: path.to_path_buf(),
            target,
        })
    }

    /// Writes `text` atomically to the checked path (or the target of the link it is).
    ///
    /// # Errors
    /// The write's error, naming the path.
    pub fn write(&self, text: &str) -> anyhow::Result<()> {
        pamdp_core::io::write_bytes_atomic(&self.target, text.as_bytes())
            .with_context(|| format!("writing {}", self.given.display()))
    }
}

/// The output folder of `parasym learn`, replaced whole.
///
/// [`OutputFolder::check`] runs before learning: it checks the folder, cleans up left-overs
/// of stopped runs, and makes the fresh folder `.NAME.new-PID-N` beside `--out` (so on the
/// same file system) that the outputs are written into. [`OutputFolder::replace_with`] writes
/// them and the marker, then, holding an exclusive lock on the file `.NAME.lock` beside
/// `--out` (left in place, it is empty), checks the folder again and swaps the two folders in
/// one atomic exchange (Linux `renameat2`), so `--out` always exists; the fresh name then
/// holds the old model, which is removed. Where the exchange is not supported, the old folder
/// is renamed aside to `.NAME.old-PID-N` first. A run stopped at any point leaves `--out`
/// whole, old or new; what it leaves beside it is cleaned up by the next run ([`recover`]).
/// The lock serializes concurrent runs into one folder, so each leaves a whole set.
#[derive(Debug)]
pub struct OutputFolder {
    path: PathBuf,
    parent: PathBuf,
    name: String,
    fresh: PathBuf,
    /// What [`recover`] did before learning, to be reported.
    pub recovered: Vec<String>,
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        // Gone when the swap succeeded; else the run failed and its outputs are dropped.
        let _ = std::fs::remove_dir_all(&self.fresh);
    }
}

/// A left-over beside an output folder: `.NAME.new-PID-N` or `.NAME.old-PID-N`.
struct Leftover {
    path: PathBuf,
    file: String,
    old: bool,
    pid: u32,
}

/// Whether process `pid` may be running: on a system without `/proc`, always.
fn alive(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new(&format!("/proc/{pid}")).exists()
}

fn leftovers(parent: &Path, name: &str) -> Vec<Leftover> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut out: Vec<Leftover> = entries
        .flatten()
        .filter_map(|e| {
            let file = e.file_name().to_str()?.to_string();
            let rest = file.strip_prefix('.')?.strip_prefix(name)?;
            let (old, rest) = if let Some(r) = rest.strip_prefix(".old-") {
                (true, r)
            } else {
                (false, rest.strip_prefix(".new-")?)
            };
            let (pid, n) = rest.split_once('-')?;
            n.parse::<u32>().ok()?;
            let pid = pid.parse().ok()?;
            e.file_type().ok()?.is_dir().then(|| Leftover {
                path: e.path(),
                file,
                old,
                pid,
            })
        })
        .filter(|l| !alive(l.pid))
        .collect();
    // Old models first: one may be put back before the rest is removed.
    out.sort_by(|a, b| (!a.old, &a.file).cmp(&(!b.old, &b.file)));
    out
}

/// Holds the lock file `.NAME.lock` beside an output folder until dropped.
fn lock(parent: &Path, name: &str) -> anyhow::Result<std::fs::File> {
    let lock_path = parent.join(format!(".{name}.lock"));
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .with_context(|| format!("opening {}", lock_path.display()))?;
    lock.lock()
        .with_context(|| format!("locking {}", lock_path.display()))?;
    Ok(lock)
}

/// Cleans up what runs into the output folder `parent/name` left when they were stopped, and
/// says what it did, one sentence each: when the folder is missing and a run left the previous
/// model aside (`.NAME.old-PID-N`), that model is put back; any other left-over of a process
/// no longer running (an unfinished `.NAME.new-PID-N`, an old model already replaced) is
/// removed. Runs under the folder's lock.
///
/// # Errors
/// When the lock cannot be taken or a left-over cannot be moved or removed.
pub fn recover(parent: &Path, name: &str) -> anyhow::Result<Vec<String>> {
    let found = leftovers(parent, name);
    if found.is_empty() {
        return Ok(Vec::new());
    }
    let _lock = lock(parent, name)?;
    let path = if parent == Path::new(".") {
        PathBuf::from(name)
    } else {
        parent.join(name)
    };
    let mut said = Vec::new();
    for l in leftovers(parent, name) {
        if l.old && std::fs::symlink_metadata(&path).is_err() {
            std::fs::rename(&l.path, &path).with_context(|| {
                format!("putting the previous model back from {}", l.path.display())
            })?;
            said.push(format!(
                "{} was missing: put back the previous model from {}, left by a run \
                 (process {}) stopped while it replaced the folder",
                path.display(),
                l.file,
                l.pid
            ));
        } else {
            std::fs::remove_dir_all(&l.path)
                .with_context(|| format!("removing {}", l.path.display()))?;
            let what = if l.old {
                "the previous model of a run that had already replaced it"
            } else {
                "the unfinished output of a run that was stopped"
            };
            said.push(format!(
                "removed {} beside {}: {what} (process {})",
                l.file,
                path.display(),
                l.pid
            ));
        }
    }
    Ok(said)
}

/// [`recover`] for the folder a missing model file lies in (`plan m/model.msgpack` after a
/// `learn --out m` was stopped): its left-overs are cleaned up or its model put back.
///
/// # Errors
/// As [`recover`].
pub fn recover_model_folder(model: &Path) -> anyhow::Result<Vec<String>> {
    if std::fs::symlink_metadata(model).is_ok() {
        return Ok(Vec::new());
    }
    let Some((_, parent, name)) = model.parent().and_then(folder_name) else {
        return Ok(Vec::new());
    };
    recover(&parent, &name)
}

/// `path` without `.` components; `None` when it names no folder of its own (`.`, `..`, `/`,
/// or a path ending in `..`).
fn folder_name(path: &Path) -> Option<(PathBuf, PathBuf, String)> {
    let clean: PathBuf = path
        .components()
        .filter(|c| !matches!(c, Component::CurDir))
        .collect();
    let Some(Component::Normal(name)) = clean.components().next_back() else {
        return None;
    };
    let name = name.to_str()?.to_string();
    let parent = match clean.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some((clean, parent, name))
}

impl OutputFolder {
    /// Checks `--out` before learning (see the type's docs): it must be a folder `learn`
    /// wrote, an empty folder or a new path (its parent folder is created), hold no input of
    /// the command (`inputs`), and not be read-only. Left-overs of stopped runs are cleaned
    /// up first ([`recover`]; what was done is in [`OutputFolder::recovered`]), and the fresh
    /// folder the outputs go into is made.
    ///
    /// # Errors
    /// For a path that names no folder, a symbolic link, a file, a folder holding anything
    /// `learn` does not write or one of the inputs, a read-only folder, or a folder that
    /// cannot be read or created.
    pub fn check(path: &Path, inputs: &[&Path]) -> anyhow::Result<Self> {
        let (clean, parent, name) = folder_name(path).with_context(|| {
            format!(
                "--out {}: name the folder itself (not `.`, `..` or `/`)",
                path.display()
            )
        })?;
        std::fs::create_dir_all(&parent)
            .with_context(|| format!("--out {}: creating {}", path.display(), parent.display()))?;
        let recovered = recover(&parent, &name)?;
        check_contents(&clean, path, inputs)?;
        let fresh = sibling(&parent, &name, "new");
        std::fs::create_dir(&fresh).with_context(|| {
            format!(
                "--out {}: cannot make a folder in {}",
                path.display(),
                parent.display()
            )
        })?;
        Ok(Self {
            path: clean,
            parent,
            name,
            fresh,
            recovered,
        })
    }

    /// Writes the outputs with `write` into the fresh folder, with the marker, then puts it in
    /// place of `--out`.
    ///
    /// # Errors
    /// `write`'s errors, or when the folder changed since it was checked or the folders
    /// cannot be locked or renamed; `--out` is then left as it was.
    pub fn replace_with(
        &self,
        write: impl FnOnce(&Path) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        pamdp_core::io::write_bytes_atomic(&self.fresh.join(MARKER), MARKER_TEXT.as_bytes())?;
        write(&self.fresh)?;
        let _lock = lock(&self.parent, &self.name)?;
        // Another run (or a person) may have changed the folder since it was checked.
        check_contents(&self.path, &self.path, &[])?;
        if std::fs::symlink_metadata(&self.path).is_err() {
            return std::fs::rename(&self.fresh, &self.path)
                .with_context(|| format!("moving the new model to {}", self.path.display()));
        }
        if exchange(&self.fresh, &self.path).is_err() {
            // No atomic exchange here: the old folder goes aside first.
            let aside = sibling(&self.parent, &self.name, "old");
            std::fs::rename(&self.path, &aside)
                .with_context(|| format!("moving {} aside", self.path.display()))?;
            if let Err(e) = std::fs::rename(&self.fresh, &self.path) {
                let _ = std::fs::rename(&aside, &self.path);
                return Err(e)
                    .with_context(|| format!("moving the new model to {}", self.path.display()));
            }
            return std::fs::remove_dir_all(&aside).with_context(|| {
                format!(
                    "the new model is in {}, but the old one could not be removed from {}",
                    self.path.display(),
                    aside.display()
                )
            });
        }
        // The fresh name now holds the old model.
        std::fs::remove_dir_all(&self.fresh).with_context(|| {
            format!(
                "the new model is in {}, but the old one could not be removed from {}",
                self.path.display(),
                self.fresh.display()
            )
        })
    }
}

/// Swaps two folders in one step.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(std::io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

fn sibling(parent: &Path, name: &str, kind: &str) -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    parent.join(format!(
        ".{name}.{kind}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Checks what `--out` (`path`, given as `given`) holds: nothing, or what `learn` wrote.
fn check_contents(path: &Path, given: &Path, inputs: &[&Path]) -> anyhow::Result<()> {
    let shown = given.display();
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("--out {shown}")),
    };
    if meta.file_type().is_symlink() {
        bail!(
            "--out {shown} is a symbolic link; the folder is replaced whole, so name the folder \
             itself"
        );
    }
    if !meta.is_dir() {
        bail!(
            "--out {shown} is {}, not a folder; choose a folder for {}",
            if meta.is_file() {
                "a file"
            } else {
                pamdp_core::io::file_kind(&meta)
            },
            OUTPUTS.join(", ")
        );
    }
    if let Ok(out) = std::fs::canonicalize(path) {
        for input in inputs {
            if std::fs::canonicalize(input).is_ok_and(|i| i.starts_with(&out)) {
                bail!(
                    "--out {shown} holds {}, which this command reads; the folder is replaced \
                     whole, so choose another --out",
                    input.display()
                );
            }
        }
    }
    let refuse = |what: &str| {
        anyhow::anyhow!(
            "--out {shown} holds {what}, which `parasym learn` does not write; the folder is \
             replaced whole, so choose another --out or move it away"
        )
    };
    let mut marked = false;
    let mut any = false;
    let entries = std::fs::read_dir(path).with_context(|| format!("--out {shown}"))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("--out {shown}"))?;
        let file = entry.file_name();
        let name = file.to_string_lossy();
        let meta = entry
            .metadata()
            .with_context(|| format!("--out {shown}: {name}"))?;
        if !meta.is_file() {
            let inner = if meta.is_dir() {
                first_inside(&entry.path())
                    .map(|p| format!(" (with `{name}/{}` in it)", p.display()))
                    .unwrap_or_default()
            } else {
                String::new()
            };
            return Err(refuse(&format!(
                "`{name}`, {}{inner}",
                pamdp_core::io::file_kind(&meta)
            )));
        }
        if file == MARKER {
            marked = true;
        } else if !OUTPUTS.iter().any(|o| file == *o) {
            return Err(refuse(&format!("`{name}`")));
        }
        if meta.permissions().readonly() {
            bail!("--out {shown}: `{name}` is read-only, so the folder is left as it is");
        }
        any = true;
    }
    if any && !marked {
        bail!(
            "--out {shown} holds files but not the marker `{MARKER}` that `parasym learn` \
             writes, so it is not replaced; choose another --out, or empty it"
        );
    }
    if meta.permissions().readonly() {
        bail!("--out {shown} is read-only, so it is left as it is");
    }
    Ok(())
}

/// The first thing found inside a folder, depth first, as a path relative to it.
fn first_inside(dir: &Path) -> Option<PathBuf> {
    let entry = std::fs::read_dir(dir).ok()?.flatten().next()?;
    let name = PathBuf::from(entry.file_name());
    if entry.file_type().is_ok_and(|t| t.is_dir()) {
        Some(match first_inside(&entry.path()) {
            Some(inner) => name.join(inner),
            None => name,
        })
    } else {
        Some(name)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn folder_names_drop_dots_and_refuse_what_names_no_folder() {
        let (clean, parent, name) = folder_name(Path::new("m/.")).unwrap();
        assert_eq!(
            (clean, parent, name.as_str()),
            ("m".into(), ".".into(), "m")
        );
        let (clean, parent, _) = folder_name(Path::new("./a/./b/")).unwrap();
        assert_eq!((clean, parent), ("a/b".into(), "a".into()));
        for bad in [".", "..", "/", "m/..", ""] {
            assert!(folder_name(Path::new(bad)).is_none(), "{bad}");
        }
    }
}
