//! Reaching a goal the learned symbols cannot say: the goal as the last precondition of the
//! plan, and the last skill's θ chosen for it (Definition 4, Eq. 2).
//!
//! Symbols are learned before any goal is known, from where skills leave the world. A goal is
//! a region the user names at planning time (`puck.y > 0.68 and puck.y < 0.9`), and where the
//! skills' effects spread continuously over the state (a puck that slides to a stop anywhere
//! along the table, some of it inside a pocket), no learned symbol need lie inside it:
//! `goal_literals` then finds none, or the operators whose outcomes reach it carry θ ranges
//! chosen for other effects. Equation 2's product of intersections ends with the goal itself,
//! `Inter(o_n, θ_n, goal, Z_n)`: the probability that the last skill leaves the world in the
//! goal region. This module estimates it from the data's kept tries
//! ([`crate::pipeline::images`]) and adds, per skill and situation that reaches the goal, an
//! operator that does:
//!
//! 1. a try *reaches* the goal when it ran from a state outside the goal region and left the
//!    world inside it (the goal's predicates read on the states' own values);
//! 2. a skill's tries are grouped by their start state's symbols on the factors its operators'
//!    preconditions read (its *situations*); a skill without an operator (its precondition
//!    said in no symbols) is read on the factors where every run of it started in one symbol,
//!    so that where it ran is a situation apart from where it could not. A situation with at
//!    least [`ReachParams::min_hits`] tries that reach the goal (default 2: a goal reached by
//!    2 of 20,000 random transitions is still a goal the data shows) is a candidate;
//! 3. for a skill with θ, Inter(θ) = the share of the situation's tries (from outside the
//!    goal) that reach it, as a kernel mean over θ, and the box around its argmax where it
//!    stays high, on Lemma 1's grid ([`intersect::high_box`]); without θ, all its tries.
//!    The box is found on one half of the tries (every other one) and judged by the other
//!    half, both ways round, and the box whose held-out tries give the higher lower bound
//!    (mean − 2 standard errors) is kept: a box chosen where a few tries happened to succeed
//!    would otherwise be judged by the very tries that chose it, and an outcome that happens
//!    half the time anywhere in a window would be predicted at its luckiest spot's 0.7–0.8
//!    (steps 3–4 are [`intersect::situations`]' estimator, the tries grouped into situations
//!    and their outcomes read in symbols by [`density::tries`]; this module makes operators of
//!    the boxes);
//! 4. the operator's probability of reaching the goal is the posterior mean of the held-out
//!    tries inside the box under Jeffreys' prior, `(hits + ½) / (tries + 1)`, each kept try
//!    weighted for the data's tries it stands for: a box that three tries support says less
//!    than one that 300 do. Its other outcomes are where the box's other tries (of both
//!    halves) left the world, in symbols on the factors the skill's operators change; a try
//!    that could not run changes nothing;
//! 5. the goal becomes one new symbol, `goal`, that only these operators add, and the plan is
//!    made for it. Operators under [`ReachParams::min_probability`] (the paper's 0.25) are
//!    left out, and so are those whose lower bound is under it: a goal operator resting on
//!    one or two held-out tries says too little to plan on.
//!
//! The model returned is the learned one with the symbol and the operators added; it is made
//! for one goal and not saved. [`Pipeline::plan_goal`](crate::pipeline::Pipeline::plan_goal)
//! turns to it when the symbols cannot say the goal or no plan reaches it.

use intersect::situations::{Reached, SituationParams, Tries};
use pamdp_core::{Literal, Operator, Outcome, Probability, SkillId, Symbol, SymbolId, SymbolKind};
use serde::{Deserialize, Serialize};

use density::tries::{TryOutcomes, shared_factors, situations};

use crate::pipeline::images::KeptTry;
use crate::pipeline::symbols::{SymbolGrounding, SymbolIndex, THIN_SAMPLES};
use crate::pipeline::{Error, Learned, LearnedPartition, Predicate};

/// Settings of [`reach_goal`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReachParams {
    /// The θ box search (its ε is Lemma 1's target for the last step).
    pub region: intersect::RegionParams,
    /// A situation needs at least this many tries that reached the goal. Default 2.
    pub min_hits: usize,
    /// Operators whose probability of reaching the goal is below this are left out (the
    /// paper's 0.25), and so are those whose lower confidence bound (the
    /// posterior mean less two standard errors over the tries it rests on) is: a box one
    /// held-out try supports, (1 + ½)/(1 + 1) = 0.75, has a lower bound of 0.14.
    pub min_probability: f64,
}

impl Default for ReachParams {
    fn default() -> Self {
        Self {
            region: intersect::RegionParams::default(),
            min_hits: 2,
            min_probability: 0.25,
        }
    }
}

impl ReachParams {
    /// The per-situation search's settings ([`intersect::situations::SituationParams`]).
    pub(crate) fn situations(&self) -> SituationParams {
        SituationParams {
            region: self.region,
            min_hits: self.min_hits,
            min_probability: self.min_probability,
        }
    }

    /// Checks every field: the box search's settings ([`intersect::RegionParams::check`]), at
    /// least one hit, and a least probability in (0, 1].
    ///
    /// # Errors
    /// [`Error::Params`] naming the first bad field and its value.
    pub fn check(&self) -> Result<(), Error> {
        self.region
            .check()
            .map_err(|e| Error::Params(format!("goal and subgoal operators: region: {e}")))?;
        if self.min_hits == 0 {
            return Err(Error::Params(
                "goal and subgoal operators: min_hits = 0 must be at least 1".into(),
            ));
        }
        if !(self.min_probability > 0.0 && self.min_probability <= 1.0) {
            return Err(Error::Params(format!(
                "goal and subgoal operators: min_probability = {} is not in (0, 1]",
                self.min_probability
            )));
        }
        Ok(())
    }

    /// These settings with Lemma 1's ε for the box search ([`intersect::RegionParams::epsilon`]).
    pub fn with_epsilon(self, epsilon: f64) -> Self {
        Self {
            region: intersect::RegionParams {
                epsilon,
                ..self.region
            },
            ..self
        }
    }
}

/// A model extended for one goal: the learned model with the goal's symbol and the operators
/// that reach it.
#[derive(Clone, Debug, PartialEq)]
pub struct GoalModel {
    /// The learned model with the goal symbol and operators added.
    pub learned: Learned,
    /// The goal as a literal over the new symbol.
    pub goal: Vec<Literal>,
    /// The names of the operators added.
    pub operators: Vec<String>,
}

/// The model extended with operators that reach `goal` (module docs); `None` when the model
/// keeps no tries or no situation of any skill reaches the goal often enough.
///
/// # Errors
/// [`Error::Params`] for settings [`ReachParams::check`] refuses; [`Error::Goal`] for a
/// predicate over an unknown variable; [`Error::StageFailed`] when the θ box search fails.
pub fn reach_goal(
    learned: &Learned,
    goal: &[Predicate],
    params: &ReachParams,
) -> Result<Option<GoalModel>, Error> {
    params.check()?;
    let Some(images) = learned.images.as_ref() else {
        return Ok(None);
    };
    // An unknown variable is an error here, as in `goal_literals`.
    for p in goal {
        p.index_in(&learned.state_space)?;
    }
    let inside = |s: &[f64]| density::goal::all_hold(goal, &learned.state_space, s);
    let thinned: Vec<SymbolGrounding> = learned
        .groundings
        .iter()
        .map(|g| g.thinned(THIN_SAMPLES))
        .collect();
    let reach = GoalReach {
        learned,
        index: SymbolIndex::new(&learned.factors, &thinned),
        thinned,
        goal_id: SymbolId(learned.model.symbols.len() as u32),
        params,
    };
    let mut extended = Extended {
        learned: learned.clone(),
        added: Vec::new(),
    };
    for (k, skill) in learned.skills.iter().enumerate() {
        let id = SkillId(k as u32);
        let tries: Vec<KeptTry> = images
            .kept_tries(id)
            .into_iter()
            .filter(|t| !inside(&t.before))
            .collect();
        let hit: Vec<bool> = tries
            .iter()
            .map(|t| t.executed && inside(&t.after))
            .collect();
        reach.skill_operators(id, &skill.parameters, &tries, &hit, &mut extended)?;
    }
    let Extended {
        learned: mut extended,
        added,
    } = extended;
    if added.is_empty() {
        return Ok(None);
    }
    extended
        .model
        .symbols
        .push(goal_symbol(&learned.state_space, goal, reach.goal_id));
    Ok(Some(GoalModel {
        learned: extended,
        goal: vec![Literal::pos(reach.goal_id)],
        operators: added,
    }))
}

/// What the operators that reach the goal are found with: the learned model, its groundings
/// thinned to [`THIN_SAMPLES`] and their index, the goal symbol's id, and the settings.
struct GoalReach<'a> {
    learned: &'a Learned,
    thinned: Vec<SymbolGrounding>,
    index: SymbolIndex,
    goal_id: SymbolId,
    params: &'a ReachParams,
}

impl GoalReach<'_> {
    /// Adds to `extended` an operator per situation of skill `id` (θ in `parameters`) that
    /// reaches the goal (module docs, steps 2–4), from its `tries` from outside the goal and
    /// whether each reached it (`hit`).
    ///
    /// # Errors
    /// [`Error::StageFailed`] when the θ box search fails.
    fn skill_operators(
        &self,
        id: SkillId,
        parameters: &pamdp_core::ParameterSpace,
        tries: &[KeptTry],
        hit: &[bool],
        extended: &mut Extended,
    ) -> Result<(), Error> {
        let (learned, params) = (self.learned, self.params);
        let (mut reads, changes) = skill_factors(learned, id);
        if !learned.model.operators.iter().any(|o| o.skill == id) {
            reads = shared_factors(tries, learned.factors.len(), &self.index);
        }
        let read = TryOutcomes {
            tries,
            hit,
            changes: &changes,
            index: &self.index,
            symbols: &self.thinned,
        };
        for (situation, reached) in
            situation_boxes(tries, hit, &reads, &self.index, parameters, params)?
        {
            let failures = read.failures(&reached.rows, 1.0 - reached.probability);
            extended.add(id, &situation, reached, failures, self.goal_id);
        }
        Ok(())
    }
}

/// The learned model being extended for one goal, and the names of the operators added to it.
struct Extended {
    learned: Learned,
    added: Vec<String>,
}

impl Extended {
    /// Adds the operator `g{skill}-{n}` (`n` counting the operators added) that runs `skill`
    /// from `situation` (its symbols) with θ in `reached`'s range, adds the goal symbol
    /// `goal_id` with `reached`'s probability and otherwise gives the `failures`, and the
    /// partition it is built from.
    fn add(
        &mut self,
        skill: SkillId,
        situation: &[usize],
        reached: Reached,
        failures: Vec<Outcome>,
        goal_id: SymbolId,
    ) {
        let name = format!("g{}-{}", skill.0, self.added.len());
        let mut outcomes = vec![Outcome {
            probability: Probability::clamped(reached.probability),
            add: vec![goal_id],
            delete: Vec::new(),
            reward: 0.0,
        }];
        outcomes.extend(failures);
        let (partition, mut operator) =
            into_operator(reached, skill, name.clone(), situation, outcomes);
        let extended = &mut self.learned;
        extended.partitions.push(partition);
        operator.partitions = vec![(extended.partitions.len() - 1) as u32];
        extended.model.operators.push(operator);
        self.added.push(name);
    }
}

/// The goal's symbol, `id`: over the state variables `goal`'s predicates read, described by
/// them.
fn goal_symbol(space: &pamdp_core::StateSpace, goal: &[Predicate], id: SymbolId) -> Symbol {
    let variables: Vec<usize> = goal
        .iter()
        .filter_map(|p| space.index(&p.variable).ok())
        .collect();
    let words: Vec<String> = goal.iter().map(ToString::to_string).collect();
    Symbol {
        id,
        name: format!("symbol_{}", id.0),
        kind: SymbolKind::Conditional,
        variables,
        description: format!("the goal: {}", words.join(" and ")),
    }
}

/// The factors skill `id`'s operators read in their preconditions, and those their outcomes
/// change (each ascending).
pub(crate) fn skill_factors(learned: &Learned, id: SkillId) -> (Vec<usize>, Vec<usize>) {
    let factor = |s: &SymbolId| learned.groundings.get(s.index()).map(|g| g.factor);
    let mut reads = Vec::new();
    let mut changes = Vec::new();
    for o in learned.model.operators.iter().filter(|o| o.skill == id) {
        reads.extend(o.precondition.iter().filter_map(|l| factor(&l.symbol)));
        changes.extend(
            o.outcomes
                .iter()
                .flat_map(|out| out.add.iter().filter_map(factor)),
        );
    }
    for v in [&mut reads, &mut changes] {
        v.sort_unstable();
        v.dedup();
    }
    (reads, changes)
}

/// The operator `name` that runs `skill` from `situation` (its symbols) with θ in `reached`'s
/// box, with `outcomes`, and the partition that holds the box (no samples: its tries come from
/// many partitions). The operator's `partitions` is left for the caller to set to that
/// partition's index.
pub(crate) fn into_operator(
    reached: Reached,
    skill: SkillId,
    name: String,
    situation: &[usize],
    outcomes: Vec<Outcome>,
) -> (LearnedPartition, Operator) {
    let partition = LearnedPartition {
        partition: pamdp_core::Partition {
            skill,
            theta_range: reached.range.clone(),
            samples: Vec::new(),
            outcomes: Vec::new(),
        },
        theta_range: reached.range.clone(),
        theta_curve: Vec::new(),
        range_probability: reached.probability,
        cut_by: Vec::new(),
        theta_lipschitz: reached.lipschitz,
    };
    let operator = Operator {
        name,
        skill,
        theta_range: reached.range,
        precondition: situation
            .iter()
            .map(|&s| Literal::pos(SymbolId(s as u32)))
            .collect(),
        outcomes,
        partitions: Vec::new(),
        tries: reached.tries.round() as u32,
    };
    (partition, operator)
}

/// Steps 2–4 of the module docs for one skill (θ in `parameters`): its `tries` grouped by
/// their start symbols on the factors `reads`, and for each situation with at least
/// [`ReachParams::min_hits`] tries that hit (`hit`) the θ box
/// [`intersect::situations::reach_in`] finds, when its held-out lower bound reaches
/// [`ReachParams::min_probability`] ([`intersect::situations::situation_boxes`]).
///
/// # Errors
/// [`Error::StageFailed`] when the θ box search fails.
pub(crate) fn situation_boxes(
    tries: &[KeptTry],
    hit: &[bool],
    reads: &[usize],
    index: &SymbolIndex,
    parameters: &pamdp_core::ParameterSpace,
    params: &ReachParams,
) -> Result<Vec<(Vec<usize>, Reached)>, Error> {
    let theta: Vec<&[f64]> = tries.iter().map(|t| t.theta.as_slice()).collect();
    let weight: Vec<f64> = tries.iter().map(|t| t.weight).collect();
    let search = || -> intersect::Result<Vec<(Vec<usize>, Reached)>> {
        let data = Tries::new(&theta, &weight, hit)?;
        if data.hits() < params.min_hits {
            return Ok(Vec::new());
        }
        let groups = situations(tries, reads, index);
        intersect::situations::situation_boxes(&data, groups, parameters, &params.situations())
    };
    search().map_err(|e| {
        Error::stage_failed(
            crate::pipeline::Stage::ThetaSearch,
            "the θ box that reaches the goal",
            e,
        )
    })
}
