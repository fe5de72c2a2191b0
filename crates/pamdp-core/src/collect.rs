//! Collecting execution data from an [`Environment`] with a random agent, as the paper does
//! (§IV-A1: "an agent uniformly at random selects θ … until 10,000 parameterized skill executions
//! have been collected").

use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{Dataset, DatasetBuilder, Environment, Error, Result, SkillId, Transition, rng};

/// How much to collect and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CollectParams {
    /// Stop once this many transitions are collected (the last episode is cut to fit).
    pub transitions: usize,
    /// An episode ends after this many steps if it has not reached a terminal state.
    pub max_steps_per_episode: u32,
    /// Base seed; episode `i` runs on [`rng::task_rng`]`(seed, i)`.
    pub seed: u64,
    /// Episodes simulated per parallel batch. Does not change the result, only the granularity of
    /// progress reports and of the parallel work. A batch never runs more episodes than may still
    /// be needed (the transitions still missing over `max_steps_per_episode`), so the last
    /// batches are smaller and little is simulated only to be cut.
    pub batch: usize,
}

impl Default for CollectParams {
    fn default() -> Self {
        Self {
            transitions: 10_000,
            max_steps_per_episode: 20,
            seed: 0,
            batch: 64,
        }
    }
}

impl CollectParams {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for zero transitions, steps or batch.
    pub fn check(&self) -> Result<()> {
        if self.transitions == 0 {
            return Err(Error::invalid_parameter(
                "transitions",
                0,
                "must be at least 1",
            ));
        }
        if self.max_steps_per_episode == 0 {
            return Err(Error::invalid_parameter(
                "max_steps_per_episode",
                0,
                "must be at least 1",
            ));
        }
        if self.batch == 0 {
            return Err(Error::invalid_parameter("batch", 0, "must be at least 1"));
        }
        Ok(())
    }
}

/// Progress of a long job: `done` of `total` units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Units finished.
    pub done: usize,
    /// Units in all.
    pub total: usize,
}

/// Runs one episode: reset, then skills drawn uniformly with θ uniform on Θ_o, until a terminal
/// state or the step cap.
///
/// # Errors
/// Whatever the environment's `execute` returns.
pub fn run_episode<E: Environment>(
    env: &mut E,
    episode: u64,
    max_steps: u32,
    seed: u64,
) -> Result<Vec<Transition>> {
    let mut rng = rng::task_rng(seed, episode);
    let mut state = env.reset(&mut rng);
    let n_skills = env.skills().len();
    if n_skills == 0 {
        return Err(Error::Empty("the environment's skill list".into()));
    }
    let mut out = Vec::new();
    for step in 0..max_steps {
        if env.is_terminal(&state) {
            break;
        }
        let skill = SkillId(rng.random_range(0..n_skills) as u32);
        let theta = env.skills()[skill.index()].parameters.sample(&mut rng);
        let result = env.execute(skill, &theta, &mut rng)?;
        out.push(Transition::of_step(
            episode,
            step,
            skill,
            theta,
            std::mem::take(&mut state),
            &result,
        ));
        state = result.next;
    }
    Ok(out)
}

/// Collects a dataset: episodes run in parallel batches, each on a clone of `env` with its own
/// seed, and are concatenated in episode order. The result depends only on `env` and `params`,
/// never on the number of threads.
///
/// `progress` is called after each batch with transitions collected so far.
///
/// # Errors
/// [`Error::InvalidParameter`] for bad `params`; an environment that returns no transitions for
/// `params.batch` episodes in a row gives [`Error::Empty`]; errors from the environment are
/// passed on.
pub fn collect<E: Environment>(
    env: &E,
    params: &CollectParams,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Dataset> {
    params.check()?;
    let _span = tracing::info_span!("collect", transitions = params.transitions).entered();
    let mut builder = DatasetBuilder::new(
        env.state_space().clone(),
        env.skills().to_vec(),
        params.transitions,
    );
    let mut next_episode = 0u64;
    // Episodes in a row, up to the last one run, that returned no transition.
    let mut empty_run = 0usize;
    while builder.len() < params.transitions {
        // An episode gives at most `max_steps_per_episode` transitions: at least this many more
        // episodes are needed, and the ones after them would only be cut.
        let needed =
            (params.transitions - builder.len()).div_ceil(params.max_steps_per_episode as usize);
        let size = params.batch.min(needed) as u64;
        let batch: Vec<Result<Vec<Transition>>> = (next_episode..next_episode + size)
            .into_par_iter()
            .map(|ep| {
                run_episode(
                    &mut env.clone(),
                    ep,
                    params.max_steps_per_episode,
                    params.seed,
                )
            })
            .collect();
        next_episode += size;
        'batch: for episode in batch {
            let episode = episode?;
            empty_run = if episode.is_empty() { empty_run + 1 } else { 0 };
            for t in episode {
                if builder.len() == params.transitions {
                    break 'batch;
                }
                builder.push(&t)?;
            }
        }
        if empty_run >= params.batch {
            return Err(Error::Empty("a batch of episodes".into()));
        }
        progress(Progress {
            done: builder.len(),
            total: params.transitions,
        });
    }
    Ok(builder.finish())
}
