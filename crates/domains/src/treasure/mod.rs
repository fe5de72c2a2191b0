//! The Treasure Game of Konidaris, Kaelbling & Lozano-Pérez, "From Skills to Symbols" (JAIR
//! 2018, §6.2), ported from the rules of the public `gym-treasure-game`: a small platform game in
//! which the agent climbs down into a dungeon, fetches a key, opens a bolt with it, takes a gold
//! coin behind the door the bolt held, and climbs back to the top. Options run frame by frame in
//! the game's pixel world (gravity, ladders, jumps, noisy moves); see `docs/treasure.md`.
//!
//! - [`Treasure`] — the [`Environment`](pamdp_core::Environment): nine options without
//!   parameters ([`TreasureOption`]), a state of nine normalized variables ([`STATE_NAMES`]).
//! - [`collect`], [`collect_with`] — the JAIR data collection: 40 episodes × 1,000 options drawn
//!   uniformly among those that can run.
//! - [`goal_reached`], [`GOAL_PREDICATES`] — the game's goal on the true state and as predicates
//!   for the planner.
//! - The level: [`DOORS`], [`HANDLES`], [`KEY_START`], [`BOLT`], [`GOLD_START`].
//!
//! # Example
//!
//! From the start, climb down the ladder and walk to the handle at the left end of the top
//! corridor; working it opens the top door (unless it only wiggles, one time in five):
//!
//! ```
//! use domains::treasure::{Treasure, TreasureOption::*};
//! use pamdp_core::{Environment, rng::rng};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut env = Treasure::new()?;
//! let mut r = rng(3);
//! env.reset(&mut r);
//! assert_eq!(env.player_cell(), (4, 0));
//! assert!(!env.can_run(Interact));
//! for option in [DownLadder, GoLeft] {
//!     assert!(env.run_option(option, &mut r).is_some());
//! }
//! assert_eq!(env.player_cell(), (1, 1));
//! assert_eq!(env.door_closed(0), Some(true));
//! let step = env.execute(Interact.id(), &[], &mut r)?;
//! assert!(step.executed);
//! # Ok(()) }
//! ```

mod collect;
mod env;
mod game;
mod goals;
mod level;
mod options;

pub use collect::{CollectParams, collect, collect_with};
pub use env::{STATE_NAMES, Treasure};
pub use goals::{GOAL_PREDICATES, goal_reached};
pub use level::{
    BOLT, CELL, COLUMNS, DOORS, GOLD_START, HANDLES, HEIGHT, KEY_START, KEY_USED, ROWS, Tile, WIDTH,
};
pub use options::{MAX_FRAMES, OptionRun, TreasureOption};
