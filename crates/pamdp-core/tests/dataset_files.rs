//! Dataset files: CSV ⇄ Dataset ⇄ MessagePack round trips, and every kind of bad row.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::io::{
    Manifest, read_csv_from, read_msgpack, write_csv, write_csv_to, write_msgpack,
};
use pamdp_core::{Dataset, Error, ParameterSpace, Skill, SkillId, StateSpace, Transition};

fn spaces() -> (StateSpace, Vec<Skill>) {
    let space = StateSpace::new(["x", "y", "door"]).unwrap();
    let skills = vec![
        Skill::new(
            "reach",
            ParameterSpace::new([("dx", -1.0, 1.0), ("dy", 0.0, 2.0)]).unwrap(),
        )
        .unwrap(),
        Skill::new("openDoor", ParameterSpace::none()).unwrap(),
    ];
    (space, skills)
}

/// Values that stress a text round trip: tiny, huge, negative zero, many digits.
fn awkward(i: usize) -> f64 {
    let v = [
        0.1,
        -0.0,
        1e-300,
        6.02214076e23,
        std::f64::consts::PI,
        -2.5e-7,
        1.0 / 3.0,
    ];
    v[i % v.len()] * (1.0 + i as f64 * 1e-3)
}

fn sample_dataset() -> Dataset {
    let (space, skills) = spaces();
    let mut ts = Vec::new();
    for i in 0..40 {
        let reach = i % 3 != 0;
        ts.push(Transition {
            episode: (i / 5) as u64,
            step: (i % 5) as u32,
            skill: SkillId(if reach { 0 } else { 1 }),
            theta: if reach {
                vec![(awkward(i) % 1.0).clamp(-1.0, 1.0), 1.0 / (i as f64 + 1.0)]
            } else {
                vec![]
            },
            before: vec![awkward(i), awkward(i + 1), 0.0],
            after: vec![awkward(i + 2), awkward(i + 3), 1.0],
            reward: -(i as f64) / 7.0,
            executed: i % 4 != 1,
        });
    }
    Dataset::from_transitions(space, skills, &ts).unwrap()
}

fn same_bits(a: &Dataset, b: &Dataset) {
    assert_eq!(a.len(), b.len());
    assert_eq!(a.skill_ids(), b.skill_ids());
    assert_eq!(a.episodes(), b.episodes());
    assert_eq!(a.steps(), b.steps());
    assert_eq!(a.executed(), b.executed());
    let bits = |v: ndarray::ArrayView2<'_, f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(a.theta()), bits(b.theta()));
    assert_eq!(bits(a.before()), bits(b.before()));
    assert_eq!(bits(a.after()), bits(b.after()));
    let r = |d: &Dataset| d.rewards().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(r(a), r(b));
}

#[test]
fn csv_to_dataset_to_msgpack_round_trip_is_bit_identical() {
    let dir = tempdir();
    let original = sample_dataset();
    let csv = dir.join("data.csv");
    let mp = dir.join("data.msgpack");
    write_csv(&original, &csv).unwrap();
    let (space, skills) = spaces();
    let from_csv = pamdp_core::io::read_csv(&csv, &space, &skills).unwrap();
    same_bits(&original, &from_csv);
    write_msgpack(&from_csv, &mp).unwrap();
    let from_mp = read_msgpack(&mp).unwrap();
    same_bits(&original, &from_mp);
    assert_eq!(from_mp, original);
    // No temporary file is left beside the outputs.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn manifest_round_trips_and_rebuilds_the_spaces() {
    let dir = tempdir();
    let (space, skills) = spaces();
    let m = Manifest::new(&space, &skills);
    let path = dir.join("manifest.json");
    m.write(&path).unwrap();
    let back = Manifest::read(&path).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.spaces().unwrap(), (space, skills));
}

#[test]
fn manifest_errors_name_the_line_and_the_bad_skill() {
    let dir = tempdir();
    let path = dir.join("bad.json");
    std::fs::write(
        &path,
        "{\n  \"state_variables\": [\"x\"],\n  \"skils\": []\n}\n",
    )
    .unwrap();
    let err = Manifest::read(&path).unwrap_err();
    assert!(matches!(err, Error::Encoding { .. }), "{err}");
    assert!(err.to_string().contains("line 3"), "{err}");

    let m = Manifest {
        state_variables: vec!["x".into()],
        skills: vec![pamdp_core::io::ManifestSkill {
            name: "push".into(),
            parameters: vec![pamdp_core::io::ManifestParameter {
                name: "f".into(),
                lower: 2.0,
                upper: 1.0,
            }],
        }],
    };
    let err = m.spaces().unwrap_err();
    assert!(err.to_string().contains("push"), "{err}");
}

/// Reads `body` under the standard header and returns the one row error it must produce.
fn bad_row(body: &str) -> (u64, usize, String, String) {
    let (space, skills) = spaces();
    let header =
        "episode,step,skill,theta0,theta1,s.x,s.y,s.door,s'.x,s'.y,s'.door,reward,executed\n";
    let good = "0,0,reach,0.5,1,0,0,0,1,1,0,-1,1\n";
    let text = format!("{header}{good}{body}");
    match read_csv_from(text.as_bytes(), "t.csv", &space, &skills) {
        Err(Error::BadRows { file, errors, .. }) => {
            assert_eq!(file, "t.csv");
            assert_eq!(errors.len(), 1, "{errors:?}");
            match &errors[0] {
                Error::Row {
                    line,
                    column,
                    field,
                    message,
                    ..
                } => (*line, *column, field.clone(), message.clone()),
                e => panic!("not a row error: {e}"),
            }
        }
        other => panic!("expected bad rows, got {other:?}"),
    }
}

#[test]
fn non_numeric_value_names_line_and_column() {
    let (line, col, field, msg) = bad_row("0,1,reach,0.5,1,abc,0,0,1,1,0,-1,1\n");
    assert_eq!((line, col, field.as_str()), (3, 6, "s.x"));
    assert!(msg.contains("abc"), "{msg}");
}

#[test]
fn non_finite_value_names_line_and_column() {
    let (line, col, field, msg) = bad_row("0,1,reach,0.5,1,0,0,0,1,inf,0,-1,1\n");
    assert_eq!((line, col, field.as_str()), (3, 10, "s'.y"));
    assert!(msg.contains("not finite"), "{msg}");
    let (_, col, _, _) = bad_row("0,1,reach,0.5,1,0,0,0,1,1,0,NaN,1\n");
    assert_eq!(col, 12);
}

#[test]
fn missing_and_extra_columns_are_reported() {
    let (line, col, _, msg) = bad_row("0,1,reach,0.5,1,0,0,0,1,1,0,-1\n");
    assert_eq!((line, col), (3, 13));
    assert!(msg.contains("missing"), "{msg}");
    let (line, col, _, msg) = bad_row("0,1,reach,0.5,1,0,0,0,1,1,0,-1,1,9\n");
    assert_eq!((line, col), (3, 14));
    assert!(msg.contains("extra"), "{msg}");
}

#[test]
fn unknown_skill_is_reported() {
    let (line, col, field, msg) = bad_row("0,1,jump,0.5,1,0,0,0,1,1,0,-1,1\n");
    assert_eq!((line, col, field.as_str()), (3, 3, "skill"));
    assert!(msg.contains("jump"), "{msg}");
}

#[test]
fn theta_out_of_bounds_is_reported() {
    let (line, col, field, msg) = bad_row("0,1,reach,0.5,2.5,0,0,0,1,1,0,-1,1\n");
    assert_eq!((line, col, field.as_str()), (3, 5, "theta1"));
    assert!(msg.contains("2.5") && msg.contains("[0, 2]"), "{msg}");
}

#[test]
fn theta_for_a_skill_without_parameters_is_reported() {
    let (line, col, field, msg) = bad_row("0,1,openDoor,0.1,,0,0,0,0,0,1,0,1\n");
    assert_eq!((line, col, field.as_str()), (3, 4, "theta0"));
    assert!(msg.contains("takes no θ"), "{msg}");
}

#[test]
fn missing_theta_and_bad_boolean_are_reported() {
    let (_, col, _, msg) = bad_row("0,1,reach,,1,0,0,0,1,1,0,-1,1\n");
    assert_eq!(col, 4);
    assert!(msg.contains("needs θ[0]"), "{msg}");
    let (_, col, _, msg) = bad_row("0,1,reach,0,1,0,0,0,1,1,0,-1,maybe\n");
    assert_eq!(col, 13);
    assert!(msg.contains("boolean"), "{msg}");
}

#[test]
fn every_bad_row_is_listed_in_file_order() {
    let (space, skills) = spaces();
    let mut text = Vec::new();
    write_csv_to(&sample_dataset(), &mut text).unwrap();
    let mut text = String::from_utf8(text).unwrap();
    text.push_str("9,0,fly,,,0,0,0,0,0,0,0,1\n9,1,reach,0,0,x,0,0,0,0,0,0,1\n");
    let Err(Error::BadRows { errors, .. }) =
        read_csv_from(text.as_bytes(), "f.csv", &space, &skills)
    else {
        panic!("expected bad rows");
    };
    let lines: Vec<u64> = errors
        .iter()
        .map(|e| match e {
            Error::Row { line, .. } => *line,
            _ => 0,
        })
        .collect();
    assert_eq!(lines, vec![42, 43]);
}

#[test]
fn header_problems_name_the_column() {
    let (space, skills) = spaces();
    let text = "episode,step,skill,theta0,theta1,s.x,s.y,s.door,s'.x,s'.y,s'.door,reward\n";
    let err = read_csv_from(text.as_bytes(), "h.csv", &space, &skills).unwrap_err();
    assert!(
        err.to_string().contains("missing column `executed`"),
        "{err}"
    );
    let text = "episode,step,skill,theta0,theta1,s.x,s.y,s.door,s'.x,s'.y,s'.door,reward,executed,colour\n";
    let err = read_csv_from(text.as_bytes(), "h.csv", &space, &skills).unwrap_err();
    assert!(
        err.to_string()
            .contains("column 14: unknown column `colour`"),
        "{err}"
    );
}

#[test]
fn columns_may_come_in_any_order() {
    let (space, skills) = spaces();
    let text = "executed,reward,s'.door,s'.y,s'.x,s.door,s.y,s.x,theta1,theta0,skill,step,episode\n1,-1,0,1,1,0,0,0,1,0.5,reach,0,0\n";
    let d = read_csv_from(text.as_bytes(), "o.csv", &space, &skills).unwrap();
    assert_eq!(d.transition(0).theta, vec![0.5, 1.0]);
    assert_eq!(d.transition(0).after, vec![1.0, 1.0, 0.0]);
}

#[test]
fn msgpack_of_another_kind_is_refused() {
    let dir = tempdir();
    let path = dir.join("x.msgpack");
    std::fs::write(&path, rmp_serde::to_vec_named(&("hello", 3)).unwrap()).unwrap();
    let err = read_msgpack(&path).unwrap_err();
    assert!(matches!(err, Error::Encoding { .. }), "{err}");
}

#[test]
fn failed_write_leaves_no_file() {
    let dir = tempdir();
    let path = dir.join("out.csv");
    let err = pamdp_core::io::write_atomic(&path, |w| {
        w.write_all(b"half a file").unwrap();
        Err(Error::Empty("test".into()))
    })
    .unwrap_err();
    assert!(matches!(err, Error::Empty(_)));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn unwritable_path_is_an_io_error_naming_it() {
    let err = write_csv(
        &sample_dataset(),
        std::path::Path::new("/nonexistent-dir/x.csv"),
    )
    .unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
    assert!(err.to_string().contains("/nonexistent-dir/x.csv"), "{err}");
}

#[test]
fn quoted_fields_crlf_and_blank_lines_are_read() {
    let (space, skills) = spaces();
    let text = "\"episode\",step,skill,theta0,theta1,s.x,s.y,s.door,s'.x,s'.y,s'.door,reward,executed\r\n\
                \r\n0,0,\"reach\",0.5,\"1\",0,0,0,1,1,0,-1,true\r\n\n0,1,openDoor,,,1,1,0,1,1,1,0,false\r\n";
    let d = read_csv_from(text.as_bytes(), "q.csv", &space, &skills).unwrap();
    assert_eq!(d.len(), 2);
    assert_eq!(d.transition(0).theta, vec![0.5, 1.0]);
    assert_eq!(d.transition(1).after, vec![1.0, 1.0, 1.0]);
    assert!(!d.executed()[1]);
    // Line numbers count the blank lines too: the bad row is on line 7.
    let bad = format!("{text}\n1,0,reach,0.5,1,0,0,0,1,1,0,-1,2\n");
    let Err(Error::BadRows { errors, .. }) =
        read_csv_from(bad.as_bytes(), "q.csv", &space, &skills)
    else {
        panic!("expected a bad row");
    };
    assert!(
        matches!(
            errors[0],
            Error::Row {
                line: 7,
                column: 13,
                ..
            }
        ),
        "{}",
        errors[0]
    );
}

#[test]
fn files_larger_than_a_block_read_back_exactly_with_correct_line_numbers() {
    let (space, skills) = spaces();
    let mut ts = Vec::new();
    for i in 0..90_000u64 {
        ts.push(Transition {
            episode: i / 10,
            step: (i % 10) as u32,
            skill: SkillId(0),
            theta: vec![
                (i as f64 * 0.618).fract() * 2.0 - 1.0,
                (i as f64 * 0.414).fract() * 2.0,
            ],
            before: vec![awkward(i as usize), i as f64 / 3.0, 0.5],
            after: vec![awkward(i as usize + 1), i as f64 / 7.0, 0.25],
            reward: -1.0,
            executed: true,
        });
    }
    let data = Dataset::from_transitions(space.clone(), skills.clone(), &ts).unwrap();
    let mut text = Vec::new();
    write_csv_to(&data, &mut text).unwrap();
    assert!(
        text.len() > 5 << 20,
        "the file spans more than one 4 MiB block"
    );
    same_bits(
        &data,
        &read_csv_from(&text[..], "big.csv", &space, &skills).unwrap(),
    );
    // Break row 80,000 (line 80,001) far past the first block.
    let s = String::from_utf8(text).unwrap();
    let mut lines: Vec<&str> = s.lines().collect();
    lines[80_000] = "1,1,reach,0,0,0,0,0,0,0,0,0,oops";
    let broken = lines.join("\n");
    let Err(Error::BadRows { errors, .. }) =
        read_csv_from(broken.as_bytes(), "big.csv", &space, &skills)
    else {
        panic!("expected a bad row");
    };
    assert_eq!(errors.len(), 1);
    assert!(
        matches!(
            errors[0],
            Error::Row {
                line: 80_001,
                column: 13,
                ..
            }
        ),
        "{}",
        errors[0]
    );
}

#[test]
fn msgpack_with_bad_values_is_refused() {
    let dir = tempdir();
    let (space, skills) = spaces();
    let t = Transition {
        episode: 0,
        step: 0,
        skill: SkillId(0),
        theta: vec![0.0, 1.0],
        before: vec![0.0; 3],
        after: vec![1.0; 3],
        reward: 0.0,
        executed: true,
    };
    let data = Dataset::from_transitions(space, skills, &[t]).unwrap();
    let path = dir.join("d.msgpack");
    write_msgpack(&data, &path).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    // Overwrite s′.x (1.0 = 0x3ff0… little-endian) with NaN.
    let one = 1.0f64.to_le_bytes();
    let at = bytes.windows(8).position(|w| w == one).unwrap();
    bytes[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let err = read_msgpack(&path).unwrap_err();
    assert!(matches!(err, Error::Format { .. }), "{err}");
    assert!(err.to_string().contains("row 1"), "{err}");
    // A truncated file is an encoding error, not a panic.
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(read_msgpack(&path), Err(Error::Encoding { .. })));
}

fn tempdir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!(
        "pamdp-core-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
