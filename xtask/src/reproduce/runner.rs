//! What the experiments share: a learned model with its plans ([`Learnt`]), made by one
//! [`plan`] call per goal. The reports measure these plans; the goldens keep them.

use std::time::Instant;

use pamdp_core::{Dataset, Plan, Problem, State};
use parasym::pipeline::execute::state_symbols;
use parasym::pipeline::{Learned, Pipeline, Predicate};
use parasym::report::PlanReport;

/// A plan an experiment made for one goal, or why there is none.
#[derive(Debug)]
pub struct Planned {
    /// The start state whose symbols it planned from; `None`: the data's start symbols.
    pub start: Option<State>,
    /// The problem and plan, or the planner's error.
    pub result: Result<(Problem, Plan), String>,
    /// Seconds the planner took.
    pub seconds: f64,
}

impl Planned {
    /// The plan, if there is one.
    pub fn plan(&self) -> Option<&Plan> {
        self.result.as_ref().ok().map(|(_, p)| p)
    }

    /// The plan with its predictions, as `parasym plan --json` prints it.
    pub fn report(&self, learned: &Learned) -> Option<PlanReport> {
        let (problem, plan) = self.result.as_ref().ok()?;
        Some(PlanReport::new(learned, problem, plan, self.start.as_ref()))
    }
}

/// An experiment's data, pipeline, model and plans, one per goal.
#[derive(Debug)]
pub struct Learnt {
    /// The data it learned from.
    pub data: Dataset,
    /// The pipeline it learned and plans with.
    pub pipeline: Pipeline,
    /// The model.
    pub learned: Learned,
    /// Seconds learning took.
    pub learn_seconds: f64,
    /// Its plans, one per goal.
    pub plans: Vec<Planned>,
}

/// Learns from `data` with `pipeline`, timed.
///
/// # Errors
/// The pipeline's.
pub fn learn(
    pipeline: &Pipeline,
    data: &Dataset,
) -> Result<(Learned, f64), parasym::pipeline::Error> {
    let t = Instant::now();
    let learned = pipeline.learn(data)?;
    Ok((learned, t.elapsed().as_secs_f64()))
}

/// Plans for `goal` from the symbols of `start`, or from the data's start symbols.
pub fn plan(
    pipeline: &Pipeline,
    learned: &Learned,
    goal: &[Predicate],
    start: Option<State>,
) -> Planned {
    let symbols = start.as_ref().map(|s| state_symbols(learned, s));
    let t = Instant::now();
    let result = pipeline
        .plan(learned, goal, symbols.as_deref())
        .map_err(|e| e.to_string());
    Planned {
        start,
        result,
        seconds: t.elapsed().as_secs_f64(),
    }
}
