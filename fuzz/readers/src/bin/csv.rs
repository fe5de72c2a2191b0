//! AFL++ target: any bytes, read as a dataset CSV for a fixed manifest (two state variables,
//! a skill with one θ and one without), give a dataset or an error, never a panic; a dataset
//! read writes back and reads again to the same dataset.

use pamdp_core::{ParameterSpace, Skill, StateSpace};

fn main() {
    let space = StateSpace::new(["target.x", "target.down"]).expect("names");
    let skills = vec![
        Skill::new("fire", ParameterSpace::new([("angle", 0.0, 1.0)]).expect("Θ")).expect("skill"),
        Skill::new("lift", ParameterSpace::none()).expect("skill"),
    ];
    afl::fuzz!(|data: &[u8]| {
        let Ok(d) = pamdp_core::io::read_csv_from(data, "fuzz.csv", &space, &skills) else {
            return;
        };
        let mut out = Vec::new();
        pamdp_core::io::write_csv_to(&d, &mut out).expect("writes");
        let again = pamdp_core::io::read_csv_from(&out[..], "again.csv", &space, &skills)
            .expect("reads back");
        assert_eq!(again, d);
        let _ = pamdp_core::audit::audit(&d, &Default::default());
        let _ = pamdp_core::audit::cannot_learn(&d);
    });
}
