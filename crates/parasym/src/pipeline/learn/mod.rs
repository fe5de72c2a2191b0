//! The learning stages, in the paper's order (`Pipeline::learn`), one file each:
//!
//! | stage | file | paper |
//! |---|---|---|
//! | 0. clustering scale | [`partition`] (`Setup`) | — |
//! | 1. partition | [`partition`] | §II-B, Definitions 5–6 |
//! | 2. preconditions | [`preconditions`] | §IV-A step 2 |
//! | 2b. intersection cuts | [`cuts`] | §III, Definitions 3–4 |
//! | 3. effects and symbols | [`effects`] | §IV-A2 |
//! | 4. θ search | [`operator_stage`] | §III, Theorem 2 |
//! | 5. operators | [`operator_stage`] | §IV-A3 |
//!
//! Each stage takes the typed result of the one before and is timed by the stage clock
//! ([`Clock`]); [`model`] holds what `learn` gives and assembles it.

mod cuts;
mod effects;
mod model;
mod operator_stage;
mod partition;
mod preconditions;

pub use model::{LearnWarning, Learned, LearnedPartition, PlanBound, StartSituation, StepBound};

use pamdp_core::Dataset;

use crate::pipeline::{Error, Pipeline, Stage, StageTimes};

/// The stage clock: runs a stage, and when it succeeds records its wall-clock seconds and
/// reports it to the pipeline's progress callback.
struct Clock<'p> {
    pipe: &'p Pipeline,
    times: StageTimes,
}

impl<'p> Clock<'p> {
    fn new(pipe: &'p Pipeline) -> Self {
        Self {
            pipe,
            times: StageTimes::default(),
        }
    }

    fn run<T>(&mut self, stage: Stage, f: impl FnOnce() -> Result<T, Error>) -> Result<T, Error> {
        let start = std::time::Instant::now();
        let out = f()?;
        self.times.0.push((stage, start.elapsed().as_secs_f64()));
        self.pipe
            .report(stage.name(), self.times.0.len(), Stage::ALL.len());
        Ok(out)
    }
}

/// Learns a model from `data` with `pipe`'s stages.
pub(crate) fn learn(pipe: &Pipeline, data: &Dataset) -> Result<Learned, Error> {
    let setup = partition::Setup::new(pipe, data)?;
    let mut clock = Clock::new(pipe);
    let parts = clock.run(Stage::Partition, || partition::partition(&setup))?;
    let fitted = clock.run(Stage::Preconditions, || preconditions::fit(pipe, parts))?;
    let cut = clock.run(Stage::ThetaCuts, || {
        cuts::intersection_cuts(pipe, &setup, fitted)
    })?;
    let effects = clock.run(Stage::Effects, || effects::symbols(pipe, &setup, &cut))?;
    let searched = clock.run(Stage::ThetaSearch, || {
        operator_stage::theta_search(pipe, &cut)
    })?;
    let operators = clock.run(Stage::Operators, || {
        operator_stage::operators(pipe, &setup, &cut, &effects, &searched)
    })?;
    let regions = run_regions(pipe, setup.original)?;
    let learned = model::assemble(pipe, setup, &cut, effects, searched, operators, clock.times);
    match (&pipe.subgoal_operators, regions) {
        (Some(params), Some(regions)) => {
            crate::pipeline::subgoal::add_subgoal_operators(learned, &regions, params)
        }
        _ => Ok(learned),
    }
}

/// Each skill's run region in the data's own units ([`::partition::RunRegion`]), when the
/// initiation cells and the subgoal operators are on.
fn run_regions(
    pipe: &Pipeline,
    data: &Dataset,
) -> Result<Option<Vec<::partition::RunRegion>>, Error> {
    let (Some(cells), Some(_)) = (&pipe.initiation_cells, &pipe.subgoal_operators) else {
        return Ok(None);
    };
    (0..data.skills().len())
        .map(|k| {
            let sd = data.skill_data(pamdp_core::SkillId(k as u32))?;
            Ok(::partition::RunRegion::of_skill(&sd, cells))
        })
        .collect::<Result<Vec<_>, Error>>()
        .map(Some)
}
