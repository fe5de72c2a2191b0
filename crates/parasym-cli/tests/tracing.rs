//! `RUST_LOG` logs the learning stages to standard error and leaves `--json` output alone.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../parasym/tests/common/mod.rs"]
mod common;

use std::process::Command;

#[test]
fn rust_log_info_shows_the_stage_spans_on_stderr_only() {
    let dir = std::env::temp_dir().join(format!("parasym-cli-tracing-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, manifest) = (dir.join("cannon.csv"), dir.join("cannon.json"));
    let data = common::dataset(1_500, 3);
    pamdp_core::io::write_csv(&data, &csv).unwrap();
    pamdp_core::io::Manifest::new(data.state_space(), data.skills())
        .write(&manifest)
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_parasym"))
        .env("RUST_LOG", "info")
        .arg("learn")
        .arg(&csv)
        .arg("--manifest")
        .arg(&manifest)
        .arg("--out")
        .arg(dir.join("model"))
        .args(["--eps", "0.3", "--min-samples", "10", "--fast", "--json"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // stdout is the one JSON summary, with no log line mixed in.
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert!(summary["operators"].as_u64().unwrap() >= 1);
    // Each stage's span closes on stderr with its time.
    for stage in [
        "partition",
        "preconditions",
        "intersection",
        "effects",
        "theta_search",
        "operators",
    ] {
        assert!(
            stderr
                .lines()
                .any(|l| l.contains(stage) && l.contains("close") && l.contains("time.busy")),
            "no closing span `{stage}` in:\n{stderr}"
        );
    }
    // Without RUST_LOG nothing is logged.
    let quiet = Command::new(env!("CARGO_BIN_EXE_parasym"))
        .env_remove("RUST_LOG")
        .args(["inspect", dir.join("model/model.msgpack").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(quiet.status.success());
    assert!(!String::from_utf8_lossy(&quiet.stderr).contains("close"));
    let _ = std::fs::remove_dir_all(&dir);
}
