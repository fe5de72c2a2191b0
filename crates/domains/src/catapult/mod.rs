//! The catapult of the paper's virtual experiment (§IV-A, Figures 2–4): a launcher at the origin
//! fires a ball at angle θ at three walls; two obstacles stand beyond walls 1 and 2 and fall
//! only when their wall falls onto them. Real 2-D rigid-body dynamics (rapier2d, deterministic).
//!
//! - [`CatapultParams`] — the geometry, materials and simulation settings, with `check()`.
//! - [`Catapult`] — the [`Environment`](pamdp_core::Environment): one skill `shootAtAngle(θ)`,
//!   θ ∈ [0, 1.57]; state = each wall's (x, y, φ).
//! - [`goals`] — the paper's two goals as predicates on the true state.
//! - [`Scene`], [`ShotTrace`] — the full situation and a traced shot, for pictures.

mod env;
pub mod goals;
mod params;
mod scene;

pub use env::{Catapult, STATE_NAMES, THETA_MAX};
pub use goals::{all_walls_down, wall_down, wall1_against_obstacle1};
pub use params::CatapultParams;
pub use scene::{BodyPose, Scene, ShotTrace};
