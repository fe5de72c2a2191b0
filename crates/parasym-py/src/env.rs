//! The domains of the `domains` crate, stepped from Python: `parasym.envs` wraps them as
//! Gymnasium environments.

use numpy::PyArray1;
use pamdp_core::{Environment, SkillId, rng};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::dataset::Manifest;
use crate::errors::from_env;

/// The domains, one variant each. A new domain becomes one more variant here and one more name
/// in [`Domain::new`].
#[derive(Debug, Clone)]
enum Domain {
    Catapult(Box<domains::catapult::Catapult>),
    Coffee(Box<domains::coffee::Coffee>),
    Treasure(Box<domains::treasure::Treasure>),
}

impl Domain {
    fn new(name: &str) -> PyResult<Self> {
        let bad = |e: domains::Error| PyValueError::new_err(e.to_string());
        match name {
            "catapult" => Ok(Self::Catapult(Box::new(
                domains::catapult::Catapult::new(domains::catapult::CatapultParams::default())
                    .map_err(bad)?,
            ))),
            "coffee" => Ok(Self::Coffee(Box::new(
                domains::coffee::Coffee::new(domains::coffee::CoffeeParams::default())
                    .map_err(bad)?,
            ))),
            "treasure" => Ok(Self::Treasure(Box::new(
                domains::treasure::Treasure::new().map_err(bad)?,
            ))),
            other => Err(PyValueError::new_err(format!(
                "unknown domain `{other}` (catapult, coffee or treasure)"
            ))),
        }
    }

    fn env(&mut self) -> &mut dyn DynEnv {
        match self {
            Self::Catapult(e) => e.as_mut(),
            Self::Coffee(e) => e.as_mut(),
            Self::Treasure(e) => e.as_mut(),
        }
    }

    fn env_ref(&self) -> &dyn DynEnv {
        match self {
            Self::Catapult(e) => e.as_ref(),
            Self::Coffee(e) => e.as_ref(),
            Self::Treasure(e) => e.as_ref(),
        }
    }
}

/// [`Environment`] without `Clone`, so that it can be a trait object.
trait DynEnv {
    fn manifest(&self) -> Manifest;
    fn reset(&mut self, rng: &mut rng::SeedRng) -> Vec<f64>;
    fn reset_to(&mut self, s: &[f64]) -> pamdp_core::Result<Vec<f64>>;
    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        rng: &mut rng::SeedRng,
    ) -> pamdp_core::Result<pamdp_core::Step>;
    fn is_terminal(&self, s: &[f64]) -> bool;
}

impl<E: Environment> DynEnv for E {
    fn manifest(&self) -> Manifest {
        Manifest::of(self.state_space(), self.skills())
    }
    fn reset(&mut self, rng: &mut rng::SeedRng) -> Vec<f64> {
        Environment::reset(self, rng)
    }
    fn reset_to(&mut self, s: &[f64]) -> pamdp_core::Result<Vec<f64>> {
        Environment::reset_to(self, &s.to_vec())
    }
    fn execute(
        &mut self,
        skill: SkillId,
        theta: &[f64],
        rng: &mut rng::SeedRng,
    ) -> pamdp_core::Result<pamdp_core::Step> {
        Environment::execute(self, skill, theta, rng)
    }
    fn is_terminal(&self, s: &[f64]) -> bool {
        Environment::is_terminal(self, &s.to_vec())
    }
}

/// One of parasym's domains (`"catapult"`, `"coffee"` or `"treasure"`), stepped skill by
/// skill. Use `parasym.envs.CatapultEnv` / `CoffeeEnv` / `TreasureEnv` for the Gymnasium
/// interface.
#[pyclass(module = "parasym")]
#[derive(Debug)]
pub struct NativeEnv {
    domain: Domain,
    rng: rng::SeedRng,
    state: Vec<f64>,
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (domain, seed = 0))]
    fn new(domain: &str, seed: u64) -> PyResult<Self> {
        let mut domain = Domain::new(domain)?;
        let mut r = rng::rng(seed);
        let state = domain.env().reset(&mut r);
        Ok(Self {
            domain,
            rng: r,
            state,
        })
    }

    /// The state variables and skills.
    #[getter]
    fn manifest(&self) -> Manifest {
        self.domain.env_ref().manifest()
    }

    /// Starts an episode from the domain's start distribution; with a seed, the random
    /// stream restarts from it first, so the same seed gives the same episode.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f64>> {
        if let Some(s) = seed {
            self.rng = rng::rng(s);
        }
        self.state = self.domain.env().reset(&mut self.rng);
        PyArray1::from_slice(py, &self.state)
    }

    /// Starts an episode from a given state, where the domain can.
    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        state: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = state;
        self.state = self.domain.env().reset_to(&s).map_err(from_env)?;
        Ok(PyArray1::from_slice(py, &self.state))
    }

    /// Runs skill `skill` (its index) with parameter θ (the skill's own dimensions; extra
    /// values are ignored) and returns `(next state, reward, executed)`. The GIL is released
    /// while the skill runs. Raises `ValueError` for an unknown skill or a θ out of bounds.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        skill: usize,
        theta: Vec<f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool)> {
        let m = self.domain.env_ref().manifest();
        let info = m.skills.get(skill).ok_or_else(|| {
            PyValueError::new_err(format!(
                "skill index {skill}: the domain has {} skills",
                m.skills.len()
            ))
        })?;
        let dims = info.parameters.dim();
        if theta.len() < dims {
            return Err(PyValueError::new_err(format!(
                "skill `{}` takes {dims} parameter(s), got {}",
                info.name,
                theta.len()
            )));
        }
        let (domain, rng) = (&mut self.domain, &mut self.rng);
        let id = SkillId(skill as u32);
        let step = py
            .detach(|| domain.env().execute(id, &theta[..dims], rng))
            .map_err(from_env)?;
        self.state = step.next;
        Ok((
            PyArray1::from_slice(py, &self.state),
            step.reward,
            step.executed,
        ))
    }

    /// Whether the episode is over in this state (a goal or a dead end).
    fn is_terminal(&self, state: Vec<f64>) -> bool {
        self.domain.env_ref().is_terminal(&state)
    }

    /// A copy with its own simulator, random stream and state (`copy.copy` and
    /// `copy.deepcopy`, as `parasym.explore` makes one per episode).
    fn __copy__(&self) -> Self {
        Self {
            domain: self.domain.clone(),
            rng: self.rng.clone(),
            state: self.state.clone(),
        }
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }

    /// The current state.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.state)
    }
}
