//! parasym: learning symbolic representations for planning with parameterized skills (Ames,
//! Thackston & Konidaris, IROS 2018), as a library; the `parasym` command is the `parasym-cli` crate.
//!
//! This crate composes the stage crates into the paper's method ([`pipeline::Pipeline`]):
//!
//! 1. **partition** each skill into θ ranges × effect clusters so the parameterized subgoal
//!    property holds (§II-B, Definitions 5–6; `partition`);
//! 2. learn a **precondition** classifier per partition — the conditional symbols (`classify`);
//! 3. turn each partition's **effects** and the start states (clustered per factor by DBSCAN)
//!    into grounding sets over factors, and **merge** alike sets into distributional symbols
//!    (§IV-A2): one symbol per situation at the clustering scale by default
//!    ([`pipeline::SituationMerger`]), or by the paper's KS test (`density::KsMerger`);
//! 4. **search θ**: the range where a partition's effect is most likely (§III; `intersect`);
//! 5. build probabilistic **operators** (§IV-A3; `density::operators`, re-exported as
//!    [`pipeline::operators`]), drop those under 0.25, write PPDDL (`ppddl`);
//! 6. **plan** for a goal over named state variables (`planner`), predict the plan's open-loop
//!    success from the data's images (Equation 2, [`pipeline::images`]) and run the plan back as
//!    skills with θ drawn from their ranges ([`pipeline::execute`]).
//!
//! Models are saved and loaded with [`model`]; [`inspect`] describes one in words;
//! [`report::PlanReport`] is a plan with its predictions, as `parasym plan --json` prints it. The
//! `parasym` command (crate `parasym-cli`) offers `learn`, `plan`, `inspect` and `solve` (any PPDDL file, the IPPC
//! benchmarks included).
//!
//! # Example
//!
//! A target stands at x ≈ 5; `fire(θ)` knocks it down when θ ∈ [0.4, 0.6]. From 1,200 random
//! executions the pipeline learns symbols for "standing" and "down", and plans the one shot with
//! a θ range inside the true window:
//!
//! ```
//! use pamdp_core::{collect, CollectParams, Environment, ParameterSpace, Result, Skill, SkillId,
//!                  State, StateSpace, Step};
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
//! let data = collect(&env, &CollectParams { transitions: 1_200, max_steps_per_episode: 4, seed: 1, batch: 16 }, &|_| {})?;
//!
//! // DBSCAN ε = 0.3 with at least 10 samples suits this small problem.
//! let pipeline = Pipeline::builder()?
//!     .name("target")
//!     .dbscan(partition::DbscanParams { eps: 0.3, min_samples: 10 })?
//!     .precondition(classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast())?)
//!     .build()?;
//! let learned = pipeline.learn(&data)?;
//!
//! let goal = [Predicate::parse("target.down > 0.5")?];
//! let (_problem, plan) = pipeline.plan(&learned, &goal, None)?;
//! assert_eq!(plan.steps.len(), 1);
//! let range = &plan.steps[0].theta_range;
//! assert!(range.lower()[0] >= 0.38 && range.upper()[0] <= 0.62);
//! let domain = ppddl::write_domain(&learned.model)?; // PPDDL for any planner
//! assert!(domain.contains("(:action"));
//! # Ok(()) }
//! ```
#![deny(missing_docs)]

pub mod inspect;
pub mod model;
pub mod pipeline;
pub mod report;

/// An error and its sources on one line, `outer: cause: root cause`, for people: a source whose
/// text the line already holds (an I/O error shown inside the error naming its file) is left
/// out. What the `parasym` command prints, and [`pipeline::Error::chain`].
pub fn error_report(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = e.to_string();
    let mut next = e.source();
    while let Some(cause) = next {
        let text = cause.to_string();
        if !out.contains(&text) {
            out.push_str(": ");
            out.push_str(&text);
        }
        next = cause.source();
    }
    out
}

pub use pamdp_core;
pub use planner;
pub use ppddl;
