//! [`ChainWorld`]: one seed's world description, drawn once, and its rules on the true state.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// A link is done when its variable lies within this distance of its `done` value.
pub const DONE_TOLERANCE: f64 = 0.25;

/// With sensors, a link's object is on its start spot within this share of the way to `done`.
pub const START_SPOT_SHARE: f64 = 0.1;

/// With sensors, a reading's noise σ as a share of the variable's span.
pub const SENSOR_NOISE_SHARE: f64 = 0.001;

/// σ of the noise the world adds to θ before testing it against a window.
pub const THETA_NOISE: f64 = 0.005;

/// One link of the chain: a skill that runs only once the link before it is done and its own
/// object is not, and that moves its object from `start` to `done` when θ lies in its window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// The skill's name, `Skill{i}{Push|Turn|Lift|Slide}`.
    pub name: String,
    /// Lower bounds of Θ (all 0); empty for a skill without θ.
    pub lower: Vec<f64>,
    /// Upper bounds of Θ, each in [1, 3].
    pub upper: Vec<f64>,
    /// Per θ dimension, the window `[a, b]` where the skill reaches `done`.
    pub window: Vec<[f64; 2]>,
    /// The object's state variable, `obj{i}.{pos|angle|level|height}`.
    pub var: String,
    /// The object's start value, in [−1, 1].
    pub start: f64,
    /// The object's done value, ±[2, 4].
    pub done: f64,
    /// σ of the Gaussian noise on the object's value after the skill and at the start.
    pub noise: f64,
    /// Where a miss leaves the object in the plain world (20–50 % of the way to `done`).
    pub miss: f64,
}

/// A skill that changes nothing that matters: `Idle{j}`, or with sensors `ResetObjects`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdleSkill {
    /// The skill's name.
    pub name: String,
    /// Lower bounds of Θ (`[0]` or empty).
    pub lower: Vec<f64>,
    /// Upper bounds of Θ (`[1]` or empty).
    pub upper: Vec<f64>,
    /// `ResetObjects`: every object that is not done goes back to its start spot.
    pub reset: bool,
}

/// The dead end: `Force(θ)`, θ ∈ [0, 1], breaks the first object for good when θ exceeds the
/// threshold while that object is not done; a broken first object's skill never runs again.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeadEnd {
    /// The skill's name, `Force`.
    pub name: String,
    /// The θ above which the first object breaks, in [0.6, 0.9].
    pub threshold: f64,
}

/// A world of the chain domain: what seed `seed` draws, with or without sensors.
///
/// The state vector is `vars`: each link's variable in chain order, `obj0.broken` when there
/// is a dead end, then the distractors. The skills, in the order of
/// [`ChainEnv::skills`](pamdp_core::Environment::skills), are the links, the idle skills
/// (`ResetObjects` last, with sensors) and `Force`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChainWorld {
    /// The seed the world was drawn from.
    pub seed: u64,
    /// Whether readings are noisy, skills need their object on its start spot, misses are
    /// continuous and `ResetObjects` exists.
    pub sensors: bool,
    /// The chain, 3 or 4 links.
    pub links: Vec<Link>,
    /// Skills that do nothing useful.
    pub idle: Vec<IdleSkill>,
    /// The dead end, in half the worlds.
    pub dead_end: Option<DeadEnd>,
    /// The state variables, in order.
    pub vars: Vec<String>,
    /// Variables drawn afresh, uniform in [0, 1], after every skill that runs.
    pub distractors: Vec<String>,
}

/// Whether a link has one window per θ dimension inside its bounds, finite values and a
/// finite noise ≥ 0.
fn link_fits(l: &Link) -> bool {
    let windows = l.window.iter().zip(l.lower.iter().zip(&l.upper));
    l.lower.len() == l.upper.len()
        && l.window.len() == l.lower.len()
        && windows.into_iter().all(|(&[a, b], (&lo, &hi))| {
            a.is_finite() && b.is_finite() && lo <= a && a <= b && b <= hi
        })
        && [l.start, l.done, l.noise, l.miss]
            .iter()
            .all(|x| x.is_finite())
        && l.noise >= 0.0
}

fn uniform(r: &mut dyn Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * r.random::<f64>()
}

fn round_to(x: f64, places: i32) -> f64 {
    let f = 10f64.powi(places);
    (x * f).round() / f
}

fn pick<T: Copy>(r: &mut dyn Rng, items: &[T]) -> T {
    items[r.random_range(0..items.len())]
}

/// A normal draw with standard deviation `sd`.
pub(crate) fn gauss(r: &mut dyn Rng, sd: f64) -> f64 {
    let z: f64 = StandardNormal.sample(r);
    sd * z
}

/// Draws one link: θ dimension `d`, bounds, windows, the object and its values.
fn draw_link(r: &mut dyn Rng, i: usize, d: usize) -> Link {
    let upper: Vec<f64> = (0..d).map(|_| round_to(uniform(r, 1.0, 3.0), 2)).collect();
    // A box inside Θ, 15-35 % of the range wide (30-50 % per side when d = 2).
    let mut window = Vec::with_capacity(d);
    for &hi in &upper {
        let share = if d == 1 {
            uniform(r, 0.15, 0.35)
        } else {
            uniform(r, 0.30, 0.50)
        };
        let w = hi * share;
        let a = uniform(r, 0.0, hi - w);
        window.push([round_to(a, 3), round_to(a + w, 3)]);
    }
    let var = format!("obj{i}.{}", pick(r, &["pos", "angle", "level", "height"]));
    let start = round_to(uniform(r, -1.0, 1.0), 2);
    let done = round_to(uniform(r, 2.0, 4.0) * pick(r, &[-1.0, 1.0]), 2);
    let name = format!("Skill{i}{}", pick(r, &["Push", "Turn", "Lift", "Slide"]));
    let noise = round_to(uniform(r, 0.005, 0.05), 3);
    // Outside the window the object moves partly, to a value that does not count.
    let miss = round_to(start + (done - start) * uniform(r, 0.2, 0.5), 2);
    Link {
        name,
        lower: vec![0.0; d],
        upper,
        window,
        var,
        start,
        done,
        noise,
        miss,
    }
}

impl ChainWorld {
    /// The world of `seed`: 3 or 4 links (the first of four always has θ; the others have 0, 1
    /// or 2 θ dimensions, 1 twice as often), 1-3 distractors, 1-2 idle skills with 0 or 1 θ
    /// dimension, a dead end half the time, and with `sensors` the skill `ResetObjects`. The
    /// same seed draws the same rules with and without sensors.
    pub fn new(seed: u64, sensors: bool) -> Self {
        let mut rng = pamdp_core::rng::rng(seed);
        let r: &mut dyn Rng = &mut rng;
        let n = r.random_range(3..=4usize);
        let mut links = Vec::with_capacity(n);
        for i in 0..n {
            let d = if i > 0 || n == 3 {
                pick(r, &[0, 1, 1, 2])
            } else {
                pick(r, &[1, 2])
            };
            links.push(draw_link(r, i, d));
        }
        let distractors: Vec<String> = (0..r.random_range(1..=3usize))
            .map(|j| format!("noise{j}"))
            .collect();
        let mut idle: Vec<IdleSkill> = (0..r.random_range(1..=2usize))
            .map(|j| {
                let d = pick(r, &[0usize, 1]);
                IdleSkill {
                    name: format!("Idle{j}"),
                    lower: vec![0.0; d],
                    upper: vec![1.0; d],
                    reset: false,
                }
            })
            .collect();
        let dead_end = (r.random::<f64>() < 0.5).then(|| DeadEnd {
            name: "Force".into(),
            threshold: round_to(uniform(r, 0.6, 0.9), 2),
        });
        if sensors {
            idle.push(IdleSkill {
                name: "ResetObjects".into(),
                lower: Vec::new(),
                upper: Vec::new(),
                reset: true,
            });
        }
        let mut vars: Vec<String> = links.iter().map(|l| l.var.clone()).collect();
        if dead_end.is_some() {
            vars.push("obj0.broken".into());
        }
        vars.extend(distractors.iter().cloned());
        Self {
            seed,
            sensors,
            links,
            idle,
            dead_end,
            vars,
            distractors,
        }
    }

    /// The skills as (name, lower bounds, upper bounds), in the environment's order: the links,
    /// the idle skills, `Force`.
    pub fn skill_bounds(&self) -> Vec<(&str, Vec<f64>, Vec<f64>)> {
        let mut out: Vec<(&str, Vec<f64>, Vec<f64>)> = self
            .links
            .iter()
            .map(|l| (l.name.as_str(), l.lower.clone(), l.upper.clone()))
            .chain(
                self.idle
                    .iter()
                    .map(|u| (u.name.as_str(), u.lower.clone(), u.upper.clone())),
            )
            .collect();
        if let Some(d) = &self.dead_end {
            out.push((d.name.as_str(), vec![0.0], vec![1.0]));
        }
        out
    }

    /// The index of `obj0.broken` in the state, when there is a dead end.
    pub(crate) fn broken_index(&self) -> Option<usize> {
        self.dead_end.as_ref().map(|_| self.links.len())
    }

    /// The index of the first distractor in the state.
    pub(crate) fn distractor_index(&self) -> usize {
        self.links.len() + usize::from(self.dead_end.is_some())
    }

    /// The goal as `parasym plan --goal` predicates: the last link's variable within
    /// [`DONE_TOLERANCE`] of its done value, e.g. `["obj2.pos > 2.86", "obj2.pos < 3.36"]`.
    pub fn goal_predicates(&self) -> Vec<String> {
        let Some(last) = self.links.last() else {
            return Vec::new();
        };
        vec![
            format!("{} > {:.2}", last.var, last.done - DONE_TOLERANCE),
            format!("{} < {:.2}", last.var, last.done + DONE_TOLERANCE),
        ]
    }

    /// A plan that works: each link in order with θ anywhere in its window.
    pub fn reference_plan(&self) -> Vec<PlanStep> {
        self.links
            .iter()
            .map(|l| PlanStep {
                skill: l.name.clone(),
                lower: l.window.iter().map(|w| w[0]).collect(),
                upper: l.window.iter().map(|w| w[1]).collect(),
            })
            .collect()
    }

    /// Checks that the world holds together (as one from [`ChainWorld::new`] does; one read from
    /// a file may not): at least one link, `vars` as the links, the dead end and the distractors
    /// make it, one window per θ dimension inside the skill's bounds, idle bounds that pair up.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field at fault.
    pub fn check(&self) -> Result<()> {
        if self.links.is_empty() {
            return Err(Error::invalid(
                "links",
                "[]",
                "a chain has at least one link",
            ));
        }
        let mut want: Vec<&str> = self.links.iter().map(|l| l.var.as_str()).collect();
        if self.dead_end.is_some() {
            want.push("obj0.broken");
        }
        want.extend(self.distractors.iter().map(String::as_str));
        if self.vars != want {
            return Err(Error::invalid(
                "vars",
                self.vars.join(", "),
                &format!(
                    "must be the links' variables, the dead end's, then the distractors: {}",
                    want.join(", ")
                ),
            ));
        }
        if let Some(l) = self.links.iter().find(|l| !link_fits(l)) {
            return Err(Error::invalid(
                &format!("link `{}`", l.name),
                format!("{:?}", l.window),
                "needs one window [a, b] per θ dimension inside its bounds, finite values and \
                 noise ≥ 0",
            ));
        }
        if let Some(u) = self.idle.iter().find(|u| u.lower.len() != u.upper.len()) {
            return Err(Error::invalid(
                &format!("idle skill `{}`", u.name),
                format!("{:?} / {:?}", u.lower, u.upper),
                "needs as many lower as upper bounds",
            ));
        }
        Ok(())
    }

    /// Checks that `state` is a true state of this world: one finite value per variable.
    ///
    /// # Errors
    /// As [`ChainWorld::check`]; [`Error::State`] naming the expected length or the bad value.
    pub fn check_state(&self, state: &[f64]) -> Result<()> {
        self.check()?;
        if state.len() != self.vars.len() {
            return Err(Error::State(pamdp_core::Error::DimensionMismatch {
                what: format!("state of chain world {}", self.seed),
                expected: self.vars.len(),
                got: state.len(),
            }));
        }
        if let Some((v, &x)) = self.vars.iter().zip(state).find(|(_, x)| !x.is_finite()) {
            return Err(Error::State(pamdp_core::Error::NonFinite {
                what: format!("state variable `{v}`"),
                value: x,
            }));
        }
        Ok(())
    }

    /// Whether link `i` is done in `state` (its object within [`DONE_TOLERANCE`] of `done`).
    ///
    /// # Errors
    /// [`Error::State`] for a state of the wrong length or with a non-finite value;
    /// [`Error::InvalidParameter`] for a link the world does not have.
    pub fn link_done(&self, state: &[f64], i: usize) -> Result<bool> {
        self.check_state(state)?;
        if i >= self.links.len() {
            return Err(Error::invalid(
                "link",
                i,
                &format!("the world has {} links", self.links.len()),
            ));
        }
        Ok(self.done(state, i))
    }

    /// Whether the goal holds in `state`: the last link is done.
    ///
    /// # Errors
    /// [`Error::State`] for a state of the wrong length or with a non-finite value.
    pub fn goal_reached(&self, state: &[f64]) -> Result<bool> {
        self.check_state(state)?;
        Ok(self.goal(state))
    }

    pub(crate) fn done(&self, s: &[f64], i: usize) -> bool {
        (s[i] - self.links[i].done).abs() < DONE_TOLERANCE
    }

    pub(crate) fn goal(&self, s: &[f64]) -> bool {
        self.done(s, self.links.len() - 1)
    }

    /// The span of variable `v`: |done − start| for a link's object, 1 otherwise.
    fn span(&self, v: usize) -> f64 {
        self.links.get(v).map_or(1.0, |l| (l.done - l.start).abs())
    }

    /// With sensors, whether link `i`'s object is on its start spot; always without.
    pub(crate) fn on_start_spot(&self, s: &[f64], i: usize) -> bool {
        let l = &self.links[i];
        !self.sensors || (s[i] - l.start).abs() < START_SPOT_SHARE * (l.done - l.start).abs()
    }

    /// A start state: every object at its start with its noise, distractors uniform in
    /// [0, 1], the first object whole.
    pub(crate) fn start_state(&self, r: &mut dyn Rng) -> Vec<f64> {
        let mut s: Vec<f64> = self
            .links
            .iter()
            .map(|l| l.start + gauss(r, l.noise))
            .collect();
        if self.dead_end.is_some() {
            s.push(0.0);
        }
        for _ in &self.distractors {
            s.push(r.random::<f64>());
        }
        s
    }

    /// What the logger records of the true state `s`: `s` itself, or with sensors every
    /// value with noise of σ = [`SENSOR_NOISE_SHARE`] × its span.
    pub(crate) fn observe(&self, s: &[f64], r: &mut dyn Rng) -> Vec<f64> {
        if !self.sensors {
            return s.to_vec();
        }
        s.iter()
            .enumerate()
            .map(|(v, &x)| x + gauss(r, SENSOR_NOISE_SHARE * self.span(v)))
            .collect()
    }
}

/// One step of an open-loop plan: a skill by name and the θ range its θ is drawn from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanStep {
    /// The skill's name.
    pub skill: String,
    /// Lower ends of the θ range (empty for a skill without θ).
    pub lower: Vec<f64>,
    /// Upper ends of the θ range.
    pub upper: Vec<f64>,
}
