//! The loop: learn, plan, measure, collect where the model is unsure, save, report.

use std::time::Instant;

use pamdp_core::{Dataset, DatasetBuilder, Environment, State, rng::task_seed};
use parasym::pipeline::{GoalPlan, Learned, Pipeline, Predicate};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::episodes::{self, Episode, Probe, Tries};
use crate::store::{self, RoundState};
use crate::{Explore, ExploreError};

/// What one round did, passed to the callback after the round's data is saved.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RoundReport {
    /// The round, from 0.
    pub round: usize,
    /// Transitions in the dataset at the end of the round (measuring runs included).
    pub transitions: usize,
    /// Of this round's transitions, those of the runs that measured the plan.
    pub measured_transitions: usize,
    /// Of this round's transitions, those collected where the model is unsure (the probes).
    pub probe_transitions: usize,
    /// Of this round's transitions, those of ordinary random episodes.
    pub random_transitions: usize,
    /// Symbols of the model learned at the start of the round (0 without one).
    pub symbols: usize,
    /// Its operators (0 without one).
    pub operators: usize,
    /// The plan's steps, if a plan was found.
    pub plan_steps: Option<usize>,
    /// The planner's probability that the plan reaches the goal, if a plan was found.
    pub predicted_success: Option<f64>,
    /// The share of the measuring runs that reached the goal, if a plan was found.
    pub measured_success: Option<f64>,
    /// The measuring runs made: `measure_runs`, or fewer when so many had failed that the
    /// share could no longer reach the target ([`crate::ExploreParams::measure_runs`]).
    #[serde(default)]
    pub measure_runs: usize,
    /// Seconds spent learning.
    pub learn_seconds: f64,
    /// Seconds spent planning.
    pub plan_seconds: f64,
    /// Why the round had no model or no plan, when it had none.
    pub note: Option<String>,
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The goal's measured success reached the target.
    TargetReached,
    /// The budget was spent and its last collection measured.
    BudgetSpent,
    /// The callback asked to stop; the dataset file resumes the run.
    Interrupted,
}

impl StopReason {
    /// The reason's name as its JSON says it: `target_reached`, `budget_spent` or
    /// `interrupted`.
    pub fn name(self) -> &'static str {
        match self {
            Self::TargetReached => "target_reached",
            Self::BudgetSpent => "budget_spent",
            Self::Interrupted => "interrupted",
        }
    }
}

/// What the callback answers after each round.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on with the next round.
    Continue,
    /// Stop now; with a dataset file, a later run resumes from here.
    Stop,
}

/// The outcome of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Exploration {
    /// Every round's report, those of a resumed run's earlier sessions first.
    pub rounds: Vec<RoundReport>,
    /// Why the run ended.
    pub stop: StopReason,
    /// All the data collected (the dataset file's content, when there is one).
    pub dataset: Dataset,
}

/// The goal of a run: the predicates the planner plans for, and the test of a state that
/// measures success (the same goal, read on the environment's true states).
#[derive(Clone, Copy)]
pub struct Goal<'a> {
    /// The goal as predicates over named state variables ([`Predicate::parse`]).
    pub predicates: &'a [Predicate],
    /// Whether a state reached the goal.
    pub reached: &'a (dyn Fn(&State) -> bool + Sync),
}

impl std::fmt::Debug for Goal<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Goal")
            .field("predicates", &self.predicates)
            .finish_non_exhaustive()
    }
}

impl Explore {
    /// Runs the loop on `env` until the goal's measured success reaches the target, the
    /// budget is spent, or `callback` answers [`Control::Stop`].
    ///
    /// Round `r`:
    /// 1. learns a model from all the data so far with `pipeline` (round 0 of a run without
    ///    data has none);
    /// 2. plans for the goal from the data's start symbols ([`Pipeline::plan_goal`]);
    /// 3. runs the plan open loop `measure_runs` times, θ drawn uniformly from each step's
    ///    range (paper §IV-B3), and measures the share that reach the goal; the runs are data;
    /// 4. stops when that share is at least the target, or when the dataset holds the budget;
    ///    otherwise collects the round's quota ([`Explore::round_quota`], capped to the budget
    ///    left): a `random_share` of random episodes, the rest probes where the model is
    ///    unsure, from the states the plan's prefixes reach (θ inside and around the next
    ///    step's box, or the skill least tried in that symbol combination) and from the
    ///    frontier (the states plans to the rarest symbols reach; see
    ///    [`ExploreParams::frontier_share`](crate::ExploreParams::frontier_share));
    /// 5. saves the dataset and round state (with a dataset file) and calls `callback`.
    ///
    /// Round `r` draws only from seeds under `task_seed(seed, r)`, and learning depends only
    /// on the data, so a run interrupted after any round and resumed from its file ends with
    /// the same dataset as one never interrupted. A run that resumes a finished file returns
    /// its reports without running a round.
    ///
    /// # Errors
    /// [`ExploreError::Dataset`], [`ExploreError::DatasetMismatch`] or
    /// [`ExploreError::RoundState`] for a file that cannot be resumed (or written);
    /// [`ExploreError::Environment`] when the environment fails. A round whose learning or
    /// planning fails is no error: it says why in [`RoundReport::note`] and collects at random.
    pub fn run<E: Environment>(
        &self,
        env: &E,
        pipeline: &Pipeline,
        goal: Goal<'_>,
        mut callback: impl FnMut(&RoundReport) -> Control,
    ) -> Result<Exploration, ExploreError> {
        let p = &self.0;
        let schedule = p.schedule();
        let loaded = match &p.dataset {
            Some(path) => store::load(path, env, &schedule)?,
            None => None,
        };
        let (mut data, mut state) = loaded.unwrap_or_else(|| {
            (
                Dataset::new(env.state_space().clone(), env.skills().to_vec()),
                RoundState::new(schedule, 0),
            )
        });
        if let Some(stop) = state.stopped {
            return Ok(Exploration {
                rounds: state.rounds,
                stop,
                dataset: data,
            });
        }
        loop {
            let round = state.next_round;
            let seed = task_seed(p.seed, round as u64);
            let _span =
                tracing::info_span!("explore_round", round, transitions = data.len()).entered();
            let mut report = RoundReport {
                round,
                ..RoundReport::default()
            };
            let (learned, planned) = learn_and_plan(pipeline, &data, goal, &mut report);
            let mut fresh: Vec<Episode> = Vec::new();
            // A plan is only ever found with a model.
            if let (Some(learned), Some(gp)) = (&learned, &planned) {
                let runs = self.measure(env, pipeline, learned, gp, goal, task_seed(seed, 0))?;
                let ok = runs.iter().filter(|e| e.success).count();
                report.measure_runs = runs.len();
                report.measured_success = Some(ok as f64 / runs.len().max(1) as f64);
                report.measured_transitions = runs.iter().map(|e| e.transitions.len()).sum();
                fresh.extend(runs);
            }
            let have = data.len() + report.measured_transitions;
            let stop = if report.measured_success.is_some_and(|m| m >= p.target) {
                Some(StopReason::TargetReached)
            } else if have >= p.budget {
                Some(StopReason::BudgetSpent)
            } else {
                None
            };
            if stop.is_none() {
                let quota = self.round_quota(round).min(p.budget - have);
                let plan = planned
                    .as_ref()
                    .map(|g| &g.plan)
                    .filter(|pl| !pl.steps.is_empty());
                let probes = match &learned {
                    Some(learned) => {
                        let n = (quota as f64 * (1.0 - p.random_share)).round() as usize;
                        let got = self.probes(env, pipeline, plan, learned, &data, n, seed)?;
                        report.probe_transitions = got.iter().map(|e| e.transitions.len()).sum();
                        fresh.extend(got);
                        report.probe_transitions
                    }
                    None => 0,
                };
                let got = episodes::gather(
                    env,
                    quota - probes,
                    p.batch,
                    p.max_steps_per_episode as usize,
                    &|e, i| {
                        episodes::random_episode(e, i, p.max_steps_per_episode, task_seed(seed, 2))
                    },
                )
                .map_err(ExploreError::Environment)?;
                report.random_transitions = got.iter().map(|e| e.transitions.len()).sum();
                fresh.extend(got);
            }
            data = append(data, fresh)?;
            report.transitions = data.len();
            state.next_round = round + 1;
            state.transitions = data.len();
            state.stopped = stop;
            state.rounds.push(report.clone());
            if let Some(path) = &p.dataset {
                store::save(path, &data, &state)?;
            }
            tracing::info!(
                round,
                transitions = report.transitions,
                symbols = report.symbols,
                predicted = report.predicted_success,
                measured = report.measured_success,
                "explore round"
            );
            let asked = callback(&report);
            let stop = match (stop, asked) {
                (Some(s), _) => Some(s),
                (None, Control::Stop) => Some(StopReason::Interrupted),
                (None, Control::Continue) => None,
            };
            if let Some(stop) = stop {
                return Ok(Exploration {
                    rounds: state.rounds,
                    stop,
                    dataset: data,
                });
            }
        }
    }

    /// The runs that measure the goal's plan (paper §IV-B3: open loop, θ uniform in each step's
    /// range; closed loop with [`crate::ExploreParams::closed_loop`]), run `i` seeded by
    /// `task_seed(seed, i)`: `measure_runs` of them, in parallel batches, but no more once more have failed than the target allows. The share measured
    /// over all `measure_runs` could then no longer reach the target, so the stopping rule
    /// decides as it would have, and the runs that would only confirm a miss are not spent.
    /// The cut is at the first run, in index order, that exceeds the failures allowed, so the
    /// runs kept do not depend on the thread count.
    fn measure<E: Environment>(
        &self,
        env: &E,
        pipeline: &Pipeline,
        learned: &Learned,
        planned: &GoalPlan,
        goal: Goal<'_>,
        seed: u64,
    ) -> Result<Vec<Episode>, ExploreError> {
        let p = &self.0;
        let how = if p.closed_loop {
            episodes::Measure::ClosedLoop(parasym::pipeline::execute::Policy::for_plan(
                pipeline,
                learned,
                goal.predicates,
                &planned.plan,
            ))
        } else {
            episodes::Measure::OpenLoop(&planned.plan)
        };
        let allowed = ((1.0 - p.target) * p.measure_runs as f64 + 1e-9).floor() as usize;
        let mut runs: Vec<Episode> = Vec::new();
        let mut failed = 0usize;
        while runs.len() < p.measure_runs {
            let from = runs.len();
            let to = (from + p.batch).min(p.measure_runs);
            let got: Vec<Episode> = (from..to)
                .into_par_iter()
                .map(|i| {
                    episodes::measure_run(
                        &mut env.clone(),
                        &how,
                        goal.reached,
                        task_seed(seed, i as u64),
                    )
                })
                .collect::<Result<_, ExploreError>>()?;
            for e in got {
                failed += usize::from(!e.success);
                runs.push(e);
                if failed > allowed {
                    return Ok(runs);
                }
            }
        }
        Ok(runs)
    }

    /// `quota` transitions of probe episodes for the goal's `plan` and the frontier (see
    /// [`Explore::run`], step 4); none when there is neither.
    #[allow(clippy::too_many_arguments)]
    fn probes<E: Environment>(
        &self,
        env: &E,
        pipeline: &Pipeline,
        plan: Option<&pamdp_core::Plan>,
        learned: &Learned,
        data: &Dataset,
        quota: usize,
        seed: u64,
    ) -> Result<Vec<Episode>, ExploreError> {
        let p = &self.0;
        if quota == 0 {
            return Ok(Vec::new());
        }
        let frontier = if plan.is_none() || p.frontier_share > 0.0 {
            frontier(pipeline, learned, p.frontier)
        } else {
            Vec::new()
        };
        if plan.is_none() && frontier.is_empty() {
            return Ok(Vec::new());
        }
        let index = learned.symbol_index();
        let before = data.before();
        let keys: Vec<_> = (0..data.len())
            .into_par_iter()
            .map(|i| {
                let row = before.row(i).to_vec();
                (index.symbols(&row), data.skill_ids()[i])
            })
            .collect();
        let mut tries = Tries::new();
        for k in keys {
            *tries.entry(k).or_insert(0) += 1;
        }
        let symbols = |s: &[f64]| index.symbols(s);
        let probe = Probe {
            plan,
            frontier: &frontier,
            frontier_share: p.frontier_share,
            box_share: p.box_share,
            widen: p.widen,
            tail: p.probe_tail,
            tries: &tries,
            symbols: &symbols,
        };
        let longest = plan
            .into_iter()
            .chain(&frontier)
            .map(|pl| pl.steps.len())
            .max()
            .unwrap_or(0);
        let max_steps = longest + 1 + p.probe_tail as usize;
        episodes::gather(env, quota, p.batch, max_steps, &|e, i| {
            episodes::probe_episode(e, &probe, task_seed(task_seed(seed, 1), i))
        })
        .map_err(ExploreError::Environment)
    }
}

/// Plans from the data's start symbols to each of the `n` rarest symbols (fewest grounding
/// samples, ties in model order) the model can plan to, that do not hold at the start.
fn frontier(pipeline: &Pipeline, learned: &Learned, n: usize) -> Vec<pamdp_core::Plan> {
    let mut order: Vec<usize> = (0..learned.model.symbols.len())
        .filter(|&s| {
            !learned
                .start_symbols
                .contains(&pamdp_core::SymbolId(s as u32))
        })
        .collect();
    let count = |s: usize| learned.groundings.get(s).map_or(0, |g| g.samples.nrows());
    order.sort_by_key(|&s| (count(s), s));
    let mut plans = Vec::new();
    for s in order {
        if plans.len() == n {
            break;
        }
        let problem = pamdp_core::Problem {
            name: format!("{}-frontier", pipeline.name),
            start: learned.start_symbols.clone(),
            goal: vec![pamdp_core::Literal::pos(pamdp_core::SymbolId(s as u32))],
        };
        if let Ok(plan) = pipeline.planner.plan(&learned.model, &problem)
            && !plan.steps.is_empty()
        {
            plans.push(plan);
        }
    }
    plans
}

/// Learns from `data` and plans for the goal, noting in `report` the model's size, the plan,
/// the time taken, and why there is no model or plan when there is none.
fn learn_and_plan(
    pipeline: &Pipeline,
    data: &Dataset,
    goal: Goal<'_>,
    report: &mut RoundReport,
) -> (Option<Learned>, Option<GoalPlan>) {
    if data.is_empty() {
        report.note = Some("no data yet".into());
        return (None, None);
    }
    let t = Instant::now();
    let learned = pipeline.learn(data);
    report.learn_seconds = t.elapsed().as_secs_f64();
    let learned = match learned {
        Ok(l) => l,
        Err(e) => {
            report.note = Some(format!("learning: {}", e.chain()));
            return (None, None);
        }
    };
    report.symbols = learned.model.symbols.len();
    report.operators = learned.model.operators.len();
    let t = Instant::now();
    let planned = pipeline.plan_goal(&learned, goal.predicates, None);
    report.plan_seconds = t.elapsed().as_secs_f64();
    match planned {
        Ok(gp) => {
            report.plan_steps = Some(gp.plan.steps.len());
            report.predicted_success = Some(gp.plan.success_probability.get());
            (Some(learned), Some(gp))
        }
        Err(e) => {
            report.note = Some(format!("planning: {}", e.chain()));
            (Some(learned), None)
        }
    }
}

/// `data` with the episodes appended in order, each numbered after the data's last episode.
fn append(data: Dataset, fresh: Vec<Episode>) -> Result<Dataset, ExploreError> {
    if fresh.is_empty() {
        return Ok(data);
    }
    let first = data.episodes().iter().max().map_or(0, |&e| e + 1);
    let n: usize = fresh.iter().map(|e| e.transitions.len()).sum();
    let mut b = DatasetBuilder::new(data.state_space().clone(), data.skills().to_vec(), n);
    for (episode, e) in (first..).zip(fresh) {
        for mut t in e.transitions {
            t.episode = episode;
            b.push(&t).map_err(ExploreError::Environment)?;
        }
    }
    let mut data = data;
    data.append(&b.finish())
        .map_err(ExploreError::Environment)?;
    Ok(data)
}
