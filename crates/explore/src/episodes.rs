//! The episodes a round runs: the plan's measuring runs, the probes where the model is unsure,
//! and random episodes. Each episode draws from its own seed, so a batch runs in parallel and
//! gives the same transitions whatever the thread count.

use std::collections::HashMap;

use pamdp_core::{Environment, Plan, SkillId, State, SymbolId, ThetaRange, Transition, rng};
use parasym::pipeline::execute::{Policy, Start, run_closed_loop_recorded, run_open_loop_recorded};
use rand::{Rng, RngExt};
use rayon::prelude::*;

use crate::ExploreError;

/// An episode's transitions and whether its final state reached the goal.
pub(crate) struct Episode {
    pub transitions: Vec<Transition>,
    pub success: bool,
}

/// Runs `skill(θ)` from `state`, records the transition (its episode number is set later) and
/// moves `state` on.
fn step<E: Environment>(
    env: &mut E,
    state: &mut State,
    steps: &mut Vec<Transition>,
    skill: SkillId,
    theta: Vec<f64>,
    r: &mut dyn Rng,
) -> pamdp_core::Result<()> {
    let result = env.execute(skill, &theta, r)?;
    let at = steps.len() as u32;
    steps.push(Transition::of_step(
        0,
        at,
        skill,
        theta,
        std::mem::take(state),
        &result,
    ));
    *state = result.next;
    Ok(())
}

/// How a measuring run runs the plan.
pub(crate) enum Measure<'a> {
    /// The fixed plan.
    OpenLoop(&'a Plan),
    /// The model's policy, choosing again after every step.
    ClosedLoop(Policy<'a>),
}

/// One run that measures the plan from a reset, its transitions kept: the run
/// [`parasym::pipeline::execute::run_open_loop`] (or `run_closed_loop`) makes with the same
/// seed (each step's θ uniform in its range, paper §IV-B3), so its success is the one
/// `success_rate` measures.
pub(crate) fn measure_run<E: Environment>(
    env: &mut E,
    how: &Measure<'_>,
    reached: &(dyn Fn(&State) -> bool + Sync),
    seed: u64,
) -> Result<Episode, ExploreError> {
    let ran = match how {
        Measure::OpenLoop(plan) => run_open_loop_recorded(env, &Start::Reset, plan, reached, seed),
        Measure::ClosedLoop(policy) => {
            run_closed_loop_recorded(env, &Start::Reset, policy, reached, seed)
        }
    };
    let (run, transitions) = ran.map_err(|e| match e {
        parasym::pipeline::Error::Core(e) => ExploreError::Environment(e),
        other => ExploreError::Pipeline(other),
    })?;
    Ok(Episode {
        success: run.success,
        transitions,
    })
}

/// The box `range` moved out on each side by `widen` × its width (at least 5 % of Θ's width on
/// that dimension), clipped to `theta` (Θ).
pub(crate) fn widened(range: &ThetaRange, theta: &ThetaRange, widen: f64) -> ThetaRange {
    let (lo, hi): (Vec<f64>, Vec<f64>) = (0..range.dim())
        .map(|d| {
            let (a, b) = (range.lower()[d], range.upper()[d]);
            let (ta, tb) = (theta.lower()[d], theta.upper()[d]);
            let margin = widen * (b - a).max(0.05 * (tb - ta));
            ((a - margin).max(ta), (b + margin).min(tb))
        })
        .unzip();
    // The box lies in Θ, so the clipped box is ordered; should it not be, the box itself serves.
    ThetaRange::new(lo, hi).unwrap_or_else(|_| range.clone())
}

/// How tried each skill is in each symbol combination of the data's states.
pub(crate) type Tries = HashMap<(Vec<SymbolId>, SkillId), usize>;

/// What a probe needs to know: the goal's plan (if any) and the frontier's plans, the shares
/// and widening of [`crate::ExploreParams`], the tries per symbol combination and the map from
/// states to symbols.
pub(crate) struct Probe<'a> {
    pub plan: Option<&'a Plan>,
    pub frontier: &'a [Plan],
    pub frontier_share: f64,
    pub box_share: f64,
    pub widen: f64,
    pub tail: u32,
    pub tries: &'a Tries,
    pub symbols: &'a (dyn Fn(&[f64]) -> Vec<SymbolId> + Sync),
}

/// Runs `plan`'s steps in order (θ uniform in each range) until a terminal state.
fn follow<E: Environment>(
    env: &mut E,
    state: &mut State,
    steps: &mut Vec<Transition>,
    plan: &[pamdp_core::PlanStep],
    r: &mut dyn Rng,
) -> pamdp_core::Result<()> {
    for s in plan {
        if env.is_terminal(state) {
            break;
        }
        let theta = s.theta_range.sample(r);
        step(env, state, steps, s.skill, theta, r)?;
    }
    Ok(())
}

/// The skill least tried in `state`'s symbol combination, θ uniform on Θ, unless terminal.
fn least_tried_step<E: Environment>(
    env: &mut E,
    state: &mut State,
    steps: &mut Vec<Transition>,
    probe: &Probe<'_>,
    r: &mut dyn Rng,
) -> pamdp_core::Result<()> {
    if env.is_terminal(state) {
        return Ok(());
    }
    let skill = least_tried(env.skills().len(), &(probe.symbols)(state), probe.tries, r);
    let theta = env.skills()[skill.index()].parameters.sample(r);
    step(env, state, steps, skill, theta, r)
}

/// One probe episode. With the goal's plan (share 1 − `frontier_share` when there is a
/// frontier): a reset, a prefix of the plan of uniform length k < n, then at the state it
/// reached either the plan's step k with θ drawn inside and around its box (share `box_share`)
/// or the skill tried least often in that state's symbol combination, θ uniform on Θ (ties
/// drawn at random); then the rest of the plan, so that the later steps are tried from what the
/// probe did. Otherwise a frontier plan drawn uniformly, run whole, then the least tried skill
/// and `tail` random steps. An episode stops early at a terminal state.
pub(crate) fn probe_episode<E: Environment>(
    env: &mut E,
    probe: &Probe<'_>,
    seed: u64,
) -> pamdp_core::Result<Episode> {
    let mut r = rng::rng(seed);
    let mut state = env.reset(&mut r);
    let mut steps = Vec::new();
    let goal_plan = match probe.plan {
        Some(p) if probe.frontier.is_empty() || r.random::<f64>() >= probe.frontier_share => {
            Some(p)
        }
        _ => None,
    };
    if let Some(plan) = goal_plan.filter(|p| !p.steps.is_empty()) {
        let plan = &plan.steps;
        let k = r.random_range(0..plan.len());
        follow(env, &mut state, &mut steps, &plan[..k], &mut r)?;
        if r.random::<f64>() < probe.box_share {
            if !env.is_terminal(&state) {
                let s = &plan[k];
                let space = env
                    .skills()
                    .get(s.skill.index())
                    .map(|sk| sk.parameters.bounds().clone())
                    .unwrap_or_else(|| s.theta_range.clone());
                let theta = widened(&s.theta_range, &space, probe.widen).sample(&mut r);
                step(env, &mut state, &mut steps, s.skill, theta, &mut r)?;
            }
        } else {
            least_tried_step(env, &mut state, &mut steps, probe, &mut r)?;
        }
        follow(env, &mut state, &mut steps, &plan[k + 1..], &mut r)?;
    } else if !probe.frontier.is_empty() {
        let lead = &probe.frontier[r.random_range(0..probe.frontier.len())];
        follow(env, &mut state, &mut steps, &lead.steps, &mut r)?;
        least_tried_step(env, &mut state, &mut steps, probe, &mut r)?;
        let n_skills = env.skills().len();
        for _ in 0..probe.tail {
            if env.is_terminal(&state) || n_skills == 0 {
                break;
            }
            let skill = SkillId(r.random_range(0..n_skills) as u32);
            let theta = env.skills()[skill.index()].parameters.sample(&mut r);
            step(env, &mut state, &mut steps, skill, theta, &mut r)?;
        }
    }
    Ok(Episode {
        success: false,
        transitions: steps,
    })
}

/// The skill with the fewest tries in the symbol combination `at`, ties drawn uniformly.
fn least_tried(n_skills: usize, at: &[SymbolId], tries: &Tries, r: &mut dyn Rng) -> SkillId {
    let mut key = (at.to_vec(), SkillId(0));
    let counts: Vec<usize> = (0..n_skills)
        .map(|s| {
            key.1 = SkillId(s as u32);
            tries.get(&key).copied().unwrap_or(0)
        })
        .collect();
    let fewest = counts.iter().copied().min().unwrap_or(0);
    let ties: Vec<usize> = (0..n_skills).filter(|&s| counts[s] == fewest).collect();
    SkillId(ties[r.random_range(0..ties.len())] as u32)
}

/// Runs episodes `0, 1, …` in parallel batches of `batch` (episode `i` by `episode(env, i)` on
/// its own clone of `env`) until `quota` transitions are gathered, and returns them in episode
/// order, the last one cut to fit. A batch whose episodes all return nothing ends the
/// gathering early (the environment gives no more).
pub(crate) fn gather<E: Environment>(
    env: &E,
    quota: usize,
    batch: usize,
    max_steps: usize,
    episode: &(dyn Fn(&mut E, u64) -> pamdp_core::Result<Episode> + Sync),
) -> pamdp_core::Result<Vec<Episode>> {
    let mut out = Vec::new();
    let mut have = 0usize;
    let mut next = 0u64;
    while have < quota {
        let needed = (quota - have).div_ceil(max_steps.max(1));
        let size = batch.min(needed).max(1) as u64;
        let got: Vec<Episode> = (next..next + size)
            .into_par_iter()
            .map(|i| episode(&mut env.clone(), i))
            .collect::<pamdp_core::Result<_>>()?;
        next += size;
        let mut any = false;
        for mut e in got {
            if have >= quota {
                break;
            }
            any |= !e.transitions.is_empty();
            e.transitions.truncate(quota - have);
            have += e.transitions.len();
            if !e.transitions.is_empty() {
                out.push(e);
            }
        }
        if !any {
            break;
        }
    }
    Ok(out)
}

/// Random episodes as [`pamdp_core::collect()`] runs them ([`pamdp_core::run_episode`]: skills
/// drawn uniformly, θ uniform on Θ), episode `i` seeded by `task_rng(seed, i)`.
pub(crate) fn random_episode<E: Environment>(
    env: &mut E,
    i: u64,
    max_steps: u32,
    seed: u64,
) -> pamdp_core::Result<Episode> {
    Ok(Episode {
        transitions: pamdp_core::run_episode(env, i, max_steps, seed)?,
        success: false,
    })
}
