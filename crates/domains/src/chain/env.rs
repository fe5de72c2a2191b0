//! [`ChainEnv`]: a [`ChainWorld`] as a pamdp-core [`Environment`], and the rules of a skill.

use std::sync::Arc;

use pamdp_core::{
    CollectParams, Environment, ParameterSpace, Skill, SkillId, State, StateSpace, Step,
};
use rand::{Rng, RngExt};

use super::world::{ChainWorld, THETA_NOISE, gauss};
use crate::{Error, Result};

/// What a skill of the world is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    Link(usize),
    Idle { reset: bool },
    Force(f64),
}

/// What the environment's clones share: the world, its spaces and the skills' roles.
#[derive(Debug)]
struct Shared {
    world: ChainWorld,
    space: StateSpace,
    skills: Vec<Skill>,
    roles: Vec<Role>,
}

/// A chain world as an [`Environment`]. It keeps the true state and returns what the logger
/// records: the true state itself in a plain world, a noisy reading of it with sensors. The
/// reading returned after a skill is the state the next skill starts from, so in collected
/// data a row's `s` is the row before's `s′`.
///
/// Reward −1 per skill, 0 when the skill ends in the goal. An episode ends at the goal (on the
/// true state, see [`is_terminal`](Environment::is_terminal)). A clone is cheap: the world is
/// shared.
#[derive(Clone, Debug)]
pub struct ChainEnv {
    shared: Arc<Shared>,
    truth: State,
    seen: State,
}

impl ChainEnv {
    /// The environment of `world`, with every object at its start value until the first
    /// [`reset`](Environment::reset).
    ///
    /// # Errors
    /// As [`ChainWorld::check`]; [`Error::State`] if the world's names or bounds are refused
    /// by pamdp-core (a world from [`ChainWorld::new`] never is).
    pub fn new(world: ChainWorld) -> Result<Self> {
        world.check()?;
        let space = StateSpace::new(world.vars.iter().cloned()).map_err(Error::State)?;
        let mut skills = Vec::new();
        for (name, lower, upper) in world.skill_bounds() {
            let dims = lower
                .iter()
                .zip(&upper)
                .enumerate()
                .map(|(k, (&lo, &hi))| (format!("t{k}"), lo, hi));
            let params = ParameterSpace::new(dims).map_err(Error::State)?;
            skills.push(Skill::new(name, params).map_err(Error::State)?);
        }
        let roles = (0..world.links.len())
            .map(Role::Link)
            .chain(world.idle.iter().map(|u| Role::Idle { reset: u.reset }))
            .chain(world.dead_end.iter().map(|d| Role::Force(d.threshold)))
            .collect();
        let mut truth: State = world.links.iter().map(|l| l.start).collect();
        truth.resize(world.vars.len(), 0.0);
        Ok(Self {
            shared: Arc::new(Shared {
                world,
                space,
                skills,
                roles,
            }),
            seen: truth.clone(),
            truth,
        })
    }

    /// The world.
    pub fn world(&self) -> &ChainWorld {
        &self.shared.world
    }

    /// The true state (with sensors, what the last reading was taken of).
    pub fn true_state(&self) -> &State {
        &self.truth
    }

    /// How the chain domain is collected: `transitions` rows, episodes of
    /// (8 with sensors, else 4) × chain length + 6 steps, seeded with the world's seed.
    pub fn collect_params(&self, transitions: usize) -> CollectParams {
        let w = self.world();
        let per_link = if w.sensors { 8 } else { 4 };
        CollectParams {
            transitions,
            max_steps_per_episode: (per_link * w.links.len() + 6) as u32,
            seed: w.seed,
            ..CollectParams::default()
        }
    }

    /// The true state after skill `role` runs with θ from the true state `s`, and whether it
    /// could run.
    fn transition(&self, s: &[f64], role: Role, theta: &[f64], r: &mut dyn Rng) -> (State, bool) {
        let w = self.world();
        let mut next = s.to_vec();
        match role {
            Role::Link(i) => {
                if !self.ready(s, i) {
                    return (next, false);
                }
                next[i] = link_target(w, i, theta, r);
            }
            Role::Idle { reset } => {
                for i in (0..w.links.len()).filter(|&i| reset && !w.done(s, i)) {
                    let l = &w.links[i];
                    next[i] = l.start + gauss(r, l.noise * 0.2);
                }
            }
            Role::Force(threshold) => {
                if let Some(b) = w.broken_index()
                    && theta.first().is_some_and(|&t| t > threshold)
                    && !w.done(s, 0)
                {
                    next[b] = 1.0;
                }
            }
        }
        for x in &mut next[w.distractor_index()..] {
            *x = r.random::<f64>();
        }
        (next, true)
    }

    /// Whether link `i`'s skill can run in `s`: the link before is done, this one is not, its
    /// object is on its start spot (with sensors) and, for the first, not broken.
    fn ready(&self, s: &[f64], i: usize) -> bool {
        let w = self.world();
        let broken = i == 0 && w.broken_index().is_some_and(|b| s[b] > 0.5);
        (i == 0 || w.done(s, i - 1)) && !w.done(s, i) && w.on_start_spot(s, i) && !broken
    }
}

/// Where link `i`'s skill leaves its object for θ: `done` inside the window (θ read with
/// noise σ = [`THETA_NOISE`]); outside, the plain world's `miss`, or with sensors a share of
/// the way that falls from 0.7 at the window's edge to 0.2 a window's width away; then the
/// link's noise.
fn link_target(w: &ChainWorld, i: usize, theta: &[f64], r: &mut dyn Rng) -> f64 {
    let l = &w.links[i];
    let inside = theta
        .iter()
        .zip(&l.window)
        .all(|(&t, &[a, b])| (a..=b).contains(&(t + gauss(r, THETA_NOISE))));
    let target = if inside {
        l.done
    } else if w.sensors {
        let far = theta
            .iter()
            .zip(&l.window)
            .map(|(&t, &[a, b])| (a - t).max(t - b).max(0.0) / (b - a).max(1e-9))
            .fold(0.0, f64::max);
        let share = 0.7 - 0.5 * far.min(1.0) + (r.random::<f64>() - 0.5) * 0.1;
        l.start + (l.done - l.start) * share
    } else {
        l.miss
    };
    target + gauss(r, l.noise)
}

impl Environment for ChainEnv {
    fn state_space(&self) -> &StateSpace {
        &self.shared.space
    }

    fn skills(&self) -> &[Skill] {
        &self.shared.skills
    }

    /// Every object at its start with its noise, distractors uniform in [0, 1]; returns the
    /// reading.
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.truth = self.world().start_state(rng);
        self.seen = self.world().observe(&self.truth, rng);
        self.seen.clone()
    }

    /// Takes `state` as the true state and returns it as the reading.
    fn reset_to(&mut self, state: &State) -> pamdp_core::Result<State> {
        self.world().check_state(state)?;
        self.truth = state.clone();
        self.seen = state.clone();
        Ok(self.seen.clone())
    }

    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        rng: &mut dyn Rng,
    ) -> pamdp_core::Result<Step> {
        let role = *self
            .shared
            .roles
            .get(skill.index())
            .ok_or_else(|| pamdp_core::Error::UnknownSkill(skill.to_string()))?;
        self.shared.skills[skill.index()].check_theta(theta)?;
        let (next, executed) = self.transition(&self.truth, role, theta, rng);
        self.truth = next;
        // A reading is taken after every skill, one that could not run too.
        self.seen = self.world().observe(&self.truth, rng);
        let reward = if self.world().goal(&self.truth) {
            0.0
        } else {
            -1.0
        };
        Ok(Step {
            next: self.seen.clone(),
            reward,
            executed,
        })
    }

    /// The goal on the true state behind `state`: for the reading this environment returned
    /// last, its true state; for any other state of the right length, `state` itself.
    fn is_terminal(&self, state: &State) -> bool {
        if *state == self.seen {
            self.world().goal(&self.truth)
        } else {
            self.world().goal_reached(state).unwrap_or(false)
        }
    }
}
