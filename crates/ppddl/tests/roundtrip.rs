//! parse → write → parse gives the same definitions and the same grounded task, on the IPPC
//! fixtures.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/ppddl")
}

#[test]
fn written_definitions_read_back_to_the_same_task() {
    let cases = [
        ("triangle-tireworld/p01.pddl", 11, 12),
        ("search-and-rescue/p01-z4.pddl", 18, 21),
        ("elevators/p01.pddl", 26, 41),
        ("tireworld/p01.pddl", 26, 52),
        ("ex-blocksworld/p02.pddl", 0, 0),
    ];
    for (file, atoms, actions) in cases {
        let (d, p) = ppddl::load(&fixtures().join(file), None).unwrap();
        let task = ppddl::ground(&d, &p).unwrap();
        if atoms > 0 {
            assert_eq!(
                (task.atoms.len(), task.actions.len()),
                (atoms, actions),
                "{file}"
            );
        }
        let text = format!("{}\n{}", ppddl::domain_text(&d), ppddl::problem_text(&p));
        let (d2, p2) = ppddl::select(ppddl::parse_str(&text, file).unwrap(), None).unwrap();
        assert_eq!(ppddl::domain_text(&d2), ppddl::domain_text(&d), "{file}");
        assert_eq!(ppddl::problem_text(&p2), ppddl::problem_text(&p), "{file}");
        assert_eq!(ppddl::ground(&d2, &p2).unwrap(), task, "{file}");
    }
}
