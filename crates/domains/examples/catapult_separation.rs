//! Measures how far apart a collected dataset's wall outcomes lie (the separation section of
//! docs/catapult.md): for each wall, among shots that change it, a histogram of φ after the
//! shot, and the nearest distance in (x, y, φ) between "standing" (|φ| ≤ 1.2) and "down".
//!
//! `cargo run -p domains --example catapult_separation -- [shots] [seed] [name=value ...]`:
//! `name=value` overrides a geometry or material default (e.g. `obstacle_height=1.2`), for
//! trying other scenes; with `SWEEP=1` in the environment it first prints the θ windows from the
//! canonical scene and, per θ in [0, 0.59], how many of five start positions of wall 1 end
//! against obstacle 1 / with wall 1 down. It also prints the episode count and the success of
//! the two one-shot operators from wall 1 at its start.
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
            "rest_tolerance" => p.rest_tolerance = v,
            "wall2" => p.wall_x[1] = v,
            "wall3" => p.wall_x[2] = v,
            _ => anyhow::bail!("unknown parameter {k}"),
        }
    }
    let p_x0 = p.wall_x[0];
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
    let episodes = d.episodes();
    let ends: Vec<usize> = (0..d.len())
        .filter(|&i| i + 1 == d.len() || episodes[i + 1] != episodes[i])
        .collect();
    let all_down = ends
        .iter()
        .filter(|&&i| domains::catapult::all_walls_down(&after.row(i).to_vec()).unwrap_or(false))
        .count();
    println!(
        "{} shots in {} episodes, {all_down} end with all walls down",
        d.len(),
        ends.len()
    );
    // Effect masks (variables changed by more than 1e-3), most frequent first.
    let mut masks = std::collections::BTreeMap::<Vec<&str>, usize>::new();
    for i in 0..d.len() {
        let m: Vec<&str> = (0..9)
            .filter(|&j| (before[[i, j]] - after[[i, j]]).abs() > 1e-3)
            .map(|j| domains::catapult::STATE_NAMES[j])
            .collect();
        *masks.entry(m).or_default() += 1;
    }
    let mut masks: Vec<_> = masks.into_iter().collect();
    masks.sort_by_key(|(_, n)| std::cmp::Reverse(*n));
    println!("effect masks: {masks:?}");
    // The two one-shot operators, from wall 1 upright at its start.
    for (lo, hi, what) in [(0.23, 0.51, "down"), (0.07, 0.14, "against")] {
        let (mut n, mut ok) = (0, 0);
        for i in 0..d.len() {
            let th = d.theta()[[i, 0]];
            let b = before.row(i).to_vec();
            let fresh = (b[0] - p_x0).abs() <= 0.05 + 1e-6 && b[1] == 1.0 && b[2] == 0.0;
            if th < lo || th > hi || !fresh {
                continue;
            }
            let a = after.row(i).to_vec();
            n += 1;
            ok += usize::from(if what == "down" {
                domains::catapult::wall_down(&a, 0)?
            } else {
                domains::catapult::wall1_against_obstacle1(&a, env.params())?
            });
        }
        println!("θ ∈ [{lo}, {hi}] from wall 1 at its start: {ok} of {n} {what}");
    }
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
        // DBSCAN at the paper's ε = 0.32, min_samples scaled from 100 per 10,000 shots.
        let rows: Vec<[f64; 3]> = standing.iter().chain(&down).copied().collect();
        let x = ndarray::Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]);
        let min_samples = (shots / 100).max(2);
        let c = partition::DbscanParams {
            eps: 0.32,
            min_samples,
        }
        .check()?
        .fit(x.view())?;
        let mut members = vec![(0usize, 0usize); c.n_clusters()];
        for (r, l) in rows.iter().zip(c.labels()) {
            if let Some(l) = *l {
                if r[2].abs() > DOWN_PHI {
                    members[l].1 += 1;
                } else {
                    members[l].0 += 1;
                }
            }
        }
        let noise = c.labels().iter().filter(|l| l.is_none()).count();
        println!(
            "  DBSCAN(0.32, {min_samples}): (standing, down) per cluster {members:?}, noise {noise}"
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
