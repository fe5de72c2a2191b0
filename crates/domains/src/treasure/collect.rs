//! The data collection of the JAIR experiments: episodes of options chosen uniformly at random
//! among those that can run.

use pamdp_core::{Dataset, DatasetBuilder, Environment, State, Transition, rng};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{Treasure, TreasureOption};
use crate::{Error, Result};

/// How much to collect, and whether to record the options that could not run.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CollectParams {
    /// Episodes, each from a fresh [`reset`](Environment::reset).
    pub episodes: usize,
    /// An episode ends after this many executed options, or earlier at the goal.
    pub options_per_episode: usize,
    /// Base seed; episode `i` runs on [`rng::task_rng`]`(seed, i)`.
    pub seed: u64,
    /// Before each executed option, record every option that cannot run in that state as a row
    /// with `executed = false` and s′ = s (the JAIR learner's initiation data holds the same).
    pub record_unavailable: bool,
}

impl CollectParams {
    /// The JAIR protocol (40 episodes × 1,000 options in the paper) with the given sizes, the
    /// unavailable options recorded.
    pub fn jair(episodes: usize, options_per_episode: usize, seed: u64) -> Self {
        Self {
            episodes,
            options_per_episode,
            seed,
            record_unavailable: true,
        }
    }

    /// Checks the sizes.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for zero episodes or options per episode.
    pub fn check(&self) -> Result<()> {
        if self.episodes == 0 {
            return Err(Error::invalid("episodes", 0, "must be at least 1"));
        }
        if self.options_per_episode == 0 {
            return Err(Error::invalid(
                "options_per_episode",
                0,
                "must be at least 1",
            ));
        }
        if u32::try_from(
            self.options_per_episode
                .saturating_mul(TreasureOption::ALL.len()),
        )
        .is_err()
        {
            return Err(Error::invalid(
                "options_per_episode",
                self.options_per_episode,
                "too many steps for one episode",
            ));
        }
        Ok(())
    }
}

/// [`collect_with`] under the JAIR protocol ([`CollectParams::jair`]): `collect(40, 1000, seed)`
/// is the paper's data set.
///
/// # Errors
/// As [`collect_with`].
pub fn collect(episodes: usize, options_per_episode: usize, seed: u64) -> Result<Dataset> {
    collect_with(&CollectParams::jair(episodes, options_per_episode, seed))
}

/// Collects a data set: in each episode, from the game's start, an option drawn uniformly among
/// those that can run is executed, until `options_per_episode` have run or the goal is reached.
/// Rows are numbered within their episode from 0 (so row 0 holds the start state), unavailable
/// options (when recorded) before the executed one, so that each row's s is the s′ of the row
/// before.
///
/// Episodes run in parallel, each on its own generator, and are concatenated in order: the data
/// set is the same bit for bit whatever the number of threads.
///
/// # Errors
/// [`Error::InvalidParameter`] from [`CollectParams::check`]; [`Error::Dataset`] should the
/// game or the data set refuse a row (they cannot, short of a bug).
pub fn collect_with(params: &CollectParams) -> Result<Dataset> {
    params.check()?;
    let env = Treasure::new()?;
    let _span = tracing::info_span!("treasure_collect", episodes = params.episodes).entered();
    let episodes: Vec<pamdp_core::Result<Vec<Transition>>> = (0..params.episodes as u64)
        .into_par_iter()
        .map(|ep| episode(&mut env.clone(), ep, params))
        .collect();
    let rows = params.episodes * params.options_per_episode;
    let mut b = DatasetBuilder::new(env.state_space().clone(), env.skills().to_vec(), rows);
    for ep in episodes {
        for t in ep.map_err(Error::Dataset)? {
            b.push(&t).map_err(Error::Dataset)?;
        }
    }
    Ok(b.finish())
}

fn episode(
    env: &mut Treasure,
    episode: u64,
    params: &CollectParams,
) -> pamdp_core::Result<Vec<Transition>> {
    let mut r = rng::task_rng(params.seed, episode);
    let mut state: State = env.reset(&mut r);
    let mut out = Vec::new();
    let mut row = 0u32;
    let mut push =
        |out: &mut Vec<Transition>, option: TreasureOption, before, step: &pamdp_core::Step| {
            out.push(Transition::of_step(
                episode,
                row,
                option.id(),
                Vec::new(),
                before,
                step,
            ));
            row += 1;
        };
    for _ in 0..params.options_per_episode {
        if env.is_terminal(&state) {
            break;
        }
        let available = env.available();
        if params.record_unavailable {
            for option in TreasureOption::ALL {
                if !available.contains(&option) {
                    let step = env.execute(option.id(), &[], &mut r)?;
                    push(&mut out, option, state.clone(), &step);
                }
            }
        }
        // Some option can always run in this level; should none, the episode is over.
        if available.is_empty() {
            break;
        }
        let option = available[r.random_range(0..available.len())];
        let step = env.execute(option.id(), &[], &mut r)?;
        let before = std::mem::replace(&mut state, step.next.clone());
        push(&mut out, option, before, &step);
    }
    Ok(out)
}
