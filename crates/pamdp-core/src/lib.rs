//! The vocabulary of parasym: the parameterized-action MDP of Ames, Thackston & Konidaris
//! (IROS 2018, §II–III) as Rust types, and the traits through which the learning stages meet.
//!
//! - **Spaces** — [`StateSpace`] (named variables of S ⊆ ℝⁿ), [`ParameterSpace`] (the box
//!   Θ_o ⊂ ℝᵐ of a skill; m = 0 for an ordinary skill), [`ThetaRange`] (a sub-box) and [`Grid`]
//!   (the Δ-spaced grid of Lemma 1).
//! - **Skills and environments** — [`Skill`] and the [`Environment`] trait: reset to a start
//!   state, execute a skill with θ, observe s′, reward, and whether the skill could run.
//! - **Data** — [`Transition`], the columnar [`Dataset`] with per-skill views ([`SkillData`]) and
//!   effect masks, the parallel, seeded [`collect`](collect()) and CSV/MessagePack files in
//!   [`io`].
//! - **Symbols** — [`Symbol`] (distributional or conditional, §II-B), [`Operator`] with
//!   probabilistic [`Outcome`]s, [`SymbolicModel`], [`Problem`], and [`Plan`] (Definition 1:
//!   skills with θ ranges).
//! - **Stages** — [`Partitioner`], [`PreconditionLearner`]/[`PreconditionModel`],
//!   [`ImageModel`], [`StateDistribution`] and [`Planner`]:
//!   the concept crates implement them and a user can replace any one.
//!
//! # Example
//!
//! A one-variable environment whose single skill moves the state to θ, collected with the random
//! agent and written to CSV:
//!
//! ```
//! use pamdp_core::{collect, CollectParams, Environment, ParameterSpace, Result, Skill, SkillId,
//!                  State, StateSpace, Step};
//! use rand::Rng;
//!
//! #[derive(Clone)]
//! struct Slider { space: StateSpace, skills: Vec<Skill>, x: f64 }
//!
//! impl Environment for Slider {
//!     fn state_space(&self) -> &StateSpace { &self.space }
//!     fn skills(&self) -> &[Skill] { &self.skills }
//!     fn reset(&mut self, _rng: &mut dyn Rng) -> State { self.x = 0.0; vec![self.x] }
//!     fn execute(&mut self, skill: SkillId, theta: &[f64], _rng: &mut dyn Rng) -> Result<Step> {
//!         self.skills[skill.index()].check_theta(theta)?;
//!         self.x = theta[0];
//!         Ok(Step { next: vec![self.x], reward: -1.0, executed: true })
//!     }
//! }
//!
//! # fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
//! let env = Slider {
//!     space: StateSpace::new(["x"])?,
//!     skills: vec![Skill::new("slideTo", ParameterSpace::new([("target", -1.0, 1.0)])?)?],
//!     x: 0.0,
//! };
//! let params = CollectParams { transitions: 100, max_steps_per_episode: 5, seed: 7, batch: 8 };
//! let data = collect(&env, &params, &|_| {})?;
//! assert_eq!(data.len(), 100);
//! // Every step lands where θ said, so s′ equals θ.
//! assert_eq!(data.after().column(0), data.theta().column(0));
//!
//! let mut csv = Vec::new();
//! pamdp_core::io::write_csv_to(&data, &mut csv)?;
//! let back = pamdp_core::io::read_csv_from(&csv[..], "in-memory", data.state_space(), data.skills())?;
//! assert_eq!(back, data);
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

pub mod audit;
pub mod collect;
pub mod dataset;
pub mod env;
pub mod error;
pub mod grounding;
pub mod io;
pub mod noise;
pub mod rng;
pub mod skill;
pub mod space;
pub mod stages;
pub mod symbolic;
pub mod task;

pub use collect::{CollectParams, Progress, collect, run_episode};
pub use dataset::{Dataset, DatasetBuilder, DistinctRows, SkillData, Transition, effect_mask};
pub use env::{Environment, Step};
pub use error::{Error, Result};
pub use skill::{Skill, SkillId, skill_by_name};
pub use space::{Grid, ParameterSpace, Probability, State, StateSpace, ThetaRange};
pub use stages::{
    BuiltOperators, Clusterer, ImageModel, OperatorBuilder, OutcomeSymbols, PairCut, Partition,
    PartitionInput, PartitionOutcome, Partitioner, Planner, PreconditionLearner, PreconditionModel,
    StartClusterer, StateDistribution, SymbolMerger, ThetaChoice, ThetaCutter, ThetaSearch, Try,
    Unbuilt,
};
pub use symbolic::{
    Literal, Operator, Outcome, Plan, PlanStep, Problem, Symbol, SymbolId, SymbolKind,
    SymbolicModel,
};
pub use task::Task;
