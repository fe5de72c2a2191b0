//! A small environment for the pipeline's tests: a cannon and a target.
//!
//! State: `target.x` (the target's position) and `target.down` (0 standing, 1 knocked down).
//! `fire(θ)`, θ ∈ [0, 1]: a standing target is knocked down when θ ∈ [0.4, 0.6] (it lands a
//! little further on, x + 1 ± 0.05); otherwise nothing changes. `lift()`: a knocked-down target
//! is stood up again at x = 5 ± 0.05; it cannot run when the target stands.
#![allow(dead_code, clippy::unwrap_used)]

use pamdp_core::{
    Environment, Error, ParameterSpace, Result, Skill, SkillId, State, StateSpace, Step,
};
use rand::{Rng, RngExt};

#[derive(Clone)]
pub struct Cannon {
    space: StateSpace,
    skills: Vec<Skill>,
    state: [f64; 2],
}

impl Cannon {
    pub fn new() -> Self {
        Self {
            space: StateSpace::new(["target.x", "target.down"]).unwrap(),
            skills: vec![
                Skill::new("fire", ParameterSpace::new([("angle", 0.0, 1.0)]).unwrap()).unwrap(),
                Skill::new("lift", ParameterSpace::none()).unwrap(),
            ],
            state: [5.0, 0.0],
        }
    }
}

impl Environment for Cannon {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }
    fn skills(&self) -> &[Skill] {
        &self.skills
    }
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.state = [5.0 + rng.random_range(-0.05..0.05), 0.0];
        self.state.to_vec()
    }
    fn reset_to(&mut self, s: &State) -> Result<State> {
        self.space.check(s)?;
        self.state = [s[0], s[1]];
        Ok(s.clone())
    }
    fn execute(&mut self, skill: SkillId, theta: &[f64], rng: &mut dyn Rng) -> Result<Step> {
        let info = self
            .skills
            .get(skill.index())
            .ok_or_else(|| Error::UnknownSkill(skill.to_string()))?;
        info.check_theta(theta)?;
        let down = self.state[1] > 0.5;
        let executed = match skill.0 {
            0 => {
                if !down && (0.4..=0.6).contains(&theta[0]) {
                    self.state = [self.state[0] + 1.0 + rng.random_range(-0.05..0.05), 1.0];
                }
                true
            }
            _ => {
                if down {
                    self.state = [5.0 + rng.random_range(-0.05..0.05), 0.0];
                }
                down
            }
        };
        Ok(Step {
            next: self.state.to_vec(),
            reward: -1.0,
            executed,
        })
    }
}

pub fn dataset(transitions: usize, seed: u64) -> pamdp_core::Dataset {
    let params = pamdp_core::CollectParams {
        transitions,
        max_steps_per_episode: 6,
        seed,
        batch: 16,
    };
    pamdp_core::collect(&Cannon::new(), &params, &|_| {}).unwrap()
}

/// The test pipeline: DBSCAN ε = 0.3, min 10, the fast classifier settings.
pub fn pipeline(seed: u64) -> parasym::pipeline::Pipeline {
    parasym::pipeline::Pipeline::builder()
        .unwrap()
        .name("cannon")
        .dbscan(partition::DbscanParams {
            eps: 0.3,
            min_samples: 10,
        })
        .unwrap()
        .precondition(
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap(),
        )
        .seed(seed)
        .build()
        .unwrap()
}
