//! The [`Planner`] stage of the pipeline: a learned [`SymbolicModel`] and [`Problem`] become a
//! grounded [`Task`] directly (symbols are atoms, each operator one action whose outcomes form
//! one probabilistic effect), solved for the highest goal probability (the skill-optimal plan
//! of the paper, Definition 1: skills with θ ranges).

use pamdp_core::task::{Action, Condition, Effect, Lit, Task};
use pamdp_core::{Literal, Plan, PlanStep, Planner, Probability, Problem, SymbolId, SymbolicModel};

use crate::{Algorithm, Error, PlanObjective, PlannerParams, Result, solve};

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
/// fewest expected steps; `success_probability` is the policy's (closed loop, choosing each
/// step again from the symbols reached).
///
/// The plan printed is one of four candidates: the policy's most likely path
/// ([`crate::Solution::most_likely_plan`]) and the most probable path over every action
/// ([`crate::Solution::most_probable_path`]), each found on the model and on its *cautious*
/// reading ([`cautious_model`]: every outcome's probability lowered to the Wilson lower bound
/// at `confidence` standard errors over the operator's [`Operator::tries`]). The candidate
/// that succeeds most often run as printed by the cautious reading
/// ([`SymbolicModel::open_loop_success`], by more than 10⁻⁹ over the earlier ones) is
/// printed. So confidence counts: among many operators estimated from a few tries, the best
/// looking is the luckiest (the winner's curse), and a step of 0.995 from 3 tries reads 0.74
/// beside 0.990 for one of 0.994 from 648. `confidence` 0 prints the policy's path unless the
/// most probable path succeeds more often by the model itself.
///
/// [`Operator::tries`]: pamdp_core::Operator::tries
#[derive(Clone, Debug)]
pub struct SymbolicPlanner {
    /// Settings; `objective` and `algorithm` are overridden (maxprob, value iteration).
    pub params: PlannerParams,
    /// The longest plan returned (default 1000).
    pub max_steps: usize,
    /// z of the Wilson lower bound the printed plan is chosen by (default 1; 0 switches the
    /// cautious reading off).
    pub confidence: f64,
}

impl Default for SymbolicPlanner {
    fn default() -> Self {
        Self {
            params: PlannerParams::default(),
            max_steps: 1000,
            confidence: 1.0,
        }
    }
}

/// The Wilson score lower bound of a probability `p` estimated from `n` tries, at `z`
/// standard errors: `(p + z²/2n − z·√(p(1 − p)/n + z²/4n²)) / (1 + z²/n)`. `p` itself for
/// `n` = 0 (nothing counted) or `z` = 0.
///
/// ```
/// // 3 tries at 0.995 and 648 at 0.994: the second is surer.
/// let (few, many) = (planner::wilson_lower(0.995, 3, 1.0), planner::wilson_lower(0.994, 648, 1.0));
/// assert!((few - 0.7426).abs() < 1e-3 && (many - 0.9901).abs() < 1e-3 && few < many);
/// ```
pub fn wilson_lower(p: f64, n: u32, z: f64) -> f64 {
    if n == 0 || z <= 0.0 {
        return p;
    }
    let (p, n) = (p.clamp(0.0, 1.0), f64::from(n));
    let z2 = z * z;
    let centre = p + z2 / (2.0 * n);
    let spread = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - spread) / (1.0 + z2 / n)).clamp(0.0, p)
}

/// The model with every outcome's probability lowered to its Wilson lower bound
/// ([`wilson_lower`]) over the operator's tries at `z`; the mass taken off is the chance that
/// nothing happens (PPDDL's reading of outcomes that sum to less than 1). Operators with no
/// tries counted keep their probabilities.
pub fn cautious_model(model: &SymbolicModel, z: f64) -> SymbolicModel {
    let mut cautious = model.clone();
    for op in &mut cautious.operators {
        for o in &mut op.outcomes {
            o.probability = Probability::clamped(wilson_lower(o.probability.get(), op.tries, z));
        }
    }
    cautious
}

impl SymbolicPlanner {
    /// Plans, with this crate's error type.
    ///
    /// # Errors
    /// [`Error::Model`] for a malformed model, [`Error::Unreachable`] when no plan reaches the
    /// goal, and the errors of [`solve()`].
    pub fn plan_task(&self, model: &SymbolicModel, problem: &Problem) -> Result<Plan> {
        let params = PlannerParams {
            objective: PlanObjective::MaxProb,
            algorithm: Algorithm::ValueIteration,
            ..self.params.clone()
        };
        let cautious = (self.confidence > 0.0).then(|| cautious_model(model, self.confidence));
        // The model's and the cautious model's solutions are independent: they are solved side
        // by side, and each gives its candidates in a fixed order whatever the thread count.
        let (main, careful) = rayon::join(
            || self.candidates(model, problem, &params),
            || {
                cautious
                    .as_ref()
                    .map(|c| self.candidates(c, problem, &params))
            },
        );
        let (p, mut candidates) = main?;
        if p <= 0.0 {
            return Err(Error::Unreachable {
                task: problem.name.clone(),
            });
        }
        // A cautious model that cannot reach the goal suggests no plan.
        if let Some((_, more)) = careful.transpose()? {
            candidates.extend(more);
        }
        let judge = cautious.as_ref().unwrap_or(model);
        let as_plan = |actions: &[u32]| -> Plan {
            Plan {
                steps: actions
                    .iter()
                    .map(|&a| {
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
        // The first candidate that succeeds more often run as printed than every earlier one
        // (the policy's path, always first, unless another beats it).
        let open = |plan: &Plan| judge.open_loop_success(&problem.start, &problem.goal, plan);
        let mut best = as_plan(&candidates[0]);
        let mut best_open = open(&best);
        for (k, actions) in candidates.iter().enumerate().skip(1) {
            if candidates[..k].contains(actions) {
                continue;
            }
            let plan = as_plan(actions);
            let reads = open(&plan);
            if reads > best_open + 1e-9 {
                (best, best_open) = (plan, reads);
            }
        }
        Ok(best)
    }
}

impl SymbolicPlanner {
    /// The goal probability of `model`'s optimal policy from the problem's start and the plans
    /// it suggests: the policy's most likely path, then the most probable path to the goal.
    fn candidates(
        &self,
        model: &SymbolicModel,
        problem: &Problem,
        params: &PlannerParams,
    ) -> Result<(f64, Vec<Vec<u32>>)> {
        let task = model_task(model, problem)?;
        let mut sol = solve(&task, params)?;
        let p = sol.value_s0();
        let _span = tracing::debug_span!("candidates").entered();
        let mut candidates = Vec::new();
        if p > 0.0 {
            candidates.push(sol.most_likely_plan(self.max_steps));
            candidates.extend(sol.most_probable_path(self.max_steps));
        }
        Ok((p, candidates))
    }
}

impl Planner for SymbolicPlanner {
    fn plan(&self, model: &SymbolicModel, problem: &Problem) -> pamdp_core::Result<Plan> {
        Ok(self.plan_task(model, problem)?)
    }
}
