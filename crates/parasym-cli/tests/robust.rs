//! The `parasym` command on bad input: model files whose parts disagree, files of another
//! kind, failed `learn` runs that must keep the previous model, concurrent runs into one
//! folder, user errors under `RUST_BACKTRACE=1`, a `--start` outside the data, an unreachable
//! goal. Each must give the right result or one message naming the input and exit 1.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../parasym/tests/common/mod.rs"]
mod common;

mod cli_common;
use cli_common::{Out, inputs, learn_args, model, parasym, run, s, workdir};

use std::path::Path;
use std::process::Command;

use pamdp_core::{Literal, SkillId, StateSpace, SymbolId};
use parasym::pipeline::Learned;

/// A user error: exit code 1, one `error:` line naming `needle`, no panic.
fn refused(out: &Out, needle: &str) {
    assert_eq!(
        out.code,
        Some(1),
        "stdout: {}\nstderr: {}",
        out.stdout,
        out.stderr
    );
    assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
    assert!(out.stderr.starts_with("error: "), "{}", out.stderr);
    assert!(
        out.stderr.contains(needle),
        "`{needle}` not in: {}",
        out.stderr
    );
}

fn learned() -> Learned {
    parasym::model::load(model()).unwrap()
}

/// Saves an altered copy of the model and checks that `plan` and `inspect` refuse it with
/// `message`, naming the file.
fn refuses_altered(name: &str, alter: impl FnOnce(&mut Learned), message: &str) {
    let mut l = learned();
    alter(&mut l);
    let path = workdir(&format!("alt-{name}")).join("bad.msgpack");
    parasym::model::save(&l, &path).unwrap();
    let want = format!("{}: {message}", path.display());
    let plan = parasym(&[
        "plan",
        s(&path),
        "--goal",
        "target.down > 0.5",
        "--start=5,0",
    ]);
    refused(&plan, &want);
    refused(&parasym(&["inspect", s(&path)]), &want);
    // And the library says the same, as a typed error.
    assert!(matches!(
        parasym::model::load(&path),
        Err(parasym::pipeline::Error::Core(
            pamdp_core::Error::Format { .. }
        ))
    ));
}

#[test]
fn the_learned_model_passes_its_own_checks() {
    let l = learned();
    parasym::model::validate(&l, "m").unwrap();
    assert!(!l.model.operators.is_empty() && !l.partitions.is_empty());
}

#[test]
fn an_operator_running_a_skill_past_the_list_is_refused() {
    refuses_altered(
        "op-skill",
        |l| l.model.operators[0].skill = SkillId(9),
        "operator 0 (`p0-c0`) runs skill 9, but the model has 2 skill(s)",
    );
}

#[test]
fn a_precondition_naming_a_symbol_past_the_list_is_refused() {
    refuses_altered(
        "pre",
        |l| {
            l.model.operators[0]
                .precondition
                .push(Literal::pos(SymbolId(99)))
        },
        "operator 0 (`p0-c0`)'s precondition names symbol 99, but the model has 2 symbol(s)",
    );
}

#[test]
fn a_start_symbol_past_the_list_is_refused() {
    refuses_altered(
        "start",
        |l| l.start_symbols.push(SymbolId(99)),
        "the start state names symbol 99, but the model has",
    );
}

#[test]
fn an_outcome_symbol_past_the_list_is_refused() {
    refuses_altered(
        "add",
        |l| l.model.operators[0].outcomes[0].add.push(SymbolId(99)),
        "operator 0 (`p0-c0`), outcome 0 names symbol 99, but the model has 2 symbol(s)",
    );
}

#[test]
fn a_factor_variable_past_the_state_is_refused() {
    refuses_altered(
        "factor",
        |l| l.factors[0].variables.push(5),
        "factor 0 speaks of state variable 5, but the state has 2 variable(s)",
    );
}

#[test]
fn a_shortened_skill_list_is_refused() {
    refuses_altered(
        "skills",
        |l| {
            l.skills.pop();
        },
        "the symbolic model names 2 skill(s) [fire, lift], the model file has 1 [fire]",
    );
}

#[test]
fn a_shortened_state_space_is_refused() {
    refuses_altered(
        "space",
        |l| l.state_space = StateSpace::new(["target.x"]).unwrap(),
        "symbol 0 (`symbol_0`) speaks of state variable 1, but the state has 1 variable(s)",
    );
}

#[test]
fn a_grounding_of_the_wrong_width_is_refused() {
    refuses_altered(
        "grounding",
        |l| {
            let g = &mut l.groundings[0];
            assert_ne!(g.samples.nrows(), g.samples.ncols());
            g.samples = g.samples.t().to_owned();
        },
        "the grounding of symbol 0 has ",
    );
}

#[test]
fn missing_groundings_are_refused() {
    refuses_altered(
        "groundings",
        |l| {
            l.groundings.pop();
        },
        "1 grounding(s) for 2 symbol(s)",
    );
}

#[test]
fn an_outcome_sample_outside_its_partition_is_refused() {
    refuses_altered(
        "samples",
        |l| {
            l.partitions[0].partition.outcomes[0]
                .samples
                .push(usize::MAX)
        },
        "partition 0, outcome 0 holds sample 18446744073709551615, which is not among the partition's",
    );
}

#[test]
fn an_operator_partition_past_the_list_is_refused() {
    refuses_altered(
        "op-part",
        |l| l.model.operators[0].partitions.push(999),
        "operator 0 (`p0-c0`) was built from partition 999, but the model has 2 partition(s)",
    );
}

#[test]
fn an_operator_theta_range_of_the_wrong_width_is_refused() {
    refuses_altered(
        "range",
        |l| {
            assert_eq!(l.model.operators[0].skill, SkillId(0));
            l.model.operators[0].theta_range =
                pamdp_core::ThetaRange::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        },
        "operator 0 (`p0-c0`) (skill `fire`): θ range has 2 lower and 2 upper bound(s); the skill has 1 θ \
         dimension(s)",
    );
}

#[test]
fn files_of_another_kind_say_what_they_are_not() {
    let dir = workdir("foreign");
    let empty = dir.join("empty.msgpack");
    std::fs::write(&empty, b"").unwrap();
    refused(
        &parasym(&["inspect", s(&empty)]),
        &format!(
            "{}: not a parasym model file: the file is empty",
            empty.display()
        ),
    );
    let (csv, _) = inputs();
    refused(
        &parasym(&["plan", s(csv), "--goal", "target.down > 0.5"]),
        "not a parasym model file: it is text, not MessagePack (it begins `episode,step,skill,theta0,",
    );
    let data = dir.join("data.msgpack");
    pamdp_core::io::write_msgpack(&common::dataset(50, 1), &data).unwrap();
    refused(
        &parasym(&["inspect", s(&data)]),
        "not a parasym model file: its format is `parasym-dataset`, not `parasym-model`",
    );
}

#[test]
fn user_errors_print_one_message_even_with_rust_backtrace() {
    let missing = std::env::temp_dir().join("parasym-robust-no-such-model.msgpack");
    for bt in ["1", "full"] {
        let out = run(
            &["plan", s(&missing), "--goal", "x > 1"],
            &[("RUST_BACKTRACE", bt), ("RUST_LIB_BACKTRACE", bt)],
        );
        refused(
            &out,
            "parasym-robust-no-such-model.msgpack: No such file or directory",
        );
        assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
        assert!(
            !out.stderr.to_lowercase().contains("backtrace"),
            "{}",
            out.stderr
        );
    }
}

fn snapshot(out: &Path) -> Vec<Vec<u8>> {
    ["model.msgpack", "domain.pddl", "model.txt"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect()
}

/// The names in `dir` other than `keep`: temporary folders left behind.
fn leftovers(dir: &Path, keep: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()) && !n.ends_with(".lock"))
        .collect()
}

#[test]
fn a_failed_learn_keeps_the_previous_model() {
    let (csv, manifest) = inputs();
    let dir = workdir("keep");
    let out = dir.join("model");
    let r = parasym(&learn_args(csv, manifest, &out));
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let before = snapshot(&out);
    // A domain name PPDDL refuses.
    let mut args = learn_args(csv, manifest, &out);
    args.extend(["--name", "my robot"]);
    refused(&parasym(&args), "--name `my robot`");
    assert_eq!(snapshot(&out), before);
    // A bad row.
    let bad = dir.join("bad.csv");
    let text = std::fs::read_to_string(csv).unwrap();
    std::fs::write(&bad, text.replacen("fire,", "fire,nope", 1)).unwrap();
    refused(&parasym(&learn_args(&bad, manifest, &out)), "bad.csv:2:");
    assert_eq!(snapshot(&out), before);
    // A header-only file, named.
    let empty = dir.join("empty.csv");
    std::fs::write(&empty, text.lines().next().unwrap()).unwrap();
    refused(
        &parasym(&learn_args(&empty, manifest, &out)),
        &format!("{}: the dataset has no rows", empty.display()),
    );
    assert_eq!(snapshot(&out), before);
    // Settings a stage refuses.
    let mut args = learn_args(csv, manifest, &out);
    let at = args.iter().position(|a| *a == "--eps").unwrap();
    args[at] = "--eps=-1";
    args.remove(at + 1);
    refused(&parasym(&args), "partition settings");
    assert_eq!(snapshot(&out), before);
    // A folder holding a file learn did not write is not replaced.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &out)),
        "holds `notes.txt`, which `parasym learn` does not write",
    );
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    assert_eq!(snapshot(&out), before);
    // --out naming a file.
    let file = dir.join("a-file");
    std::fs::write(&file, "keep me").unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &file)),
        "is a file, not a folder",
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"keep me");
    assert_eq!(
        leftovers(&dir, &["model", "bad.csv", "empty.csv", "a-file"]),
        Vec::<String>::new()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn learn_reads_msgpack_in_any_case_and_names_a_manifest_difference() {
    let (_, manifest) = inputs();
    let dir = workdir("mp");
    let data = dir.join("cannon.MPK");
    pamdp_core::io::write_msgpack(&common::dataset(600, 3), &data).unwrap();
    let out = dir.join("model");
    let r = parasym(&learn_args(&data, manifest, &out));
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(out.join("model.msgpack").exists());
    let other = dir.join("other.json");
    std::fs::write(
        &other,
        r#"{"state_variables": ["target.x", "target.up"], "skills": [{"name": "fire", "parameters": [{"name": "angle", "lower": 0, "upper": 1}]}, {"name": "lift"}]}"#,
    )
    .unwrap();
    refused(
        &parasym(&learn_args(&data, &other, &out)),
        "the dataset differs from the manifest: state variable 2 is `target.down` in the dataset but `target.up` in the manifest",
    );
    let txt = dir.join("cannon.txt");
    std::fs::write(&txt, "x").unwrap();
    refused(
        &parasym(&learn_args(&txt, manifest, &out)),
        "unknown extension `.txt`",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_start_outside_the_data_is_warned_about() {
    let model = model();
    let r = parasym(&[
        "plan",
        s(model),
        "--goal",
        "target.down > 0.5",
        "--start=1e300,0",
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr
            .starts_with("warning: --start `target.x` = 1000000000000000000000000000000000"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("lies outside the data's range ["),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("target.down"), "{}", r.stderr);
    // Inside the data: no warning.
    let r = parasym(&[
        "plan",
        s(model),
        "--goal",
        "target.down > 0.5",
        "--start=5,0",
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert_eq!(r.stderr, "");
}

#[test]
fn an_unreachable_goal_exits_non_zero_saying_so() {
    let mut l = learned();
    // No operator, and no kept tries from which plan could make goal operators.
    l.model.operators.clear();
    l.images = None;
    let path = workdir("unreachable").join("m.msgpack");
    parasym::model::save(&l, &path).unwrap();
    refused(
        &parasym(&["plan", s(&path), "--goal", "target.down > 0.5"]),
        "unreachable: no plan reaches the goal target.down > 0.5 from the data's start states",
    );
}

/// Whether the three files in `out` are one run's set: the description and the PPDDL are those
/// of the model file. Returns the model's name.
fn consistent(out: &Path) -> String {
    let l = parasym::model::load(&out.join("model.msgpack")).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("model.txt")).unwrap(),
        parasym::inspect::describe(&l)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("domain.pddl")).unwrap(),
        ppddl::write_domain(&l.model).unwrap()
    );
    l.model.name
}

fn race(pairs: usize) {
    let (csv, manifest) = inputs();
    let dir = workdir(&format!("race-{pairs}"));
    let out = dir.join("model");
    let mut winners = std::collections::BTreeMap::new();
    for _ in 0..pairs {
        let spawn = |name: &str, seed: &str| {
            let mut args = learn_args(csv, manifest, &out);
            args.extend(["--name", name, "--seed", seed]);
            Command::new(env!("CARGO_BIN_EXE_parasym"))
                .args(&args)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (a, b) = (spawn("alpha", "1"), spawn("beta", "2"));
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        *winners.entry(consistent(&out)).or_insert(0) += 1;
        assert_eq!(leftovers(&dir, &["model"]), Vec::<String>::new());
    }
    println!("{pairs} pairs: last writer {winners:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// 50 pairs of concurrent runs (a few seconds with the tiny dataset and `--fast`).
#[test]
fn fifty_pairs_of_concurrent_learns_leave_whole_sets() {
    race(50);
}

#[test]
fn goal_typos_are_named() {
    let model = model();
    refused(
        &parasym(&["plan", s(model), "--goal", "target.down => 0.5"]),
        "goal: `target.down => 0.5`: `=>` is not a comparison; use <, <=, > or >=",
    );
    refused(
        &parasym(&["plan", s(model), "--goal", "target.height > 1"]),
        "unknown goal variable `target.height`; the state variables are target.x, target.down",
    );
}

#[test]
fn cuts_are_chosen_by_name() {
    let (csv, manifest) = inputs();
    let dir = workdir("cuts");
    for cuts in ["none", "pairs", "outcomes", "both"] {
        let out = dir.join(cuts);
        let mut args = learn_args(csv, manifest, &out);
        args.extend(["--cuts", cuts]);
        let r = parasym(&args);
        assert_eq!(r.code, Some(0), "--cuts {cuts}: {}", r.stderr);
        if cuts == "none" {
            let text = std::fs::read_to_string(out.join("model.txt")).unwrap();
            assert!(!text.contains("cut "), "--cuts none cut: {text}");
        }
    }
    let bad = dir.join("bad");
    let mut args = learn_args(csv, manifest, &bad);
    args.extend(["--cuts", "some"]);
    // A usage error (clap's exit code 2), naming the value and the choices.
    let r = parasym(&args);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(
        r.stderr
            .contains("invalid value 'some' for '--cuts <CUTS>'")
            && r.stderr.contains("both, pairs, outcomes, none"),
        "{}",
        r.stderr
    );
}

#[test]
fn images_of_another_state_space_are_refused() {
    let skills = vec![pamdp_core::Skill::new("a", pamdp_core::ParameterSpace::none()).unwrap()];
    let t = pamdp_core::Transition {
        episode: 0,
        step: 0,
        skill: SkillId(0),
        theta: vec![],
        before: vec![0.0, 0.0, 0.0],
        after: vec![1.0, 0.0, 0.0],
        reward: -1.0,
        executed: true,
    };
    let space = StateSpace::new(["a", "b", "c"]).unwrap();
    let other = pamdp_core::Dataset::from_transitions(space, skills, &[t]).unwrap();
    refuses_altered(
        "images",
        |l| {
            l.images = Some(parasym::pipeline::images::Images::from_dataset(
                &other, None, 1,
            ))
        },
        "the images (the data's tries a plan is carried through): they keep states of 3 \
         variable(s), the model's state has 2",
    );
}
