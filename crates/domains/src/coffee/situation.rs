//! The hidden situation of the make-coffee task, what the robot's camera and switch report of it
//! (the paper's state features, §IV-B1), and the goal tests.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use super::CoffeeParams;
use crate::{Error, Result};

/// The fifteen state variables, in order: the cup's blob (position, area), the button's blob
/// (position, visible area), four AprilTags (x, y), and the button's switch (0 or 1).
pub const STATE_NAMES: [&str; 15] = [
    "cup.x",
    "cup.y",
    "cup.area",
    "button.x",
    "button.y",
    "button.area",
    "tag1.x",
    "tag1.y",
    "tag2.x",
    "tag2.y",
    "tag3.x",
    "tag3.y",
    "tag4.x",
    "tag4.y",
    "button.pressed",
];

/// Index of `cup.x` in a state.
pub const CUP_X: usize = 0;
/// Index of `cup.y`.
pub const CUP_Y: usize = 1;
/// Index of `cup.area`.
pub const CUP_AREA: usize = 2;
/// Index of `button.x`.
pub const BUTTON_X: usize = 3;
/// Index of `button.y`.
pub const BUTTON_Y: usize = 4;
/// Index of `button.area`.
pub const BUTTON_AREA: usize = 5;
/// Index of `tag1.x` (the handle tag); `tag1.y` follows, then tags 2–4.
pub const TAG1_X: usize = 6;
/// Index of `button.pressed`.
pub const BUTTON_PRESSED: usize = 14;

/// Noise-free blob of the cup on its shelf in the open cabinet: (x, y, area); x is shifted by
/// the episode's [`Situation::cup_offset`].
pub const CUP_IN_CABINET: [f64; 3] = [1.6, 2.9, 0.9];
/// Noise-free blob of the cup standing in the coffee machine: (x, y, area).
pub const CUP_IN_MACHINE: [f64; 3] = [4.6, 2.0, 1.4];
/// Noise-free blob of the uncovered button: (x, y, visible area).
pub const BUTTON: [f64; 3] = [4.7, 1.5, 0.25];
/// What the blob detector reports for a blob it cannot see: position (0, 0), area 0, exactly.
pub const NOT_SEEN: [f64; 3] = [0.0, 0.0, 0.0];
/// Tag 1, on the cabinet handle: closed and locked; closed and unlocked (the handle rests
/// turned); door open (swung to the left of the image).
pub const TAG1: [[f64; 2]; 3] = [[2.0, 1.4], [3.1, 2.1], [0.7, 1.9]];
/// Tag 2, on the cabinet door's far edge: closed; open.
pub const TAG2: [[f64; 2]; 2] = [[2.4, 3.6], [0.5, 3.3]];
/// Tag 3, on the coffee machine: it never moves.
pub const TAG3: [f64; 2] = [5.2, 0.9];
/// Tag 4, on the table edge: it never moves.
pub const TAG4: [f64; 2] = [3.4, 4.5];

/// The observed goal test counts the cup as in the machine when its blob's area exceeds this…
pub const CUP_SEEN_AREA: f64 = 0.5;
/// …and its x exceeds this: the right half of the image, where the machine stands (the cup on
/// the shelf is seen at x ≤ 2).
pub const CUP_IN_MACHINE_X: f64 = 3.2;

/// Where the cup is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CupPlace {
    /// On its shelf in the cabinet (visible only while the door is open).
    Cabinet,
    /// Standing in the coffee machine; `covers_button` when it was placed handle inwards.
    Machine {
        /// Whether the cup's handle hides the button from the camera and the gripper.
        covers_button: bool,
    },
}

/// The true, hidden situation: what the robot's features are measurements of.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Situation {
    /// Whether the cabinet is locked (only meaningful while it is closed).
    pub locked: bool,
    /// Whether the cabinet door is open.
    pub open: bool,
    /// Where the cup is.
    pub cup: CupPlace,
    /// Whether the momentary switch is down: true only right after a `PressButton()` that ran.
    pub button_pressed: bool,
    /// Offset of the cup's x on the shelf from [`CUP_IN_CABINET`], fixed for an episode.
    pub cup_offset: f64,
}

impl Situation {
    /// The task's start: cabinet closed and locked, the cup inside, the button up.
    pub fn start(cup_offset: f64) -> Self {
        Self {
            locked: true,
            open: false,
            cup: CupPlace::Cabinet,
            button_pressed: false,
            cup_offset,
        }
    }

    /// Whether the button is in view (and so can be pressed): the cup does not cover it.
    pub fn button_visible(&self) -> bool {
        !matches!(
            self.cup,
            CupPlace::Machine {
                covers_button: true
            }
        )
    }

    /// Whether the cup is visible: on the shelf of the open cabinet, or in the machine.
    pub fn cup_visible(&self) -> bool {
        self.open || self.cup != CupPlace::Cabinet
    }

    /// The noise-free observation: the features the robot would measure with perfect sensors.
    pub fn expected_observation(&self) -> Vec<f64> {
        let cup = match self.cup {
            _ if !self.cup_visible() => NOT_SEEN,
            CupPlace::Cabinet => {
                let [x, y, a] = CUP_IN_CABINET;
                [x + self.cup_offset, y, a]
            }
            CupPlace::Machine { .. } => CUP_IN_MACHINE,
        };
        let button = if self.button_visible() {
            BUTTON
        } else {
            NOT_SEEN
        };
        let tag1 = TAG1[match (self.open, self.locked) {
            (true, _) => 2,
            (false, true) => 0,
            (false, false) => 1,
        }];
        let tag2 = TAG2[usize::from(self.open)];
        let mut s = Vec::with_capacity(STATE_NAMES.len());
        s.extend_from_slice(&cup);
        s.extend_from_slice(&button);
        for t in [tag1, tag2, TAG3, TAG4] {
            s.extend_from_slice(&t);
        }
        s.push(if self.button_pressed { 1.0 } else { 0.0 });
        s
    }

    /// A noisy observation: [`Situation::expected_observation`] plus independent Gaussian noise
    /// on every image-space feature of a blob or tag that is seen. Unseen blobs report
    /// [`NOT_SEEN`] exactly, areas are clipped at 0, and the switch is read without error.
    pub fn observe(&self, p: &CoffeeParams, rng: &mut dyn Rng) -> Vec<f64> {
        let mut s = self.expected_observation();
        let mut noise = |v: &mut f64, sd: f64| {
            let z: f64 = StandardNormal.sample(rng);
            *v += sd * z;
        };
        for blob in [CUP_X, BUTTON_X] {
            if s[blob..blob + 3] == NOT_SEEN {
                continue;
            }
            noise(&mut s[blob], p.blob_position_noise);
            noise(&mut s[blob + 1], p.blob_position_noise);
            noise(&mut s[blob + 2], p.blob_area_noise);
            s[blob + 2] = s[blob + 2].max(0.0);
        }
        for v in &mut s[TAG1_X..BUTTON_PRESSED] {
            noise(v, p.tag_noise);
        }
        s
    }
}

/// The task's goal on the true situation: the cup in the machine beside the button, with the
/// button pressed (§IV-B).
pub fn goal_reached(s: &Situation) -> bool {
    s.button_pressed
        && s.cup
            == CupPlace::Machine {
                covers_button: false,
            }
}

/// [`observed_goal`] as goal predicates over the state variables (`Predicate::parse` of the
/// `parasym` crate reads them): the switch pressed, the cup's blob larger than
/// [`CUP_SEEN_AREA`] and beyond [`CUP_IN_MACHINE_X`].
pub fn goal_predicates() -> Vec<String> {
    vec![
        "button.pressed > 0.5".into(),
        format!("cup.area > {CUP_SEEN_AREA}"),
        format!("cup.x > {CUP_IN_MACHINE_X}"),
    ]
}

/// The task's goal as the robot sees it: the switch reads pressed and the cup's blob is seen in
/// the machine (area above [`CUP_SEEN_AREA`], x beyond [`CUP_IN_MACHINE_X`]).
///
/// # Errors
/// [`Error::State`] unless the state has fifteen finite values.
pub fn observed_goal(state: &[f64]) -> Result<bool> {
    if state.len() != STATE_NAMES.len() {
        return Err(Error::State(pamdp_core::Error::DimensionMismatch {
            what: "coffee state".into(),
            expected: STATE_NAMES.len(),
            got: state.len(),
        }));
    }
    if let Some((v, n)) = state.iter().zip(STATE_NAMES).find(|(v, _)| !v.is_finite()) {
        return Err(Error::State(pamdp_core::Error::NonFinite {
            what: format!("state variable `{n}`"),
            value: *v,
        }));
    }
    Ok(state[BUTTON_PRESSED] > 0.5
        && state[CUP_AREA] > CUP_SEEN_AREA
        && state[CUP_X] > CUP_IN_MACHINE_X)
}
