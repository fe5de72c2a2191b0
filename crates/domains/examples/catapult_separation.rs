//! Measures how far apart a collected dataset's wall outcomes lie (the separation section of
//! docs/catapult.md): for each wall, among shots that change it, a histogram of φ after the
//! shot, and the nearest distance in (x, y, φ) between "standing" (|φ| ≤ 1.2) and "down".
//!
//! `cargo run -p domains --example catapult_separation -- [shots] [seed]`
use domains::catapult::{Catapult, CatapultParams, goals::DOWN_PHI};
use pamdp_core::collect;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let shots: usize = args.next().map_or(Ok(10_000), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(1), |s| s.parse())?;
    let mut p = CatapultParams::default();
    for a in args {
        let (k, v) = a
            .split_once('=')
            .ok_or_else(|| anyhow::anyhow!("{a}: want key=value"))?;
        let v: f64 = v.parse()?;
        match k {
            "launch_speed" => p.launch_speed = v,
            "ball_density" => p.ball_density = v,
            "ball_radius" => p.ball_radius = v,
            "wall_width" => p.wall_width = v,
            "wall_height" => p.wall_height = v,
            "wall_density" => p.wall_density = v,
            "obstacle_gap" => p.obstacle_gap = v,
            "obstacle_width" => p.obstacle_width = v,
            "obstacle_height" => p.obstacle_height = v,
            "obstacle_density" => p.obstacle_density = v,
            "friction" => p.friction = v,
            "restitution" => p.restitution = v,
            "wall2" => p.wall_x[1] = v,
            "wall3" => p.wall_x[2] = v,
            _ => anyhow::bail!("unknown parameter {k}"),
        }
    }
    let env = Catapult::new(p)?;
    if std::env::var("SWEEP").is_ok() {
        let mut runs: Vec<(f64, f64, String)> = Vec::new();
        for k in 0..158 {
            let theta = 1.57 * k as f64 / 157.0;
            let mut e = env.clone();
            let s = e.shoot(theta)?;
            let mut label = String::new();
            for i in 0..3 {
                let moved = (0..3).any(|j| (env.state()[3 * i + j] - s[3 * i + j]).abs() > 0.01);
                label.push(if s[3 * i + 2].abs() > DOWN_PHI {
                    'D'
                } else if moved {
                    'm'
                } else {
                    '.'
                });
            }
            if domains::catapult::wall1_against_obstacle1(&s, e.params())? {
                label.push_str(&format!(" against {:.2}", s[2]));
            }
            match runs.last_mut() {
                Some(r) if r.2 == label => r.1 = theta,
                _ => runs.push((theta, theta, label.clone())),
            }
        }
        let mut line = String::new();
        for k in 0..60 {
            let theta = 0.01 * f64::from(k);
            let (mut ag, mut dn) = (0, 0);
            for dx in [-0.05, -0.025, 0.0, 0.025, 0.05] {
                let mut e = env.clone();
                e.reset_canonical(e.params().wall_x[0] + dx);
                let s = e.shoot(theta)?;
                ag += usize::from(domains::catapult::wall1_against_obstacle1(&s, e.params())?);
                dn += usize::from(s[2].abs() > DOWN_PHI && s[5].abs() <= DOWN_PHI);
            }
            line.push_str(&format!("{theta:.2}:{ag}{dn} "));
        }
        println!("against/down of 5: {line}");
        for (a, b, l) in runs {
            print!("{a:.2}-{b:.2} {l} | ");
        }
        println!();
    }
    let mut cp = env.paper_collect_params(seed);
    cp.transitions = shots;
    let d = collect(&env, &cp, &|_| {})?;
    let (before, after) = (d.before(), d.after());
    for w in 0..3 {
        let mut hist = [0usize; 20];
        let (mut standing, mut down) = (Vec::new(), Vec::new());
        for i in 0..d.len() {
            let changed = (0..3).any(|j| before[[i, 3 * w + j]] != after[[i, 3 * w + j]]);
            if !changed {
                continue;
            }
            let v = [
                after[[i, 3 * w]],
                after[[i, 3 * w + 1]],
                after[[i, 3 * w + 2]],
            ];
            let bin = (((v[2] + 0.4) / 0.1).floor().max(0.0) as usize).min(19);
            hist[bin] += 1;
            if v[2].abs() > DOWN_PHI {
                down.push(v);
            } else {
                standing.push(v);
            }
        }
        let mut nearest = f64::INFINITY;
        for a in &standing {
            for b in &down {
                let dist =
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
                nearest = nearest.min(dist);
            }
        }
        let max_phi = standing
            .iter()
            .map(|v| v[2])
            .fold(f64::NEG_INFINITY, f64::max);
        let min_y = standing.iter().map(|v| v[1]).fold(f64::INFINITY, f64::min);
        let min_down = down
            .iter()
            .map(|v| v[2].abs())
            .fold(f64::INFINITY, f64::min);
        println!(
            "wall {}: {} standing (max φ {max_phi:.3}, min y {min_y:.3}), {} down (min |φ| {min_down:.3}), nearest {nearest:.3}",
            w + 1,
            standing.len(),
            down.len()
        );
        let line: Vec<String> = hist
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(b, c)| {
                format!(
                    "[{:.1},{:.1}):{c}",
                    b as f64 * 0.1 - 0.4,
                    b as f64 * 0.1 - 0.3
                )
            })
            .collect();
        println!("  φ: {}", line.join(" "));
    }
    Ok(())
}
