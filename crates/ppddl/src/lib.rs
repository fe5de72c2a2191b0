//! PPDDL 1.0 (Younes & Littman 2004) for parasym: write the learned symbolic model as PPDDL, read
//! PPDDL as the IPPC benchmark files use it, and ground it to the propositional probabilistic
//! [`Task`](pamdp_core::task::Task) that the `planner` crate solves.
//!
//! The paper (§III) turns learned operators into PPDDL "so that off-the-shelf planners can be
//! used"; this crate writes that file ([`write_domain`], [`write_problem`]), and reads any PPDDL
//! file back ([`parse_str`], [`load`]) so that our own planner can be used alone on it too.
//!
//! - [`parse_str`] / [`parse_file`] / [`load`]: text to [`Domain`] and [`ProblemDef`], with
//!   errors naming line and column. Supported: domain and problem in one file or two; types,
//!   constants, objects; `probabilistic` (nested), `when`, `forall`, `exists`, `or`, `imply`,
//!   negative preconditions and goals, equality; `:rewards` (`increase`/`decrease` of `reward`),
//!   `:goal-reward`, `:metric` are read and kept.
//! - [`check()`]: the pass [`select`] runs before grounding: names declared once, atoms with
//!   declared predicates, arities and argument types; errors name the file at fault. Lists
//!   nest at most [`sexp::MAX_DEPTH`] levels.
//! - [`ground()`]: reachability-based grounding with the semantics of PPDDL and mdpsim (see
//!   [`pamdp_core::task`]).
//! - [`domain_text`] / [`problem_text`]: parsed definitions back to text.
//!
//! # Example
//!
//! ```
//! let text = "
//! (define (domain coin)
//!   (:requirements :probabilistic-effects)
//!   (:predicates (heads))
//!   (:action flip :effect (probabilistic 1/2 (heads))))
//! (define (problem p) (:domain coin) (:init) (:goal (heads)))";
//! let defs = ppddl::parse_str(text, "coin.pddl")?;
//! let (domain, problem) = ppddl::select(defs, None)?;
//! let task = ppddl::ground(&domain, &problem)?;
//! assert_eq!(task.atoms, ["(heads)"]);
//! assert_eq!(task.actions[0].name, "(flip)");
//!
//! // Errors name the line and column.
//! let err = ppddl::parse_str("(define (domain d)\n  (:predicates (p))\n  (:action a :effect (p))", "d.pddl");
//! assert!(matches!(err, Err(ppddl::Error::Syntax { line: 1, column: 1, .. })));
//! # Ok::<(), ppddl::Error>(())
//! ```
#![deny(missing_docs)]

pub mod ast;
pub mod check;
pub mod error;
pub mod export;
pub mod ground;
pub mod parse;
pub mod sexp;
pub mod write;

pub use ast::{Definition, Domain, ProblemDef};
pub use check::check;
pub use error::{Error, Result};
pub use export::{format_probabilities, write_domain, write_problem};
pub use ground::ground;
pub use parse::{load, parse_file, parse_str, select};
pub use write::{domain_text, problem_text};
