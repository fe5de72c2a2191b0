//! [`Coffee`]: the make-coffee task as a pamdp-core [`Environment`].

use pamdp_core::{Environment, ParameterSpace, Skill, SkillId, State, StateSpace, Step};
use rand::{Rng, RngExt};

#[cfg(doc)]
use super::situation::goal_reached;
use super::situation::{CupPlace, STATE_NAMES, Situation, observed_goal};
use super::{CoffeeParams, PHI_MAX, PHI_MIN, THETA_MAX, THETA_MIN};
use crate::Result;

/// The five skills, in the order of [`Coffee::skills`](Environment::skills).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CoffeeSkill {
    /// `UnlockCabinet(φ)`: grasp the handle, turn it to φ ∈ [0, 90]°, let go. Runs while the
    /// cabinet is closed; unlocks it when φ lies in the unlock window.
    UnlockCabinet,
    /// `OpenCabinet()`: grasp the handle and pull. Runs only while the cabinet is closed and
    /// unlocked; opens it, so the cup comes into view.
    OpenCabinet,
    /// `PickPlaceCup(θ)`: approach the cup at θ ∈ [−90, 90]°, pick it up, place it in the
    /// machine. Runs while the cup stands visible on its shelf; outside the pick window the cup
    /// ends up handle inwards, covering the button.
    PickPlaceCup,
    /// `PressButton()`: approach the machine from above and press the button. Runs only while
    /// the button is visible.
    PressButton,
    /// `NoOp()`: the robot does nothing and looks again (the paper's 30 no-ops).
    NoOp,
}

impl CoffeeSkill {
    /// All skills, in order.
    pub const ALL: [CoffeeSkill; 5] = [
        Self::UnlockCabinet,
        Self::OpenCabinet,
        Self::PickPlaceCup,
        Self::PressButton,
        Self::NoOp,
    ];

    /// The skill's id in the environment's skill list.
    pub fn id(self) -> SkillId {
        SkillId(self as u32)
    }

    /// The skill's name as in the paper.
    pub fn name(self) -> &'static str {
        match self {
            Self::UnlockCabinet => "UnlockCabinet",
            Self::OpenCabinet => "OpenCabinet",
            Self::PickPlaceCup => "PickPlaceCup",
            Self::PressButton => "PressButton",
            Self::NoOp => "NoOp",
        }
    }

    /// The skill of an id, if any.
    pub fn from_id(id: SkillId) -> Option<Self> {
        Self::ALL.get(id.index()).copied()
    }
}

/// The simulated make-coffee task of the paper's robot experiment (§IV-B): a hidden
/// [`Situation`] (lock, door, cup, switch) seen through noisy image-space features
/// ([`STATE_NAMES`]). Every skill that runs costs −1 reward; a skill that cannot run, and
/// `NoOp()`, cost 0.
///
/// A skill that cannot run leaves the state exactly as it was (the robot never moved, so it
/// takes no new picture); a skill that runs, `NoOp()` included, ends with a fresh noisy
/// observation.
#[derive(Clone, Debug)]
pub struct Coffee {
    params: CoffeeParams,
    space: StateSpace,
    skills: Vec<Skill>,
    situation: Situation,
    state: State,
}

impl Coffee {
    /// The task with the given windows and noise, in the start situation with the cup at its
    /// nominal place (observed without noise until the first [`reset`](Environment::reset)).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] from [`CoffeeParams::check`].
    pub fn new(params: CoffeeParams) -> Result<Self> {
        params.check()?;
        let err = crate::Error::State;
        let space = StateSpace::new(STATE_NAMES).map_err(err)?;
        let phi = ParameterSpace::new([("phi", PHI_MIN, PHI_MAX)]).map_err(err)?;
        let theta = ParameterSpace::new([("theta", THETA_MIN, THETA_MAX)]).map_err(err)?;
        let skills = CoffeeSkill::ALL
            .iter()
            .map(|s| {
                let ps = match s {
                    CoffeeSkill::UnlockCabinet => phi.clone(),
                    CoffeeSkill::PickPlaceCup => theta.clone(),
                    _ => ParameterSpace::none(),
                };
                Skill::new(s.name(), ps)
            })
            .collect::<pamdp_core::Result<Vec<_>>>()
            .map_err(err)?;
        let situation = Situation::start(0.0);
        let state = situation.expected_observation();
        Ok(Self {
            params,
            space,
            skills,
            situation,
            state,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CoffeeParams {
        &self.params
    }

    /// The true, hidden situation.
    pub fn situation(&self) -> &Situation {
        &self.situation
    }

    /// The last observation.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Puts the world into `situation` (as an operator setting up a trial would) and observes it.
    pub fn place(&mut self, situation: Situation, rng: &mut dyn Rng) -> State {
        self.situation = situation;
        self.state = situation.observe(&self.params, rng);
        self.state.clone()
    }

    /// Whether `skill` can run in the current situation: s ∈ I_o.
    pub fn can_run(&self, skill: CoffeeSkill) -> bool {
        let s = &self.situation;
        match skill {
            CoffeeSkill::UnlockCabinet => !s.open,
            CoffeeSkill::OpenCabinet => !s.open && !s.locked,
            CoffeeSkill::PickPlaceCup => s.open && s.cup == CupPlace::Cabinet,
            CoffeeSkill::PressButton => s.button_visible(),
            CoffeeSkill::NoOp => true,
        }
    }

    /// The situation after `skill` ran with parameter `x` (φ or θ; ignored by the others).
    fn run(&self, skill: CoffeeSkill, x: f64) -> Situation {
        let inside = |[a, b]: [f64; 2]| a <= x && x <= b;
        let mut s = self.situation;
        s.button_pressed = false;
        match skill {
            CoffeeSkill::UnlockCabinet => s.locked = s.locked && !inside(self.params.unlock_window),
            CoffeeSkill::OpenCabinet => s.open = true,
            CoffeeSkill::PickPlaceCup => {
                s.cup = CupPlace::Machine {
                    covers_button: !inside(self.params.pick_window),
                }
            }
            CoffeeSkill::PressButton => s.button_pressed = true,
            CoffeeSkill::NoOp => s.button_pressed = self.situation.button_pressed,
        }
        s
    }
}

impl Environment for Coffee {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }

    fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// The task's start ([`Situation::start`]): cabinet closed and locked, the cup inside at an
    /// x offset uniform in ±`cup_spread`, observed with noise.
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        let w = self.params.cup_spread;
        let offset = if w > 0.0 {
            rng.random_range(-w..=w)
        } else {
            0.0
        };
        self.place(Situation::start(offset), rng)
    }

    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        rng: &mut dyn Rng,
    ) -> pamdp_core::Result<Step> {
        let which = CoffeeSkill::from_id(skill)
            .ok_or_else(|| pamdp_core::Error::UnknownSkill(skill.to_string()))?;
        self.skills[skill.index()].check_theta(theta)?;
        if !self.can_run(which) {
            return Ok(Step {
                next: self.state.clone(),
                reward: 0.0,
                executed: false,
            });
        }
        let after = self.run(which, theta.first().copied().unwrap_or(0.0));
        let next = self.place(after, rng);
        let reward = if which == CoffeeSkill::NoOp {
            0.0
        } else {
            -1.0
        };
        Ok(Step {
            next,
            reward,
            executed: true,
        })
    }

    /// An episode ends when the goal is observed ([`observed_goal`]): the switch reads pressed
    /// and the cup is seen in the machine. With the default noise this agrees with
    /// [`goal_reached`] on the true situation (the cup's blob lies 17 standard deviations from
    /// the thresholds).
    fn is_terminal(&self, state: &State) -> bool {
        observed_goal(state).unwrap_or(false)
    }
}
