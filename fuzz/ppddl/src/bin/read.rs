//! AFL++ target: any bytes are read, selected, checked, written back and grounded without a
//! panic, a stack overflow or an abort; written definitions read back to the same text.

fn main() {
    afl::fuzz!(|data: &[u8]| {
        let text = String::from_utf8_lossy(data);
        let Ok(defs) = ppddl::parse_str(&text, "fuzz.pddl") else {
            return;
        };
        let Ok((d, p)) = ppddl::select(defs, None) else {
            return;
        };
        let written = format!("{}{}", ppddl::domain_text(&d), ppddl::problem_text(&p));
        let again =
            ppddl::parse_str(&written, "written.pddl").and_then(|defs| ppddl::select(defs, None));
        match again {
            Ok((d2, p2)) => assert_eq!(
                format!("{}{}", ppddl::domain_text(&d2), ppddl::problem_text(&p2)),
                written
            ),
            Err(e) => panic!("written text does not read back: {e}\n{written}"),
        }
        let _ = ppddl::ground(&d, &p);
    });
}
