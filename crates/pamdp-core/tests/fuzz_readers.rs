//! A bounded mutation fuzzer of the two dataset readers (CSV with its manifest, and
//! MessagePack): byte flips, inserted tokens, deletions, truncations and splices of seed files.
//! Each input must give a dataset or a typed error, never a panic; a dataset read must write
//! back and read again to the same dataset.
//!
//! Ignored by default; run one reader for a while with
//!
//! ```text
//! PARASYM_FUZZ_SECONDS=600 cargo test -p pamdp-core --test fuzz_readers -- --ignored csv --nocapture
//! PARASYM_FUZZ_SECONDS=600 cargo test -p pamdp-core --test fuzz_readers -- --ignored msgpack --nocapture
//! ```
//!
//! An input that panics is saved under `target/fuzz-findings/` and fails the run.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use pamdp_core::io::{Manifest, read_csv_from, read_msgpack_from, write_csv_to, write_msgpack_to};
use pamdp_core::{Dataset, ParameterSpace, Skill, SkillId, StateSpace, Transition};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn seed_dataset() -> Dataset {
    let space = StateSpace::new(["x", "y", "door"]).unwrap();
    let skills = vec![
        Skill::new(
            "reach",
            ParameterSpace::new([("dx", -1.0, 1.0), ("dy", 0.0, 2.0)]).unwrap(),
        )
        .unwrap(),
        Skill::new("open", ParameterSpace::none()).unwrap(),
        Skill::new("push", ParameterSpace::new([("f", 0.0, 5.0)]).unwrap()).unwrap(),
    ];
    let ts: Vec<Transition> = (0..24u32)
        .map(|i| {
            let k = i % 3;
            Transition {
                episode: u64::from(i / 6),
                step: i % 6,
                skill: SkillId(k),
                theta: match k {
                    0 => vec![f64::from(i) / 30.0 - 0.2, 1.0 / (f64::from(i) + 1.0)],
                    1 => vec![],
                    _ => vec![f64::from(i) / 5.0],
                },
                before: vec![f64::from(i) * 0.1, -1e-7 * f64::from(i), 0.0],
                after: vec![f64::from(i) * 0.1 + 1.0, 3.5e12, 1.0],
                reward: -f64::from(i) / 7.0,
                executed: i % 4 != 1,
            }
        })
        .collect();
    Dataset::from_transitions(space, skills, &ts).unwrap()
}

const TOKENS: &[&[u8]] = &[
    b",",
    b"\n",
    b"\r\n",
    b"\"",
    b"\"\"",
    b"nan",
    b"inf",
    b"-",
    b"1e400",
    b"0",
    b"1",
    b"true",
    b"\xEF\xBB\xBF",
    b"\xff",
    b"\x00",
    b"reach",
    b"open",
    b"theta0",
    b"s.x",
    b"s'.door",
    b"episode",
    b"18446744073709551616",
    b"4294967296",
    b"\xc0",
    b"\xde\xff\xff",
    b"\xdb\xff\xff\xff\xff",
    b"\xc6\x00\x00\x00\x08",
    b"\x92",
    b"\xa4name",
    b"\x90",
    b"\xcf\xff\xff\xff\xff\xff\xff\xff\xff",
];

fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], input: &mut Vec<u8>) {
    for _ in 0..=rng.below(4) {
        let len = input.len();
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                input[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                input[i] = rng.next() as u8;
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                let at = rng.below(len + 1);
                input.splice(at..at, t.iter().copied());
            }
            3 if len > 0 => {
                let a = rng.below(len);
                let b = (a + 1 + rng.below(16)).min(len);
                input.drain(a..b);
            }
            4 => input.truncate(rng.below(len + 1)),
            5 => {
                // Splice a piece of another seed in.
                let other = &seeds[rng.below(seeds.len())];
                if !other.is_empty() {
                    let a = rng.below(other.len());
                    let b = (a + 1 + rng.below(64)).min(other.len());
                    let at = rng.below(len + 1);
                    input.splice(at..at, other[a..b].iter().copied());
                }
            }
            6 if len > 1 => {
                // Repeat a piece in place.
                let a = rng.below(len);
                let b = (a + 1 + rng.below(32)).min(len);
                let piece = input[a..b].to_vec();
                input.splice(b..b, piece);
            }
            _ if len > 0 => {
                // Bump a length or number byte up or down.
                let i = rng.below(len);
                input[i] = input[i].wrapping_add(if rng.below(2) == 0 { 1 } else { 255 });
            }
            _ => {}
        }
    }
}

fn seconds() -> Duration {
    let s = std::env::var("PARASYM_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(10);
    Duration::from_secs(s)
}

fn save(name: &str, n: u64, bytes: &[u8]) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-findings");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{name}-{n}")), bytes).unwrap();
}

/// Runs `one` on mutants of `seeds` for the configured time; returns (executions, successes,
/// distinct error kinds seen) and panics at the end if any input panicked.
fn fuzz(name: &str, seeds: &[Vec<u8>], one: &dyn Fn(&[u8]) -> Result<(), String>) {
    let until = Instant::now() + seconds();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ seeds.len() as u64);
    let (mut runs, mut ok, mut crashes) = (0u64, 0u64, 0u64);
    let mut kinds = std::collections::BTreeSet::new();
    std::panic::set_hook(Box::new(|_| {}));
    let mut input = Vec::new();
    while Instant::now() < until {
        for _ in 0..64 {
            input.clear();
            input.extend_from_slice(&seeds[rng.below(seeds.len())]);
            mutate(&mut rng, seeds, &mut input);
            runs += 1;
            match catch_unwind(AssertUnwindSafe(|| one(&input))) {
                Ok(Ok(())) => ok += 1,
                Ok(Err(kind)) => {
                    kinds.insert(kind);
                }
                Err(_) => {
                    crashes += 1;
                    save(name, runs, &input);
                }
            }
        }
    }
    let _ = std::panic::take_hook();
    println!(
        "{name}: {runs} executions in {:?}: {ok} read, {} error kinds, {crashes} panics",
        seconds(),
        kinds.len()
    );
    for k in &kinds {
        println!("  {k}");
    }
    assert_eq!(
        crashes, 0,
        "inputs that panicked are in target/fuzz-findings/"
    );
}

fn kind(e: &pamdp_core::Error) -> String {
    // The variant and the message without file, numbers or quoted text, to count kinds.
    let s = format!("{e:?}");
    let variant: String = s.chars().take_while(|c| c.is_alphanumeric()).collect();
    variant
}

#[test]
#[ignore = "a fuzz run; set PARASYM_FUZZ_SECONDS"]
fn fuzz_csv_with_manifest() {
    let data = seed_dataset();
    let mut csv = Vec::new();
    write_csv_to(&data, &mut csv).unwrap();
    let manifest = serde_json::to_vec(&Manifest::new(data.state_space(), data.skills())).unwrap();
    // Seeds: the file, a quoted and CRLF variant, and the manifest (mutated in one run in five).
    let quoted: Vec<u8> = String::from_utf8(csv.clone())
        .unwrap()
        .replace(",reach,", ",\"reach\",")
        .replace('\n', "\r\n")
        .into_bytes();
    let seeds = vec![csv.clone(), quoted];
    let manifests = [manifest];
    let counter = std::sync::atomic::AtomicU64::new(0);
    fuzz("csv", &seeds, &|bytes| {
        let n = counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let m = if n.is_multiple_of(5) {
            let mut rng = Rng(n | 1);
            let mut m = manifests[0].clone();
            mutate(&mut rng, &manifests, &mut m);
            m
        } else {
            manifests[0].clone()
        };
        let manifest: Manifest = serde_json::from_slice(&m).map_err(|_| "manifest json")?;
        let (space, skills) = manifest.spaces().map_err(|e| kind(&e))?;
        let d = read_csv_from(bytes, "f.csv", &space, &skills).map_err(|e| kind(&e))?;
        let mut again = Vec::new();
        write_csv_to(&d, &mut again).unwrap();
        let back = read_csv_from(again.as_slice(), "again.csv", &space, &skills)
            .expect("a dataset read must write back and read again");
        assert!(back == d, "the round trip changed the dataset");
        Ok(())
    });
}

#[test]
#[ignore = "a fuzz run; set PARASYM_FUZZ_SECONDS"]
fn fuzz_msgpack() {
    let data = seed_dataset();
    let mut mp = Vec::new();
    write_msgpack_to(&data, &mut mp, Path::new("seed")).unwrap();
    let mut small = data.clone();
    small.truncate(2);
    let mut mp_small = Vec::new();
    write_msgpack_to(&small, &mut mp_small, Path::new("seed")).unwrap();
    let seeds = vec![mp, mp_small];
    fuzz("msgpack", &seeds, &|bytes| {
        let d = read_msgpack_from(bytes, Path::new("f.msgpack")).map_err(|e| kind(&e))?;
        let mut again = Vec::new();
        write_msgpack_to(&d, &mut again, Path::new("again")).unwrap();
        let back = read_msgpack_from(again.as_slice(), Path::new("again"))
            .expect("a dataset read must write back and read again");
        assert!(back == d, "the round trip changed the dataset");
        Ok(())
    });
}

/// Reads the files named in `PARASYM_FUZZ_REPLAY` (comma-separated) with both readers, to see
/// a finding's panic.
#[test]
#[ignore = "replays fuzz findings named in PARASYM_FUZZ_REPLAY"]
fn replay() {
    let data = seed_dataset();
    let (space, skills) = (data.state_space().clone(), data.skills().to_vec());
    for f in std::env::var("PARASYM_FUZZ_REPLAY")
        .unwrap_or_default()
        .split(',')
    {
        let bytes = std::fs::read(f).unwrap();
        println!(
            "{f}: csv {:?}",
            read_csv_from(bytes.as_slice(), f, &space, &skills).map(|d| d.len())
        );
        let d = read_msgpack_from(bytes.as_slice(), Path::new(f));
        println!("{f}: msgpack {:?}", d.as_ref().map(Dataset::len));
        if let Ok(d) = d {
            let mut again = Vec::new();
            write_msgpack_to(&d, &mut again, Path::new("again")).unwrap();
            let back = read_msgpack_from(again.as_slice(), Path::new("again"));
            println!("  again: {:?}", back.as_ref().map(|b| b == &d));
            if let Ok(b) = back {
                let nan = |a: ndarray::ArrayView2<'_, f64>| a.iter().filter(|x| x.is_nan()).count();
                println!("  theta NaN {} / {}", nan(d.theta()), nan(b.theta()));
            }
        }
    }
}
