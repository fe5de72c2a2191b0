//! Option partitioning as in the JAIR pipeline (Konidaris, Kaelbling & Lozano-Pérez 2018, §4;
//! the authors' `partition.py`): cut a skill's samples into partitions within which the
//! subgoal property Im(o, Z) = Eff(o) (paper §II-B) approximately holds.
//!
//! 1. Group the samples by effect mask (the variables that changed).
//! 2. Within each group, cluster the next states on the mask with DBSCAN; noise is dropped.
//! 3. Compare each new cluster with every cluster kept so far by clustering their start states
//!    together: the start states that fall in a DBSCAN cluster shared by both are split out of
//!    either cluster into a cluster of their own, when only part of that cluster is shared.
//! 4. Merge clusters whose start states form one cluster: when DBSCAN finds no more clusters in
//!    the union of two clusters' start states than in the larger count of either alone. Each
//!    merged group is a partition whose outcomes are its effect clusters, with probabilities
//!    from their sample counts; pieces of one effect cluster in one partition are one outcome.
//!
//! One departure from `partition.py`: a cluster whose start states are too few to form a
//! DBSCAN cluster of their own (zero clusters alone) passes the merge test against every other
//! cluster there, and so chains unrelated partitions together. Here such a cluster joins only
//! the first cluster whose start states take in all of its own (it stays alone if none does).

use ndarray::{Array2, Axis};
use pamdp_core::{PartitionOutcome, Probability, SkillData};

use rayon::prelude::*;

use crate::kd_tree::KdTree;
use crate::{Clustering, Dbscan, PartitionError, Result};

/// Points per leaf of the kd-tree that finds a big mask group's samples near a small one's.
const NEAR_LEAF_SIZE: usize = 16;

/// One effect cluster: samples (indices into the [`SkillData`]) with one mask and one cluster of
/// masked next states.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EffectCluster {
    /// Sample indices, ascending.
    pub samples: Vec<usize>,
    /// The variables the effect changes, ascending.
    pub mask: Vec<usize>,
    /// The effect cluster it is (part of): pieces split off one cluster share it, and pieces
    /// that end in one partition are one outcome again.
    pub origin: usize,
}

/// A partition found by option partitioning, before it is given a θ range.
#[derive(Clone, Debug, PartialEq)]
pub struct SubgoalPartition {
    /// All its samples (indices into the [`SkillData`]), ascending.
    pub samples: Vec<usize>,
    /// Its effect clusters with their shares of the samples; the probabilities sum to 1.
    pub outcomes: Vec<PartitionOutcome>,
}

/// Option partitioning with validated parameters; build it with
/// [`OptionParams::check`](crate::OptionParams::check).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionPartitioner {
    effect: Dbscan,
    start: Dbscan,
    mask_tolerance: f64,
    noise_sigmas: f64,
}

impl OptionPartitioner {
    pub(crate) fn from_checked(
        effect: Dbscan,
        start: Dbscan,
        mask_tolerance: f64,
        noise_sigmas: f64,
    ) -> Self {
        Self {
            effect,
            start,
            mask_tolerance,
            noise_sigmas,
        }
    }

    /// The DBSCAN used on effects.
    pub fn effect_dbscan(&self) -> Dbscan {
        self.effect
    }

    /// The DBSCAN used on start states.
    pub fn start_dbscan(&self) -> Dbscan {
        self.start
    }

    /// Partitions the samples `subset` (indices into `data`) of one skill: steps 1–4 of the
    /// module docs.
    ///
    /// # Errors
    /// [`PartitionError::Empty`] for an empty subset, [`PartitionError::NonFinite`] for a NaN
    /// in a start or next state, [`PartitionError::AllNoise`] when every sample is effect noise.
    pub fn partition(&self, data: &SkillData, subset: &[usize]) -> Result<Vec<SubgoalPartition>> {
        let clusters = self.effect_clusters(data, subset)?;
        if clusters.is_empty() {
            let p = self.effect.params();
            return Err(PartitionError::AllNoise {
                what: format!("effects of {}", data.skill),
                samples: subset.len(),
                eps: p.eps,
                min_samples: p.min_samples,
            });
        }
        self.split_and_merge(data, clusters)
    }

    /// Steps 1–2: the effect clusters of `subset`, grouped by mask in order of first appearance
    /// and numbered within a mask as DBSCAN numbers them. A mask with no variables (nothing
    /// changed) is one cluster when it has at least `min_samples` samples.
    ///
    /// # Errors
    /// As [`OptionPartitioner::partition`], except that all noise gives an empty list.
    pub fn effect_clusters(
        &self,
        data: &SkillData,
        subset: &[usize],
    ) -> Result<Vec<EffectCluster>> {
        let _span = tracing::debug_span!("effect_clusters", samples = subset.len()).entered();
        if subset.is_empty() {
            return Err(PartitionError::Empty {
                what: format!("samples of {}", data.skill),
            });
        }
        crate::check_skill_data(data)?;
        let thresholds = self.mask_thresholds(data);
        let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
        for &i in subset {
            let mask = mask_with(data, i, &thresholds);
            match groups.iter_mut().find(|(m, _)| *m == mask) {
                Some((_, members)) => members.push(i),
                None => groups.push((mask, vec![i])),
            }
        }
        // Whether, over a group's samples, variable v moves only as noise does: its mean change
        // is within two standard errors of zero.
        let noise_only = |members: &[usize], v: usize| {
            let d: Vec<f64> = members
                .iter()
                .map(|&i| data.after[[i, v]] - data.before[[i, v]])
                .collect();
            let n = d.len() as f64;
            if n < 2.0 {
                return false;
            }
            let mean = d.iter().sum::<f64>() / n;
            let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
            mean.abs() <= 2.0 * (var / n).sqrt()
        };
        // The samples of `big` whose next state, on `mask`, lies within the effect clustering's
        // ε of some next state of `small`: the part of a big group a small one could be. A
        // kd-tree over the small group's next states answers each big sample's question (is
        // any within ε?) with the same arithmetic as testing every pair, which at 10⁶ samples
        // (small groups of thousands against big ones of 10⁵) took most of this step.
        let eps2 = self.effect.params().eps.powi(2);
        let near = |small: &[usize], mask: &[usize], big: &[usize]| -> Vec<usize> {
            let points = data.after.select(Axis(0), small).select(Axis(1), mask);
            let tree = KdTree::build(points.view(), NEAR_LEAF_SIZE);
            let mut q = vec![0.0; mask.len()];
            big.iter()
                .copied()
                .filter(|&b| {
                    for (x, &v) in q.iter_mut().zip(mask) {
                        *x = data.after[[b, v]];
                    }
                    tree.reaches(&q, eps2, 1)
                })
                .collect()
        };
        let groups =
            absorb_small_masks(groups, self.effect.params().min_samples, &noise_only, &near);
        let mut out = Vec::new();
        for (mask, members) in groups {
            if mask.is_empty() {
                if members.len() >= self.effect.params().min_samples {
                    out.push(EffectCluster {
                        samples: members,
                        mask,
                        origin: out.len(),
                    });
                }
                continue;
            }
            let next = data.after.select(Axis(0), &members).select(Axis(1), &mask);
            let clustering = self.effect.fit(next.view())?;
            for cluster in clustering.clusters() {
                let mut samples: Vec<usize> = cluster.iter().map(|&k| members[k]).collect();
                samples.sort_unstable();
                out.push(EffectCluster {
                    samples,
                    mask: mask.clone(),
                    origin: out.len(),
                });
            }
        }
        Ok(out)
    }

    /// The effect mask of sample `i`: the variables whose change exceeds the tolerance
    /// relative to the variable's own spread ([`OptionPartitioner::mask_thresholds`]). This
    /// computes the spreads anew; to mask many samples, compute the thresholds once.
    pub fn mask(&self, data: &SkillData, i: usize) -> Vec<usize> {
        mask_with(data, i, &self.mask_thresholds(data))
    }

    /// Per state variable, the change a sample must exceed for the variable to be in its effect
    /// mask: the tolerance times the variable's standard deviation over all start and next
    /// states of `data`, or `noise_sigmas` times its measurement noise
    /// ([`SkillData::noise`]), whichever is larger. Relative to each variable's own spread, so
    /// the same tolerance serves lengths in kilometres and angles in degrees; above the noise,
    /// so that a sensor's jitter on a variable the skill left alone is no effect; a variable
    /// that never varies never changes.
    pub fn mask_thresholds(&self, data: &SkillData) -> Vec<f64> {
        let n = (data.before.nrows() + data.after.nrows()) as f64;
        (0..data.before.ncols())
            .map(|v| {
                let (b, a) = (data.before.column(v), data.after.column(v));
                let first = b.first().or(a.first()).copied().unwrap_or(0.0);
                if b.iter().chain(a.iter()).all(|&x| x == first) {
                    // Exactly constant: no change at all, whatever rounding the spread has.
                    return 0.0;
                }
                let mean = (b.sum() + a.sum()) / n;
                let ss: f64 = b.iter().chain(a.iter()).map(|x| (x - mean).powi(2)).sum();
                let noise = data.noise.get(v).copied().unwrap_or(0.0);
                (self.mask_tolerance * (ss / n).sqrt()).max(self.noise_sigmas * noise)
            })
            .collect()
    }

    /// Steps 3–4 on given effect clusters (sample indices into `data`): split clusters whose
    /// start states overlap in part, then merge clusters whose start states form one cluster.
    ///
    /// # Errors
    /// [`PartitionError::Empty`] when `clusters` is empty or holds an empty cluster.
    pub fn split_and_merge(
        &self,
        data: &SkillData,
        clusters: Vec<EffectCluster>,
    ) -> Result<Vec<SubgoalPartition>> {
        let _span = tracing::debug_span!("split_and_merge", clusters = clusters.len()).entered();
        if clusters.is_empty() || clusters.iter().any(|c| c.samples.is_empty()) {
            return Err(PartitionError::Empty {
                what: format!("effect clusters of {}", data.skill),
            });
        }
        let split = self.split(data, clusters)?;
        self.merge(data, split)
    }

    /// Step 3, in the order of `partition.py`: each new cluster is compared with every cluster
    /// kept so far, and the shared part of either is split off when only part of it is shared.
    ///
    /// The comparisons of one new cluster with the kept ones are independent DBSCAN fits as long
    /// as the new cluster stays whole, so they run in parallel, a batch of one per thread, and
    /// are applied in order; when one splits the new cluster, the rest of its batch is
    /// discarded and compared again with what is left of it. The result is that of the
    /// sequential order whatever the thread count.
    ///
    /// Returns the clusters with their start states' DBSCAN alone, for [`Self::merge`].
    fn split(
        &self,
        data: &SkillData,
        clusters: Vec<EffectCluster>,
    ) -> Result<Vec<(EffectCluster, Clustering)>> {
        let batch = rayon::current_num_threads().max(1);
        // Each kept cluster with the bounding box of its start states and their DBSCAN alone,
        // made anew when it is divided: the points core alone are core in any union
        // ([`Dbscan::fit_known_core`]), and merging reads the clustering again.
        let boxed = |c: EffectCluster| -> Result<Kept> {
            let b = StartBox::of(data, &c.samples);
            let alone = self.start_clusters(data, &c.samples, &[])?;
            Ok((c, b, alone))
        };
        let mut kept: Vec<Kept> = Vec::new();
        for cluster in clusters {
            let (mut cluster, mut cluster_box, mut cluster_alone) = boxed(cluster)?;
            let mut new_clusters = Vec::new();
            let mut next = 0;
            while next < kept.len() {
                let end = (next + batch).min(kept.len());
                let tests: Vec<Option<(Vec<bool>, Vec<bool>)>> = kept[next..end]
                    .par_iter()
                    .map(|(existing, existing_box, existing_alone)| {
                        // Start states farther than ε apart share no DBSCAN cluster, and
                        // neither side is split.
                        if self.apart(existing_box, &cluster_box) {
                            return Ok(None);
                        }
                        self.shared_starts(
                            data,
                            (&existing.samples, existing_alone),
                            (&cluster.samples, &cluster_alone),
                        )
                        .map(Some)
                    })
                    .collect::<Result<_>>()?;
                let mut resume = end;
                for (k, test) in (next..end).zip(tests) {
                    let Some((existing_shared, new_shared)) = test else {
                        continue;
                    };
                    if is_mixed(&existing_shared) {
                        let (shared, rest) = divide(&kept[k].0, &existing_shared);
                        kept[k] = boxed(rest)?;
                        new_clusters.push(shared);
                    }
                    if is_mixed(&new_shared) {
                        let (shared, rest) = divide(&cluster, &new_shared);
                        new_clusters.push(shared);
                        (cluster, cluster_box, cluster_alone) = boxed(rest)?;
                        resume = k + 1;
                        break;
                    }
                }
                next = resume;
            }
            // The pieces split off, then what is left of the new cluster.
            for c in new_clusters {
                kept.push(boxed(c)?);
            }
            kept.push((cluster, cluster_box, cluster_alone));
        }
        Ok(kept.into_iter().map(|(c, _, alone)| (c, alone)).collect())
    }

    /// Which start states of `a` and of `b` fall in a DBSCAN cluster of their union that both
    /// share. As in `partition.py`, one side's noise counts as shared when all of that side's
    /// labels (noise included) also occur on the other side. Each side comes with its start
    /// states' DBSCAN alone.
    fn shared_starts(
        &self,
        data: &SkillData,
        (a, a_alone): (&[usize], &Clustering),
        (b, b_alone): (&[usize], &Clustering),
    ) -> Result<(Vec<bool>, Vec<bool>)> {
        let labels = self
            .union_clusters(data, (a, a_alone), (b, b_alone))?
            .sklearn_labels();
        let (la, lb) = labels.split_at(a.len());
        let set_a: std::collections::BTreeSet<i64> = la.iter().copied().collect();
        let set_b: std::collections::BTreeSet<i64> = lb.iter().copied().collect();
        let shared: std::collections::BTreeSet<i64> = set_a
            .intersection(&set_b)
            .copied()
            .filter(|&l| l != -1)
            .collect();
        let mut sa: Vec<bool> = la.iter().map(|l| shared.contains(l)).collect();
        let mut sb: Vec<bool> = lb.iter().map(|l| shared.contains(l)).collect();
        if set_a.contains(&-1) && set_a.is_subset(&set_b) {
            sa.iter_mut()
                .zip(la)
                .filter(|(_, l)| **l == -1)
                .for_each(|(s, _)| *s = true);
        }
        if set_b.contains(&-1) && set_b.is_subset(&set_a) {
            sb.iter_mut()
                .zip(lb)
                .filter(|(_, l)| **l == -1)
                .for_each(|(s, _)| *s = true);
        }
        Ok((sa, sb))
    }

    /// Step 4: union-find over pairs whose start states overlap; groups come out in the order of
    /// their first cluster.
    ///
    /// Each cluster comes with its start states' DBSCAN alone; every pair's together is an
    /// independent DBSCAN fit, run in parallel, and the unions below follow the pairs' order.
    fn merge(
        &self,
        data: &SkillData,
        clusters: Vec<(EffectCluster, Clustering)>,
    ) -> Result<Vec<SubgoalPartition>> {
        let (clusters, alone): (Vec<EffectCluster>, Vec<Clustering>) = clusters.into_iter().unzip();
        let boxes: Vec<Option<StartBox>> = clusters
            .iter()
            .map(|c| StartBox::of(data, &c.samples))
            .collect();
        let count = |i: usize| alone[i].n_clusters();
        let pairs: Vec<(usize, usize)> = (0..clusters.len())
            .flat_map(|i| (i + 1..clusters.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| count(i) > 0 && count(j) > 0)
            .collect();
        // Start states farther than ε apart cluster together as they do alone, into
        // `count(i) + count(j)` clusters, more than either count: such a pair never merges.
        let merges: Vec<bool> = pairs
            .par_iter()
            .map(|&(i, j)| {
                if self.apart(&boxes[i], &boxes[j]) {
                    return Ok(false);
                }
                let together = self
                    .union_clusters(
                        data,
                        (&clusters[i].samples, &alone[i]),
                        (&clusters[j].samples, &alone[j]),
                    )?
                    .n_clusters();
                Ok(together <= count(i).max(count(j)))
            })
            .collect::<Result<_>>()?;
        let mut parent: Vec<usize> = (0..clusters.len()).collect();
        let union = |parent: &mut Vec<usize>, i: usize, j: usize| {
            let (ri, rj) = (find(parent, i), find(parent, j));
            parent[ri.max(rj)] = ri.min(rj);
        };
        for (&(i, j), _) in pairs.iter().zip(&merges).filter(|(_, m)| **m) {
            union(&mut parent, i, j);
        }
        // A cluster too small for its start states to form a DBSCAN cluster would pass the test
        // above with every other cluster and chain unrelated partitions together; it joins only
        // the first cluster whose start states take in all of its own.
        for i in 0..clusters.len() {
            if count(i) != 0 {
                continue;
            }
            for j in (0..clusters.len()).filter(|&j| j != i && count(j) > 0) {
                // Apart, cluster i's start states are all noise together as alone, and
                // `shared_starts` counts them shared exactly when cluster j has noise too.
                let taken_in = if self.apart(&boxes[i], &boxes[j]) {
                    alone[j].labels().iter().any(Option::is_none)
                } else {
                    let (shared, _) = self.shared_starts(
                        data,
                        (&clusters[i].samples, &alone[i]),
                        (&clusters[j].samples, &alone[j]),
                    )?;
                    shared.iter().all(|&s| s)
                };
                if taken_in {
                    union(&mut parent, i, j);
                    break;
                }
            }
        }
        let mut groups: Vec<(usize, Vec<EffectCluster>)> = Vec::new();
        for (i, cluster) in clusters.into_iter().enumerate() {
            let root = find(&mut parent, i);
            match groups.iter_mut().find(|(r, _)| *r == root) {
                Some((_, members)) => members.push(cluster),
                None => groups.push((root, vec![cluster])),
            }
        }
        groups
            .into_iter()
            .map(|(_, members)| subgoal_partition(members))
            .collect()
    }

    fn start_clusters(&self, data: &SkillData, a: &[usize], b: &[usize]) -> Result<Clustering> {
        self.start.fit(stack_starts(data, a, b).view())
    }

    /// The DBSCAN of the start states of `a` then `b`, given each side's alone: a start state
    /// core in its own side's clustering is core in the union, and is not tested again
    /// ([`Dbscan::fit_known_core`]; the result is the plain fit's). These union fits are the
    /// bulk of option partitioning on large data; a side smaller than `min_samples` has no
    /// core point alone, and saves nothing.
    fn union_clusters(
        &self,
        data: &SkillData,
        (a, a_alone): (&[usize], &Clustering),
        (b, b_alone): (&[usize], &Clustering),
    ) -> Result<Clustering> {
        let known: Vec<bool> = a_alone
            .core()
            .iter()
            .chain(b_alone.core())
            .copied()
            .collect();
        self.start
            .fit_known_core(stack_starts(data, a, b).view(), &known)
    }

    /// Whether every start state of one set lies farther than the start clustering's ε from
    /// every start state of the other, shown by their bounding boxes (`None`, no start states:
    /// not shown). Then no DBSCAN neighbourhood of the union crosses between them, and DBSCAN
    /// clusters the union exactly as it clusters each alone. Far cheaper than a DBSCAN of the
    /// union; most pairs of one θ range start in different situations.
    fn apart(&self, a: &Option<StartBox>, b: &Option<StartBox>) -> bool {
        match (a, b) {
            (Some(a), Some(b)) => {
                let eps = self.start.params().eps;
                a.gap2(b) > eps * eps
            }
            _ => false,
        }
    }
}

/// The bounding box of a set of start states ([`OptionPartitioner::apart`]).
struct StartBox {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl StartBox {
    /// The box of the start states of `rows`; `None` for no rows.
    fn of(data: &SkillData, rows: &[usize]) -> Option<Self> {
        let (first, rest) = rows.split_first()?;
        let row = data.before.row(*first);
        let (mut lo, mut hi) = (row.to_vec(), row.to_vec());
        for &i in rest {
            for ((l, h), &x) in lo.iter_mut().zip(hi.iter_mut()).zip(data.before.row(i)) {
                *l = l.min(x);
                *h = h.max(x);
            }
        }
        Some(Self { lo, hi })
    }

    /// The squared gap between two boxes, computed as the kd-tree bounds distances (per
    /// variable, the rounded difference of the facing sides, squared, added in index order).
    /// Rounding is monotone, so no pair of points, one in each box, has a smaller computed
    /// squared distance (`crate::kd_tree`'s exactness argument).
    fn gap2(&self, other: &Self) -> f64 {
        let mut gap2 = 0.0;
        for v in 0..self.lo.len() {
            let g = if other.lo[v] > self.hi[v] {
                other.lo[v] - self.hi[v]
            } else if self.lo[v] > other.hi[v] {
                self.lo[v] - other.hi[v]
            } else {
                0.0
            };
            gap2 += g * g;
        }
        gap2
    }
}

/// A cluster kept by [`OptionPartitioner::split`]: the cluster, the bounding box of its start
/// states and their DBSCAN alone.
type Kept = (EffectCluster, Option<StartBox>, Clustering);

/// `near(small, mask, big)`: the samples of `big` near those of `small` on `mask`.
type Near<'a> = dyn Fn(&[usize], &[usize], &[usize]) -> Vec<usize> + 'a;

/// A mask group too small to be a cluster (fewer than `min_samples` samples) whose mask is a
/// subset of a group big enough, the extra variables being ones that only noise moves in that
/// group (`noise_only(members, v)`), joins the smallest such group (the fewest extra
/// variables, then the first): its samples changed what that group changes, and on a variable
/// observation noise moves by chance too little to register. DBSCAN on the bigger mask's next
/// states then decides whether they belong with that group's effect; kept apart, they were
/// noise whatever they did. A variable the big group really changes (its mean change away from
/// zero) keeps the small group apart, and so does an empty mask (nothing changed).
///
/// A big group may hold several effects, one of which moves the extra variable and one of
/// which does not: a cup placed under the machine leaves the button where it is, a cup
/// dropped short knocks it away, and both change every other variable. So the test is also
/// made on the big group's samples near the small group's next states (`near(small, mask,
/// big)`, within the effect clustering's ε on the small group's mask): when the extra
/// variables move only as noise among those, the small group is the same effect as they are.
/// In the make-coffee data, a cup placed well whose button moved by less than the mask's
/// threshold was noise, and the placing operator's success was counted 13 of 14.
fn absorb_small_masks(
    groups: Vec<(Vec<usize>, Vec<usize>)>,
    min_samples: usize,
    noise_only: &dyn Fn(&[usize], usize) -> bool,
    near: &Near<'_>,
) -> Vec<(Vec<usize>, Vec<usize>)> {
    let big: Vec<bool> = groups.iter().map(|(_, m)| m.len() >= min_samples).collect();
    let target: Vec<Option<usize>> = groups
        .iter()
        .enumerate()
        .map(|(g, (mask, small))| {
            if big[g] || mask.is_empty() {
                return None;
            }
            groups
                .iter()
                .enumerate()
                .filter(|&(h, (other, members))| {
                    if !big[h]
                        || other.len() <= mask.len()
                        || !mask.iter().all(|v| other.contains(v))
                    {
                        return false;
                    }
                    let extra: Vec<usize> = other
                        .iter()
                        .copied()
                        .filter(|v| !mask.contains(v))
                        .collect();
                    extra.iter().all(|&v| noise_only(members, v)) || {
                        let close = near(small, mask, members);
                        extra.iter().all(|&v| noise_only(&close, v))
                    }
                })
                .min_by_key(|&(h, (other, _))| (other.len(), h))
                .map(|(h, _)| h)
        })
        .collect();
    let mut out: Vec<(Vec<usize>, Vec<usize>)> = Vec::with_capacity(groups.len());
    let mut moved: Vec<Vec<usize>> = vec![Vec::new(); groups.len()];
    for (g, (_, members)) in groups.iter().enumerate() {
        if let Some(h) = target[g] {
            moved[h].extend(members);
        }
    }
    for (g, (mask, mut members)) in groups.into_iter().enumerate() {
        if target[g].is_some() {
            continue;
        }
        if !moved[g].is_empty() {
            members.extend(&moved[g]);
            members.sort_unstable();
        }
        out.push((mask, members));
    }
    out
}

/// The variables of sample `i` whose change exceeds their threshold.
fn mask_with(data: &SkillData, i: usize, thresholds: &[f64]) -> Vec<usize> {
    data.before
        .row(i)
        .iter()
        .zip(data.after.row(i).iter())
        .zip(thresholds)
        .enumerate()
        .filter_map(|(j, ((a, b), t))| ((a - b).abs() > *t).then_some(j))
        .collect()
}

/// The start states of `a` then `b`, one row each.
fn stack_starts(data: &SkillData, a: &[usize], b: &[usize]) -> Array2<f64> {
    let rows: Vec<usize> = a.iter().chain(b).copied().collect();
    data.before.select(Axis(0), &rows)
}

fn is_mixed(flags: &[bool]) -> bool {
    flags.iter().any(|&f| f) && flags.iter().any(|&f| !f)
}

/// (the flagged samples, the others) of a cluster, both keeping its mask.
fn divide(cluster: &EffectCluster, flags: &[bool]) -> (EffectCluster, EffectCluster) {
    let pick = |want: bool| EffectCluster {
        samples: cluster
            .samples
            .iter()
            .zip(flags)
            .filter(|(_, f)| **f == want)
            .map(|(&s, _)| s)
            .collect(),
        mask: cluster.mask.clone(),
        origin: cluster.origin,
    };
    (pick(true), pick(false))
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// A partition from its effect clusters: each is an outcome with its share of the samples;
/// pieces of one effect cluster (one `origin`) are one outcome.
fn subgoal_partition(members: Vec<EffectCluster>) -> Result<SubgoalPartition> {
    let total: usize = members.iter().map(|c| c.samples.len()).sum();
    let mut samples: Vec<usize> = members
        .iter()
        .flat_map(|c| c.samples.iter().copied())
        .collect();
    samples.sort_unstable();
    let mut joined: Vec<EffectCluster> = Vec::new();
    for c in members {
        match joined.iter_mut().find(|j| j.origin == c.origin) {
            Some(j) => {
                j.samples.extend(c.samples);
                j.samples.sort_unstable();
            }
            None => joined.push(c),
        }
    }
    let outcomes = joined
        .into_iter()
        .map(|c| {
            Ok(PartitionOutcome {
                probability: Probability::new(c.samples.len() as f64 / total as f64)?,
                samples: c.samples,
                mask: c.mask,
            })
        })
        .collect::<Result<_>>()?;
    Ok(SubgoalPartition { samples, outcomes })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_small_mask_group_joins_the_smallest_big_superset() {
        let groups = vec![
            (vec![0, 1, 2, 3], (0..10).collect::<Vec<usize>>()),
            (vec![0, 1, 2], (10..16).collect()),
            (vec![0, 1], vec![20]),
            (vec![0, 4], vec![21, 22]),
            (vec![], vec![30, 31, 32]),
            (vec![0, 1, 2, 3, 4], vec![40]),
        ];
        // Variable 3 is moved only by noise in every group; the others are real changes.
        let noise = |_: &[usize], v: usize| v == 2 || v == 3;
        let none = |_: &[usize], _: &[usize], _: &[usize]| Vec::new();
        let out = absorb_small_masks(groups.clone(), 5, &noise, &none);
        let masks: Vec<&Vec<usize>> = out.iter().map(|(m, _)| m).collect();
        // [0, 1] joins [0, 1, 2] (the smaller of its two big supersets); [0, 4] has no big
        // superset, nothing changed stays on its own, and [0, 1, 2, 3, 4] is no one's subset.
        assert_eq!(
            masks,
            [
                &vec![0, 1, 2, 3],
                &vec![0, 1, 2],
                &vec![0, 4],
                &vec![],
                &vec![0, 1, 2, 3, 4]
            ]
        );
        assert_eq!(out[1].1, vec![10, 11, 12, 13, 14, 15, 20]);
        assert_eq!(out[0].1, (0..10).collect::<Vec<_>>());
        // When the extra variable is a real change in every bigger group, nothing moves.
        let real = |_: &[usize], _: usize| false;
        assert_eq!(absorb_small_masks(groups, 5, &real, &none).len(), 6);
        // With every group big enough, nothing moves.
        let same = vec![(vec![0, 1], vec![1, 2]), (vec![0], vec![3, 4])];
        assert_eq!(absorb_small_masks(same.clone(), 2, &noise, &none), same);
    }

    #[test]
    fn a_small_mask_group_joins_the_effect_it_lies_near() {
        // The big group [0, 1, 2] holds two effects: samples 0..5 move variable 2 only by
        // noise, samples 5..10 really move it. Over the whole group variable 2 is a real
        // change; among the first five it is noise.
        let groups = vec![
            (vec![0, 1, 2], (0..10).collect::<Vec<usize>>()),
            (vec![0, 1], vec![20]),
        ];
        let noise = |members: &[usize], v: usize| {
            members.len() >= 2 && (v != 2 || members.iter().all(|&m| m < 5))
        };
        let near_first = |_: &[usize], _: &[usize], big: &[usize]| {
            big.iter().copied().filter(|&b| b < 5).collect::<Vec<_>>()
        };
        let out = absorb_small_masks(groups.clone(), 5, &noise, &near_first);
        assert_eq!(
            out,
            vec![(vec![0, 1, 2], vec![0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 20])]
        );
        // Near the effect that moves variable 2, it stays apart; near nothing, too.
        let near_second = |_: &[usize], _: &[usize], big: &[usize]| {
            big.iter().copied().filter(|&b| b >= 5).collect::<Vec<_>>()
        };
        assert_eq!(
            absorb_small_masks(groups.clone(), 5, &noise, &near_second),
            groups
        );
        let none = |_: &[usize], _: &[usize], _: &[usize]| Vec::new();
        assert_eq!(absorb_small_masks(groups.clone(), 5, &noise, &none), groups);
    }

    #[test]
    fn pieces_of_one_effect_cluster_are_one_outcome() {
        let piece = |samples: Vec<usize>, origin| EffectCluster {
            samples,
            mask: vec![0],
            origin,
        };
        let p = subgoal_partition(vec![
            piece(vec![4, 1], 0),
            piece(vec![2], 1),
            piece(vec![0, 3], 0),
        ])
        .unwrap();
        assert_eq!(p.samples, vec![0, 1, 2, 3, 4]);
        assert_eq!(p.outcomes.len(), 2);
        assert_eq!(p.outcomes[0].samples, vec![0, 1, 3, 4]);
        assert_eq!(p.outcomes[0].probability.get(), 0.8);
        assert_eq!(p.outcomes[1].probability.get(), 0.2);
    }
}
