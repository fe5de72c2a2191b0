//! What a solve reports: the figures `parasym solve` prints (as text and with `--json`) and
//! the Python package's `solve` returns, gathered in one place so that both say the same.

use pamdp_core::task::Task;
use serde::Serialize;

use crate::{Evaluation, Simulation, Solution, Stats};

/// The most likely plan and the simulated runs stop after this many actions.
pub const HORIZON: usize = 1000;

/// The figures of one solved task.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The domain's name.
    pub domain: String,
    /// The problem's name.
    pub problem: String,
    /// Ground atoms.
    pub atoms: usize,
    /// Ground actions.
    pub actions: usize,
    /// The planner's value of the initial state ([`Solution::value_s0`]).
    pub value_s0: f64,
    /// The policy's exact probability of reaching the goal.
    pub goal_probability: f64,
    /// The policy's exact expected cost.
    pub expected_cost: f64,
    /// States given a value by the planner.
    pub states_seen: usize,
    /// States stored.
    pub states_stored: usize,
    /// Bytes of the state store per stored state.
    pub bytes_per_state: f64,
    /// Trials or sweeps.
    pub iterations: u64,
    /// States expanded by min-min searches.
    pub heuristic_expansions: u64,
    /// Seconds spent reading and grounding.
    pub ground_seconds: f64,
    /// Seconds spent solving.
    pub solve_seconds: f64,
    /// The actions of the most likely path to the goal, by name (at most [`HORIZON`]).
    pub plan: Vec<String>,
    /// Simulated runs of the policy, when asked for.
    pub simulation: Option<Simulation>,
}

impl Report {
    /// The report of `solution`, a solve of `task`, with the `stats` and `evaluation` taken of
    /// it ([`Solution::stats`], [`Solution::evaluate`]; taken by the caller, in that order,
    /// since evaluating may expand states), and `simulate` simulated runs (none for 0) seeded
    /// by `seed`, each at most [`HORIZON`] actions long.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        task: &Task,
        solution: &mut Solution<'_>,
        stats: &Stats,
        evaluation: &Evaluation,
        ground_seconds: f64,
        solve_seconds: f64,
        simulate: usize,
        seed: u64,
    ) -> Self {
        let plan = solution
            .most_likely_plan(HORIZON)
            .into_iter()
            .map(|a| task.actions[a as usize].name.clone())
            .collect();
        let simulation = (simulate > 0).then(|| solution.simulate(simulate, HORIZON, seed));
        Self {
            domain: task.domain.clone(),
            problem: task.name.clone(),
            atoms: task.atoms.len(),
            actions: task.actions.len(),
            value_s0: solution.value_s0(),
            goal_probability: evaluation.goal_probability,
            expected_cost: evaluation.expected_cost,
            states_seen: stats.states_seen,
            states_stored: stats.states_stored,
            bytes_per_state: stats.bytes_per_state,
            iterations: stats.iterations,
            heuristic_expansions: stats.heuristic_expansions,
            ground_seconds,
            solve_seconds,
            plan,
            simulation,
        }
    }
}
