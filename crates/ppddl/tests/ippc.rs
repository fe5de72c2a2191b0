//! Every IPPC 2006/2008 problem loads (parse, select, check) with the checks in place. The files
//! are not part of the repository: the test reads the folder named by `PARASYM_IPPC` (default
//! `shared/ippc` in the folder that holds the checkout) and passes, saying so, when it is absent.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

fn problems(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for year in ["ippc2006", "ippc2008"] {
        let Ok(dirs) = std::fs::read_dir(root.join(year)) else {
            continue;
        };
        for dir in dirs.flatten() {
            let Ok(files) = std::fs::read_dir(dir.path()) else {
                continue;
            };
            for f in files.flatten() {
                let p = f.path();
                let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if name.ends_with(".pddl") && name != "domain.pddl" {
                    out.push(p);
                }
            }
        }
    }
    out.sort();
    out
}

#[test]
fn every_ippc_problem_loads() {
    let root = std::env::var_os("PARASYM_IPPC").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/ippc"),
        PathBuf::from,
    );
    let files = problems(&root);
    if files.is_empty() {
        eprintln!("no IPPC files under {}: skipped", root.display());
        return;
    }
    // The one file of the collection that is not PPDDL: a stray `07` between two actions.
    let broken = Path::new("ippc2006/elevators/p07.pddl");
    let mut failures = Vec::new();
    for f in &files {
        match ppddl::load(f, None) {
            Err(ppddl::Error::Syntax {
                line: 33,
                column: 4,
                ..
            }) if f.ends_with(broken) => {}
            Err(e) => failures.push(e.to_string()),
            Ok(_) if f.ends_with(broken) => failures.push(format!("{}: loads", f.display())),
            Ok(_) => {}
        }
    }
    eprintln!(
        "{} IPPC problems, {} load, {} refused",
        files.len(),
        files.len() - 1 - failures.len(),
        1 + failures.len()
    );
    assert!(failures.is_empty(), "{failures:#?}");
}
