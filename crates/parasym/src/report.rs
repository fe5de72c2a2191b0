//! A plan for people and programs: [`PlanReport`], what `parasym plan --json` prints (without
//! its time) and what the golden outputs keep.

use pamdp_core::{Plan, Problem, State};
use serde::{Deserialize, Serialize};

use crate::pipeline::Learned;
use crate::pipeline::images::ImageParams;

/// A plan with what the model predicts of it: the steps with their θ ranges and Lemma 1
/// bounds, the planner's (closed-loop) and the plan's own (open-loop) success, Equation 2 from
/// the data's images, and Theorem 3's bound. It depends only on the model, the problem, the
/// plan and the start state, never on the time or the thread count.
///
/// The fields are declared in the order of their names, the order `parasym plan --json` has
/// always printed them in, so this type serialized is that object without `plan_seconds`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    /// Per step, Equation 2's running product from the images (see
    /// [`ImagePrediction::per_step`](crate::pipeline::images::ImagePrediction::per_step));
    /// `None` with `predicted_open_loop_from_images`.
    pub images_per_step: Option<Vec<f64>>,
    /// The steps in order.
    pub plan: Vec<StepReport>,
    /// Equation 2 from the data's images ([`Learned::image_open_loop`], default
    /// [`ImageParams`]); `None` for a model without images or without a start state.
    pub predicted_open_loop_from_images: Option<f64>,
    /// The model's probability that the steps run in order reach the goal
    /// ([`SymbolicModel::open_loop_success`](pamdp_core::SymbolicModel::open_loop_success)).
    pub predicted_open_loop_success: f64,
    /// The planner's probability of reaching the goal, re-planning after every step.
    pub predicted_success: f64,
    /// Theorem 3's bound on the plan's θ choices ([`Learned::plan_bound`]).
    pub theorem3_bound: f64,
}

/// One step of a [`PlanReport`] (fields in the order of their names, as printed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// Lemma 1's bound `√d·K·Δ/2` on the step's θ choice (0 when no θ was searched).
    pub bound: f64,
    /// Δ of the θ search's curve, when θ was searched.
    pub delta: Option<f64>,
    /// K̂ of the θ search's curve, when θ was searched.
    pub lipschitz: Option<f64>,
    /// The operator's name in the PPDDL domain.
    pub operator: String,
    /// The skill's name (`skill{N}` for an id the model does not list).
    pub skill: String,
    /// The θ range, `[lower, upper]`.
    pub theta_range: (Vec<f64>, Vec<f64>),
    /// How many of the data's tries the operator's outcome probabilities were counted from
    /// (0 for an operator the model does not list).
    pub tries: u32,
}

impl PlanReport {
    /// The report of `plan` for `problem`. The prediction from the images carries states from
    /// `start` when given, or else from the data's start states whose symbols are
    /// `problem.start`.
    pub fn new(learned: &Learned, problem: &Problem, plan: &Plan, start: Option<&State>) -> Self {
        let bound = learned.plan_bound(plan);
        let steps = plan
            .steps
            .iter()
            .zip(&bound.steps)
            .map(|(s, b)| StepReport {
                bound: b.bound,
                delta: b.lipschitz.map(|(_, d)| d),
                lipschitz: b.lipschitz.map(|(k, _)| k),
                operator: s.operator.clone(),
                skill: learned
                    .skills
                    .get(s.skill.index())
                    .map_or_else(|| format!("skill{}", s.skill.0), |k| k.name.clone()),
                theta_range: (
                    s.theta_range.lower().to_vec(),
                    s.theta_range.upper().to_vec(),
                ),
                tries: learned.model.operator(&s.operator).map_or(0, |o| o.tries),
            })
            .collect();
        let images = learned.image_open_loop(
            problem,
            plan,
            start.map(std::slice::from_ref),
            &ImageParams::default(),
        );
        Self {
            images_per_step: images.as_ref().map(|p| p.per_step.clone()),
            plan: steps,
            predicted_open_loop_from_images: images.as_ref().map(|p| p.success),
            predicted_open_loop_success: learned.model.open_loop_success(
                &problem.start,
                &problem.goal,
                plan,
            ),
            predicted_success: plan.success_probability.get(),
            theorem3_bound: bound.total,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> PlanReport {
        PlanReport {
            images_per_step: Some(vec![0.9, 0.5]),
            plan: vec![StepReport {
                bound: 0.125,
                delta: Some(0.01),
                lipschitz: Some(25.0),
                operator: "p0-c1".into(),
                skill: "fire".into(),
                theta_range: (vec![0.4], vec![0.6]),
                tries: 12,
            }],
            predicted_open_loop_from_images: Some(0.5),
            predicted_open_loop_success: 0.48,
            predicted_success: 0.75,
            theorem3_bound: 0.125,
        }
    }

    /// Serialized, the report is the object `parasym plan --json` prints (which goes through a
    /// `serde_json::Value`, whose names are in order), byte for byte, and it reads back.
    #[test]
    fn serializes_as_the_command_prints_it() -> Result<(), serde_json::Error> {
        let r = report();
        let text = serde_json::to_string(&r)?;
        assert_eq!(text, serde_json::to_value(&r)?.to_string());
        assert!(text.starts_with(r#"{"images_per_step":[0.9,0.5],"plan":[{"bound":0.125,"delta":0.01,"lipschitz":25.0,"operator":"p0-c1","skill":"fire","theta_range":[[0.4],[0.6]],"tries":12}],"#));
        assert_eq!(serde_json::from_str::<PlanReport>(&text)?, r);
        Ok(())
    }
}
