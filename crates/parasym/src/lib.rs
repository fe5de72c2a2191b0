//! parasym: learning symbolic representations for planning with parameterized skills (Ames,
//! Thackston & Konidaris, IROS 2018), as a library and the `parasym` command.
//!
//! This crate composes the stage crates. Today it offers the `parasym solve` command, which
//! reads any PPDDL file (the IPPC benchmarks included), grounds it with [`ppddl`] and plans with
//! [`planner`]; the learning pipeline's commands join it later.
//!
//! # Example
//!
//! Solving a tiny PPDDL problem, as `parasym solve` does:
//!
//! ```
//! let text = "
//! (define (domain coin)
//!   (:requirements :probabilistic-effects)
//!   (:predicates (heads))
//!   (:action flip :effect (probabilistic 1/2 (heads))))
//! (define (problem toss) (:domain coin) (:init) (:goal (heads)))";
//! let (domain, problem) = parasym::ppddl::select(parasym::ppddl::parse_str(text, "coin.pddl")?, None)?;
//! let task = parasym::ppddl::ground(&domain, &problem)?;
//! let mut solution = parasym::planner::solve(&task, &parasym::planner::Params::default())?;
//! // Two flips are expected before heads.
//! assert!((solution.value_s0() - 2.0).abs() < 1e-2);
//! assert!((solution.evaluate().goal_probability - 1.0).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod inspect;
pub mod model;
pub mod pipeline;

pub use pamdp_core;
pub use planner;
pub use ppddl;
