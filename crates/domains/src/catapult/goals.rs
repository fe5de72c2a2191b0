//! Goal tests on the true state, for measuring whether a plan succeeded (paper §IV-A, Figure 4:
//! "knock down all the walls" and "move the first wall against the first obstacle without
//! knocking it down").

use super::{BodyPose, CatapultParams};
use crate::{Error, Result};

/// A wall is **down** when |φ| exceeds this (1.2 rad ≈ 69°): lying flat (φ ≈ π/2) or on its
/// fallen obstacle (then |φ| ≥ 1.35 with the default geometry). Standing, pushed or tilted against
/// a standing obstacle, it is at most about 0.35 rad (docs/catapult.md, "Separation of outcomes").
pub const DOWN_PHI: f64 = 1.2;

/// A wall counts as **against** its obstacle when its far face lies within this distance of the
/// obstacle's canonical near face (0.1 m).
pub const AGAINST_TOLERANCE: f64 = 0.1;

fn wall(state: &[f64], i: usize) -> Result<(f64, f64, f64)> {
    if state.len() != 9 {
        return Err(Error::State(pamdp_core::Error::DimensionMismatch {
            what: "catapult state".into(),
            expected: 9,
            got: state.len(),
        }));
    }
    Ok((state[3 * i], state[3 * i + 1], state[3 * i + 2]))
}

/// Whether wall `i` (0, 1 or 2) is down: |φ| > [`DOWN_PHI`].
///
/// # Errors
/// [`Error::InvalidParameter`] for a wall index past 2; [`Error::State`] unless the state has
/// nine variables.
pub fn wall_down(state: &[f64], i: usize) -> Result<bool> {
    if i > 2 {
        return Err(Error::invalid("wall", i, "must be 0, 1 or 2"));
    }
    Ok(wall(state, i)?.2.abs() > DOWN_PHI)
}

/// The paper's first goal, all three walls down, as goal predicates over the state variables
/// (`Predicate::parse` of the `parasym` crate reads them): `|wallI.phi| > DOWN_PHI` for each wall.
/// They hold exactly where [`all_walls_down`] does.
pub fn all_walls_down_predicates() -> Vec<String> {
    (1..=3)
        .map(|i| format!("|wall{i}.phi| > {DOWN_PHI}"))
        .collect()
}

/// The paper's first goal: all three walls down.
///
/// # Errors
/// [`Error::State`] unless the state has nine variables.
pub fn all_walls_down(state: &[f64]) -> Result<bool> {
    Ok(wall_down(state, 0)? && wall_down(state, 1)? && wall_down(state, 2)?)
}

/// The paper's second goal: wall 1 moved against obstacle 1 and not knocked down — |φ| ≤
/// [`DOWN_PHI`] and the wall's farthest corner (upright: its far face; leaning: its top) reaches
/// within [`AGAINST_TOLERANCE`] of obstacle 1's canonical near face
/// (`wall_x[0] + wall_width/2 + obstacle_gap`). In the canonical pose the gap is `obstacle_gap`
/// (0.3 m by default), so the wall must have moved.
///
/// # Errors
/// [`Error::State`] unless the state has nine variables.
pub fn wall1_against_obstacle1(state: &[f64], p: &CatapultParams) -> Result<bool> {
    let (x, y, phi) = wall(state, 0)?;
    let pose = BodyPose { x, y, angle: -phi };
    let reach = pose
        .corners(p.wall_width, p.wall_height)
        .iter()
        .map(|c| c[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let obstacle_face = p.obstacle_x(0) - p.obstacle_width / 2.0;
    Ok(phi.abs() <= DOWN_PHI && reach >= obstacle_face - AGAINST_TOLERANCE)
}
