//! The [`Planner`] stage of the pipeline: a learned [`SymbolicModel`] and [`Problem`] become a
//! grounded [`Task`] directly (symbols are atoms, each operator one action whose outcomes form
//! one probabilistic effect), solved for the highest goal probability (the skill-optimal plan
//! of the paper, Definition 1: skills with θ ranges).

use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
use pamdp_core::{Literal, Plan, PlanStep, Planner, Probability, Problem, SymbolId, SymbolicModel};

use crate::{Algorithm, Error, Objective, Params, Result, solve};

fn atom(model: &SymbolicModel, s: SymbolId) -> Result<u32> {
    if s.index() < model.symbols.len() {
        Ok(s.0)
    } else {
        Err(Error::Model {
            model: model.name.clone(),
            message: format!("symbol {} does not exist", s.0),
        })
    }
}

fn lit(model: &SymbolicModel, l: &Literal) -> Result<Lit> {
    Ok(Lit {
        atom: atom(model, l.symbol)?,
        positive: l.positive,
    })
}

/// The task of `problem` over `model`: atom i is symbol i, action i is operator i.
///
/// # Errors
/// [`Error::Model`] when an operator or the problem names a symbol that does not exist.
pub fn model_task(model: &SymbolicModel, problem: &Problem) -> Result<Task> {
    let mut actions = Vec::with_capacity(model.operators.len());
    for op in &model.operators {
        let mut branches = Vec::with_capacity(op.outcomes.len());
        for o in &op.outcomes {
            let mut parts = Vec::with_capacity(o.add.len() + o.delete.len() + 1);
            for &s in &o.add {
                parts.push(Effect::Add(atom(model, s)?));
            }
            for &s in &o.delete {
                parts.push(Effect::Del(atom(model, s)?));
            }
            if o.reward != 0.0 {
                parts.push(Effect::Reward(o.reward));
            }
            branches.push((o.probability.get(), Effect::And(parts)));
        }
        actions.push(Action {
            name: format!("({})", op.name),
            precondition: op
                .precondition
                .iter()
                .map(|l| lit(model, l))
                .collect::<Result<_>>()?,
            effect: Effect::Probabilistic(branches),
        });
    }
    Ok(Task {
        name: problem.name.clone(),
        domain: model.name.clone(),
        atoms: model
            .symbols
            .iter()
            .map(|s| format!("({})", s.name))
            .collect(),
        actions,
        init: problem
            .start
            .iter()
            .map(|&s| atom(model, s))
            .collect::<Result<_>>()?,
        goal: Condition::And(
            problem
                .goal
                .iter()
                .map(|l| lit(model, l).map(Condition::Lit))
                .collect::<Result<_>>()?,
        ),
        goal_reward: None,
        metric: None,
    })
}

/// The pipeline's planner: exact value iteration for the goal probability, ties broken by
/// fewest expected steps. The plan is the policy's most likely path
/// ([`crate::Solution::most_likely_plan`]), unless the most probable path over every action
/// ([`crate::Solution::most_probable_path`]) succeeds more often run as printed
/// ([`SymbolicModel::open_loop_success`], by more than 10⁻⁹); `success_probability` is the
/// policy's (closed loop, choosing each step again from the symbols reached).
#[derive(Clone, Debug)]
pub struct SymbolicPlanner {
    /// Settings; `objective` and `algorithm` are overridden (maxprob, value iteration).
    pub params: Params,
    /// The longest plan returned (default 1000).
    pub max_steps: usize,
}

impl Default for SymbolicPlanner {
    fn default() -> Self {
        Self {
            params: Params::default(),
            max_steps: 1000,
        }
    }
}

impl SymbolicPlanner {
    /// Plans, with this crate's error type.
    ///
    /// # Errors
    /// [`Error::Model`] for a malformed model, [`Error::Unreachable`] when no plan reaches the
    /// goal, and the errors of [`solve()`].
    pub fn plan_task(&self, model: &SymbolicModel, problem: &Problem) -> Result<Plan> {
        let task = model_task(model, problem)?;
        let params = Params {
            objective: Objective::MaxProb,
            algorithm: Algorithm::ValueIteration,
            ..self.params.clone()
        };
        let mut sol = solve(&task, &params)?;
        let p = sol.value_s0();
        if p <= 0.0 {
            return Err(Error::Unreachable { task: task.name });
        }
        let as_plan = |actions: Vec<u32>| -> Plan {
            Plan {
                steps: actions
                    .into_iter()
                    .map(|a| {
                        let op = &model.operators[a as usize];
                        PlanStep {
                            skill: op.skill,
                            theta_range: op.theta_range.clone(),
                            operator: op.name.clone(),
                        }
                    })
                    .collect(),
                success_probability: Probability::clamped(p),
            }
        };
        let policy = as_plan(sol.most_likely_plan(self.max_steps));
        // The most probable path replaces the policy's only when it succeeds more often run
        // as printed, by the model's own open-loop reading.
        let printed = match sol.most_probable_path(self.max_steps).map(as_plan) {
            Some(other) if other.steps != policy.steps => {
                let open =
                    |plan: &Plan| model.open_loop_success(&problem.start, &problem.goal, plan);
                if open(&other) > open(&policy) + 1e-9 {
                    other
                } else {
                    policy
                }
            }
            _ => policy,
        };
        Ok(printed)
    }
}

impl Planner for SymbolicPlanner {
    fn plan(&self, model: &SymbolicModel, problem: &Problem) -> pamdp_core::Result<Plan> {
        Ok(self.plan_task(model, problem)?)
    }
}
