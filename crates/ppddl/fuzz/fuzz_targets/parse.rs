//! Any input must parse to definitions or a located error, never panic; whatever parses must
//! ground to a task or an error, and written definitions must parse again to the same text.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(defs) = ppddl::parse_str(text, "fuzz.pddl") else {
        return;
    };
    let Ok((domain, problem)) = ppddl::select(defs, None) else {
        return;
    };
    let written = format!("{}{}", ppddl::domain_text(&domain), ppddl::problem_text(&problem));
    let again = ppddl::parse_str(&written, "rewritten.pddl").expect("written PPDDL parses");
    let (d2, p2) = ppddl::select(again, None).expect("written PPDDL has its problem and domain");
    assert_eq!(
        format!("{}{}", ppddl::domain_text(&d2), ppddl::problem_text(&p2)),
        written
    );
    // Grounding may refuse (unknown names, too large), but must not panic.
    let _ = ppddl::ground(&domain, &problem);
});
