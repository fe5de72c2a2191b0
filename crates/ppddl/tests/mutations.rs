//! The fuzz target's property on mutated IPPC fixtures: any text parses or gives an error
//! (never a panic), written definitions parse back to the same text, grounding never panics.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;

const SOURCE: &str = concat!(
    include_str!("../../../fixtures/ppddl/search-and-rescue/domain.pddl"),
    include_str!("../../../fixtures/ppddl/search-and-rescue/p01-z4.pddl"),
);

fn check(text: &str) {
    let Ok(defs) = ppddl::parse_str(text, "mutated.pddl") else {
        return;
    };
    let Ok((d, p)) = ppddl::select(defs, None) else {
        return;
    };
    let written = format!("{}{}", ppddl::domain_text(&d), ppddl::problem_text(&p));
    let (d2, p2) = ppddl::select(ppddl::parse_str(&written, "w.pddl").unwrap(), None).unwrap();
    assert_eq!(
        format!("{}{}", ppddl::domain_text(&d2), ppddl::problem_text(&p2)),
        written
    );
    let _ = ppddl::ground(&d, &p);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn mutated_files_never_panic(cuts in prop::collection::vec((0usize..SOURCE.len(), 0usize..8), 1..4),
                                 insert in prop::sample::select(vec!["(", ")", "-", "?x", "0.5", "", "and", "1/0"])) {
        let mut text: Vec<char> = SOURCE.chars().collect();
        for (at, len) in cuts {
            let at = at.min(text.len());
            let end = (at + len).min(text.len());
            text.splice(at..end, insert.chars());
        }
        check(&text.into_iter().collect::<String>());
    }
}
