#![allow(missing_docs, clippy::unwrap_used)]
fn main() {
    let l = parasym::model::load(std::path::Path::new(
        "target/reproduce/catapult/model.msgpack",
    ))
    .unwrap();
    let d = pamdp_core::io::read_msgpack(std::path::Path::new(
        "target/reproduce/catapult/dataset.msgpack",
    ))
    .unwrap();
    let sd = d.skill_data(pamdp_core::SkillId(0)).unwrap();
    for (i, g) in l.groundings.iter().enumerate() {
        if ![6usize, 12, 17, 1].contains(&i) {
            continue;
        }
        let vars = &l.factors[g.factor].variables;
        println!("symbol {i} vars {vars:?}");
        for s in &g.sources {
            if let parasym::pipeline::symbols::Source::Effect { partition, outcome } = s {
                let o = &l.partitions[*partition].partition.outcomes[*outcome];
                let v = *vars.last().unwrap();
                let vals: Vec<f64> = o.samples.iter().map(|&r| sd.after[[r, v]]).collect();
                let m = vals.iter().sum::<f64>() / vals.len() as f64;
                let mn = vals.iter().cloned().fold(f64::INFINITY, f64::min);
                let mx = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                println!(
                    "  p{partition} o{outcome} n={} mask={:?} last-var mean {m:.3} [{mn:.3}, {mx:.3}] θ {}",
                    vals.len(),
                    o.mask,
                    l.partitions[*partition].partition.theta_range
                );
            } else {
                println!("  start");
            }
        }
    }
}
