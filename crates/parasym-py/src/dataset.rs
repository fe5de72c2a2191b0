//! `Manifest` and `Dataset`: numpy arrays and pandas frames in, numpy arrays out, and the
//! CSV and MessagePack files of docs/dataset-format.md.

use std::path::PathBuf;

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pamdp_core::{Dataset as CoreDataset, DatasetBuilder, Skill, SkillId, StateSpace, Transition};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{Location, dataset_error, from_dataset};

/// A skill as Python sees it: its name and its `(parameter, lower, upper)` dimensions.
pub type SkillSpec = (String, Vec<(String, f64, f64)>);

/// The state variables of a dataset and its skills with their parameter bounds
/// (`manifest.json` of docs/dataset-format.md).
///
/// `Manifest(state_variables, skills)`: `skills` is a list of `(name, [(parameter, lower,
/// upper), ...])` pairs or of dicts `{"name": ..., "parameters": [{"name", "lower",
/// "upper"}, ...]}` as in the JSON file.
#[pyclass(module = "parasym", frozen)]
#[derive(Debug, Clone)]
pub struct Manifest {
    pub(crate) inner: pamdp_core::io::Manifest,
    pub(crate) space: StateSpace,
    pub(crate) skills: Vec<Skill>,
}

impl Manifest {
    /// The manifest of a state space and skills.
    pub(crate) fn of(space: &StateSpace, skills: &[Skill]) -> Self {
        Self {
            inner: pamdp_core::io::Manifest::new(space, skills),
            space: space.clone(),
            skills: skills.to_vec(),
        }
    }

    fn checked(py: Python<'_>, inner: pamdp_core::io::Manifest) -> PyResult<Self> {
        let (space, skills) = inner
            .spaces()
            .map_err(|e| dataset_error(py, format!("manifest: {e}"), Location::default()))?;
        Ok(Self {
            inner,
            space,
            skills,
        })
    }

    /// The widest Θ_o.
    pub(crate) fn theta_width(&self) -> usize {
        self.skills
            .iter()
            .map(|s| s.parameters.dim())
            .max()
            .unwrap_or(0)
    }
}

fn parameter(item: &Bound<'_, PyAny>) -> PyResult<pamdp_core::io::ManifestParameter> {
    let (name, lower, upper) = if let Ok(d) = item.cast::<PyDict>() {
        let get = |k: &str| {
            d.get_item(k)?.ok_or_else(|| {
                PyValueError::new_err(format!("manifest parameter: no `{k}` in {d}"))
            })
        };
        (
            get("name")?.extract::<String>()?,
            get("lower")?.extract::<f64>()?,
            get("upper")?.extract::<f64>()?,
        )
    } else {
        item.extract::<(String, f64, f64)>()?
    };
    Ok(pamdp_core::io::ManifestParameter { name, lower, upper })
}

fn skill(item: &Bound<'_, PyAny>) -> PyResult<pamdp_core::io::ManifestSkill> {
    let (name, params): (String, Bound<'_, PyAny>) = if let Ok(d) = item.cast::<PyDict>() {
        let name = d
            .get_item("name")?
            .ok_or_else(|| PyValueError::new_err(format!("manifest skill: no `name` in {d}")))?
            .extract::<String>()?;
        let params = match d.get_item("parameters")? {
            Some(p) => p,
            None => PyList::empty(item.py()).into_any(),
        };
        (name, params)
    } else if let Ok(name) = item.extract::<String>() {
        (name, PyList::empty(item.py()).into_any())
    } else {
        item.extract::<(String, Bound<'_, PyAny>)>()?
    };
    let parameters = params
        .try_iter()?
        .map(|p| parameter(&p?))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(pamdp_core::io::ManifestSkill { name, parameters })
}

#[pymethods]
impl Manifest {
    /// The manifest itself: it is immutable, so a copy (`copy.copy`, `copy.deepcopy`, as
    /// `parasym.explore` copies an environment holding one) may share it.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    #[new]
    fn new(
        py: Python<'_>,
        state_variables: Vec<String>,
        skills: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let skills = skills
            .try_iter()?
            .map(|s| skill(&s?))
            .collect::<PyResult<Vec<_>>>()?;
        Self::checked(
            py,
            pamdp_core::io::Manifest {
                state_variables,
                skills,
            },
        )
    }

    /// A manifest from its JSON text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        let inner: pamdp_core::io::Manifest = serde_json::from_str(text).map_err(|e| {
            dataset_error(
                py,
                format!("manifest: line {} column {}: {e}", e.line(), e.column()),
                Location {
                    line: Some(e.line() as u64),
                    column: Some(e.column()),
                    ..Location::default()
                },
            )
        })?;
        Self::checked(py, inner)
    }

    /// Reads a `manifest.json` file.
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = pamdp_core::io::Manifest::read(&path).map_err(|e| from_dataset(py, e, None))?;
        Self::checked(py, inner)
    }

    /// The manifest as JSON text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.inner).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Writes the manifest as JSON, atomically.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.inner
            .write(&path)
            .map_err(|e| from_dataset(py, e, None))
    }

    /// The state variables' names, in the order of the state vector.
    #[getter]
    fn state_variables(&self) -> Vec<String> {
        self.inner.state_variables.clone()
    }

    /// The skills' names, in order (a skill's index is its position here).
    #[getter]
    fn skill_names(&self) -> Vec<String> {
        self.skills.iter().map(|s| s.name.clone()).collect()
    }

    /// The skills as `(name, [(parameter, lower, upper), ...])`.
    #[getter]
    fn skills(&self) -> Vec<SkillSpec> {
        self.inner
            .skills
            .iter()
            .map(|s| {
                (
                    s.name.clone(),
                    s.parameters
                        .iter()
                        .map(|p| (p.name.clone(), p.lower, p.upper))
                        .collect(),
                )
            })
            .collect()
    }

    /// The widest Θ_o: the number of θ columns of a dataset.
    #[getter]
    fn theta_dim(&self) -> usize {
        self.theta_width()
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "Manifest({} state variables, skills {:?})",
            self.space.dim(),
            self.skill_names()
        )
    }
}

/// A table of skill executions (episode, step, skill, θ, s, s′, reward, executed) over one
/// manifest. Build it from numpy arrays (`Dataset.from_arrays`), a pandas frame
/// (`Dataset.from_pandas`), a file (`read_csv`, `read_msgpack`) or an environment
/// (`parasym.collect`); read it back as numpy arrays.
#[pyclass(module = "parasym", frozen)]
#[derive(Debug, Clone)]
pub struct Dataset {
    pub(crate) inner: CoreDataset,
}

/// The arrays of `Dataset.from_arrays`, converted and shape-checked.
struct Columns<'py> {
    episode: PyReadonlyArray1<'py, i64>,
    step: PyReadonlyArray1<'py, i64>,
    skill: Vec<usize>,
    theta: Option<PyReadonlyArray2<'py, f64>>,
    s: PyReadonlyArray2<'py, f64>,
    s_next: PyReadonlyArray2<'py, f64>,
    reward: PyReadonlyArray1<'py, f64>,
    executed: PyReadonlyArray1<'py, bool>,
}

fn field_error(py: Python<'_>, field: &str, row: Option<usize>, message: String) -> PyErr {
    dataset_error(
        py,
        message,
        Location {
            field: Some(field.into()),
            row,
            ..Location::default()
        },
    )
}

/// `numpy.ascontiguousarray(obj, dtype)` with at most `ndim` dimensions, reshaped to
/// `ndim` when it has fewer; a failure names the array.
fn array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
    ndim: usize,
    width: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let a = np
        .call_method1("ascontiguousarray", (obj, dtype))
        .map_err(|e| {
            field_error(
                py,
                name,
                None,
                format!("{name}: not an array of {dtype}: {e}"),
            )
        })?;
    let got: usize = a.getattr("ndim")?.extract()?;
    if got == ndim {
        return Ok(a);
    }
    if ndim == 2 && got == 1 && width == 1 {
        return a.call_method1("reshape", ((-1i64, 1i64),));
    }
    Err(field_error(
        py,
        name,
        None,
        format!("{name}: expected a {ndim}-D array, got {got}-D"),
    ))
}

impl<'py> Columns<'py> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'py>,
        m: &Manifest,
        episode: &Bound<'py, PyAny>,
        step: &Bound<'py, PyAny>,
        skill: &Bound<'py, PyAny>,
        theta: Option<&Bound<'py, PyAny>>,
        s: &Bound<'py, PyAny>,
        s_next: &Bound<'py, PyAny>,
        reward: &Bound<'py, PyAny>,
        executed: &Bound<'py, PyAny>,
    ) -> PyResult<Self> {
        let n = m.space.dim();
        let w = m.theta_width();
        let episode: PyReadonlyArray1<'py, i64> =
            array(py, episode, "episode", "int64", 1, 1)?.extract()?;
        let rows = episode.len();
        let step: PyReadonlyArray1<'py, i64> = array(py, step, "step", "int64", 1, 1)?.extract()?;
        let skill = skill_indices(py, m, skill)?;
        let theta = match theta {
            Some(t) if !t.is_none() => Some(
                array(py, t, "theta", "float64", 2, w)?.extract::<PyReadonlyArray2<'py, f64>>()?,
            ),
            _ => None,
        };
        let s: PyReadonlyArray2<'py, f64> = array(py, s, "s", "float64", 2, n)?.extract()?;
        let s_next: PyReadonlyArray2<'py, f64> =
            array(py, s_next, "s_next", "float64", 2, n)?.extract()?;
        let reward: PyReadonlyArray1<'py, f64> =
            array(py, reward, "reward", "float64", 1, 1)?.extract()?;
        let executed: PyReadonlyArray1<'py, bool> =
            array(py, executed, "executed", "bool", 1, 1)?.extract()?;
        let length = |name: &str, got: usize| {
            if got == rows {
                Ok(())
            } else {
                Err(field_error(
                    py,
                    name,
                    None,
                    format!("{name} has {got} rows; episode has {rows}"),
                ))
            }
        };
        length("step", step.len())?;
        length("skill", skill.len())?;
        length("reward", reward.len())?;
        length("executed", executed.len())?;
        length("s", s.shape()[0])?;
        length("s_next", s_next.shape()[0])?;
        let width = |name: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(field_error(
                    py,
                    name,
                    None,
                    format!("{name} has {got} columns; the manifest needs {want}"),
                ))
            }
        };
        width("s", s.shape()[1], n)?;
        width("s_next", s_next.shape()[1], n)?;
        match &theta {
            Some(t) => {
                length("theta", t.shape()[0])?;
                if t.shape()[1] < w {
                    width("theta", t.shape()[1], w)?;
                }
            }
            None if w > 0 => {
                return Err(field_error(
                    py,
                    "theta",
                    None,
                    format!("theta is missing; the manifest's skills have up to {w} parameters"),
                ));
            }
            None => {}
        }
        Ok(Self {
            episode,
            step,
            skill,
            theta,
            s,
            s_next,
            reward,
            executed,
        })
    }

    /// Checks every row and builds the dataset, naming the first bad row.
    fn build(&self, py: Python<'_>, m: &Manifest) -> PyResult<CoreDataset> {
        let episode = self.episode.as_slice()?;
        let step = self.step.as_slice()?;
        let reward = self.reward.as_slice()?;
        let executed = self.executed.as_slice()?;
        let s = self.s.as_array();
        let s_next = self.s_next.as_array();
        let theta = self.theta.as_ref().map(|t| t.as_array());
        let names = m.space.names();
        let mut b = DatasetBuilder::new(m.space.clone(), m.skills.clone(), episode.len());
        for i in 0..episode.len() {
            let bad = |field: String, message: String| {
                field_error(py, &field, Some(i), format!("row {i}: {field}: {message}"))
            };
            let ep = u64::try_from(episode[i])
                .map_err(|_| bad("episode".into(), format!("{} is negative", episode[i])))?;
            let st = u32::try_from(step[i]).map_err(|_| {
                bad(
                    "step".into(),
                    format!("{} is not an integer in [0, 2^32)", step[i]),
                )
            })?;
            let k = self.skill[i];
            let info = &m.skills[k];
            let dims = info.parameters.dim();
            let th: Vec<f64> = match &theta {
                Some(t) => (0..dims).map(|j| t[[i, j]]).collect(),
                None => Vec::new(),
            };
            for (j, v) in th.iter().enumerate() {
                if !v.is_finite() {
                    return Err(bad(
                        format!("theta{j}"),
                        format!("θ of skill `{}` is {v}", info.name),
                    ));
                }
            }
            let before: Vec<f64> = s.row(i).to_vec();
            let after: Vec<f64> = s_next.row(i).to_vec();
            for (prefix, values) in [("s.", &before), ("s'.", &after)] {
                if let Some(j) = values.iter().position(|v| !v.is_finite()) {
                    return Err(bad(
                        format!("{prefix}{}", names[j]),
                        format!("non-finite value {}", values[j]),
                    ));
                }
            }
            if !reward[i].is_finite() {
                return Err(bad(
                    "reward".into(),
                    format!("non-finite value {}", reward[i]),
                ));
            }
            let t = Transition {
                episode: ep,
                step: st,
                skill: SkillId(k as u32),
                theta: th,
                before,
                after,
                reward: reward[i],
                executed: executed[i],
            };
            b.push(&t).map_err(|e| {
                let field = match &e {
                    pamdp_core::Error::ThetaOutOfBounds { dim, .. } => format!("theta{dim}"),
                    _ => "theta".into(),
                };
                bad(field, e.to_string())
            })?;
        }
        Ok(b.finish())
    }
}

fn skill_indices(py: Python<'_>, m: &Manifest, skill: &Bound<'_, PyAny>) -> PyResult<Vec<usize>> {
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (skill,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    let k = m.skills.len();
    if kind == "i" || kind == "u" {
        let ids: PyReadonlyArray1<'_, i64> = array(py, &a, "skill", "int64", 1, 1)?.extract()?;
        return ids
            .as_slice()?
            .iter()
            .enumerate()
            .map(|(i, &id)| {
                usize::try_from(id).ok().filter(|&x| x < k).ok_or_else(|| {
                    field_error(
                        py,
                        "skill",
                        Some(i),
                        format!("row {i}: skill: index {id} names no skill (the manifest has {k})"),
                    )
                })
            })
            .collect();
    }
    let names: Vec<String> = a.call_method0("tolist")?.extract().map_err(|e| {
        field_error(
            py,
            "skill",
            None,
            format!("skill: not skill names or indices: {e}"),
        )
    })?;
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            m.skills
                .iter()
                .position(|s| &s.name == name)
                .ok_or_else(|| {
                    field_error(
                        py,
                        "skill",
                        Some(i),
                        format!("row {i}: skill: unknown skill `{name}`"),
                    )
                })
        })
        .collect()
}

fn column<'py>(df: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = df.py();
    let has: bool = df
        .getattr("columns")?
        .call_method1("__contains__", (name,))?
        .extract()?;
    if !has {
        return Err(field_error(
            py,
            name,
            None,
            format!("the frame has no column `{name}` (docs/dataset-format.md)"),
        ));
    }
    df.get_item(name)?.call_method0("to_numpy")
}

fn stack<'py>(df: &Bound<'py, PyAny>, names: &[String], what: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = df.py();
    let np = py.import("numpy")?;
    let cols = names
        .iter()
        .map(|n| {
            let c = column(df, n)?;
            np.call_method1("asarray", (c, "float64"))
                .map_err(|e| field_error(py, n, None, format!("{n}: not numbers ({what}): {e}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    np.call_method1("column_stack", (PyList::new(py, cols)?,))
}

fn dataset_columns(py: Python<'_>, d: &CoreDataset) -> PyResult<Py<PyDict>> {
    let out = PyDict::new(py);
    out.set_item(
        "episode",
        PyArray1::from_vec(py, d.episodes().iter().map(|&e| e as i64).collect()),
    )?;
    out.set_item(
        "step",
        PyArray1::from_vec(py, d.steps().iter().map(|&e| i64::from(e)).collect()),
    )?;
    Ok(out.unbind())
}

#[pymethods]
impl Dataset {
    /// A dataset from numpy arrays (or anything `numpy.asarray` takes), one row per skill
    /// execution: `episode`, `step` (non-negative integers, N), `skill` (names or indices into
    /// the manifest's skills, N), `theta` (N × the widest Θ_o; values past a skill's own
    /// dimensions are ignored and may be NaN; None when no skill has parameters), `s` and
    /// `s_next` (N × state variables), `reward` (N) and `executed` (N booleans).
    ///
    /// Raises `DatasetError` naming the array (`field`) and the row (`row`, 0-based) at fault:
    /// a wrong length or width, a NaN or infinite value, an unknown skill, a θ outside its
    /// skill's bounds.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (episode, step, skill, theta, s, s_next, reward, executed, manifest))]
    fn from_arrays<'py>(
        py: Python<'py>,
        episode: &Bound<'py, PyAny>,
        step: &Bound<'py, PyAny>,
        skill: &Bound<'py, PyAny>,
        theta: Option<&Bound<'py, PyAny>>,
        s: &Bound<'py, PyAny>,
        s_next: &Bound<'py, PyAny>,
        reward: &Bound<'py, PyAny>,
        executed: &Bound<'py, PyAny>,
        manifest: &Manifest,
    ) -> PyResult<Self> {
        let cols = Columns::new(
            py, manifest, episode, step, skill, theta, s, s_next, reward, executed,
        )?;
        Ok(Self {
            inner: cols.build(py, manifest)?,
        })
    }

    /// A dataset from a pandas DataFrame with the columns of the CSV layout
    /// (docs/dataset-format.md): `episode`, `step`, `skill` (names), `theta0` … `theta{M-1}`
    /// (NaN past a skill's own dimensions), `s.<var>` and `s'.<var>` per state variable,
    /// `reward`, `executed`. Errors as `Dataset.from_arrays`, with `field` the column.
    #[staticmethod]
    fn from_pandas(py: Python<'_>, df: &Bound<'_, PyAny>, manifest: &Manifest) -> PyResult<Self> {
        let w = manifest.theta_width();
        let names = manifest.space.names();
        let theta_cols: Vec<String> = (0..w).map(|j| format!("theta{j}")).collect();
        let s_cols: Vec<String> = names.iter().map(|n| format!("s.{n}")).collect();
        let t_cols: Vec<String> = names.iter().map(|n| format!("s'.{n}")).collect();
        let theta = if w > 0 {
            Some(stack(df, &theta_cols, "θ")?)
        } else {
            None
        };
        let s = stack(df, &s_cols, "s")?;
        let s_next = stack(df, &t_cols, "s'")?;
        let cols = Columns::new(
            py,
            manifest,
            &column(df, "episode")?,
            &column(df, "step")?,
            &column(df, "skill")?,
            theta.as_ref(),
            &s,
            &s_next,
            &column(df, "reward")?,
            &column(df, "executed")?,
        )?;
        Ok(Self {
            inner: cols.build(py, manifest)?,
        })
    }

    /// Writes the dataset as CSV (docs/dataset-format.md), atomically.
    fn write_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        pamdp_core::io::write_csv(&self.inner, &path).map_err(|e| from_dataset(py, e, None))
    }

    /// Writes the dataset as MessagePack, atomically.
    fn write_msgpack(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        pamdp_core::io::write_msgpack(&self.inner, &path).map_err(|e| from_dataset(py, e, None))
    }

    /// The manifest: state variables and skills.
    #[getter]
    fn manifest(&self) -> Manifest {
        Manifest::of(self.inner.state_space(), self.inner.skills())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Dataset({} transitions, {} state variables, {} skills)",
            self.inner.len(),
            self.inner.state_space().dim(),
            self.inner.skills().len()
        )
    }

    /// Episode of each row (int64, N).
    fn episodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.inner.episodes().iter().map(|&e| e as i64).collect(),
        )
    }

    /// Step within its episode of each row (int64, N).
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.inner.steps().iter().map(|&e| i64::from(e)).collect(),
        )
    }

    /// Skill index of each row (int64, N), into `manifest.skill_names`.
    fn skill_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        PyArray1::from_vec(
            py,
            self.inner
                .skill_ids()
                .iter()
                .map(|&e| i64::from(e.0))
                .collect(),
        )
    }

    /// Skill name of each row.
    fn skill_names(&self) -> Vec<String> {
        let skills = self.inner.skills();
        self.inner
            .skill_ids()
            .iter()
            .map(|k| skills[k.index()].name.clone())
            .collect()
    }

    /// θ (float64, N × the widest Θ_o), NaN past each row's skill's own dimensions.
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let mut t = self.inner.theta().to_owned();
        let skills = self.inner.skills();
        for (i, k) in self.inner.skill_ids().iter().enumerate() {
            let dims = skills[k.index()].parameters.dim();
            for v in t.row_mut(i).iter_mut().skip(dims) {
                *v = f64::NAN;
            }
        }
        PyArray2::from_owned_array(py, t)
    }

    /// The states s before each skill (float64, N × state variables).
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        PyArray2::from_owned_array(py, self.inner.before().to_owned())
    }

    /// The states s′ after each skill (float64, N × state variables).
    fn next_states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        PyArray2::from_owned_array(py, self.inner.after().to_owned())
    }

    /// Rewards (float64, N).
    fn rewards<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.rewards())
    }

    /// Whether each skill ran (bool, N).
    fn executed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, self.inner.executed())
    }

    /// The columns as a dict of numpy arrays in the CSV layout's names (`episode`, `step`,
    /// `skill`, `theta0`…, `s.<var>`…, `s'.<var>`…, `reward`, `executed`), ready for
    /// `pandas.DataFrame(...)`.
    fn columns(&self, py: Python<'_>) -> PyResult<Py<PyDict>> {
        let out = dataset_columns(py, &self.inner)?;
        let d = out.bind(py);
        d.set_item("skill", self.skill_names())?;
        let theta = self.theta(py);
        let w = theta.shape()[1];
        for j in 0..w {
            let col: Vec<f64> = theta.readonly().as_array().column(j).to_vec();
            d.set_item(format!("theta{j}"), PyArray1::from_vec(py, col))?;
        }
        for (prefix, m) in [("s.", self.inner.before()), ("s'.", self.inner.after())] {
            for (j, name) in self.inner.state_space().names().iter().enumerate() {
                d.set_item(
                    format!("{prefix}{name}"),
                    PyArray1::from_vec(py, m.column(j).to_vec()),
                )?;
            }
        }
        d.set_item("reward", self.rewards(py))?;
        d.set_item("executed", self.executed(py))?;
        Ok(out)
    }
}

/// Reads a dataset CSV file (docs/dataset-format.md) against its manifest, checking every row.
/// Raises `DatasetError` with `file`, `line`, `column` and `field` of the first bad row and
/// `errors` listing each (up to 100).
#[pyfunction]
pub fn read_csv(py: Python<'_>, path: PathBuf, manifest: &Manifest) -> PyResult<Dataset> {
    let (space, skills) = (manifest.space.clone(), manifest.skills.clone());
    let inner = py
        .detach(|| pamdp_core::io::read_csv(&path, &space, &skills))
        .map_err(|e| from_dataset(py, e, None))?;
    Ok(Dataset { inner })
}

/// Reads a dataset MessagePack file (it carries its own state variables and skills).
#[pyfunction]
pub fn read_msgpack(py: Python<'_>, path: PathBuf) -> PyResult<Dataset> {
    let inner = py
        .detach(|| pamdp_core::io::read_msgpack(&path))
        .map_err(|e| from_dataset(py, e, None))?;
    Ok(Dataset { inner })
}
