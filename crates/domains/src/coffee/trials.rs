//! The paper's data set (§IV-B2): 34 `PressButton()`, 44 `OpenCabinet()`, 40 `PickPlaceCup(θ)`,
//! 54 `UnlockCabinet(φ)` trials and 30 no-ops, each run once from a start situation an operator
//! set up.

use pamdp_core::{Dataset, DatasetBuilder, Environment, Transition, rng};
use rand::RngExt;
use rand::seq::SliceRandom;
use rayon::prelude::*;

use super::situation::{CupPlace, Situation};
use super::{Coffee, CoffeeParams, CoffeeSkill, PHI_MAX, PHI_MIN, THETA_MAX, THETA_MIN};
use crate::{Error, Result};

/// A start situation an operator sets up for a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Start {
    /// The task's start: cabinet closed and locked, the cup inside.
    ClosedLocked,
    /// Cabinet closed but unlocked, the cup inside.
    ClosedUnlocked,
    /// Cabinet open, the cup visible on its shelf.
    OpenCupInside,
    /// Cabinet open, the cup in the machine beside the button.
    CupPlaced,
    /// Cabinet open, the cup in the machine covering the button.
    CupCoveringButton,
}

impl Start {
    /// The hidden situation, with the cup's shelf offset `cup_offset`; the button is up.
    pub fn situation(self, cup_offset: f64) -> Situation {
        let mut s = Situation::start(cup_offset);
        match self {
            Start::ClosedLocked => {}
            Start::ClosedUnlocked => s.locked = false,
            Start::OpenCupInside | Start::CupPlaced | Start::CupCoveringButton => {
                s.locked = false;
                s.open = true;
            }
        }
        s.cup = match self {
            Start::CupPlaced => CupPlace::Machine {
                covers_button: false,
            },
            Start::CupCoveringButton => CupPlace::Machine {
                covers_button: true,
            },
            _ => CupPlace::Cabinet,
        };
        s
    }
}

/// The trial design: for each skill, how many trials start from which situation. Each skill's
/// trials mix situations where it can run with some where it cannot, as an operator testing the
/// robot would; the totals are the paper's 54, 44, 40, 34 and 30.
pub const PAPER_TRIALS: [(CoffeeSkill, &[(Start, usize)]); 5] = [
    (
        CoffeeSkill::UnlockCabinet,
        &[
            (Start::ClosedLocked, 42),
            (Start::ClosedUnlocked, 6),
            (Start::OpenCupInside, 6),
        ],
    ),
    (
        CoffeeSkill::OpenCabinet,
        &[
            (Start::ClosedUnlocked, 22),
            (Start::ClosedLocked, 16),
            (Start::OpenCupInside, 6),
        ],
    ),
    (
        CoffeeSkill::PickPlaceCup,
        &[
            (Start::OpenCupInside, 32),
            (Start::ClosedLocked, 4),
            (Start::CupPlaced, 4),
        ],
    ),
    (
        CoffeeSkill::PressButton,
        &[
            (Start::CupPlaced, 20),
            (Start::CupCoveringButton, 8),
            (Start::OpenCupInside, 6),
        ],
    ),
    (
        CoffeeSkill::NoOp,
        &[
            (Start::ClosedLocked, 6),
            (Start::ClosedUnlocked, 6),
            (Start::OpenCupInside, 6),
            (Start::CupPlaced, 6),
            (Start::CupCoveringButton, 6),
        ],
    ),
];

/// Half of a parameterized skill's trials draw the parameter over its whole range, half over
/// its window widened by this many degrees each side (clipped to the range): the operator
/// explores broadly and then near where the skill worked, so that about 10 of 42 unlock trials
/// succeed instead of about 3 of 42 with uniform draws over [0, 90].
pub const FOCUS_MARGIN: f64 = 4.0;

/// One trial of the plan: the skill, its start, its parameter (empty for an ordinary skill).
#[derive(Clone, Debug, PartialEq)]
struct Trial {
    skill: CoffeeSkill,
    start: Start,
    theta: Vec<f64>,
}

/// `n` stratified draws over [lo, hi]: one uniform draw in each of n equal cells.
fn stratified(n: usize, lo: f64, hi: f64, rng: &mut impl RngExt) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let u: f64 = rng.random_range(0.0..1.0);
            (lo + (k as f64 + u) / n as f64 * (hi - lo)).min(hi)
        })
        .collect()
}

/// The parameters of `n` trials: ⌈n/2⌉ stratified over [lo, hi], the rest stratified over the
/// window ± [`FOCUS_MARGIN`], in random order.
fn parameters(
    n: usize,
    (lo, hi): (f64, f64),
    window: [f64; 2],
    rng: &mut rng::SeedRng,
) -> Vec<f64> {
    let broad = n.div_ceil(2);
    let mut v = stratified(broad, lo, hi, rng);
    let (a, b) = (
        (window[0] - FOCUS_MARGIN).max(lo),
        (window[1] + FOCUS_MARGIN).min(hi),
    );
    v.extend(stratified(n - broad, a, b, rng));
    v.shuffle(rng);
    v
}

fn plan(p: &CoffeeParams, seed: u64) -> Vec<Trial> {
    let mut r = rng::task_rng(seed, u64::MAX);
    let mut trials = Vec::new();
    for (skill, starts) in PAPER_TRIALS {
        let n: usize = starts.iter().map(|(_, k)| k).sum();
        let theta: Vec<Vec<f64>> = match skill {
            CoffeeSkill::UnlockCabinet => {
                parameters(n, (PHI_MIN, PHI_MAX), p.unlock_window, &mut r)
                    .into_iter()
                    .map(|x| vec![x])
                    .collect()
            }
            CoffeeSkill::PickPlaceCup => {
                parameters(n, (THETA_MIN, THETA_MAX), p.pick_window, &mut r)
                    .into_iter()
                    .map(|x| vec![x])
                    .collect()
            }
            _ => vec![Vec::new(); n],
        };
        let starts = starts.iter().flat_map(|&(s, k)| std::iter::repeat_n(s, k));
        trials.extend(starts.zip(theta).map(|(start, theta)| Trial {
            skill,
            start,
            theta,
        }));
    }
    trials.shuffle(&mut r);
    trials
}

/// The paper's data set with the default windows and noise; see [`paper_dataset_with`].
///
/// # Errors
/// As [`paper_dataset_with`].
pub fn paper_dataset(seed: u64) -> Result<Dataset> {
    paper_dataset_with(&CoffeeParams::default(), seed)
}

/// The paper's data set (§IV-B2): 202 trials, each its own episode of one step — 54
/// `UnlockCabinet(φ)`, 44 `OpenCabinet()`, 40 `PickPlaceCup(θ)`, 34 `PressButton()` and 30
/// `NoOp()` — from the start situations of [`PAPER_TRIALS`], in random order. φ and θ are
/// drawn half over their whole range and half near their window ([`FOCUS_MARGIN`]).
///
/// The trial plan comes from [`rng::task_rng`]`(seed, u64::MAX)`; trial `i` (its shelf offset
/// and observation noise) runs on `task_rng(seed, i)`, in parallel, so the data set is the same
/// bit for bit whatever the number of threads.
///
/// # Errors
/// [`Error::InvalidParameter`] from [`CoffeeParams::check`]; [`Error::Dataset`] should a
/// transition be refused by the data set (it cannot be, short of a bug).
pub fn paper_dataset_with(params: &CoffeeParams, seed: u64) -> Result<Dataset> {
    let env = Coffee::new(params.clone())?;
    let _span = tracing::info_span!("coffee_paper_dataset", seed).entered();
    let trials = plan(params, seed);
    let rows: Vec<pamdp_core::Result<Transition>> = trials
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            let mut env = env.clone();
            let mut r = rng::task_rng(seed, i as u64);
            let w = params.cup_spread;
            let offset = if w > 0.0 { r.random_range(-w..=w) } else { 0.0 };
            let before = env.place(t.start.situation(offset), &mut r);
            let step = env.execute(t.skill.id(), &t.theta, &mut r)?;
            Ok(Transition::of_step(
                i as u64,
                0,
                t.skill.id(),
                t.theta.clone(),
                before,
                &step,
            ))
        })
        .collect();
    let mut b = DatasetBuilder::new(env.state_space().clone(), env.skills().to_vec(), rows.len());
    for row in rows {
        b.push(&row.map_err(Error::Dataset)?)
            .map_err(Error::Dataset)?;
    }
    Ok(b.finish())
}
