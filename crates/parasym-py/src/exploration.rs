//! `explore`: the `explore` crate's loop over a Gymnasium environment written in Python.
//!
//! The loop runs over any [`pamdp_core::Environment`]. `PyEnv` is one: it steps an adapter
//! object of the Python package (`parasym._explore._Adapter`), which turns a skill and θ into
//! the environment's `(k, Box vector)` action exactly as `parasym.collect` does. The loop runs
//! every episode on its own copy of the environment ([`Clone`]), so each copy is a
//! `copy.deepcopy` of the environment as it was given, made by the adapter: episodes never share
//! a Python object, whichever thread runs them, and a seed gives the same data.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use ::explore::{Control, ExploreParams, Goal, RoundReport};
use pamdp_core::{Environment, Skill, SkillId, State, StateSpace, Step};
use parasym::pipeline::Predicate;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::dataset::{Dataset, Manifest};
use crate::errors::{GoalError, from_pipeline};
use crate::model::{Settings, pipeline, to_python};

/// The first Python error of a run, raised once the run is over.
type Failure = Arc<Mutex<Option<PyErr>>>;

fn keep(failure: &Failure, e: PyErr) {
    if let Ok(mut f) = failure.lock()
        && f.is_none()
    {
        *f = Some(e);
    }
}

/// A Python environment as a [`pamdp_core::Environment`], through its adapter.
///
/// `reset` cannot fail in the trait, so a Python error there is kept: the episode's first
/// `execute` reports it (and `is_terminal` says no until then, so that it is called), and the
/// run raises the Python error itself when it is over.
struct PyEnv {
    adapter: Py<PyAny>,
    space: StateSpace,
    skills: Vec<Skill>,
    /// The last state the environment returned, and whether its episode ended there
    /// (`terminated` or `truncated`).
    last: Option<(State, bool)>,
    /// An error of this copy's `copy` or `reset`, reported by the next `execute`.
    pending: Option<String>,
    failure: Failure,
}

impl Clone for PyEnv {
    fn clone(&self) -> Self {
        let copied = Python::attach(|py| {
            self.adapter
                .call_method0(py, "copy")
                .map_err(|e| self.fail(e))
        });
        let (adapter, pending) = match copied {
            Ok(a) => (a, None),
            Err(msg) => (Python::attach(|py| self.adapter.clone_ref(py)), Some(msg)),
        };
        Self {
            adapter,
            space: self.space.clone(),
            skills: self.skills.clone(),
            last: None,
            pending,
            failure: Arc::clone(&self.failure),
        }
    }
}

impl PyEnv {
    /// Keeps the Python error for the end of the run and gives its text.
    fn fail(&self, e: PyErr) -> String {
        let text = e.to_string();
        keep(&self.failure, e);
        text
    }

    fn env_error(msg: String) -> pamdp_core::Error {
        pamdp_core::Error::Stage {
            stage: "environment".into(),
            message: msg,
        }
    }
}

impl Environment for PyEnv {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }

    fn skills(&self) -> &[Skill] {
        &self.skills
    }

    fn reset(&mut self, rng: &mut dyn rand::Rng) -> State {
        let seed = rng.next_u32();
        let got = Python::attach(|py| {
            self.adapter
                .call_method1(py, "reset", (seed,))
                .and_then(|s| s.extract::<Vec<f64>>(py))
                .map_err(|e| self.fail(e))
        });
        match got {
            Ok(s) => {
                self.last = Some((s.clone(), false));
                s
            }
            Err(msg) => {
                self.pending.get_or_insert(msg);
                self.last = None;
                vec![0.0; self.space.dim()]
            }
        }
    }

    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        _rng: &mut dyn rand::Rng,
    ) -> pamdp_core::Result<Step> {
        if let Some(msg) = self.pending.take() {
            return Err(Self::env_error(msg));
        }
        self.skills
            .get(skill.index())
            .ok_or_else(|| pamdp_core::Error::UnknownSkill(format!("index {}", skill.index())))?
            .check_theta(theta)?;
        let got = Python::attach(|py| {
            self.adapter
                .call_method1(py, "step", (skill.index(), theta.to_vec()))
                .and_then(|r| r.extract::<(Vec<f64>, f64, bool, bool)>(py))
                .map_err(|e| self.fail(e))
        });
        let (next, reward, executed, ended) = got.map_err(Self::env_error)?;
        if next.len() != self.space.dim() {
            return Err(pamdp_core::Error::DimensionMismatch {
                what: "the environment's observation".into(),
                expected: self.space.dim(),
                got: next.len(),
            });
        }
        self.last = Some((next.clone(), ended));
        Ok(Step {
            next,
            reward,
            executed,
        })
    }

    fn is_terminal(&self, s: &State) -> bool {
        self.pending.is_none()
            && self
                .last
                .as_ref()
                .is_some_and(|(last, ended)| *ended && last == s)
    }
}

/// What `explore` returns: why the run stopped, every round's report and the data.
#[pyclass(module = "parasym", frozen, get_all)]
#[derive(Debug)]
pub struct Exploration {
    /// `"target_reached"`, `"budget_spent"` or `"interrupted"` (the callback returned
    /// `False`; with a dataset file, calling `explore` again resumes).
    pub stop: String,
    /// One dict per round (the fields of `parasym explore --json`'s rounds), a resumed run's
    /// earlier rounds first.
    pub rounds: Py<PyAny>,
    /// All the data collected (the dataset file's content, when there is one).
    dataset: Py<Dataset>,
}

#[pymethods]
impl Exploration {
    fn __repr__(&self, py: Python<'_>) -> String {
        let rounds = self.rounds.bind(py).len().unwrap_or(0);
        let n = self.dataset.get().inner.len();
        format!(
            "Exploration(stop={:?}, rounds={rounds}, transitions={n})",
            self.stop
        )
    }
}

/// A round's report as the dict `parasym.explore` gives (the fields of `RoundReport`).
fn round_dict(py: Python<'_>, r: &RoundReport) -> PyResult<Py<PyAny>> {
    let v = serde_json::to_value(r).map_err(|e| PyValueError::new_err(e.to_string()))?;
    to_python(py, &v)
}

/// Runs the exploration loop (the native half of `parasym.explore`, which documents it).
/// `adapter` has `copy()`, `reset(seed) -> list` and `step(k, θ) -> (list, reward, executed,
/// ended)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (adapter, manifest, goal, budget, target, initial_transitions, round_transitions, growth, measure_runs, closed_loop, random_share, max_steps, seed, dataset, preset, fast, callback))]
pub fn explore(
    py: Python<'_>,
    adapter: Py<PyAny>,
    manifest: &Bound<'_, Manifest>,
    goal: Vec<String>,
    budget: usize,
    target: f64,
    initial_transitions: usize,
    round_transitions: usize,
    growth: f64,
    measure_runs: usize,
    closed_loop: bool,
    random_share: f64,
    max_steps: u32,
    seed: u64,
    dataset: Option<PathBuf>,
    preset: Option<&str>,
    fast: bool,
    callback: Option<Py<PyAny>>,
) -> PyResult<Exploration> {
    let m = manifest.get();
    let params = ExploreParams {
        budget,
        target,
        initial_transitions,
        round_transitions,
        growth,
        measure_runs,
        closed_loop,
        random_share,
        max_steps_per_episode: max_steps,
        seed,
        dataset,
        ..ExploreParams::default()
    }
    .check()
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let predicates: Vec<Predicate> = goal
        .iter()
        .map(|g| Predicate::parse(g).map_err(|e| GoalError::new_err(format!("goal `{g}`: {e}"))))
        .collect::<PyResult<_>>()?;
    if predicates.is_empty() {
        return Err(GoalError::new_err("the goal needs at least one predicate"));
    }
    for p in &predicates {
        p.index_in(&m.space)
            .map_err(|e| GoalError::new_err(e.to_string()))?;
    }
    let preset = match preset {
        None => parasym::pipeline::Preset::default(),
        Some(p) => p.parse().map_err(PyValueError::new_err)?,
    };
    let settings = Settings {
        preset,
        overrides: parasym::pipeline::Overrides {
            fast,
            ..parasym::pipeline::Overrides::default()
        },
        name: "explored".into(),
        seed: 0,
    };
    let pipe = pipeline(&settings).map_err(|e| from_pipeline(py, e))?;
    let failure: Failure = Arc::new(Mutex::new(None));
    let env = PyEnv {
        adapter,
        space: m.space.clone(),
        skills: m.skills.clone(),
        last: None,
        pending: None,
        failure: Arc::clone(&failure),
    };
    let reached = |s: &State| parasym::pipeline::goal::all_hold(&predicates, &m.space, s);
    let run = py.detach(|| {
        params.run(
            &env,
            &pipe,
            Goal {
                predicates: &predicates,
                reached: &reached,
            },
            |r| {
                let Some(cb) = &callback else {
                    return Control::Continue;
                };
                Python::attach(|py| {
                    let answer = round_dict(py, r).and_then(|d| cb.call1(py, (d,)));
                    match answer {
                        Ok(a) if a.bind(py).is(&*pyo3::types::PyBool::new(py, false)) => {
                            Control::Stop
                        }
                        Ok(_) => Control::Continue,
                        Err(e) => {
                            keep(&failure, e);
                            Control::Stop
                        }
                    }
                })
            },
        )
    });
    if let Some(e) = failure.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    let run = run.map_err(|e| crate::errors::explore_error(py, e))?;
    let rounds = pyo3::types::PyList::empty(py);
    for r in &run.rounds {
        rounds.append(round_dict(py, r)?)?;
    }
    Ok(Exploration {
        stop: run.stop.name().into(),
        rounds: rounds.into_any().unbind(),
        dataset: Py::new(py, Dataset { inner: run.dataset })?,
    })
}
