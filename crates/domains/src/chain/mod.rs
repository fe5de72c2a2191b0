//! Chain worlds: random parameterized-skill domains with a known answer, for testing that a
//! learner generalizes. Each seed draws a different small world ([`ChainWorld::new`]):
//!
//! - a **chain** of 3 or 4 skills ([`Link`]s); skill `i` runs only once link `i − 1` is done and
//!   its own is not, and, when it has θ (0, 1 or 2 dimensions, each in `[0, hi]`,
//!   hi ∈ [1, 3]), moves its object `obj{i}.…` from `start` to `done` only for θ in a window
//!   (15–35 % of the range wide, 30–50 % per side in 2-D; θ is read with noise σ = 0.005). A
//!   miss moves the object partly, to `miss`, a value that does not count. Link `i` is done when
//!   its object is within 0.25 of `done`; the goal is the last link done
//!   ([`ChainWorld::goal_predicates`]).
//! - skills that do nothing useful (`Idle0`, `Idle1`), 1–3 **distractor** variables drawn
//!   afresh after every skill that runs, Gaussian noise on every effect, and in half the worlds a
//!   **dead end**: `Force(θ)` with θ above a threshold breaks the first object for good
//!   (`obj0.broken`) while it is not done.
//!
//! With `sensors`, the same rules as a robot's logger records them:
//!
//! - every reading of every variable carries sensor noise (σ = 0.1 % of the variable's span),
//!   the unchanged ones too, and the state after a skill is the same reading as the state before
//!   the next ([`ChainEnv`] keeps the true state and returns readings);
//! - a skill starts only with its object on its start spot (within 10 % of the way to done); a
//!   miss leaves the object somewhere along the way, continuously, further the further θ was
//!   from the window;
//! - a skill `ResetObjects` puts every object that is not done back on its start spot.
//!
//! [`ChainEnv`] is the [`Environment`](pamdp_core::Environment): collect it with
//! [`pamdp_core::collect()`] and [`ChainEnv::collect_params`] (episodes of (8 with sensors, else
//! 4) × chain length + 6 steps, ending at the goal). [`ChainWorld::success_rate`] runs an
//! open-loop plan back ([`parse_plan`] reads what `parasym plan --json` prints);
//! [`ChainWorld::reference_plan`] is a plan that works; [`ChainWorld::describe`] says it all.
//! The example `chain_world` does the same from the command line.
//!
//! # Example
//!
//! ```
//! use domains::chain::{ChainEnv, ChainWorld};
//! use pamdp_core::collect;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let world = ChainWorld::new(11, false);
//! let plan = world.reference_plan();
//! assert_eq!(plan.len(), world.links.len());
//! assert!(world.success_rate(&plan, 200, 1)? >= 0.9);
//! // The first link alone does not reach the goal.
//! assert_eq!(world.success_rate(&plan[..1], 50, 1)?, 0.0);
//!
//! let env = ChainEnv::new(world)?;
//! let data = collect(&env, &env.collect_params(500), &|_| {})?;
//! assert_eq!(data.len(), 500);
//! # Ok(()) }
//! ```

mod env;
mod plan;
mod world;

pub use env::ChainEnv;
pub use plan::parse_plan;
pub use world::{
    ChainWorld, DONE_TOLERANCE, DeadEnd, IdleSkill, Link, PlanStep, SENSOR_NOISE_SHARE,
    START_SPOT_SHARE, THETA_NOISE,
};

impl ChainWorld {
    /// What the world is: its rules as JSON (this value, serialized), then the reference plan
    /// as `[skill, lower, upper]` steps (a list [`parse_plan`] reads) and its measured success
    /// over 500 runs with seed 1.
    ///
    /// # Errors
    /// As [`ChainWorld::success_rate`] (a world from [`ChainWorld::new`] gives none).
    pub fn describe(&self) -> crate::Result<String> {
        let rules = serde_json::to_string_pretty(self)
            .map_err(|e| crate::Error::Plan(format!("the world as JSON: {e}")))?;
        let plan = self.reference_plan();
        let steps: Vec<serde_json::Value> = plan
            .iter()
            .map(|s| serde_json::json!([s.skill, s.lower, s.upper]))
            .collect();
        let rate = self.success_rate(&plan, 500, 1)?;
        Ok(format!(
            "{rules}\na plan that works: {} -> {rate}\n",
            serde_json::Value::Array(steps)
        ))
    }
}
