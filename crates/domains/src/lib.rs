//! The experiment domains of parasym: simulated environments that implement pamdp-core's
//! [`Environment`](pamdp_core::Environment), so the learning pipeline can collect data from
//! them and plans can be run back in them.
//!
//! - [`catapult`] — the virtual experiment of Ames, Thackston & Konidaris (IROS 2018, §IV-A):
//!   a ball fired at angle θ at three walls, in real 2-D rigid-body physics (rapier2d,
//!   deterministic), one skill `shootAtAngle(θ)`, θ ∈ [0, 1.57].
//! - [`coffee`] — the robot experiment (§IV-B), simulated: unlock a cabinet, open it, place the
//!   cup in the coffee machine and press the button, seen through noisy image-space features;
//!   the paper's 202 trials from [`coffee::paper_dataset`].
//! - [`treasure`] — the Treasure Game of Konidaris, Kaelbling & Lozano-Pérez (JAIR 2018), a
//!   platform game with nine options and no parameters, and the JAIR random-option data
//!   collection ([`treasure::collect`]).
//! - [`chain`] — random chain worlds with a known answer, one per seed: skills that work only
//!   after the one before and only for θ in a window, distractors, noise, sometimes a dead
//!   end, and with sensors noisy readings, start spots and continuous misses; for trying a
//!   learner on many worlds quickly.
//!
//! # Example
//!
//! Knock all three walls down with three shots from the canonical start (angles from the θ sweep
//! in `docs/catapult.md`), and collect a few transitions with the random agent:
//!
//! ```
//! use domains::catapult::{Catapult, CatapultParams, all_walls_down, wall_down};
//! use pamdp_core::collect;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut env = Catapult::new(CatapultParams::default())?;
//! let s = env.shoot(0.3)?; // wall 1 falls onto obstacle 1
//! assert!(wall_down(&s, 0)? && !wall_down(&s, 1)?);
//! env.shoot(0.4)?; // over the fallen wall 1 into wall 2
//! let s = env.shoot(0.6)?; // a lob onto wall 3
//! assert!(all_walls_down(&s)?);
//!
//! let fresh = Catapult::new(CatapultParams::default())?;
//! let mut params = fresh.paper_collect_params(7);
//! params.transitions = 20;
//! let data = collect(&fresh, &params, &|_| {})?;
//! assert_eq!(data.len(), 20);
//! assert_eq!(data.state_space().names()[2], "wall1.phi");
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

pub mod catapult;
pub mod chain;
pub mod coffee;
mod error;
pub mod treasure;

pub use error::{Error, Result};
