//! The game's goal, "the gold coin collected and the player back on the top row", as a test on
//! the true state and as predicates for `parasym plan --goal`.

use super::env::STATE_NAMES;
use super::level::{CELL, HEIGHT, ROWS};
use crate::{Error, Result};

/// The goal as predicates over [`STATE_NAMES`], in the syntax of `parasym plan --goal`: the coin
/// is in the bag on the bottom row (`goldcoin.y` = 12/13 ≈ 0.923 there, 8/13 ≈ 0.615 where it
/// starts), and the player's middle is in the top row (its top above pixel 24: `playery` ≤
/// 23/624 ≈ 0.0369, while standing in row 1 gives at least 48/624 ≈ 0.077).
pub const GOAL_PREDICATES: [&str; 2] = ["goldcoin.y > 0.9", "playery < 0.037"];

/// Whether `state` is the game's `done`: the coin collected (it sits in a bag slot on the bottom
/// row) and the player's cell in row 0. Exactly the game's test, read off the state.
///
/// # Errors
/// [`Error::State`] unless the state has nine finite variables.
pub fn goal_reached(state: &[f64]) -> Result<bool> {
    if state.len() != STATE_NAMES.len() {
        return Err(Error::State(pamdp_core::Error::DimensionMismatch {
            what: "treasure state".into(),
            expected: STATE_NAMES.len(),
            got: state.len(),
        }));
    }
    if let Some((i, &v)) = state.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::State(pamdp_core::Error::NonFinite {
            what: format!("treasure state variable `{}`", STATE_NAMES[i]),
            value: v,
        }));
    }
    let gold_row = (state[8] * HEIGHT as f64 / CELL as f64).round() as i64;
    let player_y = (state[1] * HEIGHT as f64).round() as i64;
    let player_row = (player_y + CELL / 2).div_euclid(CELL);
    Ok(gold_row == ROWS - 1 && player_row == 0)
}
