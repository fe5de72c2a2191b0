//! `parasym explore` on a built-in domain: the per-round lines, the dataset and manifest it
//! writes (which `parasym learn` reads), resuming a finished file, and refused settings.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod run;

use std::path::PathBuf;

use run::{parasym, s};

fn workdir(name: &str) -> PathBuf {
    run::workdir("parasym-explore", name)
}

/// A small schedule on coffee: a few rounds of a few hundred transitions.
const SMALL: [&str; 10] = [
    "--budget",
    "2000",
    "--initial",
    "300",
    "--round",
    "300",
    "--measure-runs",
    "10",
    "--fast",
    "--json",
];

#[test]
fn explore_writes_a_dataset_that_learn_reads_and_resumes_a_finished_file() {
    let dir = workdir("coffee");
    let data = dir.join("coffee.msgpack");
    let mut args = vec!["explore", "coffee", "--dataset", s(&data)];
    args.extend(SMALL);
    let (ok, stdout, stderr) = parasym(&args);
    assert!(ok, "{stderr}");
    let out: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let stop = out["stop"].as_str().unwrap();
    assert!(["target_reached", "budget_spent"].contains(&stop), "{out}");
    let rounds = out["rounds"].as_array().unwrap();
    assert_eq!(rounds[0]["transitions"], 300);
    let n = out["transitions"].as_u64().unwrap();
    assert_eq!(rounds.last().unwrap()["transitions"].as_u64(), Some(n));
    let manifest = dir.join("coffee.manifest.json");
    assert_eq!(out["manifest"].as_str(), Some(s(&manifest)));

    // The same call finds the finished file and says the same, without running a round.
    let (ok, again, stderr) = parasym(&args);
    assert!(ok, "{stderr}");
    assert_eq!(again, stdout);

    let model = dir.join("model");
    let (ok, _, stderr) = parasym(&[
        "learn",
        s(&data),
        "--manifest",
        s(&manifest),
        "--out",
        s(&model),
        "--fast",
    ]);
    assert!(ok, "{stderr}");
    assert!(model.join("domain.pddl").exists());
}

#[test]
fn each_round_is_one_line_for_people() {
    let dir = workdir("lines");
    let data = dir.join("c.msgpack");
    let (ok, stdout, stderr) = parasym(&[
        "explore",
        "coffee",
        "--dataset",
        s(&data),
        "--budget",
        "600",
        "--initial",
        "300",
        "--round",
        "300",
        "--measure-runs",
        "5",
        "--fast",
    ]);
    assert!(ok, "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("round ")).collect();
    assert!(lines.len() >= 2, "{stderr}");
    assert!(
        lines[0].starts_with("round 0: 300 transitions, 0 symbols"),
        "{stderr}"
    );
    assert!(lines[0].ends_with("no data yet"), "{stderr}");
    assert!(stdout.contains(s(&data)), "{stdout}");
}

#[test]
fn bad_settings_and_goals_are_refused_by_name() {
    let dir = workdir("bad");
    let data = dir.join("x.msgpack");
    let cases: [(&[&str], &str); 4] = [
        (
            &["--goal", "nowhere > 1"],
            "--goal `nowhere > 1`: goal: unknown goal variable `nowhere`",
        ),
        (&["--goal", "wall1.phi >"], "--goal `wall1.phi >`"),
        (
            &["--target", "2"],
            "explore setting `target` = 2: must lie in (0, 1]",
        ),
        (
            &["--measure-runs", "0"],
            "explore setting `measure_runs` = 0",
        ),
    ];
    for (extra, message) in cases {
        let mut args = vec!["explore", "catapult", "--dataset", s(&data)];
        args.extend(extra);
        let (ok, _, stderr) = parasym(&args);
        assert!(!ok && stderr.contains(message), "{extra:?}: {stderr}");
        assert!(!data.exists(), "a refused run wrote {}", data.display());
    }
    // A dataset file of another domain is not resumed.
    let mut args = vec!["explore", "coffee", "--dataset", s(&data)];
    args.extend(["--budget", "300", "--initial", "300", "--fast"]);
    assert!(parasym(&args).0);
    let manifest = std::fs::read_to_string(dir.join("x.manifest.json")).unwrap();
    let (ok, _, stderr) = parasym(&["explore", "catapult", "--dataset", s(&data)]);
    assert!(!ok && stderr.contains(s(&data)), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(dir.join("x.manifest.json")).unwrap(),
        manifest
    );
}
