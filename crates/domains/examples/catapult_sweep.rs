//! Prints the outcome of a θ sweep with all walls standing (the table in docs/catapult.md).
//!
//! `cargo run -p domains --example catapult_sweep -- [steps] [θ of earlier shots ...]`: the
//! sweep starts from the scene that the earlier shots (if any) leave.
use domains::catapult::{Catapult, CatapultParams, goals};

fn main() -> anyhow::Result<()> {
    let steps: usize = std::env::args().nth(1).map_or(Ok(158), |s| s.parse())?;
    let mut env = Catapult::new(CatapultParams::default())?;
    for a in std::env::args().skip(2) {
        env.shoot(a.parse()?)?;
    }
    let mut runs: Vec<(f64, f64, String)> = Vec::new();
    println!(
        "theta   outcome  w1(x,y,phi)          w2(x,y,phi)          w3(x,y,phi)         o1phi o2phi steps"
    );
    for k in 0..steps {
        let theta = 1.57 * k as f64 / (steps - 1) as f64;
        let mut e = env.clone();
        let before = e.state();
        let t = e.shoot_traced(theta)?;
        let s = t.after.state();
        let mut label = goals_label(&before, &s);
        if goals::wall1_against_obstacle1(&s, e.params())? {
            label.push_str(" against");
        }
        match runs.last_mut() {
            Some(r) if r.2 == label => r.1 = theta,
            _ => runs.push((theta, theta, label.clone())),
        }
        let o = t.after.obstacles.map(|o| o.phi());
        println!(
            "{theta:.3}  {:<14} ({:6.2},{:5.2},{:5.2}) ({:6.2},{:5.2},{:5.2}) ({:6.2},{:5.2},{:5.2}) {:5.2} {:5.2} {} {}",
            label,
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            s[6],
            s[7],
            s[8],
            o[0],
            o[1],
            t.steps,
            if t.settled { "" } else { "CAP" }
        );
    }
    println!("\nwindows (wall 1, 2, 3: D down, m moved, . untouched; `against`: goal 2 holds)");
    for (a, b, label) in runs {
        println!("{a:.3}–{b:.3}  {label}");
    }
    Ok(())
}

fn goals_label(before: &[f64], after: &[f64]) -> String {
    let mut out = String::new();
    for i in 0..3 {
        let moved = (0..3).any(|j| (before[3 * i + j] - after[3 * i + j]).abs() > 0.01);
        let c = if goals::wall_down(after, i).unwrap_or(false) {
            'D'
        } else if moved {
            'm'
        } else {
            '.'
        };
        out.push(c);
    }
    out
}
