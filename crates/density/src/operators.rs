//! Operators (§IV-A3): "Clusters which occurred before an action require a conditional symbol.
//! Clusters which occurred after an action require a distributional symbol." A partition's
//! precondition classifier is expressed over the symbols of the factors it reads: every
//! combination of one symbol per such factor is tried, and its probability
//! p = ∫ Pre(o, s) Z(s) ds (§II-B) is estimated with s drawn from the combination's symbols.
//! Combinations under `min_probability` (the paper's 0.25) are dropped; each kept one becomes an
//! operator whose outcomes, with probability p·P(outcome), add the outcome's symbols and delete
//! every other symbol of the factors it changes ("the rest of the symbols become false because
//! they conflict with one of the positive symbols").

use ndarray::{ArrayView2, Axis};
use pamdp_core::{
    Literal, Operator, Outcome, Partition, Probability, SkillData, SymbolId, ThetaRange, rng,
};
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::OperatorError;
use crate::factors::{Factor, factor_of};
use crate::symbols::{SymbolGrounding, SymbolIndex, THIN_SAMPLES};

/// Settings of operator building.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OperatorParams {
    /// Operators whose precondition probability is below this are dropped (paper: 0.25).
    pub min_probability: f64,
    /// States drawn per symbol combination to estimate its precondition probability.
    pub samples: usize,
    /// At most this many symbol combinations (of the symbols the partition started in, per
    /// factor the classifier reads) are tried exhaustively per partition; beyond it, every
    /// distinct combination its start states in the data show.
    pub max_combinations: usize,
    /// Accepted combinations that differ only in one factor, all of whose symbols the
    /// classifier accepts with precondition probabilities within this of each other, are one
    /// operator without that factor (the Monte-Carlo error of `samples` = 64 draws is several
    /// hundredths, so estimates this close do not tell the symbols apart).
    pub merge_tolerance: f64,
    /// The classifier's estimate of a combination counts as this many tries of the data
    /// (default 5): a combination is dropped when (own + w·q) / (tries + w) is below
    /// `min_probability`, with `tries` the states of the data in that combination where the
    /// skill was tried (θ in the partition's range) and `own` those that ran into the
    /// partition (see `PartitionInput::tries`). So 81 tries from one place, none of them the
    /// partition's, veto a combination the classifier accepts, while three do not. `f64::INFINITY`
    /// trusts the classifier alone.
    pub prior_tries: f64,
    /// The classifier's estimate counts as this many tries when each outcome's probability is
    /// estimated from the data's tries in the operator's situations with θ in its range
    /// (default 1; `f64::INFINITY` takes the classifier's estimate alone). Lower than
    /// `prior_tries`: a Platt probability stays below 1 even where the skill never failed, so
    /// as a prior it is worth less than as a guard against a few contradicting tries.
    pub outcome_prior_tries: f64,
    /// Narrow each operator's θ range to where the data's tries in its situation had one of
    /// the partition's outcomes ([`crate::narrow`]; default `true`): a run of tries at an edge
    /// of the partition's range that did something else is left out of the range the plan
    /// draws θ from, and the outcomes' probabilities are counted over the narrowed range.
    #[serde(default = "narrow_by_default")]
    pub narrow_theta: bool,
}

fn narrow_by_default() -> bool {
    true
}

impl Default for OperatorParams {
    fn default() -> Self {
        Self {
            min_probability: 0.25,
            samples: 64,
            max_combinations: 4096,
            merge_tolerance: 0.02,
            prior_tries: 5.0,
            outcome_prior_tries: 1.0,
            narrow_theta: true,
        }
    }
}

impl OperatorParams {
    /// Checks the settings, giving the operator stage built from them.
    ///
    /// # Errors
    /// [`OperatorError::Params`] for a threshold outside [0, 1] or zero samples or combinations.
    pub fn check(&self) -> Result<CombinationBuilder, OperatorError> {
        if !(0.0..=1.0).contains(&self.min_probability) {
            return Err(OperatorError::Params(format!(
                "min_probability = {} is not in [0, 1]",
                self.min_probability
            )));
        }
        if !(0.0..=1.0).contains(&self.merge_tolerance) {
            return Err(OperatorError::Params(format!(
                "merge_tolerance = {} is not in [0, 1]",
                self.merge_tolerance
            )));
        }
        if self.outcome_prior_tries.is_nan() || self.outcome_prior_tries <= 0.0 {
            return Err(OperatorError::Params(format!(
                "operators: outcome_prior_tries must be positive, got {}",
                self.outcome_prior_tries
            )));
        }
        if self.prior_tries.is_nan() || self.prior_tries <= 0.0 {
            return Err(OperatorError::Params(format!(
                "operators: prior_tries must be positive, got {}",
                self.prior_tries
            )));
        }
        if self.samples == 0 || self.max_combinations == 0 {
            return Err(OperatorError::Params(
                "samples and max_combinations must be at least 1".into(),
            ));
        }
        Ok(CombinationBuilder {
            params: self.clone(),
        })
    }
}

/// The paper's operator building with checked settings ([`OperatorParams::check`]): every
/// combination of the symbols a partition's precondition reads tried against it
/// ([`build_operators`]), as the pipeline's [`OperatorBuilder`](pamdp_core::OperatorBuilder).
#[derive(Clone, Debug, PartialEq)]
pub struct CombinationBuilder {
    params: OperatorParams,
}

impl CombinationBuilder {
    /// The settings.
    pub fn params(&self) -> &OperatorParams {
        &self.params
    }
}

impl pamdp_core::OperatorBuilder for CombinationBuilder {
    /// [`CombinationBuilder::operators`]: the settings are not checked again.
    fn build(
        &self,
        partitions: &[PartitionInput<'_>],
        factors: &[Factor],
        symbols: &[SymbolGrounding],
        seed: u64,
    ) -> pamdp_core::Result<BuiltOperators> {
        self.operators(partitions, factors, symbols, seed)
            .map_err(|e| pamdp_core::Error::Failed {
                stage: "operators".into(),
                context: "building operators".into(),
                source: Box::new(e),
            })
    }

    fn min_probability(&self) -> f64 {
        self.params.min_probability
    }
}

pub use pamdp_core::stages::{BuiltOperators, OutcomeSymbols, PartitionInput, Try, Unbuilt};

/// Builds the operators of every partition, in partition order, then combination order, and
/// names the partitions left without one ([`BuiltOperators::unbuilt`]): `params` checked
/// ([`OperatorParams::check`]), then [`CombinationBuilder::operators`].
///
/// # Errors
/// [`OperatorError::Params`] for bad `params`.
pub fn build_operators(
    partitions: &[PartitionInput<'_>],
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    params: &OperatorParams,
    seed: u64,
) -> Result<BuiltOperators, OperatorError> {
    params
        .check()?
        .operators(partitions, factors, symbols, seed)
}

impl CombinationBuilder {
    /// The operators of every partition with the checked settings, in partition order, then
    /// combination order, and the partitions left without one ([`BuiltOperators::unbuilt`]).
    ///
    /// # Errors
    /// None with checked settings; an [`OperatorError`] of a partition's estimate.
    pub fn operators(
        &self,
        partitions: &[PartitionInput<'_>],
        factors: &[Factor],
        symbols: &[SymbolGrounding],
        seed: u64,
    ) -> Result<BuiltOperators, OperatorError> {
        let params = &self.params;
        let per: Vec<Result<BuiltOperators, OperatorError>> = partitions
            .par_iter()
            .map(|p| partition_operators(p, factors, symbols, params, seed))
            .collect();
        let mut out = BuiltOperators::default();
        for built in per {
            let built = built?;
            out.operators.extend(built.operators);
            out.unbuilt.extend(built.unbuilt);
        }
        Ok(out)
    }
}

/// The tries of a partition's skill (`data`) that bear on the partition `part`: those with θ in
/// the operator's range `range`, those where the skill could not run, and the partition's own
/// samples, each with its outcome in the partition; only the rows `keep` accepts are read (all
/// of them, or the judging half of a box found on the other half).
pub fn partition_tries(
    data: &SkillData,
    part: &Partition,
    range: &ThetaRange,
    keep: impl Fn(usize) -> bool,
) -> Vec<Try> {
    let mut outcome_of: Vec<Option<usize>> = vec![None; data.len()];
    for (o, out) in part.outcomes.iter().enumerate() {
        for &j in &out.samples {
            outcome_of[j] = Some(o);
        }
    }
    (0..data.len())
        .filter(|&j| keep(j))
        .filter_map(|j| {
            let in_range = !data.executed[j] || range.contains_row(data.theta.row(j));
            (in_range || outcome_of[j].is_some()).then_some(Try {
                start: j,
                outcome: outcome_of[j],
                in_range,
                ran: data.executed[j],
            })
        })
        .collect()
}

/// Every try of every skill in symbols (per skill, `befores` its tries' start states; per try,
/// the symbol of each factor nearest its start state, `usize::MAX` where none is), so that
/// each operator can be checked against what the data saw in the combinations it is grounded
/// in ([`OperatorParams::prior_tries`], [`PartitionInput::tried_symbols`]). The nearest-sample
/// search runs on at most [`THIN_SAMPLES`] samples of each symbol. Many tries share a start
/// state (every option that could not run at a decision records the same one, for every
/// skill), so each distinct state is described once.
///
/// # Errors
/// A [`ndarray::ShapeError`] when the skills' start states differ in width.
pub fn tried_symbols(
    befores: &[ArrayView2<'_, f64>],
    factors: &[Factor],
    symbols: &[SymbolGrounding],
) -> Result<Vec<Vec<Vec<usize>>>, ndarray::ShapeError> {
    let thinned: Vec<SymbolGrounding> = symbols.iter().map(|g| g.thinned(THIN_SAMPLES)).collect();
    let thin_index = SymbolIndex::new(factors, &thinned);
    let all = ndarray::concatenate(Axis(0), befores)?;
    let rows = pamdp_core::DistinctRows::new(all.view());
    let described: Vec<Vec<usize>> = (0..rows.distinct().nrows())
        .into_par_iter()
        .map(|k| {
            let s = rows.distinct().row(k).to_vec();
            (0..factors.len())
                .map(|f| thin_index.nearest(f, &s).unwrap_or(usize::MAX))
                .collect()
        })
        .collect();
    let mut of_row = rows.of_row().iter();
    Ok(befores
        .iter()
        .map(|b| {
            of_row
                .by_ref()
                .take(b.nrows())
                .map(|&k| described[k].clone())
                .collect()
        })
        .collect())
}

fn partition_operators(
    p: &PartitionInput<'_>,
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    params: &OperatorParams,
    seed: u64,
) -> Result<BuiltOperators, OperatorError> {
    let g = Grounding::of(p, factors, symbols);
    let combos = combinations(p, factors, symbols, &g, params);
    let mut accepted: Vec<Accepted> = Vec::new();
    let mut best: Option<(f64, &[usize])> = None;
    let mut vetoed = 0;
    for (c, pick) in &combos {
        let (c, pick) = (*c, pick.as_slice());
        let q = precondition_probability(
            p,
            factors,
            symbols,
            &g.relevant,
            pick,
            params.samples,
            rng::task_seed(seed, (p.index as u64) << 32 | c as u64),
        );
        if best.is_none_or(|(b, _)| q > b) {
            best = Some((q, pick));
        }
        let contradicted = g.seen_tries.get(pick).is_some_and(|&(own, n)| {
            let w = params.prior_tries;
            w.is_finite() && (own as f64 + w * q) / (n as f64 + w) < params.min_probability
        });
        if q >= params.min_probability && !contradicted {
            accepted.push(Accepted {
                first: c,
                pick: pick.iter().map(|&s| Some(s)).collect(),
                q: vec![q],
            });
        } else if q >= params.min_probability {
            vetoed += 1;
        }
    }
    let sizes: Vec<usize> = g.choices.iter().map(Vec::len).collect();
    let operators: Vec<Operator> = merge_dont_cares(accepted, &sizes, params.merge_tolerance)
        .into_iter()
        .filter_map(|a| operator_of(p, &g, symbols, &a, params))
        .collect();
    // A partition none of whose outcomes adds a symbol needs no operator.
    let matters = p.outcomes.iter().any(|o| !o.symbols.is_empty());
    let unbuilt = (operators.is_empty() && matters).then(|| Unbuilt {
        partition: p.index,
        best: best.map(|(q, _)| q),
        symbols: best.map_or_else(Vec::new, |(_, pick)| {
            pick.iter().map(|&s| SymbolId(s as u32)).collect()
        }),
        vetoed,
    });
    Ok(BuiltOperators {
        operators,
        unbuilt: unbuilt.into_iter().collect(),
    })
}

/// What a partition's operators are grounded in: the factors its precondition reads, their
/// symbols, the factors each outcome changes, the data's tries per symbol combination, and the
/// symbols of the factors it does not read that it was only seen to start in.
struct Grounding {
    /// The factors the precondition reads.
    relevant: Vec<usize>,
    /// Per relevant factor, its symbols.
    choices: Vec<Vec<usize>>,
    /// Per outcome, the factors it changes.
    changed: Vec<Vec<usize>>,
    /// Per combination of the relevant factors' symbols: (own, tries) in the data.
    seen_tries: std::collections::HashMap<Vec<usize>, (usize, usize)>,
    /// Per relevant factor, the symbols the partition's own start states show.
    started_in: Vec<std::collections::BTreeSet<usize>>,
    /// On the factors the classifier does not read, the one symbol each where every own start
    /// state lies.
    only_seen: Vec<usize>,
}

impl Grounding {
    fn of(p: &PartitionInput<'_>, factors: &[Factor], symbols: &[SymbolGrounding]) -> Self {
        let mut relevant: Vec<usize> = p
            .precondition
            .variables()
            .iter()
            .filter_map(|&v| factor_of(factors, v))
            .collect();
        relevant.sort_unstable();
        relevant.dedup();
        let choices: Vec<Vec<usize>> = relevant
            .iter()
            .map(|&f| {
                (0..symbols.len())
                    .filter(|&s| symbols[s].factor == f)
                    .collect()
            })
            .collect();
        let changed: Vec<Vec<usize>> = p
            .outcomes
            .iter()
            .map(|o| {
                o.symbols
                    .iter()
                    .map(|s| symbols[s.index()].factor)
                    .collect()
            })
            .collect();
        let mut seen_tries: std::collections::HashMap<Vec<usize>, (usize, usize)> =
            std::collections::HashMap::new();
        for t in &p.tries {
            let key: Vec<usize> = relevant
                .iter()
                .map(|&f| p.tried_symbols[t.start][f])
                .collect();
            let e = seen_tries.entry(key).or_default();
            e.0 += usize::from(t.own());
            e.1 += 1;
        }
        // Per factor, the symbols the partition's own start states show.
        let mut own_symbols: Vec<std::collections::BTreeSet<usize>> =
            vec![Default::default(); factors.len()];
        for t in p.tries.iter().filter(|t| t.own()) {
            for (f, seen) in own_symbols.iter_mut().enumerate() {
                seen.insert(p.tried_symbols[t.start][f]);
            }
        }
        // On a factor the classifier does not read, a partition whose every start state shows
        // one symbol has only been seen to run there: its operators require that symbol rather
        // than claim the skill works the same in situations the data never showed (the
        // make-coffee cup placed after the button was pressed: the data never placed a cup
        // after a press, so it cannot show that placing resets the switch).
        let only_seen: Vec<usize> = (0..factors.len())
            .filter(|f| !relevant.contains(f))
            .filter_map(|f| match own_symbols[f].iter().collect::<Vec<_>>()[..] {
                [&s] if s != usize::MAX => Some(s),
                _ => None,
            })
            .collect();
        // On a factor the classifier reads, only those symbols: away from them the classifier
        // answers with its prior, not with evidence (an RBF SVM's decision value far from
        // every support vector is its intercept), so no combination is grounded in a symbol
        // the partition never started in.
        let started_in = relevant.iter().map(|&f| own_symbols[f].clone()).collect();
        Self {
            relevant,
            choices,
            changed,
            seen_tries,
            started_in,
            only_seen,
        }
    }

    /// The index of a combination in the product of every symbol of every relevant factor
    /// (which names the operator).
    fn index_of(&self, pick: &[usize]) -> usize {
        pick.iter().zip(&self.choices).fold(0, |c, (s, ch)| {
            c * ch.len() + ch.iter().position(|x| x == s).unwrap_or(0)
        })
    }
}

/// The combinations to try, each with its index in the product of every symbol of every
/// relevant factor ([`Grounding::index_of`]): the product of the symbols the partition started
/// in, in full, when it has at most `max_combinations`; otherwise every distinct combination
/// its start states show (all of them, not a sample). Either way, each is on symbols the
/// partition started in. Sorted by index.
fn combinations(
    p: &PartitionInput<'_>,
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    g: &Grounding,
    params: &OperatorParams,
) -> Vec<(usize, Vec<usize>)> {
    let support: Vec<Vec<usize>> = g
        .choices
        .iter()
        .zip(&g.started_in)
        .map(|(ch, seen)| {
            ch.iter()
                .copied()
                .filter(|s| p.tries.is_empty() || seen.contains(s))
                .collect()
        })
        .collect();
    let product: usize = support
        .iter()
        .try_fold(1usize, |n, ch| n.checked_mul(ch.len()))
        .unwrap_or(usize::MAX);
    let mut combos: Vec<(usize, Vec<usize>)> = if product <= params.max_combinations {
        (0..product)
            .map(|c| {
                let mut k = c;
                let mut pick = vec![0usize; support.len()];
                for (d, ch) in support.iter().enumerate().rev() {
                    pick[d] = ch[k % ch.len()];
                    k /= ch.len();
                }
                (g.index_of(&pick), pick)
            })
            .collect()
    } else {
        tracing::debug!(
            partition = p.index,
            product,
            "too many symbol combinations; trying those the start states show"
        );
        let mut seen = shown_combinations(p, factors, symbols, &g.relevant);
        seen.sort();
        seen.dedup();
        seen.into_iter()
            .map(|pick| (g.index_of(&pick), pick))
            .collect()
    };
    combos.sort();
    combos
}

/// The combinations of the relevant factors' symbols the partition's own start states show:
/// from its tries when known, otherwise read from its start states.
fn shown_combinations(
    p: &PartitionInput<'_>,
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    relevant: &[usize],
) -> Vec<Vec<usize>> {
    if p.tries.is_empty() {
        let index = SymbolIndex::new(factors, symbols);
        p.start_states
            .outer_iter()
            .map(|s| {
                let s = s.to_vec();
                relevant
                    .iter()
                    .filter_map(|&f| index.nearest(f, &s))
                    .collect::<Vec<usize>>()
            })
            .filter(|pick| pick.len() == relevant.len())
            .collect()
    } else {
        p.tries
            .iter()
            .filter(|t| t.own())
            .map(|t| {
                relevant
                    .iter()
                    .map(|&f| p.tried_symbols[t.start][f])
                    .collect()
            })
            .filter(|pick: &Vec<usize>| pick.iter().all(|&s| s != usize::MAX))
            .collect()
    }
}

/// The operator of one accepted (merged) combination, `None` when none of its outcomes adds a
/// symbol with a positive probability.
fn operator_of(
    p: &PartitionInput<'_>,
    g: &Grounding,
    symbols: &[SymbolGrounding],
    a: &Accepted,
    params: &OperatorParams,
) -> Option<Operator> {
    let q = a.q.iter().sum::<f64>() / a.q.len() as f64;
    let holds = |t: &Try| combination_holds(p, &g.relevant, &a.pick, &g.only_seen, t);
    let theta_range = if params.narrow_theta {
        narrowed_range(p, &holds).unwrap_or_else(|| p.theta_range.clone())
    } else {
        p.theta_range.clone()
    };
    let (probabilities, tries) = outcome_probabilities(p, &theta_range, &holds, q, params);
    let outcomes = p
        .outcomes
        .iter()
        .zip(&g.changed)
        .zip(&probabilities)
        .filter(|((o, _), pk)| !o.symbols.is_empty() && **pk > 0.0)
        .map(|((o, fs), &pk)| Outcome {
            probability: Probability::clamped(pk),
            add: o.symbols.clone(),
            delete: (0..symbols.len())
                .filter(|&s| {
                    fs.contains(&symbols[s].factor) && !o.symbols.contains(&SymbolId(s as u32))
                })
                .map(|s| SymbolId(s as u32))
                .collect(),
            reward: o.reward,
        })
        .collect::<Vec<_>>();
    if outcomes.is_empty() {
        return None;
    }
    Some(Operator {
        name: format!("p{}-c{}", p.index, a.first),
        skill: p.skill,
        theta_range,
        precondition: a
            .pick
            .iter()
            .flatten()
            .chain(&g.only_seen)
            .map(|&s| Literal::pos(SymbolId(s as u32)))
            .collect(),
        outcomes,
        partitions: vec![p.index as u32],
        tries: u32::try_from(tries).unwrap_or(u32::MAX),
    })
}

/// The probability of each of the partition's outcomes when the operator runs as a plan runs
/// it: in a state its precondition accepts (`holds`), θ drawn from its range `range` (the
/// partition's, or narrower: [`OperatorParams::narrow_theta`]).
///
/// The data's tries in those states with θ in the range (and the tries there where the skill
/// could not run) are counted per outcome, and the classifier's estimate, q times the
/// outcome's share of the partition, is a prior worth `outcome_prior_tries` of them: with n such tries
/// and c_k followed by outcome k, P_k = (c_k + w·q·share_k) / (n + w) (the posterior mean
/// under a Dirichlet prior). With no tries this is q·share_k; with many, the share of the
/// tries that had the outcome. The classifier alone is not enough: a Platt probability stays
/// below 1 even where the skill never failed (on the make-coffee task each step's is about 0.9,
/// so a four-step plan that always works was predicted 0.70), and a partition's outcome shares
/// are over its whole θ range, not over the narrower range the θ search chose.
///
/// Returns the probabilities and n.
fn outcome_probabilities(
    p: &PartitionInput<'_>,
    range: &ThetaRange,
    holds: &dyn Fn(&Try) -> bool,
    q: f64,
    params: &OperatorParams,
) -> (Vec<f64>, usize) {
    let prior: Vec<f64> = p.outcomes.iter().map(|o| q * o.probability).collect();
    let w = params.outcome_prior_tries;
    if p.tries.is_empty() || !w.is_finite() {
        return (prior, 0);
    }
    let within =
        |t: &Try| t.in_range && (range == &p.theta_range || !t.ran || theta_in(p, t, range));
    let mut counts = vec![0usize; p.outcomes.len()];
    let mut n = 0usize;
    for t in p.tries.iter().filter(|t| within(t) && holds(t)) {
        n += 1;
        if let Some(k) = t.outcome
            && let Some(c) = counts.get_mut(k)
        {
            *c += 1;
        }
    }
    let probabilities = counts
        .iter()
        .zip(&prior)
        .map(|(&c, &pk)| (c as f64 + w * pk) / (n as f64 + w))
        .collect();
    (probabilities, n)
}

/// Whether a try started in the operator's situation: the combination's symbol on each
/// relevant factor it names, and the symbols the partition was only seen to start in.
fn combination_holds(
    p: &PartitionInput<'_>,
    relevant: &[usize],
    pick: &[Option<usize>],
    only_seen: &[usize],
    t: &Try,
) -> bool {
    let symbols = &p.tried_symbols[t.start];
    relevant
        .iter()
        .zip(pick)
        .all(|(&f, s)| s.is_none_or(|s| symbols[f] == s))
        && only_seen.iter().all(|&s| symbols.contains(&s))
}

/// Whether the try's θ lies in `range` (false when its θ is not known).
fn theta_in(p: &PartitionInput<'_>, t: &Try, range: &ThetaRange) -> bool {
    t.start < p.thetas.nrows() && range.contains_row(p.thetas.row(t.start))
}

/// The partition's θ range narrowed to where the tries in the operator's situation (θ in the
/// range, the skill ran) had one of the partition's outcomes ([`crate::narrow`]); `None` when
/// nothing moves or θ is not known.
fn narrowed_range(p: &PartitionInput<'_>, holds: &dyn Fn(&Try) -> bool) -> Option<ThetaRange> {
    let d = p.theta_range.dim();
    if d == 0 || p.thetas.ncols() != d || p.thetas.nrows() == 0 {
        return None;
    }
    let tries: Vec<(Vec<f64>, bool)> = p
        .tries
        .iter()
        .filter(|t| t.ran && t.in_range && t.start < p.thetas.nrows() && holds(t))
        .map(|t| (p.thetas.row(t.start).to_vec(), t.own()))
        .collect();
    crate::narrow::narrow_to_tries(&p.theta_range, &tries)
}

/// An accepted precondition: one symbol per relevant factor, or `None` where every symbol of
/// the factor is accepted alike; the estimates of the combinations it stands for.
#[derive(Clone, Debug, PartialEq)]
struct Accepted {
    /// The index of its first combination (names the operator).
    first: usize,
    pick: Vec<Option<usize>>,
    q: Vec<f64>,
}

/// Merges accepted combinations that differ only in one factor, when every symbol of that
/// factor is accepted with estimates within `tolerance` of each other: the classifier does not
/// care which of the factor's symbols holds, and since one of them always holds, the factor
/// leaves the precondition. Factor by factor, in order, so the result is deterministic. This
/// is what keeps an exhaustive grounding small: an operator per distinct precondition, not per
/// combination of symbols the classifier ignores.
fn merge_dont_cares(mut accepted: Vec<Accepted>, sizes: &[usize], tolerance: f64) -> Vec<Accepted> {
    for (d, &size) in sizes.iter().enumerate() {
        if size < 2 {
            continue;
        }
        let mut groups: std::collections::BTreeMap<Vec<Option<usize>>, Vec<usize>> =
            Default::default();
        for (i, a) in accepted.iter().enumerate() {
            if a.pick[d].is_some() {
                let mut key = a.pick.clone();
                key[d] = None;
                groups.entry(key).or_default().push(i);
            }
        }
        let mut gone = vec![false; accepted.len()];
        let mut merged = Vec::new();
        for (key, members) in groups {
            if members.len() != size {
                continue;
            }
            let qs: Vec<f64> = members
                .iter()
                .flat_map(|&i| accepted[i].q.clone())
                .collect();
            let (lo, hi) = qs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &q| {
                    (l.min(q), h.max(q))
                });
            if hi - lo > tolerance {
                continue;
            }
            for &i in &members {
                gone[i] = true;
            }
            merged.push(Accepted {
                first: members
                    .iter()
                    .map(|&i| accepted[i].first)
                    .min()
                    .unwrap_or(0),
                pick: key,
                q: qs,
            });
        }
        accepted = accepted
            .into_iter()
            .zip(gone)
            .filter_map(|(a, g)| (!g).then_some(a))
            .chain(merged)
            .collect();
        accepted.sort_by_key(|a| a.first);
    }
    accepted
}

/// Mean Pre(o, s) over `n` states: the reference state with each relevant factor's variables
/// replaced by a sample drawn from the chosen symbol's grounding set.
fn precondition_probability(
    p: &PartitionInput<'_>,
    factors: &[Factor],
    symbols: &[SymbolGrounding],
    relevant: &[usize],
    pick: &[usize],
    n: usize,
    seed: u64,
) -> f64 {
    let mut r = rng::rng(seed);
    let mut states = ndarray::Array2::zeros((n, p.reference_state.len()));
    for mut s in states.outer_iter_mut() {
        s.assign(&ndarray::ArrayView1::from(&p.reference_state));
        for (&f, &sym) in relevant.iter().zip(pick) {
            let g = &symbols[sym];
            if g.samples.nrows() == 0 {
                continue;
            }
            let row = g.samples.row(r.random_range(0..g.samples.nrows()));
            for (&v, &x) in factors[f].variables.iter().zip(row.iter()) {
                s[v] = x;
            }
        }
    }
    p.precondition
        .probabilities(states.view())
        .mean()
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use ndarray::{ArrayView1, array};
    use pamdp_core::{PreconditionModel, SkillId, ThetaRange};

    /// Factor 0 = {x}, factor 1 = {y}. Symbols: 0 "x≈0", 1 "x≈2", 2 "y≈0", 3 "y≈5".
    fn two_factors() -> (Vec<Factor>, Vec<SymbolGrounding>) {
        let factors = vec![Factor { variables: vec![0] }, Factor { variables: vec![1] }];
        let g = |f, v: f64| SymbolGrounding {
            factor: f,
            samples: array![[v], [v + 0.1]],
            sources: vec![],
        };
        (factors, vec![g(0, 0.0), g(0, 2.0), g(1, 0.0), g(1, 5.0)])
    }

    /// Pre(s) = 1 when variable 0 is below 1, else 0.
    #[derive(Debug)]
    struct Below1;
    impl PreconditionModel for Below1 {
        fn variables(&self) -> &[usize] {
            &[0]
        }
        fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
            f64::from(u8::from(s[0] < 1.0))
        }
    }

    /// Pre(s) = 1 everywhere, reading the variables given.
    #[derive(Debug)]
    struct Always(&'static [usize]);
    impl PreconditionModel for Always {
        fn variables(&self) -> &[usize] {
            self.0
        }
        fn probability(&self, _: ArrayView1<'_, f64>) -> f64 {
            1.0
        }
    }

    /// A try from start `start` with θ in range, followed by the partition's one outcome when
    /// `own`.
    fn try_at(start: usize, own: bool) -> Try {
        Try {
            start,
            outcome: own.then_some(0),
            in_range: true,
            ran: true,
        }
    }

    /// A partition of skill 0 with precondition `pre`, whose one outcome makes symbol 1
    /// (x≈2) true, with the data's tries given.
    fn tried_partition<'a>(
        pre: &'a dyn PreconditionModel,
        start_states: ndarray::Array2<f64>,
        tried_symbols: &'a [Vec<usize>],
        tries: Vec<Try>,
    ) -> PartitionInput<'a> {
        PartitionInput {
            index: 0,
            skill: SkillId(0),
            theta_range: ThetaRange::empty(),
            precondition: pre,
            reference_state: vec![0.0, 0.0],
            outcomes: vec![OutcomeSymbols {
                probability: 1.0,
                symbols: vec![SymbolId(1)],
                reward: 0.0,
            }],
            start_states,
            tried_symbols,
            tries,
            thetas: ArrayView2::from_shape((0, 0), &[]).unwrap(),
        }
    }

    #[test]
    fn the_data_vetoes_a_combination_where_the_skill_was_tried_and_did_other_things() {
        let (factors, symbols) = two_factors();
        let pre = Always(&[0]);
        // Tries in symbols (x symbol, y symbol). The partition started 30 times at x≈0 and
        // twice at x≈2, always at y≈0; at x≈2 the skill was also tried `n` times with other
        // outcomes.
        let tried: Vec<Vec<usize>> = vec![vec![0, 2], vec![1, 2], vec![1, 3]];
        let ops_with = |own_at_2: usize, n: usize| {
            let mut tries = vec![try_at(0, true); 30];
            tries.extend(std::iter::repeat_n(try_at(1, true), own_at_2));
            tries.extend(std::iter::repeat_n(try_at(1, false), n));
            let input = tried_partition(&pre, array![[0.05, 0.0]], &tried, tries);
            build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1)
                .unwrap()
                .operators
        };
        let pre_of = |ops: &[Operator]| {
            assert_eq!(ops.len(), 1, "{ops:?}");
            ops[0].precondition.clone()
        };
        // 30 other outcomes at x≈2: (2 + 5·1) / (32 + 5) = 0.19 < 0.25, so only x≈0 is
        // grounded; y, which the classifier does not read, was y≈0 at every start: required.
        assert_eq!(
            pre_of(&ops_with(2, 30)),
            vec![Literal::pos(SymbolId(0)), Literal::pos(SymbolId(2))]
        );
        // 3 are too few to overrule the classifier: (2 + 5) / (5 + 5) = 0.7. Both x symbols
        // are accepted alike, so the operator does not read x.
        assert_eq!(pre_of(&ops_with(2, 3)), vec![Literal::pos(SymbolId(2))]);
        // Never started at x≈2: not grounded there, whatever the classifier says.
        assert_eq!(
            pre_of(&ops_with(0, 0)),
            vec![Literal::pos(SymbolId(0)), Literal::pos(SymbolId(2))]
        );
        // A prior worth no tries is refused.
        assert!(
            OperatorParams {
                prior_tries: 0.0,
                ..OperatorParams::default()
            }
            .check()
            .is_err()
        );
    }

    #[test]
    fn operators_follow_the_classifier_and_delete_conflicting_symbols() {
        let (factors, symbols) = two_factors();
        let pre = Below1;
        let input = PartitionInput {
            index: 3,
            skill: SkillId(0),
            theta_range: ThetaRange::interval(0.2, 0.4).unwrap(),
            precondition: &pre,
            reference_state: vec![0.0, 0.0],
            start_states: array![[0.05, 0.0], [0.1, 0.0]],
            tried_symbols: &[],
            tries: vec![],
            thetas: ArrayView2::from_shape((0, 0), &[]).unwrap(),
            // With probability 0.75 x becomes ≈2 and y ≈5; otherwise nothing changes.
            outcomes: vec![
                OutcomeSymbols {
                    probability: 0.75,
                    symbols: vec![SymbolId(1), SymbolId(3)],
                    reward: -1.0,
                },
                OutcomeSymbols {
                    probability: 0.25,
                    symbols: vec![],
                    reward: -1.0,
                },
            ],
        };
        let ops = build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 9)
            .unwrap()
            .operators;
        // Only the combination with x≈0 passes the classifier.
        assert_eq!(ops.len(), 1);
        let op = &ops[0];
        assert_eq!(op.name, "p3-c0");
        assert_eq!(op.precondition, vec![Literal::pos(SymbolId(0))]);
        assert_eq!(op.outcomes.len(), 1);
        assert_eq!(op.outcomes[0].probability.get(), 0.75);
        assert_eq!(op.outcomes[0].add, vec![SymbolId(1), SymbolId(3)]);
        assert_eq!(op.outcomes[0].delete, vec![SymbolId(0), SymbolId(2)]);
        assert_eq!(op.partitions, vec![3]);
    }

    /// The catapult's case at 10⁶ shots: from the operator's situation the effect starts a
    /// little inside the partition's range. The tries there that did something else are cut
    /// off the operator's range and no longer count against it; `narrow_theta: false` keeps
    /// the partition's range and its failures.
    #[test]
    fn an_operator_range_leaves_out_a_failing_edge_of_its_tries() {
        let (factors, symbols) = two_factors();
        let pre = Always(&[0]);
        let tried: Vec<Vec<usize>> = vec![vec![0, 2]; 200];
        // θ = 0.5 + i/400 for try i; the first 8 did something else.
        let theta: Vec<f64> = (0..200).map(|i| 0.5 + i as f64 / 400.0).collect();
        let thetas = ArrayView2::from_shape((200, 1), &theta).unwrap();
        let tries: Vec<Try> = (0..200).map(|i| try_at(i, i >= 8)).collect();
        let mut input = tried_partition(&pre, array![[0.05, 0.0]], &tried, tries);
        input.theta_range = ThetaRange::interval(0.5, 1.0).unwrap();
        input.thetas = thetas;
        let build = |narrow_theta| {
            let params = OperatorParams {
                narrow_theta,
                ..Default::default()
            };
            build_operators(std::slice::from_ref(&input), &factors, &symbols, &params, 1)
                .unwrap()
                .operators
        };
        let narrowed = build(true);
        assert_eq!(narrowed.len(), 1);
        assert_eq!(narrowed[0].theta_range.lower(), &[0.52]);
        assert_eq!(narrowed[0].theta_range.upper(), &[1.0]);
        assert_eq!(narrowed[0].tries, 192);
        // (192 + 1·q) / (192 + 1) with q = 1.
        assert_eq!(narrowed[0].outcomes[0].probability.get(), 1.0);
        let whole = build(false);
        assert_eq!(whole[0].theta_range, input.theta_range);
        assert_eq!(whole[0].tries, 200);
        assert!((whole[0].outcomes[0].probability.get() - 193.0 / 201.0).abs() < 1e-12);
    }

    #[test]
    fn beyond_max_combinations_only_the_observed_ones_are_tried() {
        let (factors, symbols) = two_factors();
        let pre = Always(&[0, 1]);
        // Every start had x ≈ 0 and y ≈ 5: one combination of the four.
        let input = tried_partition(&pre, array![[0.02, 5.01], [0.07, 4.98]], &[], vec![]);
        let all = build_operators(
            std::slice::from_ref(&input),
            &factors,
            &symbols,
            &OperatorParams::default(),
            1,
        )
        .unwrap()
        .operators;
        // All four combinations are accepted alike: neither factor matters, so one operator
        // with no precondition stands for them.
        assert_eq!(all.len(), 1);
        assert!(all[0].precondition.is_empty());
        let params = OperatorParams {
            max_combinations: 2,
            ..Default::default()
        };
        let seen = build_operators(&[input], &factors, &symbols, &params, 1)
            .unwrap()
            .operators;
        assert_eq!(seen.len(), 1);
        assert_eq!(
            seen[0].precondition,
            vec![Literal::pos(SymbolId(0)), Literal::pos(SymbolId(3))]
        );
    }

    #[test]
    fn past_the_cap_every_start_of_the_data_counts_not_a_sample() {
        let (factors, symbols) = two_factors();
        let pre = Always(&[0, 1]);
        // The partition started at (x≈0, y≈5) 100 times, then once at (x≈2, y≈0), and its
        // first start states show only the first: the tries decide, all of them.
        let tried: Vec<Vec<usize>> = vec![vec![0, 3], vec![1, 2]];
        let mut tries = vec![try_at(0, true); 100];
        tries.push(try_at(1, true));
        let input = |max_combinations| {
            let starts = array![[0.02, 5.01], [0.07, 4.98]];
            let input = tried_partition(&pre, starts, &tried, tries.clone());
            let params = OperatorParams {
                max_combinations,
                ..Default::default()
            };
            build_operators(&[input], &factors, &symbols, &params, 1)
                .unwrap()
                .operators
        };
        // Within the cap the four combinations of the symbols it started in are tried, all are
        // accepted alike, and one operator reads neither factor.
        let within = input(4096);
        assert_eq!(within.len(), 1);
        assert!(within[0].precondition.is_empty());
        // The 2 × 2 product exceeds a cap of 3: the two distinct combinations of all 101
        // starts are tried (the first start states alone show one), and they differ in both
        // factors, so each is an operator.
        let pre: Vec<_> = input(3).iter().map(|o| o.precondition.clone()).collect();
        assert_eq!(
            pre,
            vec![
                vec![Literal::pos(SymbolId(0)), Literal::pos(SymbolId(3))],
                vec![Literal::pos(SymbolId(1)), Literal::pos(SymbolId(2))],
            ]
        );
    }

    #[test]
    fn outcome_probabilities_are_the_tries_in_range_with_the_classifier_as_prior() {
        let (factors, symbols) = two_factors();
        let pre = Always(&[0]);
        let tried: Vec<Vec<usize>> = vec![vec![0, 2], vec![1, 2]];
        let at = |start: usize, own: bool, in_range: bool| Try {
            start,
            outcome: own.then_some(0),
            in_range,
            ran: true,
        };
        // At x≈0: 10 tries in range with the outcome, 2 in range without (the skill did
        // something else, or could not run), and 5 with the outcome but θ outside the range,
        // which say nothing of the operator's range.
        let mut tries = vec![at(0, true, true); 10];
        tries.extend([at(0, false, true); 2]);
        tries.extend([at(0, true, false); 5]);
        let input = tried_partition(&pre, array![[0.05, 0.0]], &tried, tries);
        let ops = build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1)
            .unwrap()
            .operators;
        assert_eq!(ops.len(), 1, "{ops:?}");
        // (10 + 1 · q · share) / (12 + 1) with q = 1 and share = 1.
        let p = ops[0].outcomes[0].probability.get();
        assert!((p - 11.0 / 13.0).abs() < 1e-12, "{p}");
        // The operator says how many tries it was counted from: the 12 in range.
        assert_eq!(ops[0].tries, 12);
        // A prior worth infinitely many tries is the classifier's estimate alone.
        let trusting = OperatorParams {
            outcome_prior_tries: f64::INFINITY,
            ..OperatorParams::default()
        };
        let tries = vec![at(0, true, true), at(0, false, true)];
        let input = tried_partition(&pre, array![[0.05, 0.0]], &tried, tries);
        let ops = build_operators(&[input], &factors, &symbols, &trusting, 1)
            .unwrap()
            .operators;
        assert_eq!(ops[0].outcomes[0].probability.get(), 1.0);
        assert_eq!(ops[0].tries, 0, "nothing counted");
        for bad in [0.0, -1.0, f64::NAN] {
            let params = OperatorParams {
                outcome_prior_tries: bad,
                ..OperatorParams::default()
            };
            let err = params.check().unwrap_err().to_string();
            assert!(err.contains("outcome_prior_tries"), "{err}");
        }
    }

    #[test]
    fn a_factor_the_classifier_ignores_leaves_the_precondition() {
        // Pre reads x and y but accepts x < 1 whatever y is: two operators' worth of
        // combinations (x≈0 with y≈0 and with y≈5) become one operator on x≈0 alone.
        let (factors, symbols) = two_factors();
        #[derive(Debug)]
        struct XBelow1;
        impl PreconditionModel for XBelow1 {
            fn variables(&self) -> &[usize] {
                &[0, 1]
            }
            fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
                f64::from(u8::from(s[0] < 1.0))
            }
        }
        let input = PartitionInput {
            index: 0,
            skill: SkillId(0),
            theta_range: ThetaRange::empty(),
            precondition: &XBelow1,
            reference_state: vec![0.0, 0.0],
            outcomes: vec![OutcomeSymbols {
                probability: 1.0,
                symbols: vec![SymbolId(1)],
                reward: 0.0,
            }],
            start_states: array![[0.0, 0.0]],
            tried_symbols: &[],
            tries: vec![],
            thetas: ArrayView2::from_shape((0, 0), &[]).unwrap(),
        };
        let ops = build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1)
            .unwrap()
            .operators;
        assert_eq!(ops.len(), 1);
        assert_eq!(ops[0].precondition, vec![Literal::pos(SymbolId(0))]);
        assert_eq!(ops[0].name, "p0-c0");
        assert_eq!(ops[0].outcomes[0].probability.get(), 1.0);
    }

    /// Pre(s) = 1 when variable 0 lies in [0.45, 0.55]: a spot inside a spread symbol.
    #[derive(Debug)]
    struct Spot;
    impl PreconditionModel for Spot {
        fn variables(&self) -> &[usize] {
            &[0]
        }
        fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
            f64::from(u8::from((0.45..=0.55).contains(&s[0])))
        }
    }

    #[test]
    fn a_partition_that_matters_without_an_operator_is_named_with_why() {
        let factors = vec![Factor { variables: vec![0] }, Factor { variables: vec![1] }];
        // x ≈ 0.0, 0.1, …, 0.9 (one symbol over the spread), x ≈ 2, y ≈ 0.
        let spread = ndarray::Array2::from_shape_fn((10, 1), |(i, _)| 0.1 * i as f64);
        let symbols = vec![
            SymbolGrounding {
                factor: 0,
                samples: spread,
                sources: vec![],
            },
            SymbolGrounding {
                factor: 0,
                samples: array![[2.0], [2.1]],
                sources: vec![],
            },
            SymbolGrounding {
                factor: 1,
                samples: array![[0.0], [0.1]],
                sources: vec![],
            },
        ];
        let tried: Vec<Vec<usize>> = vec![vec![0, 2]];
        // The skill runs only on the spot, one sample in ten of its symbol: q ≈ 0.1 < 0.25.
        let input = tried_partition(&Spot, array![[0.5, 0.0]], &tried, vec![try_at(0, true); 4]);
        let built =
            build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1).unwrap();
        assert!(built.operators.is_empty());
        assert_eq!(built.unbuilt.len(), 1, "{:?}", built.unbuilt);
        let u = &built.unbuilt[0];
        assert_eq!((u.partition, u.vetoed), (0, 0));
        assert_eq!(u.symbols, vec![SymbolId(0)]);
        assert!(u.best.is_some_and(|b| b > 0.0 && b < 0.25), "{:?}", u.best);

        // The classifier accepts x ≈ 0 everywhere, but of 41 tries there only one ran into the
        // partition: (1 + 5·1) / (41 + 5) = 0.13 < 0.25, vetoed.
        let mut tries = vec![try_at(0, true)];
        tries.extend(std::iter::repeat_n(try_at(0, false), 40));
        let input = tried_partition(&Always(&[0]), array![[0.05, 0.0]], &tried, tries);
        let built =
            build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1).unwrap();
        assert!(built.operators.is_empty());
        assert_eq!(built.unbuilt.len(), 1);
        assert_eq!(
            (built.unbuilt[0].best, built.unbuilt[0].vetoed),
            (Some(1.0), 1)
        );

        // A partition none of whose outcomes adds a symbol needs no operator: not named.
        let mut input = tried_partition(&Spot, array![[0.5, 0.0]], &tried, vec![try_at(0, true)]);
        input.outcomes[0].symbols.clear();
        let built =
            build_operators(&[input], &factors, &symbols, &OperatorParams::default(), 1).unwrap();
        assert!(built.operators.is_empty() && built.unbuilt.is_empty());
    }

    #[test]
    fn bad_params_are_refused() {
        for p in [
            OperatorParams {
                min_probability: 1.5,
                ..Default::default()
            },
            OperatorParams {
                samples: 0,
                ..Default::default()
            },
            OperatorParams {
                max_combinations: 0,
                ..Default::default()
            },
            OperatorParams {
                merge_tolerance: -0.1,
                ..Default::default()
            },
        ] {
            assert!(matches!(p.check(), Err(OperatorError::Params(_))));
        }
    }
}
