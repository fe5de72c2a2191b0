//! What the command-line bad-input tests share: running the binary, a fresh folder per test
//! binary, and the cannon dataset with a model learned from it, each made once per binary.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

/// A finished `parasym` run.
pub struct Out {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `parasym` with `args` and the extra environment `envs` (no backtrace or log settings
/// of the caller's, no standard input).
pub fn run(args: &[&str], envs: &[(&str, &str)]) -> Out {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_parasym"));
    cmd.args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LOG")
        .stdin(Stdio::null());
    for (k, v) in envs {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs `parasym` with `args`.
pub fn parasym(args: &[&str]) -> Out {
    run(args, &[])
}

/// A fresh, empty folder `name` of this test binary.
pub fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "parasym-{}-{name}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The path as a `&str`.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The cannon dataset as CSV with its manifest, written once.
pub fn inputs() -> &'static (PathBuf, PathBuf) {
    static INPUTS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    INPUTS.get_or_init(|| {
        let dir = workdir("inputs");
        let data = crate::common::dataset(600, 3);
        let csv = dir.join("cannon.csv");
        let manifest = dir.join("cannon.json");
        pamdp_core::io::write_csv(&data, &csv).unwrap();
        pamdp_core::io::Manifest::new(data.state_space(), data.skills())
            .write(&manifest)
            .unwrap();
        (csv, manifest)
    })
}

/// `parasym learn` of `data` into `out` with the tests' settings.
pub fn learn_args<'a>(data: &'a Path, manifest: &'a Path, out: &'a Path) -> Vec<&'a str> {
    vec![
        "learn",
        s(data),
        "--manifest",
        s(manifest),
        "--out",
        s(out),
        "--eps",
        "0.3",
        "--min-samples",
        "10",
        "--fast",
    ]
}

/// A model learned once from the cannon data.
pub fn model() -> &'static PathBuf {
    static MODEL: OnceLock<PathBuf> = OnceLock::new();
    MODEL.get_or_init(|| {
        let (csv, manifest) = inputs();
        let out = workdir("model").join("model");
        let r = parasym(&learn_args(csv, manifest, &out));
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        out.join("model.msgpack")
    })
}
