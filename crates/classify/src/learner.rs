//! The precondition learner of the pipeline: feature selection, scaling, grid search over
//! (C, γ), the final fit and Platt scaling, behind pamdp-core's [`PreconditionLearner`].

use ndarray::{Array2, ArrayView1, ArrayView2, Axis, concatenate};
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

use pamdp_core::{PreconditionLearner, PreconditionModel};

use crate::anova::anova_top_k;
use crate::cv::select;
use crate::data::check_finite;
use crate::error::{ClassifyError, Result};
use crate::folds::stratified_folds;
use crate::grid::{GridParams, grid_with_folds};
use crate::platt::Sigmoid;
use crate::scale::Scaler;
use crate::stability::{StabilityParams, stability_selected};
use crate::svm::{Svm, SvmParams};
use crate::wrapper::{WrapperParams, wrapper_selection};

/// Which feature selection runs before the classifier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Selection {
    /// Keep every state variable.
    All,
    /// Stability selection with randomised L1 logistic regression (catapult, §IV-A2).
    Stability(StabilityParams),
    /// The k variables with the largest ANOVA F (coffee, §IV-B: k = 4).
    AnovaTopK {
        /// How many to keep (fewer when the state has fewer variables).
        k: usize,
    },
    /// The JAIR authors' drop-one/add-one wrapper.
    Wrapper(WrapperParams),
}

/// Hyperparameters of [`SvmPreconditionLearner`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvmLearnerParams {
    /// Feature selection. Default stability selection with the paper's 500 resamples and 55 %.
    pub selection: Selection,
    /// The (C, γ) grid and the fits. Default 8 C × 8 γ × 3 folds, class-balanced.
    pub grid: GridParams,
    /// Each class is subsampled (seeded, without replacement, order kept) to at most this many
    /// rows before any work, which bounds the cost of the learner: the grid search costs about
    /// n² per fit. Default 500 (so at most 1,000 rows; the default learner then takes well
    /// under a second on two cores for 5,000 × 9 input).
    pub max_per_class: usize,
}

impl Default for SvmLearnerParams {
    fn default() -> Self {
        Self {
            selection: Selection::Stability(StabilityParams::default()),
            grid: GridParams::default(),
            max_per_class: 500,
        }
    }
}

impl SvmLearnerParams {
    /// The paper's make-coffee setting (§IV-B2): the 4 variables of largest ANOVA F, otherwise
    /// the defaults (8 C × 8 γ × 3-fold grid, at most 500 rows per class).
    pub fn coffee() -> Self {
        Self {
            selection: Selection::AnovaTopK { k: 4 },
            ..Self::default()
        }
    }

    /// The setting for data of one's own (`parasym learn`'s default): the JAIR authors'
    /// drop-one/add-one wrapper ([`Selection::Wrapper`]), otherwise the defaults. The wrapper
    /// keeps a variable whenever dropping it costs cross-validated accuracy, so a variable that
    /// tells a partition from a rare sibling stays, where a fixed top 4 by ANOVA F (§IV-B) can
    /// miss it: on the Treasure Game the ANOVA top 4 left `playery` out of moves that only work
    /// on one floor.
    pub fn auto() -> Self {
        Self {
            selection: Selection::Wrapper(WrapperParams::default()),
            ..Self::default()
        }
    }

    /// A preset for CI-sized runs: 100 stability resamples, a 4 × 4 grid, at most 300 rows
    /// per class.
    pub fn fast() -> Self {
        Self {
            selection: Selection::Stability(StabilityParams {
                resamples: 100,
                ..StabilityParams::default()
            }),
            grid: GridParams {
                cs: vec![0.5, 2.0, 8.0, 32.0],
                gammas: vec![0.125, 0.5, 2.0, 8.0],
                ..GridParams::default()
            },
            max_per_class: 300,
        }
    }

    /// Validates every field.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] naming the first bad field.
    pub fn check(&self) -> Result<()> {
        match &self.selection {
            Selection::All => {}
            Selection::Stability(p) => p.check()?,
            Selection::AnovaTopK { k } => {
                if *k == 0 {
                    return Err(ClassifyError::invalid(
                        "selection.k",
                        k,
                        "must be at least 1",
                    ));
                }
            }
            Selection::Wrapper(p) => p.check()?,
        }
        if self.max_per_class < 2 {
            return Err(ClassifyError::invalid(
                "max_per_class",
                self.max_per_class,
                "must be at least 2",
            ));
        }
        self.grid.check()
    }
}

/// A learned precondition Pre(o, s) = P(s ∈ I_o) (paper §II-B: a conditional symbol).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PreconditionClassifier {
    /// An RBF SVM on the selected, standardised variables with a Platt sigmoid.
    Svm {
        /// The state variables read, ascending.
        variables: Vec<usize>,
        /// Standardisation of those variables.
        scaler: Scaler,
        /// The SVM (boxed: it is much larger than the constant variant).
        svm: Box<Svm>,
        /// The Platt sigmoid, fitted on cross-validated decision values.
        sigmoid: Sigmoid,
        /// The chosen C.
        c: f64,
        /// The chosen γ.
        gamma: f64,
        /// The cross-validated score of the chosen (C, γ).
        cv_score: f64,
    },
    /// The fallback when the data cannot support a classifier — one class only or a class with
    /// a single sample: a constant probability, Laplace's rule
    /// (N₊ + 1)/(N + 2) (the Platt targets of LIBSVM for the one-class cases).
    Constant {
        /// The probability returned for every state.
        probability: f64,
        /// Why the fallback was taken.
        reason: String,
    },
}

impl PreconditionClassifier {
    /// P(s ∈ I_o) for a full state, or an error when it is too short or not finite.
    ///
    /// # Errors
    /// [`ClassifyError::DimensionMismatch`] when `state` lacks a selected variable;
    /// [`ClassifyError::NonFinite`] for a NaN or infinite selected value.
    pub fn try_probability(&self, state: ArrayView1<'_, f64>) -> Result<f64> {
        match self {
            Self::Constant { probability, .. } => Ok(*probability),
            Self::Svm {
                variables,
                scaler,
                svm,
                sigmoid,
                ..
            } => {
                let mut row = Vec::with_capacity(variables.len());
                for &v in variables {
                    let value = *state
                        .get(v)
                        .ok_or_else(|| ClassifyError::DimensionMismatch {
                            what: "state length (must include every selected variable)".into(),
                            expected: v + 1,
                            got: state.len(),
                        })?;
                    if !value.is_finite() {
                        return Err(ClassifyError::NonFinite {
                            what: "state".into(),
                            row: 0,
                            column: v,
                            value,
                        });
                    }
                    row.push(value);
                }
                scaler.transform_row(&mut row);
                Ok(sigmoid.probability(svm.decision_value(&row)))
            }
        }
    }
}

impl PreconditionModel for PreconditionClassifier {
    fn variables(&self) -> &[usize] {
        match self {
            Self::Svm { variables, .. } => variables,
            Self::Constant { .. } => &[],
        }
    }

    /// P(s ∈ I_o); NaN when the state is too short or holds a non-finite selected value (use
    /// [`PreconditionClassifier::try_probability`] for the error).
    fn probability(&self, state: ArrayView1<'_, f64>) -> f64 {
        self.try_probability(state).unwrap_or(f64::NAN)
    }

    /// P(s ∈ I_o) for each row, evaluated in blocks (`predict.rs`): equal bit for bit to
    /// [`PreconditionModel::probability`] of each row, NaN for the same bad rows.
    fn probabilities(&self, states: ArrayView2<'_, f64>) -> ndarray::Array1<f64> {
        match self {
            Self::Constant { probability, .. } => {
                ndarray::Array1::from_elem(states.nrows(), *probability)
            }
            Self::Svm {
                variables,
                scaler,
                svm,
                sigmoid,
                ..
            } => crate::predict::svm_probabilities(variables, scaler, svm, sigmoid, states),
        }
    }
}

/// The precondition learner: an RBF SVM with Platt probabilities after feature selection.
#[derive(Clone, Debug, PartialEq)]
pub struct SvmPreconditionLearner {
    params: SvmLearnerParams,
}

impl SvmPreconditionLearner {
    /// A learner with checked parameters.
    ///
    /// # Errors
    /// [`ClassifyError::InvalidParameter`] from [`SvmLearnerParams::check`].
    pub fn new(params: SvmLearnerParams) -> Result<Self> {
        params.check()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &SvmLearnerParams {
        &self.params
    }

    /// Learns Pre(o, ·) from start states where the partition ran (`positives`) and where it
    /// did not (`negatives`), in the paper's order: subsample, select features, standardise,
    /// grid-search (C, γ) by stratified k-fold CV, fit the SVM on all rows, fit Platt's sigmoid
    /// on the chosen point's cross-validated decision values.
    ///
    /// Fallbacks (documented, not errors): one class only, or a class with one sample, gives a
    /// [`PreconditionClassifier::Constant`]; a class with fewer samples than folds lowers the
    /// folds to its count; no variable above the stability threshold keeps every variable (the
    /// linear selector found no signal, which a non-linear region such as a disc can cause; the
    /// SVM then decides).
    ///
    /// # Errors
    /// [`ClassifyError::DimensionMismatch`] when the two sets differ in width,
    /// [`ClassifyError::NonFinite`] for NaN or infinite values, [`ClassifyError::Empty`] when
    /// both sets are empty or have no columns.
    pub fn fit(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        seed: u64,
    ) -> Result<PreconditionClassifier> {
        self.fit_keeping(positives, negatives, &[], seed)
    }

    /// [`SvmPreconditionLearner::fit`] whose selected variables always include `keep`: the
    /// selection runs as usual and `keep` is added to what it chose (sorted, no repeats).
    ///
    /// # Errors
    /// As [`SvmPreconditionLearner::fit`], and [`ClassifyError::InvalidParameter`] for an
    /// index in `keep` past the state's width.
    pub fn fit_keeping(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        keep: &[usize],
        seed: u64,
    ) -> Result<PreconditionClassifier> {
        self.fit_variables(positives, negatives, Variables::Keeping(keep), seed)
    }

    /// [`SvmPreconditionLearner::fit`] on exactly the variables `variables`, without feature
    /// selection: everything else (subsample, standardise, grid search, Platt) as `fit`. With
    /// the same rows and seed, `fit_on(p, n, v ∪ w)` equals `fit_keeping(p, n, w)` whenever the
    /// selection would choose within `v ∪ w`, at the cost of the grid search alone.
    ///
    /// # Errors
    /// As [`SvmPreconditionLearner::fit_keeping`], and [`ClassifyError::InvalidParameter`] for
    /// an empty `variables`.
    pub fn fit_on(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        variables: &[usize],
        seed: u64,
    ) -> Result<PreconditionClassifier> {
        if variables.is_empty() {
            return Err(ClassifyError::invalid(
                "variables",
                "[]",
                "must name at least one column",
            ));
        }
        self.fit_variables(positives, negatives, Variables::Exactly(variables), seed)
    }

    fn fit_variables(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        chosen: Variables<'_>,
        seed: u64,
    ) -> Result<PreconditionClassifier> {
        let p = &self.params;
        let (keep, name) = match chosen {
            Variables::Keeping(k) => (k, "keep"),
            Variables::Exactly(k) => (k, "variables"),
        };
        if let Some(&bad) = keep.iter().find(|&&v| v >= positives.ncols()) {
            return Err(ClassifyError::invalid(
                name,
                bad,
                "is not a column of the training data",
            ));
        }
        let d = positives.ncols();
        if negatives.ncols() != d && negatives.nrows() > 0 && positives.nrows() > 0 {
            return Err(ClassifyError::DimensionMismatch {
                what: "negatives columns (must equal the positives')".into(),
                expected: d,
                got: negatives.ncols(),
            });
        }
        check_finite(positives, "positives")?;
        check_finite(negatives, "negatives")?;
        let (np, nn) = (positives.nrows(), negatives.nrows());
        if np + nn == 0 {
            return Err(ClassifyError::Empty("precondition training data".into()));
        }
        if np < 2 || nn < 2 {
            let reason = format!("{np} positive and {nn} negative sample(s)");
            return Ok(constant(np, nn, reason));
        }
        if d == 0 {
            return Err(ClassifyError::Empty(
                "precondition training data (no columns)".into(),
            ));
        }
        let _span = tracing::info_span!("precondition", np, nn, d).entered();
        let pos = subsample(
            positives,
            p.max_per_class,
            pamdp_core::rng::task_seed(seed, 0),
        );
        let neg = subsample(
            negatives,
            p.max_per_class,
            pamdp_core::rng::task_seed(seed, 1),
        );
        let x = concatenate(Axis(0), &[pos.view(), neg.view()])
            .map_err(|e| ClassifyError::Empty(format!("precondition data: {e}")))?;
        let y: Vec<bool> = (0..x.nrows()).map(|i| i < pos.nrows()).collect();
        let folds = p.grid.folds.min(pos.nrows()).min(neg.nrows());

        let mut variables = match chosen {
            Variables::Keeping(_) => self.select_features(x.view(), &y, folds, seed)?,
            Variables::Exactly(_) => Vec::new(),
        };
        variables.extend_from_slice(keep);
        variables.sort_unstable();
        variables.dedup();
        let all: Vec<usize> = (0..x.nrows()).collect();
        let xs = select(x.view(), &all, &variables);
        let scaler = Scaler::fit(xs.view())?;
        let z = scaler.transform(xs.view())?;
        let grid = GridParams {
            folds,
            ..p.grid.clone()
        };
        let fold = stratified_folds(&y, folds, pamdp_core::rng::task_seed(seed, 3))?;
        let search = grid_with_folds(z.view(), &y, &grid, fold);
        let best = search.best_point();
        let svm = Box::new(Svm::fit(
            z.view(),
            &y,
            &SvmParams {
                c: best.c,
                gamma: best.gamma,
                ..p.grid.svm.clone()
            },
        )?);
        let sigmoid = Sigmoid::fit(&search.best_decisions, &y)?;
        Ok(PreconditionClassifier::Svm {
            variables,
            scaler,
            svm,
            sigmoid,
            c: best.c,
            gamma: best.gamma,
            cv_score: best.score,
        })
    }

    /// The selected variables (never empty).
    fn select_features(
        &self,
        x: ArrayView2<'_, f64>,
        y: &[bool],
        folds: usize,
        seed: u64,
    ) -> Result<Vec<usize>> {
        let d = x.ncols();
        let seed = pamdp_core::rng::task_seed(seed, 2);
        Ok(match &self.params.selection {
            Selection::All => (0..d).collect(),
            Selection::AnovaTopK { k } => anova_top_k(x, y, (*k).min(d))?,
            Selection::Wrapper(w) => {
                let w = WrapperParams {
                    folds: w.folds.min(folds),
                    ..w.clone()
                };
                wrapper_selection(x, y, None, &w, seed)?
            }
            Selection::Stability(sp) => {
                let (selected, resamples) = stability_selected(x, y, sp, seed)?;
                if selected.is_empty() {
                    tracing::debug!(resamples, "no variable selected; keeping all");
                    (0..d).collect()
                } else {
                    selected
                }
            }
        })
    }
}

impl PreconditionLearner for SvmPreconditionLearner {
    fn learn(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        seed: u64,
    ) -> pamdp_core::Result<Box<dyn PreconditionModel>> {
        Ok(Box::new(self.fit(positives, negatives, seed)?))
    }

    fn max_rows_per_class(&self) -> Option<usize> {
        Some(self.params.max_per_class)
    }

    fn learn_keeping(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        keep: &[usize],
        seed: u64,
    ) -> pamdp_core::Result<Box<dyn PreconditionModel>> {
        Ok(Box::new(
            self.fit_keeping(positives, negatives, keep, seed)?,
        ))
    }

    fn learn_on(
        &self,
        positives: ArrayView2<'_, f64>,
        negatives: ArrayView2<'_, f64>,
        variables: &[usize],
        seed: u64,
    ) -> pamdp_core::Result<Box<dyn PreconditionModel>> {
        Ok(Box::new(
            self.fit_on(positives, negatives, variables, seed)?,
        ))
    }
}

/// Which variables a fit reads: the selection's and some kept ones, or exactly the given ones.
#[derive(Clone, Copy)]
enum Variables<'a> {
    Keeping(&'a [usize]),
    Exactly(&'a [usize]),
}

fn constant(np: usize, nn: usize, reason: String) -> PreconditionClassifier {
    PreconditionClassifier::Constant {
        probability: (np as f64 + 1.0) / ((np + nn) as f64 + 2.0),
        reason,
    }
}

/// At most `max` rows of `x`, chosen without replacement by a generator seeded with `seed`,
/// kept in their original order; all rows when there are at most `max`.
fn subsample(x: ArrayView2<'_, f64>, max: usize, seed: u64) -> Array2<f64> {
    if x.nrows() <= max {
        return x.to_owned();
    }
    let mut idx: Vec<usize> = (0..x.nrows()).collect();
    idx.shuffle(&mut pamdp_core::rng::rng(seed));
    idx.truncate(max);
    idx.sort_unstable();
    let cols: Vec<usize> = (0..x.ncols()).collect();
    select(x, &idx, &cols)
}
