//! The second round of bad input (issue 26): output paths that are devices, links, inputs or
//! read-only; `--out` folders holding other things at any depth, `m/.`, left-overs of stopped
//! runs; data with outliers, repeated steps and broken episodes; datasets that cannot give a
//! model; names goals cannot write; special and UTF-16 input files; a closed standard output;
//! models whose outcome probabilities sum past 1; long goals. Each checks the exact message,
//! warning or outcome.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../../parasym/tests/common/mod.rs"]
mod common;

mod cli_common;
use cli_common::{Out, inputs, learn_args, model, parasym, s, workdir};

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Exit 1 with exactly `message` as the one `error:` line.
fn refused(out: &Out, message: &str) {
    assert_eq!(
        (out.code, out.stderr.as_str()),
        (Some(1), format!("error: {message}\n").as_str()),
        "stdout: {}",
        out.stdout
    );
}

fn ok(out: &Out) {
    assert_eq!(out.code, Some(0), "{}", out.stderr);
}

fn plan_to(problem: &Path) -> Out {
    parasym(&[
        "plan",
        s(model()),
        "--goal",
        "target.down > 0.5",
        "--problem",
        s(problem),
    ])
}

#[test]
fn problem_outputs_that_are_no_regular_file_are_refused_before_planning() {
    let dir = workdir("problem");
    refused(
        &plan_to(Path::new("/dev/null")),
        "--problem /dev/null is a character device; it is written only to a regular file or a \
         new path",
    );
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    refused(
        &plan_to(&dir),
        &format!(
            "--problem {} is a folder; it is written only to a regular file or a new path",
            dir.display()
        ),
    );
    let before = std::fs::read(model()).unwrap();
    refused(
        &plan_to(model()),
        &format!(
            "--problem {0} is the file this command reads ({0}); choose another path",
            model().display()
        ),
    );
    // A hard link is the same file under another name.
    let hard = dir.join("hard.msgpack");
    std::fs::hard_link(model(), &hard).unwrap();
    refused(
        &plan_to(&hard),
        &format!(
            "--problem {} is the file this command reads ({}); choose another path",
            hard.display(),
            model().display()
        ),
    );
    assert_eq!(std::fs::read(model()).unwrap(), before);
    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    refused(
        &plan_to(&fifo),
        &format!(
            "--problem {} is a FIFO (named pipe); it is written only to a regular file or a new \
             path",
            fifo.display()
        ),
    );
    let locked = dir.join("locked.pddl");
    std::fs::write(&locked, "mine").unwrap();
    let mut perms = std::fs::metadata(&locked).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&locked, perms).unwrap();
    refused(
        &plan_to(&locked),
        &format!(
            "--problem {} is read-only; it is left as it is",
            locked.display()
        ),
    );
    assert_eq!(std::fs::read(&locked).unwrap(), b"mine");
    let missing = dir.join("no-such-folder").join("p.pddl");
    refused(
        &plan_to(&missing),
        &format!(
            "--problem {}: the folder {} does not exist",
            missing.display(),
            dir.join("no-such-folder").display()
        ),
    );
}

use std::os::unix::fs::FileTypeExt as _;

#[test]
fn a_problem_output_that_is_a_link_is_written_through() {
    let dir = workdir("link");
    let target = dir.join("real.pddl");
    let link = dir.join("link.pddl");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    refused(
        &plan_to(&link),
        &format!(
            "--problem {} is a symbolic link to a file that does not exist, or through a folder \
             that does not; name the file itself",
            link.display()
        ),
    );
    std::fs::write(&target, "old").unwrap();
    ok(&plan_to(&link));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(
        text.starts_with("(define (problem learned-problem)"),
        "{text}"
    );
    // A new path is written as usual.
    let fresh = dir.join("fresh.pddl");
    ok(&plan_to(&fresh));
    assert!(std::fs::read_to_string(&fresh).unwrap().contains("(:goal"));
}

fn snapshot(out: &Path) -> Vec<Vec<u8>> {
    ["model.msgpack", "domain.pddl", "model.txt"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect()
}

/// The names in `dir` besides lock files.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".lock"))
        .collect();
    v.sort();
    v
}

#[test]
fn out_folders_holding_anything_else_at_any_depth_are_refused() {
    let (csv, manifest) = inputs();
    let dir = workdir("out");
    let out = dir.join("m");
    ok(&parasym(&learn_args(csv, manifest, &out)));
    assert_eq!(
        names(&out),
        [
            ".parasym-model",
            "domain.pddl",
            "model.msgpack",
            "model.txt"
        ]
    );
    let before = snapshot(&out);
    // A folder named like an output, holding a user's file.
    std::fs::remove_file(out.join("model.txt")).unwrap();
    std::fs::create_dir(out.join("model.txt")).unwrap();
    std::fs::write(out.join("model.txt").join("notes"), "mine").unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &out)),
        &format!(
            "--out {} holds `model.txt`, a folder (with `model.txt/notes` in it), which `parasym \
             learn` does not write; the folder is replaced whole, so choose another --out or move \
             it away",
            out.display()
        ),
    );
    assert_eq!(
        std::fs::read(out.join("model.txt").join("notes")).unwrap(),
        b"mine"
    );
    std::fs::remove_dir_all(out.join("model.txt")).unwrap();
    std::fs::write(out.join("model.txt"), &before[2]).unwrap();
    // A folder without the marker: not one parasym wrote.
    let plain = dir.join("plain");
    std::fs::create_dir(&plain).unwrap();
    std::fs::write(plain.join("model.txt"), "my notes").unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &plain)),
        &format!(
            "--out {} holds files but not the marker `.parasym-model` that `parasym learn` \
             writes, so it is not replaced; choose another --out, or empty it",
            plain.display()
        ),
    );
    assert_eq!(std::fs::read(plain.join("model.txt")).unwrap(), b"my notes");
    // The dataset's own folder.
    refused(
        &parasym(&learn_args(csv, manifest, csv.parent().unwrap())),
        &format!(
            "--out {} holds {}, which this command reads; the folder is replaced whole, so \
             choose another --out",
            csv.parent().unwrap().display(),
            csv.display()
        ),
    );
    // `m/.` is `m`; `..` names no folder of its own.
    let dotted = format!("{}/.", out.display());
    ok(&parasym(&learn_args(csv, manifest, Path::new(&dotted))));
    assert_eq!(names(&dir), ["m", "plain"]);
    let up = format!("{}/..", out.display());
    refused(
        &parasym(&learn_args(csv, manifest, Path::new(&up))),
        &format!("--out {up}: name the folder itself (not `.`, `..` or `/`)"),
    );
}

#[test]
fn a_read_only_out_folder_stays_as_it_is() {
    use std::os::unix::fs::PermissionsExt as _;
    let (csv, manifest) = inputs();
    let dir = workdir("readonly");
    let out = dir.join("m");
    ok(&parasym(&learn_args(csv, manifest, &out)));
    let before = snapshot(&out);
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o555)).unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &out)),
        &format!(
            "--out {} is read-only, so it is left as it is",
            out.display()
        ),
    );
    let meta = std::fs::metadata(&out).unwrap();
    assert_eq!(meta.permissions().mode() & 0o777, 0o555);
    assert_eq!(snapshot(&out), before);
    assert_eq!(names(&dir), ["m"]);
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o755)).unwrap();
    // A read-only file in it, too.
    let file = out.join("domain.pddl");
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o444)).unwrap();
    refused(
        &parasym(&learn_args(csv, manifest, &out)),
        &format!(
            "--out {}: `domain.pddl` is read-only, so the folder is left as it is",
            out.display()
        ),
    );
    assert_eq!(snapshot(&out), before);
}

#[test]
fn leftovers_of_stopped_runs_are_recovered_or_removed_and_said() {
    let (csv, manifest) = inputs();
    let dir = workdir("leftover");
    let out = dir.join("m");
    ok(&parasym(&learn_args(csv, manifest, &out)));
    let before = snapshot(&out);
    // Stopped between moving the old folder aside and the new one in (an older build), and
    // another stopped while writing: process ids that run no process.
    let aside = dir.join(".m.old-4000000-0");
    std::fs::rename(&out, &aside).unwrap();
    let unfinished = dir.join(".m.new-4000001-2");
    std::fs::create_dir(&unfinished).unwrap();
    std::fs::write(unfinished.join("model.txt"), "half").unwrap();
    let r = parasym(&["inspect", s(&out.join("model.msgpack"))]);
    ok(&r);
    assert_eq!(
        r.stderr,
        format!(
            "warning: {0} was missing: put back the previous model from .m.old-4000000-0, left \
             by a run (process 4000000) stopped while it replaced the folder\nwarning: removed \
             .m.new-4000001-2 beside {0}: the unfinished output of a run that was stopped \
             (process 4000001)\n",
            out.display()
        )
    );
    assert_eq!(snapshot(&out), before);
    assert_eq!(names(&dir), ["m"]);
    // learn cleans up before learning.
    std::fs::create_dir(dir.join(".m.new-4000002-0")).unwrap();
    let r = parasym(&learn_args(csv, manifest, &out));
    ok(&r);
    assert_eq!(
        r.stderr,
        format!(
            "warning: removed .m.new-4000002-0 beside {}: the unfinished output of a run that \
             was stopped (process 4000002)\n",
            out.display()
        )
    );
    assert_eq!(names(&dir), ["m"]);
}

#[test]
fn a_closed_standard_output_is_an_error() {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "'{}' inspect '{}' >&-",
            env!("CARGO_BIN_EXE_parasym"),
            model().display()
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "error: standard output is closed, so nothing this command prints can be read\n"
    );
    // Into /dev/null is fine.
    let out = Command::new(env!("CARGO_BIN_EXE_parasym"))
        .args(["inspect", s(model())])
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(out.success());
}

#[test]
fn special_and_utf16_inputs_are_refused_before_they_are_read() {
    let (csv, manifest) = inputs();
    let dir = workdir("special");
    let out = dir.join("m");
    // Devices behind names with the right extension.
    let zero = dir.join("zero.csv");
    std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
    refused(
        &parasym(&learn_args(&zero, manifest, &out)),
        &format!(
            "{}: is a character device, not a regular file; give a file to read",
            zero.display()
        ),
    );
    let random = dir.join("random.msgpack");
    std::os::unix::fs::symlink("/dev/urandom", &random).unwrap();
    refused(
        &parasym(&learn_args(&random, manifest, &out)),
        &format!(
            "{}: is a character device, not a regular file; give a file to read",
            random.display()
        ),
    );
    refused(
        &parasym(&learn_args(csv, Path::new("/dev/zero"), &out)),
        "/dev/zero: is a character device, not a regular file; give a file to read",
    );
    let fifo = dir.join("fifo.csv");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    refused(
        &parasym(&learn_args(&fifo, manifest, &out)),
        &format!(
            "{}: is a FIFO (named pipe), not a regular file; give a file to read",
            fifo.display()
        ),
    );
    refused(
        &parasym(&["solve", "/dev/zero"]),
        "reading /dev/zero: /dev/zero: is a character device, not a regular file; give a file \
         to read",
    );
    refused(
        &parasym(&["inspect", "/dev/urandom"]),
        "/dev/urandom: is a character device, not a regular file; give a file to read",
    );
    refused(
        &parasym(&["inspect", s(&dir)]),
        &format!(
            "{}: is a folder, not a regular file; give a file to read",
            dir.display()
        ),
    );
    // UTF-16, with and without a byte-order mark.
    let text = std::fs::read_to_string(csv).unwrap();
    let utf16: Vec<u8> = text.encode_utf16().flat_map(u16::to_le_bytes).collect();
    let with_bom = dir.join("bom.csv");
    std::fs::write(&with_bom, [&[0xFF, 0xFE][..], &utf16].concat()).unwrap();
    refused(
        &parasym(&learn_args(&with_bom, manifest, &out)),
        &format!(
            "{}: not a dataset CSV file: it is UTF-16 text; save it as UTF-8",
            with_bom.display()
        ),
    );
    let bare = dir.join("bare.csv");
    std::fs::write(&bare, &utf16).unwrap();
    refused(
        &parasym(&learn_args(&bare, manifest, &out)),
        &format!(
            "{}: not a dataset CSV file: it looks like UTF-16 text without a byte-order mark (a \
             NUL byte at offset 1); save it as UTF-8",
            bare.display()
        ),
    );
    let json16 = dir.join("m16.json");
    let m = std::fs::read_to_string(manifest).unwrap();
    let m16: Vec<u8> = m.encode_utf16().flat_map(u16::to_le_bytes).collect();
    std::fs::write(&json16, [&[0xFF, 0xFE][..], &m16].concat()).unwrap();
    refused(
        &parasym(&learn_args(csv, &json16, &out)),
        &format!("{}: it is UTF-16 text; save it as UTF-8", json16.display()),
    );
    assert!(!out.exists());
}

/// A CSV dataset of the cannon with `edit` applied to its lines (0 is the header).
fn edited(name: &str, edit: impl FnOnce(&mut Vec<String>)) -> PathBuf {
    let (csv, _) = inputs();
    let mut lines: Vec<String> = std::fs::read_to_string(csv)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    edit(&mut lines);
    let path = workdir(name).join("data.csv");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

fn field(line: &str, k: usize) -> String {
    line.split(',').nth(k).unwrap().to_string()
}

fn set_field(line: &mut String, k: usize, value: &str) {
    let mut f: Vec<String> = line.split(',').map(String::from).collect();
    f[k] = value.into();
    *line = f.join(",");
}

#[test]
fn an_outlier_is_named_and_left_out_and_the_skill_stays() {
    let (_, manifest) = inputs();
    // Column 7 is s'.target.x (episode, step, skill, theta0, s.x, s.down, s'.x, ...).
    let data = edited("outlier", |l| {
        assert_eq!(field(&l[0], 6), "s'.target.x");
        let row = (1..l.len()).find(|&i| field(&l[i], 2) == "fire").unwrap() + 40;
        set_field(&mut l[row], 6, "1000000");
    });
    let out = data.parent().unwrap().join("m");
    let r = parasym(&learn_args(&data, manifest, &out));
    ok(&r);
    let warning = r.stderr.lines().next().unwrap();
    assert!(
        warning.starts_with(&format!("warning: {}: row ", data.display()))
            && warning.contains(", column s'.target.x: 1000000 is an outlier (")
            && warning.ends_with("and no other reading near it): the row is left out of learning"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("changed nothing"), "{}", r.stderr);
    assert!(r.stdout.contains("from 599 transitions"), "{}", r.stdout);
    let p = parasym(&[
        "plan",
        s(&out.join("model.msgpack")),
        "--goal",
        "target.down > 0.5",
    ]);
    ok(&p);
    assert!(p.stdout.contains("fire("), "{}", p.stdout);
    // Kept when asked.
    let mut args = learn_args(&data, manifest, &out);
    args.push("--keep-outliers");
    let r = parasym(&args);
    ok(&r);
    assert!(r.stderr.contains("kept (--keep-outliers)"), "{}", r.stderr);
    assert!(r.stdout.contains("from 600 transitions"), "{}", r.stdout);
}

#[test]
fn repeated_steps_conflicting_starts_and_broken_chains_are_warned_about() {
    let (_, manifest) = inputs();
    let run = |data: &Path| {
        let r = parasym(&learn_args(
            data,
            manifest,
            &data.parent().unwrap().join("m"),
        ));
        ok(&r);
        r.stderr
    };
    let dup = edited("dup", |l| {
        let again = l[5].clone();
        l.insert(6, again);
    });
    let (ep, st) = {
        let text = std::fs::read_to_string(&dup).unwrap();
        let line = text.lines().nth(5).unwrap().to_string();
        (field(&line, 0), field(&line, 1))
    };
    assert_eq!(
        run(&dup).lines().next().unwrap(),
        format!(
            "warning: {}: rows 5 and 6 are both episode {ep}, step {st} (the same row twice); \
             both are used",
            dup.display()
        )
    );
    let start = edited("start", |l| {
        assert_eq!(field(&l[1], 1), "0");
        let mut other = l[1].clone();
        set_field(&mut other, 4, "5.3");
        l.insert(2, other);
    });
    let ep = field(
        std::fs::read_to_string(&start)
            .unwrap()
            .lines()
            .nth(1)
            .unwrap(),
        0,
    );
    assert_eq!(
        run(&start).lines().next().unwrap(),
        format!(
            "warning: {}: rows 1 and 2 are both episode {ep}, step 0 (two different rows); both \
             are used",
            start.display()
        )
    );
    // Every row's s′ moved: no row starts where the one before it ended.
    let broken = edited("chain", |l| {
        for line in l.iter_mut().skip(1) {
            let x: f64 = field(line, 6).parse().unwrap();
            set_field(line, 6, &format!("{:?}", x + 0.001));
        }
    });
    // The first five are named, the rest counted.
    let text = run(&broken);
    let lines: Vec<&str> = text.lines().collect();
    for line in &lines[..5] {
        assert!(
            line.starts_with(&format!("warning: {}: episode ", broken.display()))
                && line.contains("does not start where row"),
            "{text}"
        );
    }
    assert!(lines[4].ends_with(" more such pair(s)"), "{text}");
}

fn csv_of(name: &str, header: &str, rows: &[&str]) -> PathBuf {
    let path = workdir(name).join("data.csv");
    std::fs::write(&path, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    path
}

fn manifest_of(dir: &Path, json: &str) -> PathBuf {
    let path = dir.join("manifest.json");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn datasets_that_cannot_give_a_model_say_why_in_one_line() {
    let one = r#"{"state_variables": ["x"], "skills": [{"name": "a"}]}"#;
    let header = "episode,step,skill,s.x,s'.x,reward,executed";
    // No row executed.
    let data = csv_of("none-ran", header, &["0,0,a,1,1,0,0", "1,0,a,2,2,0,0"]);
    let m = manifest_of(data.parent().unwrap(), one);
    refused(
        &parasym(&[
            "learn",
            s(&data),
            "--manifest",
            s(&m),
            "--out",
            s(&data.with_extension("m")),
        ]),
        &format!(
            "{}: the dataset cannot give a model: none of the 2 row(s) has executed = 1: no \
             skill ever ran, so there is no effect to learn from",
            data.display()
        ),
    );
    // A single transition.
    let data = csv_of("single", header, &["0,0,a,1,2,0,1"]);
    let m = manifest_of(data.parent().unwrap(), one);
    refused(
        &parasym(&[
            "learn",
            s(&data),
            "--manifest",
            s(&m),
            "--out",
            s(&data.with_extension("m")),
        ]),
        &format!(
            "{}: the dataset cannot give a model: only 1 of the 1 row(s) has executed = 1: \
             learning needs skills that ran several times",
            data.display()
        ),
    );
    // No state variables.
    let data = csv_of(
        "no-vars",
        "episode,step,skill,reward,executed",
        &["0,0,a,0,1", "0,1,a,0,1"],
    );
    let m = manifest_of(
        data.parent().unwrap(),
        r#"{"state_variables": [], "skills": [{"name": "a"}]}"#,
    );
    refused(
        &parasym(&[
            "learn",
            s(&data),
            "--manifest",
            s(&m),
            "--out",
            s(&data.with_extension("m")),
        ]),
        &format!(
            "{}: the dataset cannot give a model: the manifest names no state variables, so \
             there is nothing for symbols to describe",
            data.display()
        ),
    );
    // 1,000 random state variables: no effect is seen twice.
    let dir = workdir("random");
    let vars: Vec<String> = (0..1000).map(|i| format!("v{i}")).collect();
    let mut text = String::from("episode,step,skill");
    for p in ["s.", "s'."] {
        for v in &vars {
            text.push_str(&format!(",{p}{v}"));
        }
    }
    text.push_str(",reward,executed\n");
    let mut x: u64 = 7;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    for row in 0..40 {
        text.push_str(&format!("{row},0,a"));
        for _ in 0..2000 {
            text.push_str(&format!(",{:.6}", next()));
        }
        text.push_str(",0,1\n");
    }
    let data = dir.join("data.csv");
    std::fs::write(&data, text).unwrap();
    let m = manifest_of(
        &dir,
        &format!(
            r#"{{"state_variables": {}, "skills": [{{"name": "a"}}]}}"#,
            serde_json::to_string(&vars).unwrap()
        ),
    );
    let r = parasym(&[
        "learn",
        s(&data),
        "--manifest",
        s(&m),
        "--out",
        s(&dir.join("m")),
    ]);
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr.starts_with(
            "error: model: the dataset cannot give a model: no skill has an effect seen often \
             enough to learn (skill `a`"
        ),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("ShapeError"), "{}", r.stderr);
}

#[test]
fn variable_names_goals_cannot_write_are_refused() {
    let dir = workdir("names");
    let (csv, _) = inputs();
    for (name, why) in [
        (
            "x>1",
            "the name holds `>`, which goals (`name > 1`, `|name| < 2`) or CSV headers cannot write; use letters, digits, `.`, `_` or `-`",
        ),
        (
            "|x|",
            "the name holds `|`, which goals (`name > 1`, `|name| < 2`) or CSV headers cannot write; use letters, digits, `.`, `_` or `-`",
        ),
        (
            " x",
            "the name begins or ends with white space, which goals cannot write",
        ),
        (
            "a,b",
            "the name holds `,`, which goals (`name > 1`, `|name| < 2`) or CSV headers cannot write; use letters, digits, `.`, `_` or `-`",
        ),
    ] {
        let m = manifest_of(
            &dir,
            &format!(
                r#"{{"state_variables": ["target.x", {}], "skills": [{{"name": "fire", "parameters": [{{"name": "angle", "lower": 0, "upper": 1}}]}}, {{"name": "lift"}}]}}"#,
                serde_json::to_string(name).unwrap()
            ),
        );
        refused(
            &parasym(&learn_args(csv, &m, &dir.join("m"))),
            &format!(
                "manifest {}: invalid parameter `state variable 2` = `{name}`: {why}",
                m.display()
            ),
        );
    }
}

#[test]
fn outcome_probabilities_past_one_are_refused_on_loading() {
    let mut l = parasym::model::load(model()).unwrap();
    let op = &mut l.model.operators[0];
    let first = op.outcomes[0].clone();
    op.outcomes[0].probability = pamdp_core::Probability::new(0.9).unwrap();
    op.outcomes.push(pamdp_core::Outcome {
        probability: pamdp_core::Probability::new(0.9).unwrap(),
        ..first
    });
    let name = op.name.clone();
    let path = workdir("probabilities").join("m.msgpack");
    parasym::model::save(&l, &path).unwrap();
    let want = format!(
        "{}: operator 0 (`{name}`)'s outcome probabilities sum to 1.8 (0.9 + 0.9), more than 1",
        path.display()
    );
    refused(
        &parasym(&["plan", s(&path), "--goal", "target.down > 0.5"]),
        &want,
    );
    refused(&parasym(&["inspect", s(&path)]), &want);
}

#[test]
fn long_goals_are_cut_short() {
    let long = format!("{} > 1", "x".repeat(100_000));
    let r = parasym(&["plan", s(model()), "--goal", &long]);
    refused(
        &r,
        &format!(
            "goal: unknown goal variable `{}…`; the state variables are target.x, target.down",
            "x".repeat(40)
        ),
    );
    let bad = format!("target.x > {}", "9".repeat(100_000) + "z");
    let r = parasym(&["plan", s(model()), "--goal", &bad]);
    refused(
        &r,
        &format!(
            "goal: `target.x > {}…`: `{}…` is not a number",
            "9".repeat(29),
            "9".repeat(40)
        ),
    );
}

/// 1,000 constant state variables beside the cannon's two, 320 rows: learned (the constant
/// ones never reach a classifier's feature search) and planned with. Its time is in the
/// guide, not tested here.
#[test]
fn a_thousand_constant_variables_learn_and_plan() {
    let base = common::dataset(320, 3);
    let mut names: Vec<String> = base.state_space().names().to_vec();
    names.extend((0..1000).map(|i| format!("c{i}")));
    let space = pamdp_core::StateSpace::new(names).unwrap();
    let widen = |s: Vec<f64>| {
        let mut s = s;
        s.extend(std::iter::repeat_n(1.0, 1000));
        s
    };
    let rows: Vec<pamdp_core::Transition> = (0..base.len())
        .map(|i| {
            let t = base.transition(i);
            pamdp_core::Transition {
                before: widen(t.before),
                after: widen(t.after),
                ..t
            }
        })
        .collect();
    let wide = pamdp_core::Dataset::from_transitions(space, base.skills().to_vec(), &rows).unwrap();
    let dir = workdir("wide");
    let (data, manifest) = (dir.join("wide.msgpack"), dir.join("wide.json"));
    pamdp_core::io::write_msgpack(&wide, &data).unwrap();
    pamdp_core::io::Manifest::new(wide.state_space(), wide.skills())
        .write(&manifest)
        .unwrap();
    let out = dir.join("m");
    let r = parasym(&[
        "learn",
        s(&data),
        "--manifest",
        s(&manifest),
        "--out",
        s(&out),
    ]);
    ok(&r);
    assert!(r.stdout.contains("from 320 transitions"), "{}", r.stdout);
    let p = parasym(&[
        "plan",
        s(&out.join("model.msgpack")),
        "--goal",
        "target.down > 0.5",
    ]);
    ok(&p);
    assert!(p.stdout.contains("fire("), "{}", p.stdout);
}
