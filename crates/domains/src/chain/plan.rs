//! Running an open-loop plan back in a chain world: θ drawn uniformly from each step's range,
//! as the paper runs its plans, over many runs.

use pamdp_core::{Environment, SkillId, ThetaRange, rng};
use rayon::prelude::*;
use serde_json::Value;

use super::env::ChainEnv;
use super::world::{ChainWorld, PlanStep};
use crate::{Error, Result};

/// Reads a plan: what `parasym plan --json` prints (an object whose `plan` is a list of
/// `{"skill": NAME, "theta_range": [LOWER, UPPER], …}`), that list alone, or a list of
/// `[NAME, LOWER, UPPER]`. LOWER and UPPER are lists of numbers, or `null` for a skill
/// without θ.
///
/// # Errors
/// [`Error::Plan`] naming the step and what is wrong with it, or the JSON error.
pub fn parse_plan(text: &str) -> Result<Vec<PlanStep>> {
    let value: Value =
        serde_json::from_str(text).map_err(|e| Error::Plan(format!("not JSON: {e}")))?;
    let steps = match &value {
        Value::Object(o) => o
            .get("plan")
            .ok_or_else(|| Error::Plan("an object without `plan`".into()))?,
        other => other,
    };
    let Value::Array(steps) = steps else {
        return Err(Error::Plan("`plan` is not a list of steps".into()));
    };
    steps
        .iter()
        .enumerate()
        .map(|(i, s)| parse_step(s).map_err(|m| Error::Plan(format!("step {}: {m}", i + 1))))
        .collect()
}

fn parse_step(step: &Value) -> std::result::Result<PlanStep, String> {
    let (skill, lower, upper) = match step {
        Value::Object(o) => {
            let range = o.get("theta_range").ok_or("no `theta_range`")?;
            match range.as_array().map(Vec::as_slice) {
                Some([lo, hi]) => (o.get("skill").ok_or("no `skill`")?, lo, hi),
                _ => return Err("`theta_range` is not [lower, upper]".into()),
            }
        }
        Value::Array(a) => match a.as_slice() {
            [name, lo, hi] => (name, lo, hi),
            _ => return Err("a list step is not [skill, lower, upper]".into()),
        },
        _ => return Err("neither an object nor a list".into()),
    };
    let skill = skill.as_str().ok_or("the skill is not a name")?.to_string();
    Ok(PlanStep {
        skill,
        lower: numbers(lower).ok_or("the lower ends are not a list of numbers or null")?,
        upper: numbers(upper).ok_or("the upper ends are not a list of numbers or null")?,
    })
}

fn numbers(v: &Value) -> Option<Vec<f64>> {
    match v {
        Value::Null => Some(Vec::new()),
        Value::Array(a) => a.iter().map(Value::as_f64).collect(),
        _ => None,
    }
}

/// A plan step resolved against the world's skills.
fn resolve(env: &ChainEnv, plan: &[PlanStep]) -> Result<Vec<(SkillId, ThetaRange)>> {
    plan.iter()
        .enumerate()
        .map(|(i, step)| {
            let fail = |m: String| Error::Plan(format!("step {} (`{}`): {m}", i + 1, step.skill));
            let id = pamdp_core::skill_by_name(env.skills(), &step.skill)
                .map_err(|e| fail(e.to_string()))?;
            let range = ThetaRange::new(step.lower.clone(), step.upper.clone())
                .map_err(|e| fail(e.to_string()))?;
            let bounds = env.skills()[id.index()].parameters.bounds();
            if range.dim() != bounds.dim() {
                return Err(fail(format!(
                    "a θ range of {} dimension(s) for a skill of {}",
                    range.dim(),
                    bounds.dim()
                )));
            }
            if !bounds.contains_range(&range) {
                return Err(fail(format!(
                    "θ range {range} does not lie in Θ = {bounds}"
                )));
            }
            Ok((id, range))
        })
        .collect()
}

impl ChainWorld {
    /// The share of `runs` runs of the open-loop `plan` that end in the goal (on the true
    /// state): each run starts from a reset, draws each step's θ uniformly from its range and
    /// runs the skills in order whatever happens. Run `i` uses
    /// [`rng::task_rng`]`(seed, i)`; runs go in parallel and the share does not depend on the
    /// thread count.
    ///
    /// # Errors
    /// [`Error::Plan`] for a step naming a skill the world lacks, or a θ range of the wrong
    /// dimension or outside the skill's Θ; [`Error::InvalidParameter`] for 0 runs.
    pub fn success_rate(&self, plan: &[PlanStep], runs: usize, seed: u64) -> Result<f64> {
        if runs == 0 {
            return Err(Error::invalid("runs", 0, "must be at least 1"));
        }
        let env = ChainEnv::new(self.clone())?;
        let steps = resolve(&env, plan)?;
        let reached = (0..runs)
            .into_par_iter()
            .map(|i| run_once(&env, &steps, seed, i as u64))
            .collect::<Result<Vec<bool>>>()?;
        Ok(reached.iter().filter(|&&ok| ok).count() as f64 / runs as f64)
    }
}

fn run_once(env: &ChainEnv, steps: &[(SkillId, ThetaRange)], seed: u64, i: u64) -> Result<bool> {
    let mut env = env.clone();
    let mut r = rng::task_rng(seed, i);
    env.reset(&mut r);
    for (skill, range) in steps {
        let theta = range.sample(&mut r);
        env.execute(*skill, &theta, &mut r)
            .map_err(|e| Error::Plan(e.to_string()))?;
    }
    Ok(env.world().goal(env.true_state()))
}
