//! Dataset files that are bad in ways a reader must survive: many bad rows, a byte-order mark,
//! binary files, odd extensions, MessagePack bodies whose parts disagree, files of another kind.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use pamdp_core::io::{
    DatasetFormat, Manifest, read_csv_from, read_dataset, read_msgpack, write_csv, write_msgpack,
};
use pamdp_core::{Dataset, Error, ParameterSpace, Skill, SkillId, StateSpace, Transition};
use serde::Serialize;

fn spaces() -> (StateSpace, Vec<Skill>) {
    let space = StateSpace::new(["x", "door"]).unwrap();
    let skills = vec![
        Skill::new("reach", ParameterSpace::new([("dx", -1.0, 1.0)]).unwrap()).unwrap(),
        Skill::new("open", ParameterSpace::none()).unwrap(),
    ];
    (space, skills)
}

const HEADER: &str = "episode,step,skill,theta0,s.x,s.door,s'.x,s'.door,reward,executed\n";
const GOOD: &str = "0,0,reach,0.5,0,0,1,0,-1,1\n";

fn dataset() -> Dataset {
    let (space, skills) = spaces();
    let ts: Vec<Transition> = (0..4)
        .map(|i| Transition {
            episode: 0,
            step: i,
            skill: SkillId(i % 2),
            theta: if i % 2 == 0 { vec![0.25] } else { vec![] },
            before: vec![f64::from(i), 0.0],
            after: vec![f64::from(i) + 1.0, 1.0],
            reward: -1.0,
            executed: true,
        })
        .collect();
    Dataset::from_transitions(space, skills, &ts).unwrap()
}

fn tempdir() -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "pamdp-core-robust-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn read(text: &[u8]) -> pamdp_core::Result<Dataset> {
    let (space, skills) = spaces();
    read_csv_from(text, "t.csv", &space, &skills)
}

#[test]
fn two_hundred_bad_rows_list_the_first_hundred_and_count_all() {
    let mut text = String::from(HEADER);
    for i in 0..300 {
        // Two rows in three are bad: 200 bad rows among 300.
        if i % 3 == 0 {
            text.push_str(GOOD);
        } else {
            text.push_str("0,1,reach,0.5,oops,0,1,0,-1,1\n");
        }
    }
    let Err(Error::BadRows {
        file,
        errors,
        total,
    }) = read(text.as_bytes())
    else {
        panic!("expected bad rows");
    };
    assert_eq!(file, "t.csv");
    assert_eq!(total, 200);
    assert_eq!(errors.len(), 100);
    let lines: Vec<u64> = errors
        .iter()
        .map(|e| match e {
            Error::Row { line, column, .. } => {
                assert_eq!(*column, 5);
                *line
            }
            e => panic!("not a row error: {e}"),
        })
        .collect();
    // Data rows i = 1, 2, 4, 5, … are bad; row i sits on line i + 2.
    let expected: Vec<u64> = (0..300u64)
        .filter(|i| i % 3 != 0)
        .take(100)
        .map(|i| i + 2)
        .collect();
    assert_eq!(lines, expected);
    let msg = Error::BadRows {
        file,
        errors,
        total,
    }
    .to_string();
    assert!(
        msg.starts_with("200 bad row(s) in t.csv\n  t.csv:3:5: s.x: `oops` is not a number\n"),
        "{msg}"
    );
    assert_eq!(msg.lines().count(), 1 + 100 + 1, "{msg}");
    assert!(msg.ends_with("\n  … and 100 more"), "{msg}");
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let text = format!("\u{feff}{HEADER}{GOOD}");
    let data = read(text.as_bytes()).unwrap();
    assert_eq!(data.len(), 1);
}

#[test]
fn echoed_text_is_cut_short() {
    // One line of 100 000 bytes, no line break: an unknown column, echoed in 40 characters.
    let long = "z".repeat(100_000);
    let err = read(long.as_bytes()).unwrap_err();
    let msg = err.to_string();
    assert_eq!(
        msg,
        format!(
            "t.csv: line 1, column 1: unknown column `{}…`",
            "z".repeat(40)
        )
    );
    // A huge bad value in a row.
    let text = format!("{HEADER}0,0,reach,0.5,{long},0,1,0,-1,1\n");
    let msg = read(text.as_bytes()).unwrap_err().to_string();
    assert!(msg.len() < 200, "{} bytes", msg.len());
    assert!(
        msg.contains(&format!("`{}…` is not a number", "z".repeat(40))),
        "{msg}"
    );
    // A binary file of 3 MiB without a line break: refused after the first MiB.
    let binary: Vec<u8> = (0..3u32 << 20).map(|i| (i % 251) as u8 | 0x80).collect();
    let err = read(&binary).unwrap_err();
    assert!(
        matches!(&err, Error::Format { message, .. } if message == "line 1: no line break in the first 1048576 bytes; not a dataset CSV file"),
        "{err}"
    );
}

#[test]
fn extensions_are_recognized_in_any_case() {
    let of = |p: &str| DatasetFormat::of(Path::new(p));
    assert_eq!(of("a/runs.csv").unwrap(), DatasetFormat::Csv);
    assert_eq!(of("runs.CSV").unwrap(), DatasetFormat::Csv);
    assert_eq!(of("runs.MSGPACK").unwrap(), DatasetFormat::MessagePack);
    assert_eq!(of("runs.mpk").unwrap(), DatasetFormat::MessagePack);
    assert_eq!(of("runs.Mpk").unwrap(), DatasetFormat::MessagePack);
    let err = of("runs.txt").unwrap_err().to_string();
    assert_eq!(
        err,
        "runs.txt: unknown extension `.txt`: a dataset file must end in .csv, .msgpack or .mpk"
    );
    assert!(of("runs").unwrap_err().to_string().contains("no extension"));
    // And the reader follows: an upper-case MessagePack file is read as MessagePack.
    let dir = tempdir();
    let path = dir.join("D.MSGPACK");
    write_msgpack(&dataset(), &path).unwrap();
    let (space, skills) = spaces();
    assert_eq!(read_dataset(&path, &space, &skills).unwrap(), dataset());
}

#[test]
fn a_dataset_that_differs_from_its_manifest_names_the_first_difference() {
    let dir = tempdir();
    let path = dir.join("d.mpk");
    write_msgpack(&dataset(), &path).unwrap();
    let (space, skills) = spaces();
    let check = |space: &StateSpace, skills: &[Skill], want: &str| {
        let err = read_dataset(&path, space, skills).unwrap_err();
        assert!(matches!(err, Error::Format { .. }), "{err}");
        assert_eq!(
            err.to_string(),
            format!(
                "{}: the dataset differs from the manifest: {want}",
                path.display()
            )
        );
    };
    check(
        &StateSpace::new(["x", "lid"]).unwrap(),
        &skills,
        "state variable 2 is `door` in the dataset but `lid` in the manifest",
    );
    check(
        &StateSpace::new(["x", "door", "y"]).unwrap(),
        &skills,
        "the dataset has 2 state variables, the manifest 3 (the manifest's variable 3 is `y`)",
    );
    check(
        &space,
        &skills[..1],
        "the dataset has 2 skills, the manifest 1 (the dataset's skill 2 is `open`)",
    );
    let wider = vec![
        Skill::new("reach", ParameterSpace::new([("dx", -1.0, 2.0)]).unwrap()).unwrap(),
        skills[1].clone(),
    ];
    check(
        &space,
        &wider,
        "skill `reach` has Θ [-1.0000, 1.0000] in the dataset but [-1.0000, 2.0000] in the manifest",
    );
}

#[test]
fn a_header_only_csv_is_refused_naming_the_file() {
    let dir = tempdir();
    let path = dir.join("empty.csv");
    std::fs::write(&path, HEADER).unwrap();
    let (space, skills) = spaces();
    let err = read_dataset(&path, &space, &skills).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("{}: the dataset has no rows", path.display())
    );
}

/// The wire layout of a MessagePack dataset, with every part free, to write files whose parts
/// disagree.
#[derive(Serialize)]
struct Wire {
    format: String,
    version: u32,
    state_space: Names,
    skills: Vec<WireSkill>,
    episode: Bytes,
    step: Bytes,
    skill: Bytes,
    theta: Bytes,
    before: Bytes,
    after: Bytes,
    reward: Bytes,
    executed: Bytes,
}

#[derive(Serialize)]
struct Names {
    names: Vec<String>,
}

#[derive(Serialize)]
struct WireSkill {
    name: String,
    parameters: WireParams,
}

#[derive(Serialize)]
struct WireParams {
    names: Vec<String>,
    bounds: Bounds,
}

#[derive(Serialize)]
struct Bounds {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

struct Bytes(Vec<u8>);

impl Serialize for Bytes {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(&self.0)
    }
}

fn le<T: Copy>(v: &[T], f: impl Fn(T) -> Vec<u8>) -> Bytes {
    Bytes(v.iter().flat_map(|&x| f(x)).collect())
}

/// One row of skill 0 with θ = 0.5 over two variables; `edit` bends the parts.
fn wire(edit: impl FnOnce(&mut Wire)) -> Vec<u8> {
    let mut w = Wire {
        format: "parasym-dataset".into(),
        version: 1,
        state_space: Names {
            names: vec!["x".into(), "door".into()],
        },
        skills: vec![WireSkill {
            name: "reach".into(),
            parameters: WireParams {
                names: vec!["dx".into()],
                bounds: Bounds {
                    lower: vec![-1.0],
                    upper: vec![1.0],
                },
            },
        }],
        episode: le(&[0u64], |x| x.to_le_bytes().to_vec()),
        step: le(&[0u32], |x| x.to_le_bytes().to_vec()),
        skill: le(&[0u32], |x| x.to_le_bytes().to_vec()),
        theta: le(&[0.5f64], |x| x.to_le_bytes().to_vec()),
        before: le(&[0.0f64, 0.0], |x| x.to_le_bytes().to_vec()),
        after: le(&[1.0f64, 0.0], |x| x.to_le_bytes().to_vec()),
        reward: le(&[-1.0f64], |x| x.to_le_bytes().to_vec()),
        executed: Bytes(vec![1]),
    };
    edit(&mut w);
    rmp_serde::to_vec_named(&w).unwrap()
}

fn read_wire(bytes: &[u8]) -> pamdp_core::Result<Dataset> {
    let dir = tempdir();
    let path = dir.join("w.msgpack");
    std::fs::write(&path, bytes).unwrap();
    read_msgpack(&path)
}

fn format_message(bytes: &[u8]) -> String {
    match read_wire(bytes) {
        Err(Error::Format { message, .. }) => message,
        other => panic!("expected a format error, got {other:?}"),
    }
}

#[test]
fn the_wire_helper_writes_a_dataset_the_reader_takes() {
    let data = read_wire(&wire(|_| {})).unwrap();
    assert_eq!(data.len(), 1);
    assert_eq!(data.theta()[[0, 0]], 0.5);
}

#[test]
fn a_skill_with_theta_names_but_no_bounds_is_refused() {
    let bytes = wire(|w| {
        w.skills[0].parameters.bounds = Bounds {
            lower: vec![],
            upper: vec![],
        }
    });
    assert_eq!(
        format_message(&bytes),
        "skill 0 (`reach`): 1 θ name(s) but 0 lower and 0 upper bound(s)"
    );
}

#[test]
fn inconsistent_msgpack_spaces_are_refused() {
    let m = format_message(&wire(|w| {
        w.skills[0].parameters.bounds = Bounds {
            lower: vec![1.0],
            upper: vec![-1.0],
        }
    }));
    assert!(m.starts_with("skill 0 (`reach`): invalid parameter"), "{m}");
    let m = format_message(&wire(|w| {
        w.state_space.names = vec!["x".into(), "x".into()]
    }));
    assert!(
        m.starts_with("state space: ") && m.contains("repeated"),
        "{m}"
    );
    let m = format_message(&wire(|w| w.skills[0].name = "re ach".into()));
    assert!(
        m.starts_with("skill 0: invalid parameter `skill name`"),
        "{m}"
    );
    let m = format_message(&wire(|w| w.skills.clear()));
    assert_eq!(m, "the skill list is empty");
    let m = format_message(&wire(|w| {
        w.skill = le(&[9u32], |x| x.to_le_bytes().to_vec())
    }));
    assert_eq!(m, "row 1: unknown skill#9");
    let m = format_message(&wire(|w| {
        w.theta = le(&[5.0f64], |x| x.to_le_bytes().to_vec())
    }));
    assert_eq!(m, "row 1: θ of skill `reach` lies outside its bounds");
    let m = format_message(&wire(|w| {
        w.before = le(&[0.0f64, 0.0, 0.0], |x| x.to_le_bytes().to_vec())
    }));
    assert_eq!(m, "the s column has the wrong length");
}

#[test]
fn a_theta_past_the_skills_dimensions_is_refused() {
    // Found by the fuzzer: a NaN in the θ column of a skill without θ was read, and the dataset
    // then differed from itself.
    let bytes = wire(|w| {
        w.skills.push(WireSkill {
            name: "open".into(),
            parameters: WireParams {
                names: vec![],
                bounds: Bounds {
                    lower: vec![],
                    upper: vec![],
                },
            },
        });
        w.skill = le(&[1u32], |x| x.to_le_bytes().to_vec());
        w.theta = le(&[f64::NAN], |x| x.to_le_bytes().to_vec());
    });
    assert_eq!(
        format_message(&bytes),
        "row 1: θ[0] = NaN but skill `open` has 0 θ dimension(s); the columns past them must hold 0"
    );
}

#[test]
fn files_of_another_kind_say_what_they_are_not() {
    let msg = |bytes: &[u8]| match read_wire(bytes) {
        Err(Error::Encoding { message, .. }) => message,
        other => panic!("expected an encoding error, got {other:?}"),
    };
    assert_eq!(msg(b""), "not a parasym dataset file: the file is empty");
    assert_eq!(
        msg(format!("{HEADER}{GOOD}").as_bytes()),
        "not a parasym dataset file: it is text, not MessagePack (it begins `episode,step,skill,theta0,s.x,s.door,s'.…`)"
    );
    assert_eq!(
        msg(&wire(|w| w.format = "parasym-model".into())),
        "not a parasym dataset file: its format is `parasym-model`, not `parasym-dataset`"
    );
    assert_eq!(
        msg(&wire(|w| w.version = 7)),
        "dataset format version 7 (this build reads version 1)"
    );
    assert_eq!(
        msg(&rmp_serde::to_vec(&(1, 2, 3)).unwrap()),
        "not a parasym dataset file: it is not a MessagePack map (it begins with the bytes 93 01 02 03)"
    );
    // A whole header and a cut body: the body does not decode.
    let bytes = wire(|_| {});
    let m = msg(&bytes[..bytes.len() - 5]);
    assert!(
        m.starts_with("a parasym dataset whose body does not decode: "),
        "{m}"
    );
}

#[test]
fn a_csv_written_then_read_through_read_dataset_is_unchanged() {
    let dir = tempdir();
    let path = dir.join("d.CSV");
    write_csv(&dataset(), &path).unwrap();
    let m = Manifest::new(dataset().state_space(), dataset().skills());
    let (space, skills) = m.spaces().unwrap();
    assert_eq!(read_dataset(&path, &space, &skills).unwrap(), dataset());
}
