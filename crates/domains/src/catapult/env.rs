//! [`Catapult`]: the catapult as a pamdp-core [`Environment`].

use pamdp_core::{
    CollectParams, Environment, ParameterSpace, Skill, SkillId, State, StateSpace, Step,
};
use rand::{Rng, RngExt};

use super::scene::{self, widen};
use super::{CatapultParams, Scene, ShotTrace, goals};
use crate::Result;

/// The upper end of θ (the paper's 1.57).
pub const THETA_MAX: f64 = 1.57;

/// The nine state variables, in order.
pub const STATE_NAMES: [&str; 9] = [
    "wall1.x",
    "wall1.y",
    "wall1.phi",
    "wall2.x",
    "wall2.y",
    "wall2.phi",
    "wall3.x",
    "wall3.y",
    "wall3.phi",
];

/// The catapult environment: one skill `shootAtAngle(θ)`, θ ∈ [0, 1.57], and the state of each
/// wall's (x, y, φ) ([`STATE_NAMES`]). Obstacles are part of the scene, not the state, and carry
/// over from shot to shot within an episode. Every shot costs −1 reward.
///
/// A clone is a deep copy: the scene is plain data and every shot builds its own rapier world.
#[derive(Clone, Debug)]
pub struct Catapult {
    params: CatapultParams,
    space: StateSpace,
    skills: Vec<Skill>,
    scene: Scene,
}

impl Catapult {
    /// A catapult in the canonical scene (wall 1 at `wall_x[0]`).
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] from [`CatapultParams::check`].
    pub fn new(params: CatapultParams) -> Result<Self> {
        params.check()?;
        let space = StateSpace::new(STATE_NAMES).map_err(crate::Error::State)?;
        let theta =
            ParameterSpace::new([("theta", 0.0, THETA_MAX)]).map_err(crate::Error::State)?;
        let skills = vec![Skill::new("shootAtAngle", theta).map_err(crate::Error::State)?];
        let scene = Scene::canonical(&params, params.wall_x[0]);
        Ok(Self {
            params,
            space,
            skills,
            scene,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CatapultParams {
        &self.params
    }

    /// The current scene (walls and obstacles).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The current state (each wall's x, y, φ).
    pub fn state(&self) -> State {
        self.scene.state()
    }

    /// Fires one ball at θ from the current scene, keeps the result, and returns the trace with
    /// the ball's path and the scene before and after (for pictures such as the paper's Figure 4).
    ///
    /// # Errors
    /// [`pamdp_core::Error::ThetaOutOfBounds`] for θ outside [0, 1.57] (or non-finite).
    pub fn shoot_traced(&mut self, theta: f64) -> pamdp_core::Result<ShotTrace> {
        self.skills[0].check_theta(&[theta])?;
        let _span = tracing::trace_span!("shoot", theta).entered();
        let trace = scene::shoot(&self.params, &self.scene, theta, true);
        self.scene = trace.after.clone();
        Ok(trace)
    }

    /// Fires one ball at θ and returns the new state.
    ///
    /// # Errors
    /// As [`Catapult::shoot_traced`].
    pub fn shoot(&mut self, theta: f64) -> pamdp_core::Result<State> {
        self.skills[0].check_theta(&[theta])?;
        let _span = tracing::trace_span!("shoot", theta).entered();
        let trace = scene::shoot(&self.params, &self.scene, theta, false);
        self.scene = trace.after;
        Ok(self.scene.state())
    }

    /// Puts the whole scene back to the canonical pose with wall 1 at `wall1_x`.
    pub fn reset_canonical(&mut self, wall1_x: f64) -> State {
        self.scene = Scene::canonical(&self.params, wall1_x);
        self.scene.state()
    }

    /// Collection settings for the paper's dataset (§IV-A1): 10,000 shots, θ uniform on
    /// [0, 1.57], episodes cut at `max_shots`; batches of 256 episodes (about 2,000 shots), so
    /// the threads seldom wait for each other at a batch's end.
    pub fn paper_collect_params(&self, seed: u64) -> CollectParams {
        CollectParams {
            transitions: 10_000,
            max_steps_per_episode: self.params.max_shots,
            seed,
            batch: 256,
        }
    }
}

impl Environment for Catapult {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }

    fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// The canonical scene with wall 1's x drawn uniformly from
    /// `wall_x[0] ± start_spread` (the paper's Figure 4a).
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        let s = self.params.start_spread;
        let x = self.params.wall_x[0]
            + if s > 0.0 {
                rng.random_range(-s..=s)
            } else {
                0.0
            };
        self.reset_canonical(x)
    }

    /// Places the walls at the given poses, at rest. An obstacle stands in its canonical pose
    /// while its wall is not down; for a downed wall it lies flat under the wall's centre when
    /// the wall is raised off the ground (lying on it), else just beyond the wall's far end. The caller supplies a physically sensible state (walls on the ground, not
    /// inside the obstacles); a state from the start distribution or from collected data is.
    fn reset_to(&mut self, state: &State) -> pamdp_core::Result<State> {
        self.space.check(state)?;
        let p = &self.params;
        let mut scene = Scene::canonical(p, p.wall_x[0]);
        for (i, w) in scene.walls.iter_mut().enumerate() {
            w.x = widen(state[3 * i]);
            w.y = widen(state[3 * i + 1]);
            w.angle = widen(-state[3 * i + 2]);
        }
        for i in 0..2 {
            if goals::wall_down(state, i)? {
                let w = &scene.walls[i];
                // A downed wall raised off the ground lies on its fallen obstacle; one flat on
                // the ground has the obstacle lying beyond its far end.
                let raised = w.y > p.wall_width / 2.0 + p.obstacle_width / 2.0;
                let x = if raised {
                    w.x
                } else {
                    w.x + p.wall_height / 2.0 + p.obstacle_height / 2.0 + 0.05
                };
                let o = &mut scene.obstacles[i];
                o.x = widen(x);
                o.y = widen(p.obstacle_width / 2.0);
                o.angle = widen(-std::f64::consts::FRAC_PI_2);
            }
        }
        self.scene = scene;
        Ok(self.scene.state())
    }

    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        _rng: &mut dyn Rng,
    ) -> pamdp_core::Result<Step> {
        let s = self
            .skills
            .get(skill.index())
            .ok_or_else(|| pamdp_core::Error::UnknownSkill(skill.to_string()))?;
        s.check_theta(theta)?;
        let next = self.shoot(theta[0])?;
        Ok(Step {
            next,
            reward: -1.0,
            executed: true,
        })
    }

    /// An episode ends when all walls are down.
    fn is_terminal(&self, state: &State) -> bool {
        goals::all_walls_down(state).unwrap_or(false)
    }
}
