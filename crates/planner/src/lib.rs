//! Planning on grounded PPDDL tasks ([`pamdp_core::task::Task`]): value iteration (the exact
//! reference), RTDP, and LRTDP (Bonet & Geffner 2003) with checkSolved labelling and residual ε,
//! the `zero` and `min-min` heuristics, two objectives (goal probability, the paper's
//! skill-optimal plan; or mini-gpt's expected cost with a dead-end penalty), exact policy
//! evaluation, seeded simulation, and the [`Planner`](pamdp_core::Planner) stage of the
//! pipeline for a learned [`SymbolicModel`](pamdp_core::SymbolicModel) (paper §III).
//!
//! States are bitsets of `u64` words kept once in an arena with an open-addressing table of
//! `u32` ids; successor distributions are computed once per state and cached.
//!
//! # Example
//!
//! ```
//! use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
//! use planner::{solve, PlanObjective, PlannerParams};
//!
//! // `try` reaches the goal with probability 1/2 and otherwise changes nothing: the expected
//! // number of tries is 2.
//! let task = Task {
//!     name: "coin".into(),
//!     domain: "coin".into(),
//!     atoms: vec!["(heads)".into()],
//!     actions: vec![Action {
//!         name: "(try)".into(),
//!         precondition: vec![],
//!         effect: Effect::Probabilistic(vec![(0.5, Effect::Add(0))]),
//!     }],
//!     init: vec![],
//!     goal: Condition::Lit(Lit::pos(0)),
//!     goal_reward: None,
//!     metric: None,
//! };
//! let mut sol = solve(&task, &PlannerParams::default())?;
//! assert!((sol.value_s0() - 2.0).abs() < 1e-2);
//! let eval = sol.evaluate();
//! assert!((eval.goal_probability - 1.0).abs() < 1e-9);
//! assert!((eval.expected_cost - 2.0).abs() < 1e-9);
//!
//! let params = PlannerParams { objective: PlanObjective::MaxProb, ..PlannerParams::default() };
//! assert!((solve(&task, &params)?.evaluate().goal_probability - 1.0).abs() < 1e-9);
//! # Ok::<(), planner::Error>(())
//! ```
#![deny(missing_docs)]

pub mod error;
pub mod eval;
pub mod graph;
pub mod heuristic;
pub mod model_planner;
pub mod params;
pub mod report;
pub mod solve;
pub mod store;
#[cfg(test)]
mod test_tasks;

pub use error::{Error, Result};
pub use eval::{Evaluation, Simulation};
pub use heuristic::Heuristic;
pub use model_planner::{SymbolicPlanner, cautious_model, model_task, wilson_lower};
pub use params::{Algorithm, PlanObjective, PlannerParams};
pub use report::Report;
pub use solve::{Solution, Stats, clamp_probability, solve};
