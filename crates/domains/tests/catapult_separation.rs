//! The outcome classes of each wall lie far apart in a collected dataset, so that DBSCAN at the
//! paper's ε = 0.32 (§IV-A2) on the raw after-state values cannot chain a standing wall and a
//! fallen one into one effect cluster (docs/catapult.md, "Separation of outcomes").
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::catapult::{Catapult, CatapultParams, goals::DOWN_PHI};
use ndarray::Array2;
use pamdp_core::{Dataset, collect};
use partition::DbscanParams;
use std::sync::OnceLock;

/// No wall ever comes to rest with φ in this open interval (radians): below it a wall stands
/// (upright, pushed, or leaning on its obstacle), above it the wall is down.
const GAP: (f64, f64) = (0.5, 1.3);

/// 3,000 shots of the paper's collection (θ uniform on [0, 1.57], 10-shot episodes), seed 1,
/// collected once for both tests.
fn dataset() -> &'static Dataset {
    static DATA: OnceLock<Dataset> = OnceLock::new();
    DATA.get_or_init(|| {
        let env = Catapult::new(CatapultParams::default()).unwrap();
        let mut p = env.paper_collect_params(1);
        p.transitions = 3_000;
        collect(&env, &p, &|_| {}).unwrap()
    })
}

/// The (x, y, φ) after the shot of wall `w`, for every shot that changed that wall.
fn changed(d: &Dataset, w: usize) -> Vec<[f64; 3]> {
    let (before, after) = (d.before(), d.after());
    (0..d.len())
        .filter(|&i| (0..3).any(|j| before[[i, 3 * w + j]] != after[[i, 3 * w + j]]))
        .map(|i| [0, 1, 2].map(|j| after[[i, 3 * w + j]]))
        .collect()
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(u, v)| (u - v).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn standing_and_down_walls_are_far_apart_in_the_raw_after_state() {
    let d = dataset();
    assert_eq!(d.len(), 3_000);
    for w in 0..3 {
        let rows = changed(d, w);
        let in_gap: Vec<_> = rows
            .iter()
            .filter(|r| r[2] > GAP.0 && r[2] < GAP.1)
            .collect();
        assert!(
            in_gap.is_empty(),
            "wall {}: φ in the gap: {in_gap:?}",
            w + 1
        );
        let (down, standing): (Vec<_>, Vec<_>) = rows.iter().partition(|r| r[2].abs() > DOWN_PHI);
        // Both classes occur often for every wall (wall 1 pushed against obstacle 1, wall 2
        // nudged, wall 3 pushed at its foot; each wall toppled).
        assert!(standing.len() >= 50, "wall {}: {}", w + 1, standing.len());
        assert!(down.len() >= 200, "wall {}: {}", w + 1, down.len());
        let nearest = standing
            .iter()
            .flat_map(|a| down.iter().map(move |b| dist(a, b)))
            .fold(f64::INFINITY, f64::min);
        // The paper's ε is 0.32; the classes are about four times that apart.
        assert!(nearest > 1.2, "wall {}: nearest pair {nearest}", w + 1);
    }
}

#[test]
fn dbscan_at_the_papers_epsilon_never_mixes_standing_and_down() {
    let d = dataset();
    // ε as in the paper; min_samples scaled from its 100 of 10,000 shots to 3,000.
    let dbscan = DbscanParams {
        eps: 0.32,
        min_samples: 30,
    }
    .check()
    .unwrap();
    for w in 0..3 {
        let rows = changed(d, w);
        let x = Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]);
        let c = dbscan.fit(x.view()).unwrap();
        let mut class = vec![None; c.n_clusters()];
        for (r, l) in rows.iter().zip(c.labels()) {
            if let Some(l) = *l {
                let down = r[2].abs() > DOWN_PHI;
                match class[l] {
                    None => class[l] = Some(down),
                    Some(k) => assert_eq!(k, down, "wall {}: cluster {l} mixes", w + 1),
                }
            }
        }
        // Both classes have a cluster of their own.
        assert!(class.contains(&Some(true)), "wall {}: {class:?}", w + 1);
        assert!(class.contains(&Some(false)), "wall {}: {class:?}", w + 1);
    }
}
