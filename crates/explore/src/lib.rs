//! Closing the loop for parasym: learn a model, plan for the goal, run the plan, and spend the
//! next transitions where the model is unsure, until the goal's measured success reaches a
//! target or a budget of transitions is spent.
//!
//! The paper (Ames, Thackston & Konidaris, IROS 2018) learns from random executions
//! (§IV-A1: θ drawn uniformly until 10,000 executions are collected) and measures a plan by
//! running it with θ drawn uniformly from each step's range (§IV-B3). Rare effects decide
//! success there: a goal-reaching transition is a few in thousands of random ones. This crate
//! runs rounds instead ([`Explore::run`]): each round learns from all the data so far
//! ([`parasym::pipeline::Pipeline::learn`]), plans ([`parasym::pipeline::Pipeline::plan_goal`]),
//! runs the plan open loop as §IV-B3 does and counts how often it reaches the goal, and, if
//! that is not yet enough, collects
//!
//! - **probes** from the states the plan's prefixes reach: the next step with θ drawn inside
//!   and around its θ box, or the skill tried least often in the reached state's symbol
//!   combination (never tried, first);
//! - **frontier probes**: the model plans to each of its rarest symbols (fewest grounding
//!   samples), runs that plan, and there tries the skill least tried in the reached symbol
//!   combination. Before any plan reaches the goal (a goal no learned symbol can say yet:
//!   no random episode got there often enough), every probe is one, so the data reaches
//!   one rare effect further each round;
//! - a share of ordinary **random episodes** ([`pamdp_core::run_episode`]), as the paper
//!   collects.
//!
//! Every executed transition counts against the budget and goes into the dataset, the
//! measuring runs included: they are real data. The rules and their defaults are
//! [`ExploreParams`]'.
//!
//! **The data stays the user's.** With [`ExploreParams::dataset`] set, the whole dataset is
//! written after every round, atomically (a temporary file renamed over the old one), as the
//! MessagePack file `parasym learn` reads, with a small round-state file beside it
//! ([`state_path`]). A run that finds the file resumes from it, and a run interrupted after any
//! round and resumed ends with the same dataset, byte for byte, as one never interrupted: round
//! `r` draws only from seeds under [`pamdp_core::rng::task_seed`]`(seed, r)`, and every episode
//! of a round from its own seed, so a seed gives the same run whatever the thread count.
//!
//! # Example
//!
//! A target stands at x ≈ 5; `fire(θ)` knocks it down when θ ∈ [0.4, 0.6] (the example of
//! the `parasym` crate). Exploration learns, plans the shot, and stops once 20 measuring runs
//! all reach the goal:
//!
//! ```
//! use explore::{Control, ExploreParams, Goal};
//! use pamdp_core::{Environment, ParameterSpace, Result, Skill, SkillId, State, StateSpace, Step};
//! use parasym::pipeline::{Pipeline, Predicate};
//! use rand::{Rng, RngExt};
//!
//! #[derive(Clone)]
//! struct Target { space: StateSpace, skills: Vec<Skill>, s: [f64; 2] }
//!
//! impl Environment for Target {
//!     fn state_space(&self) -> &StateSpace { &self.space }
//!     fn skills(&self) -> &[Skill] { &self.skills }
//!     fn reset(&mut self, rng: &mut dyn Rng) -> State {
//!         self.s = [5.0 + rng.random_range(-0.05..0.05), 0.0];
//!         self.s.to_vec()
//!     }
//!     fn execute(&mut self, skill: SkillId, theta: &[f64], rng: &mut dyn Rng) -> Result<Step> {
//!         self.skills[skill.index()].check_theta(theta)?;
//!         if self.s[1] < 0.5 && (0.4..=0.6).contains(&theta[0]) {
//!             self.s = [self.s[0] + 1.0 + rng.random_range(-0.05..0.05), 1.0];
//!         }
//!         Ok(Step { next: self.s.to_vec(), reward: -1.0, executed: true })
//!     }
//!     fn is_terminal(&self, s: &State) -> bool { s[1] > 0.5 }
//! }
//!
//! # fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
//! let env = Target {
//!     space: StateSpace::new(["target.x", "target.down"])?,
//!     skills: vec![Skill::new("fire", ParameterSpace::new([("angle", 0.0, 1.0)])?)?],
//!     s: [5.0, 0.0],
//! };
//! let pipeline = Pipeline::builder()?
//!     .name("target")
//!     .dbscan(partition::DbscanParams { eps: 0.3, min_samples: 10 })?
//!     .precondition(classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast())?)
//!     .build()?;
//! let goal = [Predicate::parse("target.down > 0.5")?];
//! let reached = |s: &State| s[1] > 0.5;
//!
//! let explore = ExploreParams {
//!     budget: 3_000,
//!     target: 1.0,
//!     initial_transitions: 600,
//!     round_transitions: 300,
//!     measure_runs: 20,
//!     max_steps_per_episode: 4,
//!     seed: 1,
//!     ..ExploreParams::default()
//! }
//! .check()?;
//! let run = explore.run(&env, &pipeline, Goal { predicates: &goal, reached: &reached }, |r| {
//!     println!("round {}: {} transitions, measured {:?}", r.round, r.transitions, r.measured_success);
//!     Control::Continue
//! })?;
//! assert_eq!(run.stop, explore::StopReason::TargetReached);
//! assert_eq!(run.rounds.last().and_then(|r| r.measured_success), Some(1.0));
//! assert!(run.dataset.len() <= 3_000 + 20);
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

mod episodes;
mod errors;
mod run;
mod settings;
mod store;

pub use errors::ExploreError;
pub use run::{Control, Exploration, Goal, RoundReport, StopReason};
pub use settings::{Explore, ExploreParams};
pub use store::state_path;
