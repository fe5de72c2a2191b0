//! Stage 0 and 1 of `learn`: the clustering scale, and each skill's data cut into θ ranges ×
//! effect clusters (§II-B, Definitions 5–6).

use pamdp_core::{
    Dataset, OperatorBuilder, Partition, Partitioner, SkillData, SkillId, StartClusterer,
    SymbolMerger, ThetaCutter,
};
use rayon::prelude::*;

use super::model::LearnWarning;
use crate::pipeline::{Error, Pipeline, ScaleRule, SituationMerger, Stage};

/// What every stage reads of the data and the settings: the data in clustering units (the
/// data itself, or scaled by the resolution chosen from it), the partitioner, the merger and
/// the start clustering for that unit, and the cut and operator stages, each the pipeline's own
/// or its built-in one.
pub(super) struct Setup<'a> {
    pipe: &'a Pipeline,
    /// The data in its own units, for the images a plan's prediction is carried through.
    pub(super) original: &'a Dataset,
    pub(super) auto: Option<ScaleStages>,
    /// The built-in start clustering at the scale.
    start: partition::Dbscan,
}

impl<'a> Setup<'a> {
    /// Stage 0, the clustering scale: as set, or chosen per variable from the data.
    pub(super) fn new(pipe: &'a Pipeline, data: &'a Dataset) -> Result<Self, Error> {
        if data.is_empty() {
            return Err(Error::Core(pamdp_core::Error::Empty("the dataset".into())));
        }
        if let Some(why) = pamdp_core::audit::cannot_learn(data) {
            return Err(Error::Model(format!(
                "the dataset cannot give a model: {why}"
            )));
        }
        let auto = pipe
            .auto_scale
            .as_ref()
            .map(|a| ScaleStages::from_data(a, data))
            .transpose()?;
        let start = auto
            .as_ref()
            .map_or(pipe.start_clusters, |a| a.scale.start_clusters());
        Ok(Self {
            pipe,
            original: data,
            auto,
            start,
        })
    }

    /// The start clustering: the pipeline's own, or DBSCAN at the scale.
    pub(super) fn start_clusterer(&self) -> &dyn StartClusterer {
        match &self.pipe.start_clusterer {
            Some(c) => c.as_ref(),
            None => &self.start,
        }
    }

    /// The θ cut stage: the pipeline's own, or `intersect`'s cuts.
    pub(super) fn cutter(&self) -> &dyn ThetaCutter {
        match &self.pipe.cutter {
            Some(c) => c.as_ref(),
            None => &self.pipe.intersection,
        }
    }

    /// The operator stage: the pipeline's own, or `density`'s.
    pub(super) fn operator_builder(&self) -> &dyn OperatorBuilder {
        match &self.pipe.operator_builder {
            Some(b) => b.as_ref(),
            None => &self.pipe.operators,
        }
    }

    /// The data the stages read: in clustering units when the scale was chosen from it.
    pub(super) fn data(&self) -> &Dataset {
        self.auto.as_ref().map_or(self.original, |a| &a.data)
    }

    /// The partitioner for the scale.
    fn partitioner(&self) -> &dyn Partitioner {
        match &self.auto {
            Some(a) => a.scale.partitioner(),
            None => self.pipe.partitioner.as_ref(),
        }
    }

    /// The symbol merger for the scale.
    pub(super) fn merger(&self) -> &dyn SymbolMerger {
        match (&self.auto, &self.pipe.auto_scale) {
            (Some(a), Some(scale)) if !scale.own_merger() => &a.merger,
            _ => self.pipe.merger.as_ref(),
        }
    }

    /// The clustering scale in the units of [`Setup::data`]: 1 when it was chosen from the
    /// data (the data is then in its units), else the start clustering's radius (DBSCAN's ε).
    /// A bound of an
    /// initiation set cuts only spreads wider than it ([`partition::refine_outcomes`]).
    pub(super) fn cluster_unit(&self) -> f64 {
        if self.auto.is_some() {
            1.0
        } else {
            self.start_clusterer().radius()
        }
    }

    /// The resolution chosen from the data, when it was.
    pub(super) fn resolution(&self) -> Option<&[f64]> {
        self.auto.as_ref().map(ScaleStages::resolution)
    }
}

/// The partitions of every skill kept, and the warnings about what was left out. Partition
/// `i` of the model is the `i`-th in skill order, then partition order within a skill.
pub(crate) struct Partitioned {
    pub(crate) skills: Vec<SkillPartitions>,
    /// Per partition of the model, its skill (index into `skills`) and its index there.
    flat: Vec<(usize, usize)>,
    pub(super) warnings: Vec<LearnWarning>,
    /// Where the skills' initiation sets end (no cut when the rule is off).
    pub(crate) cells: partition::Cells,
}

impl Partitioned {
    /// The partitions `skills` holds, numbered in skill order.
    pub(crate) fn new(skills: Vec<SkillPartitions>, warnings: Vec<LearnWarning>) -> Self {
        let flat = skills
            .iter()
            .enumerate()
            .flat_map(|(k, sp)| (0..sp.partitions.len()).map(move |p| (k, p)))
            .collect();
        Self {
            skills,
            flat,
            warnings,
            cells: partition::Cells::default(),
        }
    }

    /// The number of partitions.
    pub(crate) fn len(&self) -> usize {
        self.flat.len()
    }

    /// Partition `i`.
    pub(crate) fn part(&self, i: usize) -> &Partition {
        let (k, p) = self.flat[i];
        &self.skills[k].partitions[p]
    }

    /// The data of partition `i`'s skill.
    pub(crate) fn data(&self, i: usize) -> &SkillData {
        &self.skills[self.flat[i].0].data
    }

    /// The skill (index into `skills`) of partition `i` and its index among the skill's.
    pub(crate) fn place(&self, i: usize) -> (usize, usize) {
        self.flat[i]
    }

    /// Every partition with its skill's data, in the model's order.
    pub(crate) fn pairs(&self) -> Vec<(&SkillData, &Partition)> {
        (0..self.len())
            .map(|i| (self.data(i), self.part(i)))
            .collect()
    }
}

/// Stage 1: every skill partitioned ([`partition_skills`]), and each outcome whose next states
/// straddle a bound of some skill's initiation set split at it ([`partition::refine_outcomes`]
/// with the data's [`partition::Cells`], when [`Pipeline::initiation_cells`] is set); an error
/// naming each skill's reason when none kept a partition.
pub(super) fn partition(setup: &Setup<'_>) -> Result<Partitioned, Error> {
    let _s = tracing::info_span!("partition").entered();
    let data = setup.data();
    let per_skill = (0..data.skills().len())
        .into_par_iter()
        .map(|k| data.skill_data(SkillId(k as u32)))
        .collect::<Result<Vec<SkillData>, _>>()?;
    let cells = match &setup.pipe.initiation_cells {
        Some(params) => {
            partition::Cells::of_skills(data.state_space().dim(), &per_skill, params)
                .map_err(|e| Error::stage_failed(Stage::Partition, "initiation cells", e))?
        }
        None => partition::Cells::none(data.state_space().dim()),
    };
    let (mut skills, warnings) = partition_skills(
        setup.pipe,
        setup.partitioner(),
        setup.auto.as_ref(),
        data,
        per_skill,
    )?;
    for w in &warnings {
        tracing::warn!("{w}");
    }
    if skills.is_empty() {
        return Err(no_partition(&warnings));
    }
    if !cells.is_empty() {
        let (min, unit) = (setup.pipe.min_partition_samples, setup.cluster_unit());
        for sp in &mut skills {
            let refined: Vec<Partition> = sp
                .partitions
                .iter()
                .map(|p| partition::refine_outcomes(&sp.data, p, &cells, min, unit))
                .collect();
            sp.partitions = refined;
        }
    }
    let mut parts = Partitioned::new(skills, warnings);
    parts.cells = cells;
    Ok(parts)
}

/// A skill's partitions, or `None` when the skill is left out, with what was left out.
type SkillOutcome = (Option<SkillPartitions>, Vec<LearnWarning>);

/// One skill's data and its partitions.
pub(crate) struct SkillPartitions {
    pub(crate) data: SkillData,
    pub(crate) partitions: Vec<Partition>,
}

/// The error when no skill kept a partition: the dataset cannot give a model, and the
/// warnings say why for each skill.
fn no_partition(warnings: &[LearnWarning]) -> Error {
    let why: Vec<String> = warnings.iter().map(ToString::to_string).collect();
    Error::Model(format!(
        "the dataset cannot give a model: no skill has an effect seen often enough to learn ({})",
        pamdp_core::io::clip_to(&why.join("; "), 600)
    ))
}

/// Partitions every skill that the data supports, in skill order; each skill it cannot
/// support (never ran, too few executions, every effect noise) is left out with a warning
/// instead of failing the whole model. A θ of any dimension is partitioned: one θ into
/// intervals, two or more into boxes (Definition 5's Θ_o ⊂ ℝ^m).
fn partition_skills(
    pipe: &Pipeline,
    partitioner: &dyn Partitioner,
    auto: Option<&ScaleStages>,
    data: &Dataset,
    per_skill: Vec<SkillData>,
) -> Result<(Vec<SkillPartitions>, Vec<LearnWarning>), Error> {
    let per: Vec<Result<SkillOutcome, Error>> = per_skill
        .into_par_iter()
        .enumerate()
        .map(|(k, sd)| partition_skill(pipe, partitioner, auto, data, k, sd))
        .collect();
    let mut kept = Vec::new();
    let mut warnings = Vec::new();
    for r in per {
        let (sp, w) = r?;
        kept.extend(sp);
        warnings.extend(w);
    }
    Ok((kept, warnings))
}

fn partition_skill(
    pipe: &Pipeline,
    partitioner: &dyn Partitioner,
    auto: Option<&ScaleStages>,
    data: &Dataset,
    k: usize,
    sd: SkillData,
) -> Result<SkillOutcome, Error> {
    let skill = data.skills()[k].name.clone();
    let executed = sd.executed.iter().filter(|&&e| e).count();
    if executed == 0 {
        let rows = sd.len();
        return Ok((None, vec![LearnWarning::SkillNeverRan { skill, rows }]));
    }
    // With a scale chosen from the data, a rarely run skill gets a smaller DBSCAN minimum.
    let rare = auto.and_then(|a| a.scale.for_rare_skill(executed));
    let partitioner: &dyn Partitioner = match &rare {
        Some(p) => p,
        None => partitioner,
    };
    let partitions = match partitioner.partition(&sd) {
        Ok(p) => p,
        // What the data cannot support leaves the skill out; bad settings or bad data stay
        // errors.
        Err(
            e @ (pamdp_core::Error::Stage { .. }
            | pamdp_core::Error::Unsupported(_)
            | pamdp_core::Error::Empty(_)),
        ) => {
            let reason = e.to_string();
            return Ok((
                None,
                vec![LearnWarning::SkillLeftOut {
                    skill,
                    executed,
                    reason,
                }],
            ));
        }
        Err(e) => {
            return Err(Error::stage_failed(
                Stage::Partition,
                format!("skill `{skill}`"),
                e,
            ));
        }
    };
    let (partitions, warnings) = keep(pipe, skill, executed, partitions);
    if partitions.is_empty() {
        return Ok((None, warnings));
    }
    Ok((
        Some(SkillPartitions {
            data: sd,
            partitions,
        }),
        warnings,
    ))
}

/// The partitions of a skill that ran `executed` times worth an operator: those with an effect
/// and at least the pipeline's least partition size, with a warning for what was left out (the
/// executions no partition holds, partitions too small, no partition left). Empty when none is.
fn keep(
    pipe: &Pipeline,
    skill: String,
    executed: usize,
    mut partitions: Vec<Partition>,
) -> (Vec<Partition>, Vec<LearnWarning>) {
    let mut warnings = Vec::new();
    let count = |ps: &[Partition]| ps.iter().map(|p| p.samples.len()).sum::<usize>();
    let in_partitions = count(&partitions);
    if in_partitions < executed {
        warnings.push(LearnWarning::EffectNoise {
            skill: skill.clone(),
            samples: executed - in_partitions,
            executed,
        });
    }
    // A partition whose every outcome changes nothing needs no operator.
    partitions.retain(|p| p.outcomes.iter().any(|o| !o.mask.is_empty()));
    if partitions.is_empty() {
        warnings.push(LearnWarning::NoEffect { skill });
        return (partitions, warnings);
    }
    let (before, before_samples) = (partitions.len(), count(&partitions));
    partitions.retain(|p| p.samples.len() >= pipe.min_partition_samples);
    if partitions.len() < before {
        warnings.push(LearnWarning::SmallPartitions {
            skill: skill.clone(),
            partitions: before - partitions.len(),
            samples: before_samples - count(&partitions),
            min_samples: pipe.min_partition_samples,
        });
    }
    if partitions.is_empty() {
        warnings.push(LearnWarning::NoPartitionLeft { skill });
    }
    (partitions, warnings)
}

/// The stages that depend on the clustering scale, built for a scale chosen from the data
/// ([`partition::scale::Scale`]): the data in units of each variable's resolution, and DBSCAN
/// (ε = 1) and symbol merging at that unit.
pub(super) struct ScaleStages {
    pub(super) data: Dataset,
    scale: partition::scale::Scale,
    merger: SituationMerger,
}

impl ScaleStages {
    /// The scale of `data` by `a`'s gap rule, with `min_side` = `a.min_samples`.
    fn from_data(a: &ScaleRule, data: &Dataset) -> Result<Self, Error> {
        let a = a.settings();
        let rule = partition::ResolutionParams {
            min_side: a.min_samples,
            ..a.rule
        };
        let scale = partition::scale::Scale::from_data(data, &rule, a.min_samples)
            .and_then(|s| s.with_cut(a.cut))
            .map_err(|e| Error::Params(format!("auto scale: {e}")))?;
        Ok(Self {
            data: scale.rescale(data)?,
            merger: crate::pipeline::situation_merger(1.0, a.min_samples)?,
            scale,
        })
    }

    /// Each variable's resolution.
    pub(super) fn resolution(&self) -> &[f64] {
        self.scale.resolution()
    }
}
