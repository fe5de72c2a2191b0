//! The make-coffee task's hyperparameters: the skills' success windows and the measurement noise.

use serde::{Deserialize, Serialize};

use super::{PHI_MAX, PHI_MIN, THETA_MAX, THETA_MIN};
use crate::{Error, Result};

/// The windows of the parameterized skills and the noise of the image-space features.
///
/// Angles in degrees; image-space lengths in pixels / 100 and areas in pixels² / 10⁴ of a
/// 640 × 480 camera image (see `docs/coffee.md`). The default windows are the θ ranges of the
/// paper's plan (§IV-B: `UnlockCabinet(66 - 72)`, `PickPlaceCup(-15-12)`), taken as the true
/// windows of the simulated robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoffeeParams {
    /// `UnlockCabinet(φ)` unlocks the cabinet exactly when φ lies in this closed interval.
    /// Default [66, 72] degrees; must lie within Θ = [0, 90].
    pub unlock_window: [f64; 2],
    /// `PickPlaceCup(θ)` places the cup beside the button exactly when θ lies in this closed
    /// interval; outside it the cup's handle covers the button. Default [−15, 12] degrees; must
    /// lie within Θ = [−90, 90].
    pub pick_window: [f64; 2],
    /// Standard deviation of the Gaussian noise on the cup's and button's blob positions
    /// (cmvision). Default 0.08 (8 pixels).
    pub blob_position_noise: f64,
    /// Standard deviation of the Gaussian noise on the blob areas; a noisy area is clipped at 0.
    /// Default 0.04 (400 pixels²).
    pub blob_area_noise: f64,
    /// Standard deviation of the Gaussian noise on each AprilTag coordinate. Default 0.05
    /// (5 pixels).
    pub tag_noise: f64,
    /// Half-width of the uniform spread of the cup's x in the cabinet, drawn once per episode
    /// (the operator never puts the cup in quite the same place). Default 0.15 (15 pixels).
    pub cup_spread: f64,
}

impl Default for CoffeeParams {
    fn default() -> Self {
        Self {
            unlock_window: [66.0, 72.0],
            pick_window: [-15.0, 12.0],
            blob_position_noise: 0.08,
            blob_area_noise: 0.04,
            tag_noise: 0.05,
            cup_spread: 0.15,
        }
    }
}

fn window(name: &str, w: [f64; 2], lo: f64, hi: f64) -> Result<()> {
    let [a, b] = w;
    if !(a.is_finite() && b.is_finite() && lo <= a && a < b && b <= hi) {
        return Err(Error::invalid(
            name,
            format!("[{a}, {b}]"),
            &format!("must be an interval [a, b] with {lo} ≤ a < b ≤ {hi}"),
        ));
    }
    Ok(())
}

impl CoffeeParams {
    /// Checks every value before any simulation.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad value: a window that is empty, reversed,
    /// non-finite or outside its skill's parameter bounds; a negative or non-finite noise level;
    /// a cup spread that is negative, non-finite or 0.5 or more (the cup would leave the shelf).
    pub fn check(&self) -> Result<()> {
        window("unlock_window", self.unlock_window, PHI_MIN, PHI_MAX)?;
        window("pick_window", self.pick_window, THETA_MIN, THETA_MAX)?;
        for (name, v) in [
            ("blob_position_noise", self.blob_position_noise),
            ("blob_area_noise", self.blob_area_noise),
            ("tag_noise", self.tag_noise),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, v, "must be finite and non-negative"));
            }
        }
        if !(self.cup_spread.is_finite() && (0.0..0.5).contains(&self.cup_spread)) {
            return Err(Error::invalid(
                "cup_spread",
                self.cup_spread,
                "must lie in [0, 0.5)",
            ));
        }
        Ok(())
    }
}
