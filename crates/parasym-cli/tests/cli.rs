//! The `parasym` command: learn from a dataset file of another domain, plan, inspect, and the
//! errors a user sees for bad files and goals.
#![allow(clippy::unwrap_used, clippy::expect_used)]

// The cannon test environment is shared with the library's pipeline tests.
#[path = "../../parasym/tests/common/mod.rs"]
mod common;

mod run;

use std::path::{Path, PathBuf};

use run::{parasym, s};

fn workdir(name: &str) -> PathBuf {
    run::workdir("parasym-cli", name)
}

/// Writes `data` as `NAME.csv` with its manifest `NAME.json` in `dir`.
fn write_dataset(dir: &Path, name: &str, data: &pamdp_core::Dataset) -> (PathBuf, PathBuf) {
    let csv = dir.join(format!("{name}.csv"));
    let manifest = dir.join(format!("{name}.json"));
    pamdp_core::io::write_csv(data, &csv).unwrap();
    pamdp_core::io::Manifest::new(data.state_space(), data.skills())
        .write(&manifest)
        .unwrap();
    (csv, manifest)
}

/// `parasym learn DATA --manifest MANIFEST --out OUT` followed by `extra`.
fn learn(data: &Path, manifest: &Path, out: &Path, extra: &[&str]) -> (bool, String, String) {
    let mut args = vec!["learn", s(data), "--manifest", s(manifest), "--out", s(out)];
    args.extend_from_slice(extra);
    parasym(&args)
}

fn write_inputs(dir: &Path) -> (PathBuf, PathBuf) {
    write_dataset(dir, "cannon", &common::dataset(1_500, 3))
}

#[test]
fn learn_then_plan_then_inspect() {
    let dir = workdir("ok");
    let (csv, manifest) = write_inputs(&dir);
    let out = dir.join("model");
    let (ok, stdout, stderr) = learn(
        &csv,
        &manifest,
        &out,
        &["--eps", "0.3", "--min-samples", "10", "--fast", "--json"],
    );
    assert!(ok, "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert!(summary["symbols"].as_u64().unwrap() >= 2);
    // The floors learning used: the one given, and the auto preset's own.
    assert_eq!(summary["min_samples"], 10);
    assert_eq!(summary["min_partition_samples"], 3);
    for f in ["model.msgpack", "domain.pddl", "model.txt"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let model = out.join("model.msgpack");
    let problem = dir.join("problem.pddl");
    let (ok, stdout, stderr) = parasym(&[
        "plan",
        s(&model),
        "--goal",
        "target.down > 0.5",
        "--problem",
        s(&problem),
        "--json",
    ]);
    assert!(ok, "{stderr}");
    let plan: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let names = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&plan),
        [
            "closed_loop_success",
            "goal_operators",
            "images_per_step",
            "plan",
            "plan_seconds",
            "predicted_by",
            "predicted_open_loop_from_images",
            "predicted_open_loop_symbolic",
            "predicted_success",
            "theorem3_bound"
        ]
    );
    // The first number printed is the prediction for the plan as printed (from the images),
    // and the closed-loop policy's comes last, before the time.
    let text = stdout.trim();
    assert!(
        text.starts_with(r#"{"predicted_success":"#) && text.contains(r#""predicted_by":"images""#),
        "{text}"
    );
    assert_eq!(
        plan["predicted_success"],
        plan["predicted_open_loop_from_images"]
    );
    assert!(text.find("closed_loop_success") > text.find("predicted_open_loop_symbolic"));
    assert_eq!(
        names(&plan["plan"][0]),
        [
            "bound",
            "delta",
            "lipschitz",
            "operator",
            "skill",
            "theta_range",
            "tries"
        ]
    );
    assert_eq!(plan["plan"][0]["skill"], "fire");
    let range = plan["plan"][0]["theta_range"].as_array().unwrap();
    let (lo, hi) = (range[0][0].as_f64().unwrap(), range[1][0].as_f64().unwrap());
    assert!(lo >= 0.38 && hi <= 0.62, "[{lo}, {hi}]");
    // The plan's own chance, open loop, is a probability and at most the policy's, which may
    // also act again after a step that failed.
    let open = plan["predicted_open_loop_symbolic"].as_f64().unwrap();
    let closed = plan["closed_loop_success"].as_f64().unwrap();
    assert!((0.0..=closed + 1e-9).contains(&open), "{open} vs {closed}");
    // Each step says what its probabilities rest on and what bounds its θ choice; the total
    // is the steps' bounds summed, at most 1.
    let steps = plan["plan"].as_array().unwrap();
    assert!(
        steps.iter().all(|s| s["tries"].as_u64().unwrap() > 0),
        "{plan}"
    );
    let sum: f64 = steps.iter().map(|s| s["bound"].as_f64().unwrap()).sum();
    let total = plan["theorem3_bound"].as_f64().unwrap();
    assert!((total - sum.min(1.0)).abs() < 1e-12, "{plan}");
    // The written PPDDL solves to the same first action with the PPDDL planner.
    let (ok, stdout, stderr) = parasym(&[
        "solve",
        s(&out.join("domain.pddl")),
        s(&problem),
        "--objective",
        "maxprob",
        "--json",
    ]);
    assert!(ok, "{stderr}");
    let solved: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let op = plan["plan"][0]["operator"].as_str().unwrap();
    assert!(solved.to_string().contains(op), "{solved} should plan {op}");
    let (ok, stdout, _) = parasym(&["inspect", s(&model)]);
    assert!(ok);
    assert!(
        stdout.contains("symbols") && stdout.contains("fire(") && stdout.contains(" tries)"),
        "{stdout}"
    );
    // `--inter FROM NEXT`: Inter over θ of the plan's first step before itself (one line per
    // θ value after two header lines); an operator the model lacks is named.
    let (ok, stdout, stderr) = parasym(&[
        "inspect",
        s(&model),
        "--inter",
        op,
        op,
        "--points",
        "4",
        "--samples",
        "50",
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.starts_with(&format!("Inter({op}, θ, {op})")),
        "{stdout}"
    );
    assert_eq!(stdout.lines().count(), 2 + 4, "{stdout}");
    let (ok, _, stderr) = parasym(&["inspect", s(&model), "--inter", op, "nope"]);
    assert!(!ok && stderr.contains("no operator `nope`"), "{stderr}");
    let (ok, _, stderr) = parasym(&["inspect", s(&model), "--points", "4"]);
    assert!(!ok && stderr.contains("--inter"), "{stderr}");
    // `--image theta-kernel` predicts the same plan with the θ-conditional kernel image; an
    // unknown kind is refused by name.
    let (ok, stdout, stderr) = parasym(&[
        "plan",
        s(&model),
        "--goal",
        "target.down > 0.5",
        "--json",
        "--image",
        "theta-kernel",
    ]);
    assert!(ok, "{stderr}");
    let kernel: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(kernel["plan"], plan["plan"]);
    let p = kernel["predicted_success"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p), "{kernel}");
    let (ok, _, stderr) = parasym(&[
        "plan",
        s(&model),
        "--goal",
        "target.down > 0.5",
        "--image",
        "kde",
    ]);
    assert!(
        !ok && stderr.contains("--image") && stderr.contains("theta-kernel"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_files_and_goals_give_clear_errors() {
    let dir = workdir("bad");
    let (csv, manifest) = write_inputs(&dir);
    // A bad row: the error names the file, line and column.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[5] = "0,1,fire,0.5,five,0,6,1,-1,1";
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let (ok, _, stderr) = learn(&bad, &manifest, &dir.join("m"), &[]);
    assert!(!ok);
    assert!(
        stderr.contains("bad.csv:6:5") && stderr.contains("`five` is not a number"),
        "{stderr}"
    );
    // A manifest that does not parse.
    let broken = dir.join("broken.json");
    std::fs::write(&broken, "{ \"state_variables\": [").unwrap();
    let (ok, _, stderr) = parasym(&["learn", s(&csv), "--manifest", s(&broken)]);
    assert!(!ok && stderr.contains("broken.json"), "{stderr}");
    // Goals: an unknown variable, and one no symbol satisfies.
    let out = dir.join("model");
    assert!(
        learn(
            &csv,
            &manifest,
            &out,
            &["--eps", "0.3", "--min-samples", "10", "--fast"]
        )
        .0
    );
    let model = out.join("model.msgpack");
    let (ok, _, stderr) = parasym(&["plan", s(&model), "--goal", "target.height > 1"]);
    assert!(
        !ok && stderr.contains("unknown goal variable `target.height`"),
        "{stderr}"
    );
    let (ok, _, stderr) = parasym(&["plan", s(&model), "--goal", "target.down > 5"]);
    assert!(
        !ok && stderr.contains("no learned symbol satisfies"),
        "{stderr}"
    );
    let (ok, _, stderr) = parasym(&["plan", s(&model), "--goal", "target.down"]);
    assert!(
        !ok && stderr.contains("expected `variable < value`"),
        "{stderr}"
    );
    // A file that is not a model.
    let (ok, _, stderr) = parasym(&["plan", s(&csv), "--goal", "target.down > 0.5"]);
    assert!(!ok && stderr.contains("cannon.csv"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_coffee_preset_learns_the_task_and_plans_from_a_given_start() {
    use pamdp_core::Environment;
    let dir = workdir("coffee");
    let (csv, manifest) =
        write_dataset(&dir, "coffee", &domains::coffee::paper_dataset(1).unwrap());
    let out = dir.join("model");
    let (ok, _, stderr) = learn(
        &csv,
        &manifest,
        &out,
        &["--preset", "coffee", "--seed", "1"],
    );
    assert!(ok, "{stderr}");
    let model = out.join("model.msgpack");
    let mut env = domains::coffee::Coffee::new(domains::coffee::CoffeeParams::default()).unwrap();
    let start = env.reset(&mut pamdp_core::rng::rng(7));
    let start = start
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let goal = [
        "--goal",
        "button.pressed > 0.5",
        "--goal",
        "cup.area > 0.5",
        "--goal",
        "cup.x > 3.2",
    ];
    let mut args = vec!["plan", s(&model), "--json", "--start", &start];
    args.extend(goal);
    let (ok, stdout, stderr) = parasym(&args);
    assert!(ok, "{stderr}");
    let plan: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    let skills: Vec<&str> = plan["plan"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["skill"].as_str().unwrap())
        .collect();
    assert_eq!(
        skills,
        [
            "UnlockCabinet",
            "OpenCabinet",
            "PickPlaceCup",
            "PressButton"
        ]
    );
    // A start of the wrong length, and one with a value that is no number.
    let mut args = vec!["plan", s(&model), "--start", "1,2,3"];
    args.extend(goal);
    let (ok, _, stderr) = parasym(&args);
    assert!(
        !ok && stderr.contains("--start has 3 values") && stderr.contains("15 variables"),
        "{stderr}"
    );
    let mut values: Vec<&str> = start.split(',').collect();
    values[1] = "x";
    let bad = values.join(",");
    let mut args = vec!["plan", s(&model), "--start", &bad];
    args.extend(goal);
    let (ok, _, stderr) = parasym(&args);
    assert!(
        !ok && stderr.contains("--start value 2 (`cup.y`)"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_catapult_preset_counts_its_floors_per_ten_thousand_transitions() {
    let dir = workdir("floors");
    let (csv, manifest) = write_dataset(&dir, "cannon", &common::dataset(12_000, 3));
    let catapult = ["--preset", "catapult", "--fast"];
    let (ok, stdout, stderr) = learn(
        &csv,
        &manifest,
        &dir.join("json"),
        &[&catapult[..], &["--json"]].concat(),
    );
    assert!(ok, "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    // 100 and 20 per 10,000 transitions, rounded up.
    assert_eq!(summary["transitions"], 12_000);
    assert_eq!(summary["min_samples"], 120);
    assert_eq!(summary["min_partition_samples"], 24);
    let (ok, _, stderr) = learn(&csv, &manifest, &dir.join("text"), &catapult);
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("note: --preset catapult: DBSCAN min 120 and partitions of 24 or more for 12000 transitions"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
