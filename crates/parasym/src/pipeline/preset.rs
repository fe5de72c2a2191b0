//! The settings a learning run starts from ([`Preset`]) and the few a user overrides
//! ([`Overrides`]): one place where `parasym learn` and the Python package's `learn` build
//! their pipeline, so the same options give the same model from both.

use super::{AutoScale, Error, Pipeline, PipelineBuilder};

/// [`Preset::Auto`]'s DBSCAN `min_samples`.
const AUTO_MIN_SAMPLES: usize = 5;

/// [`Preset::floors_reference`] of [`Preset::Catapult`].
const CATAPULT_FLOORS_REFERENCE: usize = 10_000;

/// The settings a learning run starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Preset {
    /// For a dataset of one's own, the default: each variable's clustering scale chosen from
    /// the gaps between its values ([`AutoScale`], DBSCAN min 5), preconditions on the
    /// variables the drop-one/add-one wrapper keeps ([`classify::SvmLearnerParams::auto`]),
    /// partitions of 3 samples or more.
    #[default]
    Auto,
    /// The paper's catapult settings (§IV-A, [`Pipeline::builder`]): DBSCAN ε 0.32, min 100;
    /// stability selection; partitions of 20 samples or more. The two floors are per 10,000
    /// transitions: on more data, [`Preset::for_data`] raises them in proportion.
    Catapult,
    /// The paper's make-coffee settings (§IV-B, [`PipelineBuilder::coffee`]): DBSCAN ε 0.9,
    /// min 5; ANOVA top 4; partitions of 5 samples or more.
    Coffee,
}

impl Preset {
    /// Every preset, in the order they are listed to users.
    pub const ALL: [Self; 3] = [Self::Auto, Self::Catapult, Self::Coffee];

    /// The preset's name, as [`FromStr`](std::str::FromStr) reads it and
    /// [`Display`](std::fmt::Display) writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Catapult => "catapult",
            Self::Coffee => "coffee",
        }
    }

    /// One line on the preset's settings, for a command's help.
    pub fn summary(self) -> &'static str {
        match self {
            Self::Auto => {
                "the clustering scale chosen from the data, DBSCAN min 5, the wrapper's \
                 variables, partitions of 3 or more"
            }
            Self::Catapult => {
                "the paper's catapult settings: DBSCAN ε 0.32, min 100, stability selection, \
                 partitions of 20 or more (both floors per 10,000 transitions)"
            }
            Self::Coffee => {
                "the paper's make-coffee settings: DBSCAN ε 0.9, min 5, ANOVA top 4, \
                 partitions of 5 or more"
            }
        }
    }

    /// The preset's own smallest partition kept in the model.
    pub fn min_partition_samples(self) -> usize {
        match self {
            // Rare effects (a goal reached ten times in 20,000 rows) keep partitions of 3.
            Self::Auto => 3,
            Self::Catapult => 20,
            Self::Coffee => 5,
        }
    }

    /// The dataset size at which this preset's sample floors are the ones it names, when they
    /// grow with the data beyond it ([`Preset::for_data`]): 10,000 transitions for
    /// [`Preset::Catapult`] (the paper's 10,000 shots, §IV-A1), none for the others.
    pub fn floors_reference(self) -> Option<usize> {
        match self {
            Self::Catapult => Some(CATAPULT_FLOORS_REFERENCE),
            Self::Auto | Self::Coffee => None,
        }
    }

    /// The overrides `o` for learning from `transitions` transitions: where the preset's
    /// floors grow with the data ([`Preset::floors_reference`]) and the data is larger than
    /// the reference, the DBSCAN `min_samples` and the least partition size the user left
    /// unset become the preset's times `transitions / reference`, rounded up; otherwise `o`
    /// as it is. A floor the user set is kept as set.
    ///
    /// Why: DBSCAN with radius ε calls a point a core point when its ε-ball holds
    /// `min_samples` points, that is, when the ball's probability is at least
    /// `min_samples / n`. A fixed count lowers that level as the data grows, so ever rarer
    /// effects (a wall nudged once in a thousand shots) become clusters, partitions and
    /// symbols: with the catapult preset's fixed floors, 10⁶ shots gave 238 partitions,
    /// 27 symbols and 1,434 operators (seed 7) against about 100 partitions and 19 symbols at
    /// 10⁵. Floors in proportion to the data keep the level the paper set at 10,000 shots:
    /// 46 partitions, 14 symbols and 176 operators at 10⁶ (`docs/catapult.md`, "Scale").
    /// [`Preset::Auto`] keeps its fixed floors: it is for data of one's own, where a goal
    /// may be reached a handful of times in 20,000 rows.
    pub fn for_data(self, o: &Overrides, transitions: usize) -> Overrides {
        let Some(reference) = self.floors_reference().filter(|&r| transitions > r) else {
            return *o;
        };
        let scaled = |floor: usize| floor.saturating_mul(transitions).div_ceil(reference);
        Overrides {
            min_samples: o.min_samples.or_else(|| Some(scaled(self.min_samples()))),
            min_partition_samples: o
                .min_partition_samples
                .or_else(|| Some(scaled(self.min_partition_samples()))),
            ..*o
        }
    }

    /// The preset's own DBSCAN `min_samples` of effects and start states.
    pub fn min_samples(self) -> usize {
        match self {
            Self::Catapult => partition::DbscanParams::catapult().min_samples,
            Self::Coffee => partition::DbscanParams::coffee().min_samples,
            Self::Auto => AUTO_MIN_SAMPLES,
        }
    }

    /// A builder with this preset's settings and the overrides applied; the caller adds the
    /// name, the seed and anything else, then builds.
    ///
    /// The overrides replace the DBSCAN settings of the partitioner's effects and start
    /// states, of the start-state symbols ([`Pipeline::start_clusters`]) and of the symbol
    /// merger's resolution alike (a `min_samples` also sets the samples needed per θ range, at
    /// most 100); with [`Preset::Auto`], an `eps` replaces the scale chosen from the data by
    /// this one for every variable. `fast` takes the smaller classifier search
    /// ([`classify::SvmLearnerParams::fast`]), keeping the preset's kind of feature selection.
    ///
    /// # Errors
    /// [`Error::Params`] for settings a stage refuses (an ε that is not finite and positive,
    /// a `min_samples` of 0), naming the stage's settings.
    pub fn builder(self, o: &Overrides) -> Result<PipelineBuilder, Error> {
        let (mut part, mut classify_params) = match self {
            Self::Catapult => (
                partition::PartitionParams::catapult(),
                classify::SvmLearnerParams::default(),
            ),
            Self::Coffee => (
                partition::PartitionParams::coffee(),
                classify::SvmLearnerParams::coffee(),
            ),
            Self::Auto => (
                partition::PartitionParams::coffee(),
                classify::SvmLearnerParams::auto(),
            ),
        };
        if self == Self::Auto {
            // The coffee preset's thresholds for a few samples per effect, at a DBSCAN min of 5.
            part.option.effect.min_samples = AUTO_MIN_SAMPLES;
            part.min_range_samples = AUTO_MIN_SAMPLES;
        }
        let mut dbscan = part.option.effect;
        if let Some(eps) = o.eps {
            dbscan.eps = eps;
        }
        if let Some(min) = o.min_samples {
            dbscan.min_samples = min;
            part.min_range_samples = min.min(100);
        }
        part.option.effect = dbscan;
        part.option.start = dbscan;
        if let Some(cut) = o.partition_cut {
            part.cut = cut;
        }
        let partitioner = part
            .check()
            .map_err(|e| Error::Params(format!("partition settings: {e}")))?;
        if o.fast {
            classify_params = classify::SvmLearnerParams {
                selection: match classify_params.selection {
                    classify::Selection::Stability(_) => {
                        classify::SvmLearnerParams::fast().selection
                    }
                    other => other,
                },
                ..classify::SvmLearnerParams::fast()
            };
        }
        let precondition = classify::SvmPreconditionLearner::new(classify_params)
            .map_err(|e| Error::Params(format!("classifier settings: {e}")))?;
        let mut builder = Pipeline::builder()?;
        if self == Self::Coffee {
            builder = builder.coffee()?;
        }
        builder = builder
            .partitioner(partitioner)
            .precondition(precondition)
            .min_partition_samples(
                o.min_partition_samples
                    .unwrap_or_else(|| self.min_partition_samples()),
            )
            .merger(super::situation_merger(dbscan.eps, dbscan.min_samples)?)
            .intersection(o.cuts.apply(intersect::CutParams::default()))
            .start_clusters(dbscan);
        if let Some(eps) = o.theta_epsilon {
            builder = builder.theta_epsilon(eps);
        }
        // Last: the scale replaces the partitioner, merger and start clustering set above.
        if self == Self::Auto && o.eps.is_none() {
            builder = builder.auto_scale(AutoScale {
                min_samples: o.min_samples.unwrap_or(AUTO_MIN_SAMPLES),
                cut: part.cut,
                ..AutoScale::default()
            })?;
        }
        Ok(builder)
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = String;

    /// `auto`, `catapult` or `coffee`.
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown preset `{s}` (auto, catapult or coffee)"))
    }
}

/// The settings a user overrides on top of a [`Preset`]; `None` (and `fast: false`) keeps
/// the preset's.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// DBSCAN radius ε of effect, start-state and symbol clustering, in the state variables'
    /// units.
    pub eps: Option<f64>,
    /// DBSCAN minimum samples.
    pub min_samples: Option<usize>,
    /// Partitions with fewer samples are left out.
    pub min_partition_samples: Option<usize>,
    /// Fewer stability-selection resamples and a smaller SVM grid.
    pub fast: bool,
    /// Which θ cuts refine the partitions (default both).
    pub cuts: intersect::Cuts,
    /// Lemma 1's ε ([`PipelineBuilder::theta_epsilon`]); `None` keeps 0.01.
    pub theta_epsilon: Option<f64>,
    /// How Θ is cut into ranges before option partitioning ([`partition::CutMethod`]);
    /// `None` keeps the preset's, [`partition::CutMethod::EffectClusters`].
    pub partition_cut: Option<partition::CutMethod>,
}
