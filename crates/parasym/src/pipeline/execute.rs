//! Plans back to skills: each step's θ is drawn uniformly from its range, as the paper does
//! ("with their parameters uniformly at random selected from the provided ranges", §IV-B3), and
//! the skills run in an [`Environment`]. Open loop runs the fixed plan; closed loop re-reads the
//! state's symbols after each step and follows the planner's choice from there.

use pamdp_core::{Environment, Plan, State, SymbolId, Transition, rng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::pipeline::symbols::SymbolIndex;
use crate::pipeline::{Error, Learned, Pipeline, Predicate};

/// The symbols that describe a state: per factor, the symbol with a grounding sample nearest
/// to the state's values on the factor (see [`SymbolIndex`]).
pub fn state_symbols(learned: &Learned, state: &[f64]) -> Vec<SymbolId> {
    SymbolIndex::unindexed(&learned.factors, &learned.groundings).symbols(state)
}

/// How one run of a plan went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// Whether the goal held at the end.
    pub success: bool,
    /// The θ drawn for each step run.
    pub thetas: Vec<Vec<f64>>,
    /// The final state.
    pub final_state: State,
}

impl Run {
    fn ended(state: State, thetas: Vec<Vec<f64>>, goal: &(dyn Fn(&State) -> bool + Sync)) -> Self {
        Run {
            success: goal(&state),
            thetas,
            final_state: state,
        }
    }
}

/// Where runs start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Start {
    /// `Environment::reset` draws the start state.
    Reset,
    /// `Environment::reset_to` this state.
    State(State),
}

fn begin<E: Environment>(
    env: &mut E,
    start: &Start,
    r: &mut dyn rand::Rng,
) -> Result<State, Error> {
    Ok(match start {
        Start::Reset => env.reset(r),
        Start::State(s) => env.reset_to(s)?,
    })
}

/// Runs a fixed plan once.
///
/// # Errors
/// The environment's errors.
pub fn run_open_loop<E: Environment>(
    env: &mut E,
    start: &Start,
    plan: &Plan,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
) -> Result<Run, Error> {
    open_loop(env, start, plan, goal, seed, None)
}

/// [`run_open_loop`] that also returns the run's transitions (episode 0, steps numbered from
/// 0), for a caller that keeps the run as data: the same seed draws the same θ and gives the
/// same run.
///
/// # Errors
/// The environment's errors.
pub fn run_open_loop_recorded<E: Environment>(
    env: &mut E,
    start: &Start,
    plan: &Plan,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
) -> Result<(Run, Vec<Transition>), Error> {
    let mut steps = Vec::with_capacity(plan.steps.len());
    let run = open_loop(env, start, plan, goal, seed, Some(&mut steps))?;
    Ok((run, steps))
}

fn open_loop<E: Environment>(
    env: &mut E,
    start: &Start,
    plan: &Plan,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
    mut record: Option<&mut Vec<Transition>>,
) -> Result<Run, Error> {
    let mut r = rng::rng(seed);
    let mut state = begin(env, start, &mut r)?;
    let mut thetas = Vec::new();
    for step in &plan.steps {
        state = run_step(env, state, step, &mut thetas, record.as_deref_mut(), &mut r)?;
    }
    Ok(Run::ended(state, thetas, goal))
}

/// Runs one plan step from `state` with θ drawn uniformly from its range, noting the θ (and,
/// with `record`, the transition); the state after.
fn run_step<E: Environment>(
    env: &mut E,
    state: State,
    step: &pamdp_core::PlanStep,
    thetas: &mut Vec<Vec<f64>>,
    record: Option<&mut Vec<Transition>>,
    r: &mut dyn rand::Rng,
) -> Result<State, Error> {
    let theta = step.theta_range.sample(r);
    let result = env.execute(step.skill, &theta, r)?;
    if let Some(steps) = record {
        let at = steps.len() as u32;
        steps.push(Transition::of_step(
            0,
            at,
            step.skill,
            theta.clone(),
            state,
            &result,
        ));
    }
    thetas.push(theta);
    Ok(result.next)
}

/// The closed-loop policy of a learned model: after each step, the state's symbols are read
/// again and the planner chooses the next step from them, as `parasym plan` plans for
/// `goal_predicates` (over the learned symbols, or with goal operators where they cannot say
/// the goal: [`Pipeline::plan_goal`]), for at most `max_steps` steps.
#[derive(Clone, Copy, Debug)]
pub struct Policy<'a> {
    /// The pipeline whose planner chooses.
    pub pipeline: &'a Pipeline,
    /// The model it plans over.
    pub learned: &'a Learned,
    /// The goal it plans for.
    pub goal_predicates: &'a [Predicate],
    /// The run stops after this many steps.
    pub max_steps: usize,
}

impl<'a> Policy<'a> {
    /// The policy that follows `plan`'s goal, allowed twice the plan's steps and three more
    /// (room to repeat the steps whose effect did not come), as the reproduction and
    /// exploration measure it.
    pub fn for_plan(
        pipeline: &'a Pipeline,
        learned: &'a Learned,
        goal_predicates: &'a [Predicate],
        plan: &Plan,
    ) -> Self {
        Self {
            pipeline,
            learned,
            goal_predicates,
            max_steps: 2 * plan.steps.len() + 3,
        }
    }
}

/// Runs the policy once, until `goal` holds, no plan is found, or `policy.max_steps`.
///
/// # Errors
/// The environment's errors.
pub fn run_closed_loop<E: Environment>(
    env: &mut E,
    start: &Start,
    policy: &Policy<'_>,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
) -> Result<Run, Error> {
    closed_loop(env, start, policy, goal, seed, None)
}

/// [`run_closed_loop`] that also returns the run's transitions (episode 0, steps numbered from
/// 0), for a caller that keeps the run as data: the same seed gives the same run.
///
/// # Errors
/// The environment's errors.
pub fn run_closed_loop_recorded<E: Environment>(
    env: &mut E,
    start: &Start,
    policy: &Policy<'_>,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
) -> Result<(Run, Vec<Transition>), Error> {
    let mut steps = Vec::new();
    let run = closed_loop(env, start, policy, goal, seed, Some(&mut steps))?;
    Ok((run, steps))
}

fn closed_loop<E: Environment>(
    env: &mut E,
    start: &Start,
    policy: &Policy<'_>,
    goal: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
    mut record: Option<&mut Vec<Transition>>,
) -> Result<Run, Error> {
    let mut r = rng::rng(seed);
    let mut state = begin(env, start, &mut r)?;
    let mut thetas = Vec::new();
    let index = policy.learned.symbol_index();
    for _ in 0..policy.max_steps {
        if goal(&state) {
            break;
        }
        let symbols = index.symbols(&state);
        let Ok(planned) =
            policy
                .pipeline
                .plan_goal(policy.learned, policy.goal_predicates, Some(&symbols))
        else {
            break;
        };
        let plan = planned.plan;
        let Some(step) = plan.steps.first() else {
            break;
        };
        state = run_step(env, state, step, &mut thetas, record.as_deref_mut(), &mut r)?;
    }
    Ok(Run::ended(state, thetas, goal))
}

/// The share of `runs` successful runs, each on its own clone of `env` and its own seed (run `i`
/// uses `task_seed(seed, i)`), in parallel; the result does not depend on the thread count.
///
/// # Errors
/// The first run's error.
pub fn success_rate<E: Environment>(
    env: &E,
    runs: usize,
    seed: u64,
    run: &(dyn Fn(&mut E, u64) -> Result<Run, Error> + Sync),
) -> Result<(f64, Vec<Run>), Error> {
    let results: Vec<Run> = (0..runs)
        .into_par_iter()
        .map(|i| run(&mut env.clone(), rng::task_seed(seed, i as u64)))
        .collect::<Result<_, _>>()?;
    let ok = results.iter().filter(|r| r.success).count();
    Ok((
        if runs == 0 {
            0.0
        } else {
            ok as f64 / runs as f64
        },
        results,
    ))
}
