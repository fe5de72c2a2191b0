//! `learn`, the learned `Model`, its `Plan`s, and `solve` for PPDDL files.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use parasym::pipeline::Cuts;
use parasym::pipeline::{Learned, Overrides, Pipeline, Predicate, Preset};
use parasym::report::{PlanReport, PredictedBy};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::dataset::{Dataset, Manifest};
use crate::errors::{ModelError, PlanError, from_model_file, from_pipeline, from_plan};

/// The settings of one learning run, as `parasym learn` takes them.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The settings to start from.
    pub preset: Preset,
    /// What the user overrides.
    pub overrides: Overrides,
    /// The domain's name in PPDDL.
    pub name: String,
    /// Base seed.
    pub seed: u64,
}

/// Builds the pipeline the settings describe, exactly as `parasym learn` does: the preset
/// with the overrides given ([`Preset::builder`]), the domain's name and the seed.
///
/// # Errors
/// [`parasym::pipeline::Error::Params`] for settings a stage refuses.
pub fn pipeline(s: &Settings) -> Result<Pipeline, parasym::pipeline::Error> {
    s.preset
        .builder(&s.overrides)?
        .name(&s.name)
        .seed(s.seed)
        .build()
}

/// A learned symbolic model: its symbols and operators, PPDDL, and planning.
#[pyclass(module = "parasym", frozen)]
#[derive(Debug)]
pub struct Model {
    pub(crate) inner: Learned,
}

/// One step of a plan: a skill, the θ range its parameter is drawn from, and the operator the
/// planner chose.
#[pyclass(module = "parasym", frozen, get_all)]
#[derive(Debug, Clone)]
pub struct PlanStep {
    /// The skill's name.
    pub skill: String,
    /// The skill's index in the manifest.
    pub skill_index: usize,
    /// The θ range's lower corner (one value per parameter).
    pub theta_lower: Vec<f64>,
    /// The θ range's upper corner.
    pub theta_upper: Vec<f64>,
    /// The operator's name in the PPDDL domain.
    pub operator: String,
    /// Lemma 1's bound on this step's θ choice, `√d·K·Δ/2` (0 when no θ was searched).
    pub bound: f64,
    /// How many of the data's tries the operator's outcome probabilities were counted from.
    pub tries: u32,
}

#[pymethods]
impl PlanStep {
    /// The range's midpoint: a θ inside the range.
    fn theta_mid(&self) -> Vec<f64> {
        self.theta_lower
            .iter()
            .zip(&self.theta_upper)
            .map(|(a, b)| 0.5 * (a + b))
            .collect()
    }

    fn __repr__(&self) -> String {
        let range: Vec<String> = self
            .theta_lower
            .iter()
            .zip(&self.theta_upper)
            .map(|(a, b)| format!("[{a:.4}, {b:.4}]"))
            .collect();
        format!("{}({}) [{}]", self.skill, range.join(" × "), self.operator)
    }
}

/// A plan: its steps in order, the predicted probability that they reach the goal run as
/// printed (open loop), the planner's closed-loop figure beside it, the goals it was made for
/// and the PPDDL problem.
#[pyclass(module = "parasym", frozen, get_all)]
#[derive(Debug, Clone)]
pub struct Plan {
    /// The steps in order.
    pub steps: Vec<PlanStep>,
    /// The probability that the steps, run in order as printed (open loop, θ drawn from each
    /// step's range), reach the goal: `open_loop_from_images` where the model has images,
    /// else `open_loop_success` (`predicted_by` says which; `parasym::report::PlanReport`).
    pub predicted_success: f64,
    /// Which prediction `predicted_success` is: `"images"` or `"symbolic"`.
    pub predicted_by: String,
    /// The symbolic model's probability that the steps run in order, whatever happens in
    /// between, reach the goal (open loop; `SymbolicModel::open_loop_success`).
    pub open_loop_success: f64,
    /// The planner's probability of reaching the goal with its policy, which chooses each step
    /// again from the symbols reached (closed loop): not the printed sequence's.
    pub closed_loop_success: f64,
    /// Equation 2 from the data's images (`Learned::image_open_loop`): the share of 1,000
    /// states, drawn from `start` or the data's start states in the start situation and
    /// carried through the steps by the data's nearest tries, that end in the goal. `None`
    /// for a model saved before the images were kept.
    pub open_loop_from_images: Option<f64>,
    /// Per step, Equation 2's running product from the images: the share of those states that
    /// satisfied the next step's precondition after this step and every one before it (the
    /// goal, after the last). `None` with `open_loop_from_images`.
    pub open_loop_per_step: Option<Vec<f64>>,
    /// Theorem 3's bound on the plan's θ choices: the steps' bounds summed, at most 1.
    pub theorem3_bound: f64,
    /// The operators made at planning time to reach a goal the learned symbols cannot say
    /// (`parasym::pipeline::reach`), by name; empty when the plan is over the learned model.
    pub goal_operators: Vec<String>,
    /// The goal predicates.
    pub goals: Vec<String>,
    /// The PPDDL problem (start symbols and goal literals).
    pub problem_pddl: String,
    /// Seconds the planner took.
    pub plan_seconds: f64,
}

#[pymethods]
impl Plan {
    fn __len__(&self) -> usize {
        self.steps.len()
    }

    fn __repr__(&self) -> String {
        let steps: Vec<String> = self.steps.iter().map(PlanStep::__repr__).collect();
        format!(
            "Plan({} steps, predicted success {:.3} run as printed ({}): {})",
            self.steps.len(),
            self.predicted_success,
            self.predicted_by,
            steps.join("; ")
        )
    }
}

/// A JSON value as the Python object `json.loads` makes of it.
pub(crate) fn to_python(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    let text = v.to_string();
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

#[pymethods]
impl Model {
    /// Plans for a conjunction of goal predicates over named state variables, e.g.
    /// `["|wall1.phi| > 1.2", "|wall2.phi| > 1.2"]`, from the data's start symbols or, given
    /// `start` (one value per state variable), from the symbols of that state.
    ///
    /// `image` is the conditional density the prediction from the images draws each step's next
    /// state from: `"nearest"` (the default: one of the 10 tries that started nearest) or
    /// `"theta_kernel"` (the θ-conditional KDE of the tries in the same symbols); docs/guide.md,
    /// "Images", compares them.
    ///
    /// Raises `GoalError` for a goal that cannot be read, names an unknown variable or that no
    /// symbol satisfies; `PlanError` when the goal cannot be reached; `ValueError` for another
    /// `image`.
    #[pyo3(signature = (goals, start = None, image = "nearest"))]
    fn plan(
        &self,
        py: Python<'_>,
        goals: Vec<String>,
        start: Option<Vec<f64>>,
        image: &str,
    ) -> PyResult<Plan> {
        let kind = match image {
            "nearest" => parasym::pipeline::images::ImageKind::Nearest,
            "theta_kernel" => parasym::pipeline::images::ImageKind::ThetaKernel,
            other => {
                return Err(PyValueError::new_err(format!(
                    "image: `{other}` is not `nearest` or `theta_kernel`"
                )));
            }
        };
        let images = parasym::pipeline::images::ImageParams {
            kind,
            ..parasym::pipeline::images::ImageParams::default()
        };
        let learned = &self.inner;
        let goal: Vec<Predicate> = goals
            .iter()
            .map(|g| Predicate::parse(g))
            .collect::<Result<_, _>>()
            .map_err(|e| from_pipeline(py, e.into()))?;
        if let Some(s) = &start {
            learned
                .state_space
                .check(s)
                .map_err(|e| PyValueError::new_err(format!("start: {e}")))?;
        }
        let start_state = start;
        let start = start_state
            .as_ref()
            .map(|s| parasym::pipeline::execute::state_symbols(learned, s));
        let pipe = Pipeline::builder()
            .and_then(|b| b.name(learned.model.name.clone()).build())
            .map_err(|e| from_pipeline(py, e))?;
        let t = Instant::now();
        let planned = py
            .detach(|| pipe.plan_goal(learned, &goal, start.as_deref()))
            .map_err(|e| from_plan(py, e))?;
        let plan_seconds = t.elapsed().as_secs_f64();
        let plan = &planned.plan;
        let problem_pddl = ppddl::write_problem(&planned.model(learned).model, &planned.problem)
            .map_err(|e| ModelError::new_err(e.to_string()))?;
        let report = py.detach(|| {
            PlanReport::for_goal_with(learned, &planned, start_state.as_ref(), &goal, &images)
        });
        Ok(Plan {
            steps: report
                .plan
                .iter()
                .zip(&plan.steps)
                .map(|(r, s)| PlanStep {
                    skill: r.skill.clone(),
                    skill_index: s.skill.index(),
                    theta_lower: r.theta_range.0.clone(),
                    theta_upper: r.theta_range.1.clone(),
                    operator: r.operator.clone(),
                    bound: r.bound,
                    tries: r.tries,
                })
                .collect(),
            theorem3_bound: report.theorem3_bound,
            goal_operators: report.goal_operators.clone(),
            predicted_success: report.predicted_success,
            predicted_by: match report.predicted_by {
                PredictedBy::Images => "images",
                PredictedBy::Symbolic => "symbolic",
            }
            .to_string(),
            open_loop_success: report.predicted_open_loop_symbolic,
            closed_loop_success: report.closed_loop_success,
            open_loop_from_images: report.predicted_open_loop_from_images,
            open_loop_per_step: report.images_per_step,
            goals,
            problem_pddl,
            plan_seconds,
        })
    }

    /// Saves the model (MessagePack with a format version), atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        parasym::model::save(&self.inner, &path).map_err(from_model_file)
    }

    /// Loads a model saved by `Model.save` or `parasym learn` (`model.msgpack`). Raises
    /// `ModelError` for another kind of file or format version.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py
            .detach(|| parasym::model::load(&path))
            .map_err(from_model_file)?;
        Ok(Self { inner })
    }

    /// The model as a PPDDL domain, for any planner.
    fn domain_pddl(&self) -> PyResult<String> {
        ppddl::write_domain(&self.inner.model).map_err(|e| ModelError::new_err(e.to_string()))
    }

    /// The model described in words (as `parasym inspect`).
    fn describe(&self) -> String {
        parasym::inspect::describe(&self.inner)
    }

    /// The domain's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.model.name.clone()
    }

    /// The manifest of the data it was learned from.
    #[getter]
    fn manifest(&self) -> Manifest {
        Manifest::of(&self.inner.state_space, &self.inner.skills)
    }

    /// The symbols as dicts: `id`, `name` (as in PPDDL), `kind` (`"distributional"` or
    /// `"conditional"`), `variables` (state-variable names) and `description`.
    #[getter]
    fn symbols(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let names = self.inner.state_space.names();
        let v: Vec<serde_json::Value> = self
            .inner
            .model
            .symbols
            .iter()
            .map(|s| {
                serde_json::json!({
                    "id": s.id.0,
                    "name": s.name,
                    "kind": match s.kind {
                        pamdp_core::SymbolKind::Distributional => "distributional",
                        pamdp_core::SymbolKind::Conditional => "conditional",
                    },
                    "variables": s.variables.iter().map(|&i| names.get(i).cloned().unwrap_or_default()).collect::<Vec<_>>(),
                    "description": s.description,
                })
            })
            .collect();
        to_python(py, &serde_json::Value::Array(v))
    }

    /// The operators as dicts: `name`, `skill`, `theta_lower`, `theta_upper`, `precondition`
    /// (list of `(symbol name, positive)`), `outcomes` (list of dicts with `probability`,
    /// `add`, `delete` symbol names and `reward`).
    #[getter]
    fn operators(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let m = &self.inner.model;
        let sym = |id: pamdp_core::SymbolId| {
            m.symbols
                .get(id.index())
                .map_or_else(|| format!("symbol_{}", id.0), |s| s.name.clone())
        };
        let v: Vec<serde_json::Value> = m
            .operators
            .iter()
            .map(|o| {
                serde_json::json!({
                    "name": o.name,
                    "skill": self.inner.skills.get(o.skill.index()).map(|s| s.name.clone()),
                    "theta_lower": o.theta_range.lower(),
                    "theta_upper": o.theta_range.upper(),
                    "precondition": o.precondition.iter().map(|l| (sym(l.symbol), l.positive)).collect::<Vec<_>>(),
                    "outcomes": o.outcomes.iter().map(|out| serde_json::json!({
                        "probability": out.probability.get(),
                        "add": out.add.iter().map(|&s| sym(s)).collect::<Vec<_>>(),
                        "delete": out.delete.iter().map(|&s| sym(s)).collect::<Vec<_>>(),
                        "reward": out.reward,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        to_python(py, &serde_json::Value::Array(v))
    }

    /// The names of the symbols that hold at the data's start states.
    #[getter]
    fn start_symbols(&self) -> Vec<String> {
        let m = &self.inner.model;
        self.inner
            .start_symbols
            .iter()
            .filter_map(|s| m.symbols.get(s.index()).map(|x| x.name.clone()))
            .collect()
    }

    /// The names of the symbols that describe a state (one value per state variable).
    fn state_symbols(&self, state: Vec<f64>) -> PyResult<Vec<String>> {
        let s = state;
        self.inner
            .state_space
            .check(&s)
            .map_err(|e| PyValueError::new_err(format!("state: {e}")))?;
        let m = &self.inner.model;
        Ok(parasym::pipeline::execute::state_symbols(&self.inner, &s)
            .iter()
            .filter_map(|id| m.symbols.get(id.index()).map(|x| x.name.clone()))
            .collect())
    }

    /// Wall-clock seconds per learning stage, in order.
    #[getter]
    fn stage_seconds(&self) -> Vec<(String, f64)> {
        self.inner
            .stage_seconds
            .0
            .iter()
            .map(|(stage, s)| (stage.to_string(), *s))
            .collect()
    }

    /// The number of partitions the model was built from.
    #[getter]
    fn partitions(&self) -> usize {
        self.inner.partitions.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}: {} symbols, {} operators, {} partitions)",
            self.inner.model.name,
            self.inner.model.symbols.len(),
            self.inner.model.operators.len(),
            self.inner.partitions.len()
        )
    }
}

/// Learns a symbolic model from a dataset: the paper's stages in order (partition,
/// preconditions, effects, θ search, operators), with the settings of `parasym learn`.
///
/// `preset` is `"auto"` (the default, also for None: each variable's clustering scale chosen
/// from the gaps between its values), `"catapult"` or `"coffee"` (the paper's settings), as
/// `parasym learn --preset`; `eps`, `min_samples`, `min_partition_samples` and `fast` override
/// it (`"catapult"`'s DBSCAN min 100 and partitions of 20 are per 10,000 transitions, raised
/// in proportion on more data unless given, as `parasym learn` does); `cuts` is `"both"`, `"pairs"`, `"outcomes"` or `"none"`, as `parasym learn --cuts`;
/// `theta_eps` is Lemma 1's ε (default 0.01), as `parasym learn --theta-eps`;
/// `partition_cut` is `"effect_clusters"` (the default for None) or `"regression"`, how Θ is
/// cut before option partitioning, as `parasym learn --partition-cut`. The GIL is
/// released while learning runs;
/// `progress(stage, done, total)`, if given, is called with the GIL held, from worker threads.
/// An exception it raises is raised by `learn` once learning ends.
///
/// Before learning, the data are checked as `parasym learn` checks them
/// (`pamdp_core::audit`, docs/dataset-format.md): each finding (an outlying reading, a repeated
/// or conflicting (episode, step) row, a broken episode chain) is a `UserWarning` naming its
/// rows, and rows with outlying readings are left out of learning unless `keep_outliers`.
///
/// Raises `ValueError` for bad settings, `DatasetError` for a dataset that cannot give a model
/// (no executed row, a single one, no state variables, …), `ModelError` when a stage fails.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (dataset, preset = None, eps = None, min_samples = None, min_partition_samples = None, fast = false, name = "learned".to_string(), seed = 0, progress = None, cuts = "both", keep_outliers = false, theta_eps = None, partition_cut = None))]
pub fn learn(
    py: Python<'_>,
    dataset: &Bound<'_, Dataset>,
    preset: Option<&str>,
    eps: Option<f64>,
    min_samples: Option<usize>,
    min_partition_samples: Option<usize>,
    fast: bool,
    name: String,
    seed: u64,
    progress: Option<Py<PyAny>>,
    cuts: &str,
    keep_outliers: bool,
    theta_eps: Option<f64>,
    partition_cut: Option<&str>,
) -> PyResult<Model> {
    let partition_cut = match partition_cut {
        None => None,
        Some("effect_clusters") => Some(parasym::pipeline::CutMethod::EffectClusters),
        Some("regression") => Some(parasym::pipeline::CutMethod::Regression),
        Some(other) => {
            return Err(PyValueError::new_err(format!(
                "partition_cut: `{other}` is not `effect_clusters` or `regression`"
            )));
        }
    };
    let preset = match preset {
        None => Preset::default(),
        Some(p) => p.parse().map_err(PyValueError::new_err)?,
    };
    let cuts: Cuts = cuts.parse().map_err(PyValueError::new_err)?;
    let settings = Settings {
        preset,
        overrides: Overrides {
            eps,
            min_samples,
            min_partition_samples,
            fast,
            cuts,
            theta_epsilon: theta_eps,
            partition_cut,
        },
        name,
        seed,
    };
    // Settings a stage refuses are refused before the data are checked.
    let pipe = pipeline(&settings).map_err(|e| from_pipeline(py, e))?;
    let pruned;
    let data = match checked(py, &dataset.get().inner, keep_outliers)? {
        Some(kept) => {
            pruned = kept;
            &pruned
        }
        None => &dataset.get().inner,
    };
    // The preset's floors for this much data (`Preset::for_data`), as `parasym learn` sets them.
    let floors = settings.preset.for_data(&settings.overrides, data.len());
    let mut pipe = if floors == settings.overrides {
        pipe
    } else {
        let settings = Settings {
            overrides: floors,
            ..settings
        };
        pipeline(&settings).map_err(|e| from_pipeline(py, e))?
    };
    let failure: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
    if let Some(cb) = progress {
        let failure = Arc::clone(&failure);
        pipe = pipe.with_progress(move |stage, p| {
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (stage, p.done, p.total))
                    && let Ok(mut f) = failure.lock()
                    && f.is_none()
                {
                    *f = Some(e);
                }
            });
        });
    }
    let learned = py.detach(|| pipe.learn(data));
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    Ok(Model {
        inner: learned.map_err(|e| from_pipeline(py, e))?,
    })
}

/// The checks of `parasym learn` before learning: a `DatasetError` when the data cannot give
/// a model, a `UserWarning` per finding of `pamdp_core::audit::audit`, and the data without
/// its outlying rows (`None`: learn from the data as they are).
fn checked(
    py: Python<'_>,
    data: &pamdp_core::Dataset,
    keep_outliers: bool,
) -> PyResult<Option<pamdp_core::Dataset>> {
    use pamdp_core::audit;
    let refuse = |why: String| {
        crate::errors::dataset_error(
            py,
            format!("the dataset cannot give a model: {why}"),
            crate::errors::Location::default(),
        )
    };
    if let Some(why) = audit::cannot_learn(data) {
        return Err(refuse(why));
    }
    let found = audit::audit(data, &audit::AuditParams::default());
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for w in &found.warnings {
        let mut text = w.to_string();
        if keep_outliers {
            text = text
                .replace(
                    "the row is left out of learning",
                    "kept (keep_outliers=True)",
                )
                .replace("are left out of learning", "are kept (keep_outliers=True)");
        }
        let text = std::ffi::CString::new(text.replace('\0', " "))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        PyErr::warn(py, &category, &text, 1)?;
    }
    if keep_outliers || found.outlier_rows.is_empty() {
        return Ok(None);
    }
    let kept = audit::without_rows(data, &found.outlier_rows);
    if let Some(why) = audit::cannot_learn(&kept) {
        return Err(refuse(format!(
            "{why}, once its {} row(s) with outliers are left out (keep_outliers=True keeps \
             them)",
            found.outlier_rows.len()
        )));
    }
    Ok(Some(kept))
}

/// Grounds a PPDDL problem and plans for it with LRTDP, RTDP or value iteration, returning
/// the fields of `parasym solve --json` as a dict. `domain` is a file holding the domain (or
/// domain and problem); `problem` a problem file (a lone problem file reads `domain.pddl`
/// beside it). `heuristic`: `"zero"` or `"min-min"`; `objective`: `"cost"` or `"maxprob"`;
/// `algorithm`: `"lrtdp"`, `"rtdp"` or `"vi"`.
///
/// Raises `PlanError` for a file that cannot be read or parsed or a problem that cannot be
/// solved; `ValueError` for an unknown setting.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (domain, problem = None, heuristic = "zero", objective = "cost", algorithm = "lrtdp", epsilon = 1e-3, seed = 0, simulate = 0))]
pub fn solve(
    py: Python<'_>,
    domain: PathBuf,
    problem: Option<PathBuf>,
    heuristic: &str,
    objective: &str,
    algorithm: &str,
    epsilon: f64,
    seed: u64,
    simulate: usize,
) -> PyResult<Py<PyAny>> {
    let params = planner::PlannerParams {
        algorithm: algorithm.parse().map_err(PyValueError::new_err)?,
        heuristic: heuristic.parse().map_err(PyValueError::new_err)?,
        objective: objective.parse().map_err(PyValueError::new_err)?,
        epsilon,
        seed,
        ..planner::PlannerParams::default()
    };
    let out = py.detach(|| -> Result<serde_json::Value, String> {
        let t0 = Instant::now();
        let (d, p) = ppddl::load(&domain, problem.as_deref())
            .map_err(|e| format!("reading {}: {e}", domain.display()))?;
        let task = ppddl::ground(&d, &p).map_err(|e| e.to_string())?;
        let ground_seconds = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let mut sol = planner::solve(&task, &params).map_err(|e| e.to_string())?;
        let solve_seconds = t1.elapsed().as_secs_f64();
        let stats = sol.stats();
        let eval = sol.evaluate();
        let report = planner::Report::new(
            &task,
            &mut sol,
            &stats,
            &eval,
            ground_seconds,
            solve_seconds,
            simulate,
            seed,
        );
        serde_json::to_value(&report).map_err(|e| e.to_string())
    });
    to_python(py, &out.map_err(PlanError::new_err)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_build() {
        for preset in Preset::ALL {
            let s = Settings {
                preset,
                overrides: Overrides {
                    eps: Some(0.3),
                    min_samples: Some(10),
                    min_partition_samples: None,
                    fast: true,
                    cuts: Cuts::Pairs,
                    theta_epsilon: None,
                    partition_cut: None,
                },
                name: "t".into(),
                seed: 1,
            };
            let p = pipeline(&s).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p.seed, 1);
            assert_eq!(p.name, "t");
            assert_eq!(p.start_clusters.params().min_samples, 10);
            let cuts = p.intersection.params();
            assert!(cuts.enabled && !cuts.outcomes);
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        let s = Settings {
            preset: Preset::Catapult,
            overrides: Overrides {
                eps: Some(-1.0),
                ..Overrides::default()
            },
            name: "t".into(),
            seed: 0,
        };
        assert!(matches!(
            pipeline(&s),
            Err(parasym::pipeline::Error::Params(_))
        ));
    }
}
