//! The make-coffee task of the paper's robot experiment (§IV-B, Figures 5–7), simulated: the
//! cup is in a locked cabinet; the robot must unlock it by turning the handle to the right angle,
//! open it, place the cup in the coffee machine the right way round (handle inwards, the cup
//! hides the button), and press the button. No physics: a hidden discrete [`Situation`] with a
//! documented stochastic observation model — the paper's image-space features with Gaussian
//! measurement noise (`docs/coffee.md`).
//!
//! - [`CoffeeParams`] — the skills' windows and the noise levels, with `check()`.
//! - [`Coffee`] — the [`Environment`](pamdp_core::Environment): skills `UnlockCabinet(φ)`,
//!   `OpenCabinet()`, `PickPlaceCup(θ)`, `PressButton()`, `NoOp()` ([`CoffeeSkill`]); state =
//!   [`STATE_NAMES`].
//! - [`Situation`], [`goal_reached`], [`observed_goal`] — the hidden state and the goal tests.
//! - [`paper_dataset`] — the paper's 202 trials from documented start situations ([`Start`],
//!   [`PAPER_TRIALS`]).
//!
//! # Example
//!
//! The paper's plan `UnlockCabinet(66–72)`, `OpenCabinet()`, `PickPlaceCup(−15–12)`,
//! `PressButton()` from the task's start:
//!
//! ```
//! use domains::coffee::{Coffee, CoffeeParams, CoffeeSkill, goal_reached, observed_goal};
//! use pamdp_core::{Environment, rng::rng};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut env = Coffee::new(CoffeeParams::default())?;
//! let mut r = rng(1);
//! let start = env.reset(&mut r);
//! assert_eq!(start[2], 0.0); // cup.area: the cup is hidden in the closed cabinet
//! let plan = [
//!     (CoffeeSkill::UnlockCabinet, vec![69.0]),
//!     (CoffeeSkill::OpenCabinet, vec![]),
//!     (CoffeeSkill::PickPlaceCup, vec![0.0]),
//!     (CoffeeSkill::PressButton, vec![]),
//! ];
//! let mut last = start;
//! for (skill, theta) in plan {
//!     let step = env.execute(skill.id(), &theta, &mut r)?;
//!     assert!(step.executed);
//!     last = step.next;
//! }
//! assert!(goal_reached(env.situation()) && observed_goal(&last)?);
//! # Ok(()) }
//! ```

mod env;
mod params;
mod situation;
mod trials;

pub use env::{Coffee, CoffeeSkill};
pub use params::CoffeeParams;
pub use situation::{
    BUTTON, BUTTON_AREA, BUTTON_PRESSED, BUTTON_X, BUTTON_Y, CUP_AREA, CUP_IN_CABINET,
    CUP_IN_MACHINE, CUP_IN_MACHINE_X, CUP_SEEN_AREA, CUP_X, CUP_Y, CupPlace, NOT_SEEN, STATE_NAMES,
    Situation, TAG1, TAG1_X, TAG2, TAG3, TAG4, goal_predicates, goal_reached, observed_goal,
};
pub use trials::{FOCUS_MARGIN, PAPER_TRIALS, Start, paper_dataset, paper_dataset_with};

/// Lower end of φ, the handle angle of `UnlockCabinet(φ)`, in degrees.
pub const PHI_MIN: f64 = 0.0;
/// Upper end of φ, in degrees: a quarter turn.
pub const PHI_MAX: f64 = 90.0;
/// Lower end of θ, the approach angle of `PickPlaceCup(θ)` relative to the cup, in degrees.
pub const THETA_MIN: f64 = -90.0;
/// Upper end of θ, in degrees.
pub const THETA_MAX: f64 = 90.0;
