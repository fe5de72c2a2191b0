//! Transitions and the columnar [`Dataset`] that every learner reads.

use ndarray::{Array1, Array2, ArrayView1, ArrayView2, Axis};
use serde::{Deserialize, Serialize};

use crate::{Error, Result, Skill, SkillId, StateSpace};

/// One execution of a skill: (episode, step, o, θ, s, s′, r, executed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// The episode it belongs to.
    pub episode: u64,
    /// Its position within the episode, from 0.
    pub step: u32,
    /// The skill o.
    pub skill: SkillId,
    /// θ ∈ Θ_o (empty for an unparameterized skill).
    pub theta: Vec<f64>,
    /// The state s before.
    pub before: Vec<f64>,
    /// The state s′ after.
    pub after: Vec<f64>,
    /// The reward received.
    pub reward: f64,
    /// Whether s ∈ I_o held, so the skill ran.
    pub executed: bool,
}

impl Transition {
    /// The transition of running `skill(θ)` from `before`, as the environment answered it
    /// (`result`: s′, the reward, whether the skill ran): the one record every collector and
    /// every recorded run makes of a step.
    pub fn of_step(
        episode: u64,
        step: u32,
        skill: SkillId,
        theta: Vec<f64>,
        before: Vec<f64>,
        result: &crate::Step,
    ) -> Self {
        Self {
            episode,
            step,
            skill,
            theta,
            before,
            after: result.next.clone(),
            reward: result.reward,
            executed: result.executed,
        }
    }
}

/// A columnar table of transitions over one state space and skill list.
///
/// Row `i` is one [`Transition`]. θ is stored in a matrix as wide as the widest Θ_o; a skill with
/// m dimensions uses the first m columns and the rest hold 0.0 and are never read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dataset {
    state_space: StateSpace,
    skills: Vec<Skill>,
    episode: Vec<u64>,
    step: Vec<u32>,
    skill: Vec<SkillId>,
    theta: Array2<f64>,
    before: Array2<f64>,
    after: Array2<f64>,
    reward: Vec<f64>,
    executed: Vec<bool>,
}

/// The rows of one skill, copied out of a [`Dataset`] with the skill's own θ width.
#[derive(Clone, Debug, PartialEq)]
pub struct SkillData {
    /// The skill.
    pub skill: SkillId,
    /// Row indices in the dataset these rows came from.
    pub rows: Vec<usize>,
    /// Episode of each row.
    pub episode: Vec<u64>,
    /// θ, one row per sample, m columns.
    pub theta: Array2<f64>,
    /// s, one row per sample.
    pub before: Array2<f64>,
    /// s′, one row per sample.
    pub after: Array2<f64>,
    /// Rewards.
    pub reward: Array1<f64>,
    /// Whether the skill ran.
    pub executed: Vec<bool>,
    /// Per state variable, the measurement noise σ of one change s′ − s over the whole
    /// dataset ([`Dataset::change_noise`]): a change within a few σ is a reading error, not an
    /// effect. Empty, or 0 for a variable, where there is none to tell.
    pub noise: Vec<f64>,
}

impl SkillData {
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The rows where the skill ran, as a new `SkillData`.
    pub fn executed_only(&self) -> SkillData {
        let keep: Vec<usize> = (0..self.len()).filter(|&i| self.executed[i]).collect();
        self.select(&keep)
    }

    /// The given rows (indices into this `SkillData`), as a new `SkillData`.
    pub fn select(&self, idx: &[usize]) -> SkillData {
        SkillData {
            skill: self.skill,
            rows: idx.iter().map(|&i| self.rows[i]).collect(),
            episode: idx.iter().map(|&i| self.episode[i]).collect(),
            theta: self.theta.select(Axis(0), idx),
            before: self.before.select(Axis(0), idx),
            after: self.after.select(Axis(0), idx),
            reward: self.reward.select(Axis(0), idx),
            executed: idx.iter().map(|&i| self.executed[i]).collect(),
            noise: self.noise.clone(),
        }
    }

    /// The effect mask of each sample: which variables changed by more than `tolerance`.
    pub fn effect_masks(&self, tolerance: f64) -> Vec<Vec<bool>> {
        self.before
            .outer_iter()
            .zip(self.after.outer_iter())
            .map(|(s, sp)| effect_mask(s, sp, tolerance))
            .collect()
    }
}

/// Which variables differ between `before` and `after` by more than `tolerance`.
pub fn effect_mask(
    before: ArrayView1<'_, f64>,
    after: ArrayView1<'_, f64>,
    tolerance: f64,
) -> Vec<bool> {
    before
        .iter()
        .zip(after.iter())
        .map(|(a, b)| (a - b).abs() > tolerance)
        .collect()
}

impl Dataset {
    /// An empty dataset over `state_space` and `skills`.
    pub fn new(state_space: StateSpace, skills: Vec<Skill>) -> Self {
        let n = state_space.dim();
        let m = max_theta_dim(&skills);
        Self {
            state_space,
            skills,
            episode: Vec::new(),
            step: Vec::new(),
            skill: Vec::new(),
            theta: Array2::zeros((0, m)),
            before: Array2::zeros((0, n)),
            after: Array2::zeros((0, n)),
            reward: Vec::new(),
            executed: Vec::new(),
        }
    }

    /// Builds a dataset from transitions, checking each.
    ///
    /// # Errors
    /// As [`Dataset::check_transition`], naming the transition's index.
    pub fn from_transitions(
        state_space: StateSpace,
        skills: Vec<Skill>,
        transitions: &[Transition],
    ) -> Result<Self> {
        let mut builder = DatasetBuilder::new(state_space, skills, transitions.len());
        for t in transitions {
            builder.push(t)?;
        }
        Ok(builder.finish())
    }

    /// The state space.
    pub fn state_space(&self) -> &StateSpace {
        &self.state_space
    }

    /// The skills.
    pub fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// The skill with id `id`.
    ///
    /// # Errors
    /// [`Error::UnknownSkill`] for an id past the list.
    pub fn skill_info(&self, id: SkillId) -> Result<&Skill> {
        self.skills
            .get(id.index())
            .ok_or_else(|| Error::UnknownSkill(id.to_string()))
    }

    /// The number of transitions.
    pub fn len(&self) -> usize {
        self.episode.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.episode.is_empty()
    }

    /// Episode column.
    pub fn episodes(&self) -> &[u64] {
        &self.episode
    }

    /// Step column.
    pub fn steps(&self) -> &[u32] {
        &self.step
    }

    /// The row of each episode's first step: the row with the smallest step number of each
    /// episode (the first such row on ties), in order of the episodes' first rows. Steps may
    /// be numbered from any value; an episode is its rows with one episode number, wherever
    /// they stand in the file.
    pub fn episode_starts(&self) -> Vec<usize> {
        let mut first: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
        let mut order = Vec::new();
        for (i, (&e, &s)) in self.episode.iter().zip(&self.step).enumerate() {
            match first.entry(e) {
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert(order.len());
                    order.push(i);
                }
                std::collections::hash_map::Entry::Occupied(o) => {
                    let k = *o.get();
                    if s < self.step[order[k]] {
                        order[k] = i;
                    }
                }
            }
        }
        order
    }

    /// The same dataset with every state variable v (in s and s′) multiplied by `scale[v]`:
    /// states in units of a per-variable resolution, say.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless `scale` has one entry per state variable;
    /// [`Error::NonFinite`] for a scale that is not finite.
    pub fn with_scaled_states(&self, scale: &[f64]) -> Result<Self> {
        if scale.len() != self.state_space.dim() {
            return Err(Error::DimensionMismatch {
                what: "state scale".into(),
                expected: self.state_space.dim(),
                got: scale.len(),
            });
        }
        if let Some(&value) = scale.iter().find(|s| !s.is_finite()) {
            return Err(Error::NonFinite {
                what: "state scale".into(),
                value,
            });
        }
        let mut out = self.clone();
        for m in [&mut out.before, &mut out.after] {
            for mut row in m.outer_iter_mut() {
                row.iter_mut().zip(scale).for_each(|(x, s)| *x *= s);
            }
        }
        Ok(out)
    }

    /// Skill column.
    pub fn skill_ids(&self) -> &[SkillId] {
        &self.skill
    }

    /// θ matrix (width = the widest Θ_o).
    pub fn theta(&self) -> ArrayView2<'_, f64> {
        self.theta.view()
    }

    /// s matrix.
    pub fn before(&self) -> ArrayView2<'_, f64> {
        self.before.view()
    }

    /// s′ matrix.
    pub fn after(&self) -> ArrayView2<'_, f64> {
        self.after.view()
    }

    /// Reward column.
    pub fn rewards(&self) -> &[f64] {
        &self.reward
    }

    /// Executed column.
    pub fn executed(&self) -> &[bool] {
        &self.executed
    }

    /// Row `i` as a [`Transition`] (θ cut to the skill's width).
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn transition(&self, i: usize) -> Transition {
        let skill = self.skill[i];
        let m = self.skills[skill.index()].parameters.dim();
        Transition {
            episode: self.episode[i],
            step: self.step[i],
            skill,
            theta: self.theta.row(i).iter().take(m).copied().collect(),
            before: self.before.row(i).to_vec(),
            after: self.after.row(i).to_vec(),
            reward: self.reward[i],
            executed: self.executed[i],
        }
    }

    /// The rows of one skill, with θ cut to its own width, and the whole dataset's
    /// [measurement noise](Dataset::change_noise).
    ///
    /// # Errors
    /// [`Error::UnknownSkill`] for an id past the skill list.
    pub fn skill_data(&self, id: SkillId) -> Result<SkillData> {
        let m = self.skill_info(id)?.parameters.dim();
        let rows: Vec<usize> = (0..self.len()).filter(|&i| self.skill[i] == id).collect();
        let theta = self
            .theta
            .select(Axis(0), &rows)
            .slice(ndarray::s![.., ..m])
            .to_owned();
        Ok(SkillData {
            skill: id,
            episode: rows.iter().map(|&i| self.episode[i]).collect(),
            theta,
            before: self.before.select(Axis(0), &rows),
            after: self.after.select(Axis(0), &rows),
            reward: rows.iter().map(|&i| self.reward[i]).collect(),
            executed: rows.iter().map(|&i| self.executed[i]).collect(),
            noise: self.change_noise(),
            rows,
        })
    }

    /// The effect masks of all rows: entry (i, j) says whether variable j changed by more than
    /// `tolerance` in transition i.
    pub fn effect_masks(&self, tolerance: f64) -> Array2<bool> {
        let mut out = Array2::from_elem(self.before.raw_dim(), false);
        for ((mut o, s), sp) in out
            .outer_iter_mut()
            .zip(self.before.outer_iter())
            .zip(self.after.outer_iter())
        {
            for ((o, a), b) in o.iter_mut().zip(s.iter()).zip(sp.iter()) {
                *o = (a - b).abs() > tolerance;
            }
        }
        out
    }

    /// Checks a transition against the state space and skills.
    ///
    /// # Errors
    /// [`Error::UnknownSkill`], [`Error::ThetaOutOfBounds`], [`Error::DimensionMismatch`] or
    /// [`Error::NonFinite`].
    pub fn check_transition(&self, t: &Transition) -> Result<()> {
        check_transition(&self.state_space, &self.skills, t)
    }

    /// Appends the rows of `other`, which must share the state space and skills.
    ///
    /// # Errors
    /// [`Error::Format`] when the spaces or skills differ.
    pub fn append(&mut self, other: &Dataset) -> Result<()> {
        if other.state_space != self.state_space || other.skills != self.skills {
            return Err(Error::Format {
                file: "dataset".into(),
                message: "cannot append a dataset over another state space or skill list".into(),
            });
        }
        self.episode.extend_from_slice(&other.episode);
        self.step.extend_from_slice(&other.step);
        self.skill.extend_from_slice(&other.skill);
        self.reward.extend_from_slice(&other.reward);
        self.executed.extend_from_slice(&other.executed);
        self.theta = ndarray::concatenate(Axis(0), &[self.theta.view(), other.theta.view()])
            .map_err(|e| Error::stage("dataset", e))?;
        self.before = ndarray::concatenate(Axis(0), &[self.before.view(), other.before.view()])
            .map_err(|e| Error::stage("dataset", e))?;
        self.after = ndarray::concatenate(Axis(0), &[self.after.view(), other.after.view()])
            .map_err(|e| Error::stage("dataset", e))?;
        Ok(())
    }

    /// Keeps the first `n` rows.
    pub fn truncate(&mut self, n: usize) {
        if n >= self.len() {
            return;
        }
        self.episode.truncate(n);
        self.step.truncate(n);
        self.skill.truncate(n);
        self.reward.truncate(n);
        self.executed.truncate(n);
        self.theta = self.theta.slice(ndarray::s![..n, ..]).to_owned();
        self.before = self.before.slice(ndarray::s![..n, ..]).to_owned();
        self.after = self.after.slice(ndarray::s![..n, ..]).to_owned();
    }

    /// A dataset from its columns, as read from a file; checked by [`Dataset::validate`].
    pub(crate) fn from_columns(
        file: &str,
        state_space: StateSpace,
        skills: Vec<Skill>,
        columns: Columns,
    ) -> Result<Self> {
        crate::io::check_spaces(file, &state_space, &skills)?;
        let (n, m) = (state_space.dim(), max_theta_dim(&skills));
        if let Err(what) = columns.check_widths(n, m) {
            return Err(Error::Format {
                file: file.into(),
                message: format!("the {what} column has the wrong length"),
            });
        }
        let d = columns.into_dataset(state_space, skills);
        d.validate(file)?;
        Ok(d)
    }

    /// Checks the internal consistency of a dataset read from an untrusted file, without
    /// allocating per row.
    pub(crate) fn validate(&self, file: &str) -> Result<()> {
        crate::io::check_spaces(file, &self.state_space, &self.skills)?;
        let n = self.len();
        let m = max_theta_dim(&self.skills);
        let d = self.state_space.dim();
        let bad = |row: usize, message: String| Error::Format {
            file: file.into(),
            message: format!("row {}: {message}", row + 1),
        };
        if self.step.len() != n
            || self.skill.len() != n
            || self.reward.len() != n
            || self.executed.len() != n
            || self.theta.dim() != (n, m)
            || self.before.dim() != (n, d)
            || self.after.dim() != (n, d)
        {
            return Err(Error::Format {
                file: file.into(),
                message: "columns have different lengths or widths".into(),
            });
        }
        for i in 0..n {
            let skill = self
                .skills
                .get(self.skill[i].index())
                .ok_or_else(|| bad(i, format!("unknown {}", self.skill[i])))?;
            let theta = self.theta.row(i);
            let k = skill.parameters.dim();
            let b = skill.parameters.bounds();
            if !(0..k).all(|j| b.lower()[j] <= theta[j] && theta[j] <= b.upper()[j]) {
                return Err(bad(
                    i,
                    format!("θ of skill `{}` lies outside its bounds", skill.name),
                ));
            }
            // The columns past the skill's own θ hold 0.0, as every writer leaves them.
            if let Some(j) = (k..m).find(|&j| theta[j].to_bits() != 0) {
                return Err(bad(
                    i,
                    format!(
                        "θ[{j}] = {:?} but skill `{}` has {k} θ dimension(s); the columns past them \
                         must hold 0",
                        theta[j], skill.name
                    ),
                ));
            }
            let values = self
                .before
                .row(i)
                .into_iter()
                .chain(self.after.row(i))
                .chain(std::iter::once(&self.reward[i]));
            if let Some(v) = values.into_iter().find(|v| !v.is_finite()) {
                return Err(bad(i, format!("non-finite value {v}")));
            }
        }
        Ok(())
    }
}

fn max_theta_dim(skills: &[Skill]) -> usize {
    skills.iter().map(|s| s.parameters.dim()).max().unwrap_or(0)
}

fn check_transition(space: &StateSpace, skills: &[Skill], t: &Transition) -> Result<()> {
    let skill = skills
        .get(t.skill.index())
        .ok_or_else(|| Error::UnknownSkill(t.skill.to_string()))?;
    skill.check_theta(&t.theta)?;
    space.check(&t.before)?;
    space.check(&t.after)?;
    if !t.reward.is_finite() {
        return Err(Error::NonFinite {
            what: "reward".into(),
            value: t.reward,
        });
    }
    Ok(())
}

/// A dataset's columns as flat vectors, one entry a row: θ, s and s′ row-major, θ padded with
/// zeros to the widest Θ_o. What [`DatasetBuilder`] fills and the dataset readers decode.
#[derive(Debug, Default)]
pub(crate) struct Columns {
    pub(crate) episode: Vec<u64>,
    pub(crate) step: Vec<u32>,
    pub(crate) skill: Vec<SkillId>,
    pub(crate) theta: Vec<f64>,
    pub(crate) before: Vec<f64>,
    pub(crate) after: Vec<f64>,
    pub(crate) reward: Vec<f64>,
    pub(crate) executed: Vec<bool>,
}

impl Columns {
    fn with_capacity(rows: usize, n: usize, m: usize) -> Self {
        Self {
            episode: Vec::with_capacity(rows),
            step: Vec::with_capacity(rows),
            skill: Vec::with_capacity(rows),
            theta: Vec::with_capacity(rows * m),
            before: Vec::with_capacity(rows * n),
            after: Vec::with_capacity(rows * n),
            reward: Vec::with_capacity(rows),
            executed: Vec::with_capacity(rows),
        }
    }

    /// Appends a row; θ may be narrower than `m`, the widest Θ_o, and is padded with zeros.
    fn push(&mut self, t: &Transition, m: usize) {
        self.episode.push(t.episode);
        self.step.push(t.step);
        self.skill.push(t.skill);
        self.theta.extend_from_slice(&t.theta);
        self.theta
            .extend(std::iter::repeat_n(0.0, m.saturating_sub(t.theta.len())));
        self.before.extend_from_slice(&t.before);
        self.after.extend_from_slice(&t.after);
        self.reward.push(t.reward);
        self.executed.push(t.executed);
    }

    fn append(&mut self, other: &mut Columns) {
        self.episode.append(&mut other.episode);
        self.step.append(&mut other.step);
        self.skill.append(&mut other.skill);
        self.theta.append(&mut other.theta);
        self.before.append(&mut other.before);
        self.after.append(&mut other.after);
        self.reward.append(&mut other.reward);
        self.executed.append(&mut other.executed);
    }

    /// Whether the matrix columns hold `n` (states) and `m` (θ) values a row: the name of the
    /// first one that does not.
    fn check_widths(&self, n: usize, m: usize) -> std::result::Result<(), &'static str> {
        let rows = self.episode.len();
        for (what, len, width) in [
            ("θ", self.theta.len(), m),
            ("s", self.before.len(), n),
            ("s′", self.after.len(), n),
        ] {
            if len != rows * width {
                return Err(what);
            }
        }
        Ok(())
    }

    /// The dataset over these columns, whose widths [`Columns::check_widths`] accepts.
    fn into_dataset(self, state_space: StateSpace, skills: Vec<Skill>) -> Dataset {
        let rows = self.episode.len();
        let (n, m) = (state_space.dim(), max_theta_dim(&skills));
        let shape = |w: usize, v: Vec<f64>| {
            // The widths were checked (or kept in step by `push`), so the shape fits.
            Array2::from_shape_vec((rows, w), v).unwrap_or_else(|_| Array2::zeros((rows, w)))
        };
        Dataset {
            theta: shape(m, self.theta),
            before: shape(n, self.before),
            after: shape(n, self.after),
            state_space,
            skills,
            episode: self.episode,
            step: self.step,
            skill: self.skill,
            reward: self.reward,
            executed: self.executed,
        }
    }
}

/// Builds a [`Dataset`] row by row into preallocated columns.
#[derive(Debug)]
pub struct DatasetBuilder {
    state_space: StateSpace,
    skills: Vec<Skill>,
    columns: Columns,
}

impl DatasetBuilder {
    /// A builder with room for `capacity` rows.
    pub fn new(state_space: StateSpace, skills: Vec<Skill>, capacity: usize) -> Self {
        let (n, m) = (state_space.dim(), max_theta_dim(&skills));
        Self {
            columns: Columns::with_capacity(capacity, n, m),
            state_space,
            skills,
        }
    }

    /// The state space rows are checked against.
    pub fn state_space(&self) -> &StateSpace {
        &self.state_space
    }

    /// The skills rows are checked against.
    pub fn skills(&self) -> &[Skill] {
        &self.skills
    }

    /// Rows so far.
    pub fn len(&self) -> usize {
        self.columns.episode.len()
    }

    /// Whether no rows were pushed.
    pub fn is_empty(&self) -> bool {
        self.columns.episode.is_empty()
    }

    /// Checks and appends a transition.
    ///
    /// # Errors
    /// As [`Dataset::check_transition`].
    pub fn push(&mut self, t: &Transition) -> Result<()> {
        check_transition(&self.state_space, &self.skills, t)?;
        self.push_unchecked(t);
        Ok(())
    }

    /// Appends a row already checked by the caller; θ may be narrower than the widest Θ_o.
    pub(crate) fn push_unchecked(&mut self, t: &Transition) {
        self.columns.push(t, max_theta_dim(&self.skills));
    }

    /// Appends the rows of `other`, a builder over the same state space and skills.
    pub(crate) fn append(&mut self, mut other: DatasetBuilder) {
        self.columns.append(&mut other.columns);
    }

    /// The finished dataset.
    pub fn finish(self) -> Dataset {
        self.columns.into_dataset(self.state_space, self.skills)
    }
}

/// The rows of a matrix with each distinct row once, and which distinct row each row is. Many
/// tries share a start state (every option that could not run at a decision records the same
/// one), so a model read on the distinct rows is evaluated once per distinct state. Rows are
/// the same when their values are bit for bit equal; distinct rows keep their first
/// occurrence's order.
#[derive(Clone, Debug, PartialEq)]
pub struct DistinctRows {
    distinct: Array2<f64>,
    of_row: Vec<usize>,
}

impl DistinctRows {
    /// The distinct rows of `rows`.
    pub fn new(rows: ArrayView2<'_, f64>) -> Self {
        let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
        let mut keep = Vec::new();
        let of_row = rows
            .outer_iter()
            .enumerate()
            .map(|(i, r)| {
                let key: Vec<u64> = r.iter().map(|x| x.to_bits()).collect();
                *seen.entry(key).or_insert_with(|| {
                    keep.push(i);
                    keep.len() - 1
                })
            })
            .collect();
        Self {
            distinct: rows.select(Axis(0), &keep),
            of_row,
        }
    }

    /// Each distinct row once, in the order of first occurrence.
    pub fn distinct(&self) -> ArrayView2<'_, f64> {
        self.distinct.view()
    }

    /// For each row of the matrix, the index of its row in [`DistinctRows::distinct`].
    pub fn of_row(&self) -> &[usize] {
        &self.of_row
    }

    /// `per_distinct` (one value per distinct row) spread back over every row of the matrix.
    pub fn spread<T: Clone>(&self, per_distinct: &[T]) -> Vec<T> {
        self.of_row
            .iter()
            .map(|&k| per_distinct[k].clone())
            .collect()
    }
}

#[cfg(test)]
mod distinct_tests {
    use super::DistinctRows;
    use ndarray::array;

    #[test]
    fn repeated_rows_are_kept_once_in_first_order() {
        let m = array![[1.0, 2.0], [0.0, 0.0], [1.0, 2.0], [-0.0, 0.0], [0.0, 0.0]];
        let d = DistinctRows::new(m.view());
        // −0.0 and 0.0 differ bit for bit.
        assert_eq!(d.distinct(), array![[1.0, 2.0], [0.0, 0.0], [-0.0, 0.0]]);
        assert_eq!(d.of_row(), &[0, 1, 0, 2, 1]);
        assert_eq!(d.spread(&['a', 'b', 'c']), vec!['a', 'b', 'a', 'c', 'b']);
        let empty = ndarray::Array2::<f64>::zeros((0, 3));
        assert_eq!(DistinctRows::new(empty.view()).of_row(), &[] as &[usize]);
    }
}
