//! The exploration loop's settings, and their check.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::ExploreError;

/// How an exploration run spends its transitions and when it stops. Every field has a
/// documented default ([`ExploreParams::default`]); [`ExploreParams::check`] validates them
/// once and gives the [`Explore`] that runs.
///
/// A round `r` collects `initial_transitions` (round 0) or
/// `round_transitions · growth^(r−1)` transitions (rounds 1 and on, rounded down), after the
/// runs that measure its plan, and never more than the budget still left.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExploreParams {
    /// The run stops once the dataset holds this many transitions and the last collection has
    /// been measured. Default 20,000. Every executed transition counts, the measuring runs
    /// included, so a run may end above the budget by one round's measuring runs:
    /// at most `measure_runs` × the last plan's step count transitions.
    pub budget: usize,
    /// The run stops as soon as the goal's measured success is at least this share, in
    /// (0, 1]. Default 0.95.
    pub target: f64,
    /// Random transitions collected in round 0, before any model (when the run starts without
    /// data). Default 250.
    pub initial_transitions: usize,
    /// Transitions collected in round 1; later rounds grow by `growth`. Default 250 (with
    /// 1,000 and 1,000 the chain worlds' median runs needed 37 % and 28 % more transitions;
    /// docs/explore.md).
    pub round_transitions: usize,
    /// Each round after the first collects `growth` times the one before, at least 1. Default
    /// 1.5: the learns are then few (the data grows geometrically), so their total time stays
    /// a small multiple of one learn on the final dataset.
    pub growth: f64,
    /// Open-loop runs of the plan that measure its success each round (θ drawn uniformly from
    /// each step's range, as paper §IV-B3 runs plans), at least 1. Default 100. Their
    /// transitions count against the budget and go into the dataset. The runs stop early once
    /// more than `(1 − target) · measure_runs` of them have failed: the share could then no
    /// longer reach the target, so a plan that misses costs only the runs that show it (7
    /// runs for a plan that always fails, at the defaults).
    pub measure_runs: usize,
    /// Measure the plan closed loop instead of open loop: each measuring run re-reads the
    /// state's symbols after every step and follows the planner's choice from there
    /// ([`parasym::pipeline::execute::Policy::for_plan`], at most 2 × the plan's steps + 3
    /// steps). Default `false`: open loop, as the paper runs its plans (§IV-B3). A domain whose
    /// skills often land off the plan's next precondition (the Treasure Game's ladders) reaches
    /// its goal far more often closed loop.
    pub closed_loop: bool,
    /// The share of a round's collection spent on ordinary random episodes
    /// ([`pamdp_core::run_episode`]), in [0, 1]; the rest is spent where the model is unsure.
    /// A round without a plan spends all of it at random. Default 0.25.
    pub random_share: f64,
    /// Of the probes where the model is unsure, the share that run the plan's next step with
    /// θ drawn inside and around its θ box; the others run the skill tried least often in the
    /// reached state's symbol combination, θ uniform on Θ. In [0, 1]. Default 0.5.
    pub box_share: f64,
    /// With a plan for the goal, the share of probes that start from a frontier state instead
    /// of a prefix of the goal's plan, in [0, 1]; without one, every probe does. A frontier
    /// state is one where a rare symbol holds: the model plans to each of the `frontier`
    /// symbols with the fewest grounding samples it can plan to, runs that plan, and there
    /// tries the skill least tried in the reached symbol combination, then `probe_tail` random
    /// skills. So a goal no random episode has reached yet is approached one rare effect at a
    /// time. Default 0.25.
    pub frontier_share: f64,
    /// How many of the rarest symbols the frontier holds, at least 1. Default 8.
    pub frontier: usize,
    /// Random steps after a frontier probe (skills drawn uniformly, θ uniform on Θ). Default 2.
    pub probe_tail: u32,
    /// How far "around" the box reaches: each side of a step's θ box is moved out by `widen`
    /// times the box's width (at least 5 % of Θ's width on that dimension), clipped to Θ.
    /// Finite and ≥ 0. Default 0.5.
    pub widen: f64,
    /// A random episode ends after this many steps if it reached no terminal state, at least 1.
    /// Default 20 (the domains crate's environments say their own, e.g.
    /// `ChainEnv::collect_params`).
    pub max_steps_per_episode: u32,
    /// Episodes simulated per parallel batch, at least 1; it changes no result. Default 64.
    pub batch: usize,
    /// Base seed: round `r` draws from [`pamdp_core::rng::task_seed`]`(seed, r)`, and episode
    /// `i` of a round from its own seed under that, so a run is the same whatever the thread
    /// count, and a resumed run the same as one never interrupted. Default 0.
    pub seed: u64,
    /// Where the dataset is kept (MessagePack, as `parasym learn` reads it): written whole,
    /// atomically, after every round, with the round state beside it ([`crate::state_path`]).
    /// When the file exists at the start, the run resumes from it. Default `None`: the data is
    /// only returned.
    pub dataset: Option<PathBuf>,
}

impl Default for ExploreParams {
    fn default() -> Self {
        Self {
            budget: 20_000,
            target: 0.95,
            initial_transitions: 250,
            round_transitions: 250,
            growth: 1.5,
            measure_runs: 100,
            closed_loop: false,
            random_share: 0.25,
            box_share: 0.5,
            frontier_share: 0.25,
            frontier: 8,
            probe_tail: 2,
            widen: 0.5,
            max_steps_per_episode: 20,
            batch: 64,
            seed: 0,
            dataset: None,
        }
    }
}

fn share(setting: &'static str, v: f64) -> Result<(), ExploreError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(ExploreError::setting(setting, v, "must lie in [0, 1]"))
    }
}

fn at_least_one(setting: &'static str, v: usize) -> Result<(), ExploreError> {
    if v >= 1 {
        Ok(())
    } else {
        Err(ExploreError::setting(setting, v, "must be at least 1"))
    }
}

impl ExploreParams {
    /// Checks every setting, giving the [`Explore`] that runs with them.
    ///
    /// # Errors
    /// [`ExploreError::Setting`] naming the first setting out of its domain and its value.
    pub fn check(self) -> Result<Explore, ExploreError> {
        at_least_one("budget", self.budget)?;
        if !(self.target > 0.0 && self.target <= 1.0) {
            return Err(ExploreError::setting(
                "target",
                self.target,
                "must lie in (0, 1]",
            ));
        }
        at_least_one("initial_transitions", self.initial_transitions)?;
        at_least_one("round_transitions", self.round_transitions)?;
        if !(self.growth.is_finite() && self.growth >= 1.0) {
            return Err(ExploreError::setting(
                "growth",
                self.growth,
                "must be finite and at least 1",
            ));
        }
        at_least_one("measure_runs", self.measure_runs)?;
        share("random_share", self.random_share)?;
        share("box_share", self.box_share)?;
        share("frontier_share", self.frontier_share)?;
        at_least_one("frontier", self.frontier)?;
        if !(self.widen.is_finite() && self.widen >= 0.0) {
            return Err(ExploreError::setting(
                "widen",
                self.widen,
                "must be finite and at least 0",
            ));
        }
        if self.max_steps_per_episode == 0 {
            return Err(ExploreError::setting(
                "max_steps_per_episode",
                0,
                "must be at least 1",
            ));
        }
        at_least_one("batch", self.batch)?;
        Ok(Explore(self))
    }

    /// The settings a resumed run must share with the run that wrote the file: everything
    /// but `budget`, `target` and `dataset`, which a user may change between the two.
    pub(crate) fn schedule(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or_default();
        if let Some(m) = v.as_object_mut() {
            for k in ["budget", "target", "dataset"] {
                m.remove(k);
            }
        }
        v
    }
}

/// [`ExploreParams`] that [`ExploreParams::check`] accepted: the only way to start a run
/// ([`Explore::run`]), so the loop never sees unchecked settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Explore(pub(crate) ExploreParams);

impl Explore {
    /// The checked settings.
    pub fn settings(&self) -> &ExploreParams {
        &self.0
    }

    /// Transitions round `round` collects after measuring (before the budget's cap):
    /// `initial_transitions` for round 0, `round_transitions · growth^(round−1)` after.
    pub fn round_quota(&self, round: usize) -> usize {
        let p = &self.0;
        if round == 0 {
            return p.initial_transitions;
        }
        let exp = i32::try_from(round - 1).unwrap_or(i32::MAX);
        let q = p.round_transitions as f64 * p.growth.powi(exp);
        if q >= p.budget as f64 {
            p.budget
        } else {
            q as usize
        }
    }
}
