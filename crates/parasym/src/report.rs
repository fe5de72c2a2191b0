//! A plan for people and programs: [`PlanReport`], what `parasym plan --json` prints (without
//! its time) and what the golden outputs keep.

use pamdp_core::{Plan, Problem, State};
use serde::{Deserialize, Serialize};

use crate::pipeline::images::ImageParams;
use crate::pipeline::{GoalPlan, Learned, Predicate};

/// Where a [`PlanReport::predicted_success`] comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PredictedBy {
    /// Equation 2 carried through the data's images ([`Learned::image_open_loop`]).
    Images,
    /// The symbolic model's probability that the steps run in order reach the goal
    /// ([`SymbolicModel::open_loop_success`](pamdp_core::SymbolicModel::open_loop_success)), for
    /// a model without images or a plan without start states to carry.
    Symbolic,
}

/// A plan with what the model predicts of it. It leads with the prediction for the plan as it
/// is printed, run step by step open loop (θ drawn from each step's range): Equation 2 from the
/// data's images where the model keeps them, the symbolic model's otherwise. The planner's
/// closed-loop figure, for a policy that chooses again after every step, is labelled as such
/// and comes last: it is not what running the printed steps gives. Then come the steps with
/// their θ ranges and Lemma 1 bounds, and Theorem 3's bound. It depends only on the model, the
/// problem, the plan and the start state, never on the time or the thread count.
///
/// Serialized, the fields keep this order, so the first number a reader meets is
/// `predicted_success`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    /// The probability that the printed steps, run in order open loop, reach the goal:
    /// `predicted_open_loop_from_images` where there is one, else
    /// `predicted_open_loop_symbolic` (`predicted_by` says which). On the data nobody here
    /// tuned for (the chain worlds with sensors, the MuJoCo scenes) and on the three
    /// experiments the images' figure lies closer to the measured success (docs/guide.md).
    pub predicted_success: f64,
    /// Which prediction `predicted_success` is.
    pub predicted_by: PredictedBy,
    /// Theorem 3's bound on the plan's θ choices ([`Learned::plan_bound`]).
    pub theorem3_bound: f64,
    /// The steps in order.
    pub plan: Vec<StepReport>,
    /// The operators made at planning time to reach a goal the learned symbols cannot say
    /// ([`crate::pipeline::reach`]); empty when the plan is over the learned model alone.
    pub goal_operators: Vec<String>,
    /// Equation 2 from the data's images ([`Learned::image_open_loop`], default
    /// [`ImageParams`]); `None` for a model without images or without a start state.
    pub predicted_open_loop_from_images: Option<f64>,
    /// Per step, Equation 2's running product from the images (see
    /// [`ImagePrediction::per_step`](crate::pipeline::images::ImagePrediction::per_step));
    /// `None` with `predicted_open_loop_from_images`.
    pub images_per_step: Option<Vec<f64>>,
    /// The symbolic model's probability that the steps run in order reach the goal
    /// ([`SymbolicModel::open_loop_success`](pamdp_core::SymbolicModel::open_loop_success)).
    pub predicted_open_loop_symbolic: f64,
    /// The planner's probability of reaching the goal with its policy, which chooses the next
    /// step again from the symbols reached after every step (closed loop): not the printed
    /// sequence's.
    pub closed_loop_success: f64,
}

/// One step of a [`PlanReport`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// The skill's name (`skill{N}` for an id the model does not list).
    pub skill: String,
    /// The θ range, `[lower, upper]`.
    pub theta_range: (Vec<f64>, Vec<f64>),
    /// The operator's name in the PPDDL domain.
    pub operator: String,
    /// How many of the data's tries the operator's outcome probabilities were counted from
    /// (0 for an operator the model does not list).
    pub tries: u32,
    /// Lemma 1's bound `√d·K·Δ/2` on the step's θ choice (0 when no θ was searched).
    pub bound: f64,
    /// K̂ of the θ search's curve, when θ was searched.
    pub lipschitz: Option<f64>,
    /// Δ of the θ search's curve, when θ was searched.
    pub delta: Option<f64>,
}

impl PlanReport {
    /// The report of a plan from [`Pipeline::plan_goal`](crate::pipeline::Pipeline::plan_goal)
    /// for `goal` over `learned` (or the model it extended): the prediction from the images
    /// judges the final states by the goal's predicates, as a run in the world is judged.
    pub fn for_goal(
        learned: &Learned,
        planned: &GoalPlan,
        start: Option<&State>,
        goal: &[Predicate],
    ) -> Self {
        Self::for_goal_with(learned, planned, start, goal, &ImageParams::default())
    }

    /// [`PlanReport::for_goal`] with the images' prediction made with `images` (another
    /// [`ImageKind`](crate::pipeline::images::ImageKind), more particles, another seed).
    pub fn for_goal_with(
        learned: &Learned,
        planned: &GoalPlan,
        start: Option<&State>,
        goal: &[Predicate],
        images: &ImageParams,
    ) -> Self {
        let model = planned.model(learned);
        let mut report = Self::build(
            model,
            &planned.problem,
            &planned.plan,
            start,
            Some(goal),
            images,
        );
        report.goal_operators = planned
            .reach
            .as_ref()
            .map(|r| r.operators.clone())
            .unwrap_or_default();
        report
    }

    /// The report of `plan` for `problem`. The prediction from the images carries states from
    /// `start` when given, or else from the data's start states whose symbols are
    /// `problem.start`, and judges the final states by `problem.goal`'s symbols.
    pub fn new(learned: &Learned, problem: &Problem, plan: &Plan, start: Option<&State>) -> Self {
        Self::build(learned, problem, plan, start, None, &ImageParams::default())
    }

    fn build(
        learned: &Learned,
        problem: &Problem,
        plan: &Plan,
        start: Option<&State>,
        goal: Option<&[Predicate]>,
        images: &ImageParams,
    ) -> Self {
        let bound = learned.plan_bound(plan);
        let steps = plan
            .steps
            .iter()
            .zip(&bound.steps)
            .map(|(s, b)| StepReport {
                skill: learned
                    .skills
                    .get(s.skill.index())
                    .map_or_else(|| format!("skill{}", s.skill.0), |k| k.name.clone()),
                theta_range: (
                    s.theta_range.lower().to_vec(),
                    s.theta_range.upper().to_vec(),
                ),
                operator: s.operator.clone(),
                tries: learned.model.operator(&s.operator).map_or(0, |o| o.tries),
                bound: b.bound,
                lipschitz: b.lipschitz.map(|(k, _)| k),
                delta: b.lipschitz.map(|(_, d)| d),
            })
            .collect();
        let images = learned.image_open_loop_to(
            problem,
            plan,
            start.map(std::slice::from_ref),
            goal,
            images,
        );
        let symbolic = learned
            .model
            .open_loop_success(&problem.start, &problem.goal, plan);
        let (predicted_success, predicted_by) = match &images {
            Some(p) => (p.success, PredictedBy::Images),
            None => (symbolic, PredictedBy::Symbolic),
        };
        Self {
            predicted_success,
            predicted_by,
            theorem3_bound: bound.total,
            plan: steps,
            goal_operators: Vec::new(),
            predicted_open_loop_from_images: images.as_ref().map(|p| p.success),
            images_per_step: images.map(|p| p.per_step),
            predicted_open_loop_symbolic: symbolic,
            closed_loop_success: plan.success_probability.get(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> PlanReport {
        PlanReport {
            predicted_success: 0.5,
            predicted_by: PredictedBy::Images,
            theorem3_bound: 0.125,
            plan: vec![StepReport {
                skill: "fire".into(),
                theta_range: (vec![0.4], vec![0.6]),
                operator: "p0-c1".into(),
                tries: 12,
                bound: 0.125,
                lipschitz: Some(25.0),
                delta: Some(0.01),
            }],
            goal_operators: Vec::new(),
            predicted_open_loop_from_images: Some(0.5),
            images_per_step: Some(vec![0.9, 0.5]),
            predicted_open_loop_symbolic: 0.48,
            closed_loop_success: 0.75,
        }
    }

    /// Serialized, the report leads with the prediction for the printed plan and keeps the
    /// closed-loop figure, labelled, for last; it reads back.
    #[test]
    fn the_first_number_is_the_printed_plans_prediction() -> Result<(), serde_json::Error> {
        let r = report();
        let text = serde_json::to_string(&r)?;
        assert!(text.starts_with(r#"{"predicted_success":0.5,"predicted_by":"images","theorem3_bound":0.125,"plan":[{"skill":"fire","theta_range":[[0.4],[0.6]],"operator":"p0-c1","tries":12,"#));
        assert!(
            text.ends_with(r#""predicted_open_loop_symbolic":0.48,"closed_loop_success":0.75}"#)
        );
        assert_eq!(serde_json::from_str::<PlanReport>(&text)?, r);
        Ok(())
    }
}
