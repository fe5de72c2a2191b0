//! Operators that set up the next skill: Inter(o_i, θ, o_j, Z) of the paper's Definition 3 over
//! a θ of any dimension, estimated from the data's tries, for each skill o_j whose initiation
//! set the data bounds ([`partition::RunRegion`]) and each parameterized skill o_i.
//!
//! A partition's operator carries one θ range, chosen for its most likely outcome. Where o_i's
//! effect is a continuous function of θ and of where it started (a push whose landing spot
//! decides whether a grasp can run), the θ that sets o_j up is a window no partition's range
//! need match, and the tries inside it are spread over many partitions. So, after the
//! operators are built, for every situation Z of o_i (its start state's symbols on the factors
//! its operators read):
//!
//! 1. a try of o_i from Z, from outside o_j's run region, *sets o_j up* when it ran and left
//!    the world inside the region;
//! 2. Inter(θ) is the share of Z's tries that set o_j up, as a kernel mean over θ, and the θ
//!    box around its argmax (Definition 4) where it stays high is found on Lemma 1's grid
//!    ([`intersect::high_box`]), on one half of the tries and judged by the other, as for
//!    goal operators ([`crate::pipeline::reach`], by [`intersect::situations`]);
//! 3. a box whose held-out posterior mean, and its lower bound (mean less two standard errors),
//!    reach [`ReachParams::min_probability`] becomes an operator `s<i>-<j>-<n>`: o_i over the
//!    box, precondition Z, one outcome per tuple of symbols (on the factors o_i's operators
//!    change) that the box's tries left the world in, the tries that set o_j up sharing the
//!    held-out probability and the others the rest.
//!
//! The operators are added to the learned model, with a [`LearnedPartition`] each that holds
//! the box (no samples: the box's tries come from many partitions).

use pamdp_core::{Operator, SkillId};
use rayon::prelude::*;

use crate::pipeline::images::KeptTry;
use crate::pipeline::reach::{ReachParams, into_operator, situation_boxes, skill_factors};
use crate::pipeline::symbols::{SymbolGrounding, SymbolIndex, THIN_SAMPLES};
use crate::pipeline::{Error, Learned, LearnedPartition};
use density::tries::{TryOutcomes, merge_alike};

/// `learned` with the operators that set up each bounded skill of `regions` (module docs);
/// `regions[j]` is skill j's run region, in the units of the model's states.
///
/// # Errors
/// [`Error::Params`] for settings [`ReachParams::check`] refuses; [`Error::StageFailed`] when
/// a θ box search fails.
pub fn add_subgoal_operators(
    mut learned: Learned,
    regions: &[partition::RunRegion],
    params: &ReachParams,
) -> Result<Learned, Error> {
    params.check()?;
    let found = match learned.images.as_ref() {
        Some(images) => find_operators(&learned, images, regions, params)?,
        None => return Ok(learned),
    };
    for (partition, mut operator) in found {
        learned.partitions.push(partition);
        operator.partitions = vec![(learned.partitions.len() - 1) as u32];
        learned.model.operators.push(operator);
    }
    Ok(learned)
}

/// The operators of [`add_subgoal_operators`], each with its partition, in (o_i, o_j) order.
fn find_operators(
    learned: &Learned,
    images: &crate::pipeline::images::Images,
    regions: &[partition::RunRegion],
    params: &ReachParams,
) -> Result<Vec<(LearnedPartition, Operator)>, Error> {
    let thinned: Vec<SymbolGrounding> = learned
        .groundings
        .iter()
        .map(|g| g.thinned(THIN_SAMPLES))
        .collect();
    let index = SymbolIndex::new(&learned.factors, &thinned);
    // Every (o_i, o_j) pair on its own, in parallel; the operators keep the pairs' order.
    let pairs: Vec<(usize, usize)> = (0..learned.skills.len())
        .filter(|&i| learned.skills[i].parameters.dim() > 0)
        .flat_map(|i| {
            (0..regions.len())
                .filter(move |&j| j != i && !regions[j].is_unbounded())
                .map(move |j| (i, j))
        })
        .collect();
    let per_pair = pairs
        .par_iter()
        .map(|&(i, j)| pair_operators(learned, images, &index, &thinned, i, j, &regions[j], params))
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(per_pair
        .into_iter()
        .flatten()
        .enumerate()
        .map(|(n, (part, mut op))| {
            op.name = format!("{}-{n}", op.name);
            (part, op)
        })
        .collect())
}

/// The operators by which skill `i` sets up skill `j` (whose run region is `region`), one per
/// situation of `i` whose θ box passes (module docs); each named `s<i>-<j>` (the caller numbers
/// them).
#[allow(clippy::too_many_arguments)]
fn pair_operators(
    learned: &Learned,
    images: &crate::pipeline::images::Images,
    index: &SymbolIndex,
    thinned: &[SymbolGrounding],
    i: usize,
    j: usize,
    region: &partition::RunRegion,
    params: &ReachParams,
) -> Result<Vec<(LearnedPartition, Operator)>, Error> {
    let id = SkillId(i as u32);
    let skill = &learned.skills[i];
    let (reads, changes) = skill_factors(learned, id);
    if changes.is_empty() {
        return Ok(Vec::new());
    }
    let tries: Vec<KeptTry> = images
        .kept_tries(id)
        .into_iter()
        .filter(|t| !region.contains(&t.before))
        .collect();
    let hit: Vec<bool> = tries
        .iter()
        .map(|t| t.executed && region.contains(&t.after))
        .collect();
    let read = TryOutcomes {
        tries: &tries,
        hit: &hit,
        changes: &changes,
        index,
        symbols: thinned,
    };
    let mut found = Vec::new();
    for (situation, reached) in
        situation_boxes(&tries, &hit, &reads, index, &skill.parameters, params)?
    {
        let mut outcomes = read.successes(&reached.rows, reached.probability);
        outcomes.extend(read.failures(&reached.rows, 1.0 - reached.probability));
        let outcomes = merge_alike(outcomes);
        if outcomes.is_empty() {
            continue;
        }
        found.push(into_operator(
            reached,
            id,
            format!("s{i}-{j}"),
            &situation,
            outcomes,
        ));
    }
    Ok(found)
}
