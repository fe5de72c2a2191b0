//! Each state variable's measurement noise, read off the data.
//!
//! A robot's logger records every reading with sensor noise, so a variable that a skill left
//! alone still shows a small change s′ − s on every transition. A fixed threshold (a fraction
//! of the variable's spread) then calls that noise a change, effect masks (the variables a
//! skill changed, JAIR §4.2) become random, and the subgoal partitions fall apart. The noise
//! is measured instead, where the data shows it alone:
//!
//! 1. group the rows by skill and by whether the skill ran (a row where it could not run
//!    changed nothing but the readings), keeping groups of at least [`MIN_GROUP_ROWS`] rows;
//! 2. in each group, the median |s′ᵥ − sᵥ| of variable v. A group whose skill leaves v alone
//!    most of the time has a median at the noise; a skill that moves v has a larger one;
//! 3. the groups within [`POOL_RATIO`] of the smallest median are pooled, and the noise σᵥ of
//!    one change s′ᵥ − sᵥ is 1.4826 times their pooled median |s′ᵥ − sᵥ| (the median absolute
//!    deviation's factor for a normal distribution).
//!
//! 4. a σᵥ above [`MAX_NOISE_SHARE`] of the variable's standard deviation over the data is no
//!    measurement noise but a variable that every skill moves (a distractor drawn anew at every
//!    step): it gets σᵥ = 0, so that its every change counts, as without the estimate.
//!
//! A simulator without sensor noise leaves an untouched variable exactly where it was, the
//! median is 0 and so is σᵥ: nothing changes for such data.

use crate::Dataset;

/// The fewest rows a (skill, ran) group needs for its median to count.
pub const MIN_GROUP_ROWS: usize = 20;

/// Groups whose median change lies within this factor of the smallest are pooled.
pub const POOL_RATIO: f64 = 3.0;

/// A noise estimate above this share of the variable's standard deviation is not noise.
pub const MAX_NOISE_SHARE: f64 = 0.5;

/// The factor from the median absolute value of a zero-mean normal variable to its σ.
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

impl Dataset {
    /// Per state variable, the noise σ of one change s′ − s where nothing moved the variable
    /// (module docs: [`crate::noise`]); 0 for a variable that some skill leaves exactly where
    /// it was, for one that every skill moves, and for data with too few rows to tell (no
    /// group of [`MIN_GROUP_ROWS`]).
    ///
    /// ```
    /// use pamdp_core::{Dataset, ParameterSpace, Skill, SkillId, StateSpace, Transition};
    /// # fn main() -> Result<(), pamdp_core::Error> {
    /// let space = StateSpace::new(["x", "y"])?;
    /// let skills = vec![Skill::new("move", ParameterSpace::none())?];
    /// // `move` shifts x by 1; y, spread over 0..10, only jitters by a reading error of ±0.01.
    /// let rows: Vec<Transition> = (0..100)
    ///     .map(|i| {
    ///         let e = if i % 2 == 0 { 0.01 } else { -0.01 };
    ///         let y = (i % 10) as f64;
    ///         Transition {
    ///             episode: i, step: 0, skill: SkillId(0), theta: vec![],
    ///             before: vec![0.0, y], after: vec![1.0, y + e],
    ///             reward: 0.0, executed: true,
    ///         }
    ///     })
    ///     .collect();
    /// let data = Dataset::from_transitions(space, skills, &rows)?;
    /// let noise = data.change_noise();
    /// assert!((noise[1] - 0.01 * 1.4826).abs() < 1e-4);
    /// // x moved every time: no noise to tell, so its every change counts.
    /// assert_eq!(noise[0], 0.0);
    /// # Ok(()) }
    /// ```
    pub fn change_noise(&self) -> Vec<f64> {
        let groups = self.noise_groups();
        (0..self.state_space().dim())
            .map(|v| variable_noise(self, &groups, v))
            .collect()
    }

    /// The rows of each (skill, ran) group with at least [`MIN_GROUP_ROWS`] rows.
    fn noise_groups(&self) -> Vec<Vec<usize>> {
        let mut groups: std::collections::BTreeMap<(u32, bool), Vec<usize>> = Default::default();
        for (i, (s, &ran)) in self.skill_ids().iter().zip(self.executed()).enumerate() {
            groups.entry((s.0, ran)).or_default().push(i);
        }
        groups
            .into_values()
            .filter(|rows| rows.len() >= MIN_GROUP_ROWS)
            .collect()
    }
}

/// Steps 2–3 of the module docs for variable `v`.
fn variable_noise(data: &Dataset, groups: &[Vec<usize>], v: usize) -> f64 {
    let (before, after) = (data.before(), data.after());
    let change = |rows: &[usize]| -> Vec<f64> {
        rows.iter()
            .map(|&i| (after[[i, v]] - before[[i, v]]).abs())
            .filter(|d| d.is_finite())
            .collect()
    };
    let medians: Vec<f64> = groups
        .iter()
        .map(|rows| median(&mut change(rows)))
        .collect();
    let Some(least) = medians.iter().copied().reduce(f64::min) else {
        return 0.0;
    };
    if least <= 0.0 {
        return 0.0;
    }
    let mut pooled: Vec<f64> = groups
        .iter()
        .zip(&medians)
        .filter(|&(_, &m)| m <= POOL_RATIO * least)
        .flat_map(|(rows, _)| change(rows))
        .collect();
    let sigma = MAD_TO_SIGMA * median(&mut pooled);
    if sigma <= MAX_NOISE_SHARE * spread(before.column(v), after.column(v)) {
        sigma
    } else {
        0.0
    }
}

/// The standard deviation of the finite values of `a` and `b` together.
fn spread(a: ndarray::ArrayView1<'_, f64>, b: ndarray::ArrayView1<'_, f64>) -> f64 {
    let values = || a.iter().chain(b.iter()).filter(|x| x.is_finite());
    let n = values().count().max(1) as f64;
    let mean = values().sum::<f64>() / n;
    (values().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// The median of `values` (the lower middle for an even count; 0 when empty), reordering them.
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mid = (values.len() - 1) / 2;
    *values.select_nth_unstable_by(mid, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::{ParameterSpace, Skill, SkillId, StateSpace, Transition};
    use rand_distr::{Distribution, Normal};

    /// Two skills over (a, b, d): `pushA` moves a by 1, `pushB` moves b by 2, and d is drawn
    /// anew on every step; every reading carries N(0, σ²) noise.
    fn jittered(sigma: f64, n: usize) -> Dataset {
        let space = StateSpace::new(["a", "b", "d"]).unwrap();
        let skills = vec![
            Skill::new("pushA", ParameterSpace::none()).unwrap(),
            Skill::new("pushB", ParameterSpace::none()).unwrap(),
        ];
        let mut rng = crate::rng::rng(7);
        let noise = Normal::new(0.0, sigma).unwrap();
        let uniform = rand_distr::Uniform::new(0.0, 1.0).unwrap();
        let rows: Vec<Transition> = (0..n)
            .map(|i| {
                let k = i % 2;
                let mut read = |x: f64| x + noise.sample(&mut rng);
                let (b0, b1) = (read(0.0), read(0.0));
                let (a0, a1) = (
                    read(if k == 0 { 1.0 } else { 0.0 }),
                    read(if k == 1 { 2.0 } else { 0.0 }),
                );
                let before = vec![b0, b1, uniform.sample(&mut rng)];
                let after = vec![a0, a1, uniform.sample(&mut rng)];
                Transition {
                    episode: i as u64,
                    step: 0,
                    skill: SkillId(k as u32),
                    theta: vec![],
                    before,
                    after,
                    reward: 0.0,
                    executed: true,
                }
            })
            .collect();
        Dataset::from_transitions(space, skills, &rows).unwrap()
    }

    #[test]
    fn the_noise_of_a_change_is_sqrt_two_readings_at_every_scale() {
        for sigma in [1e-6, 1e-3, 0.05] {
            let noise = jittered(sigma, 4000).change_noise();
            let want = sigma * std::f64::consts::SQRT_2;
            for (v, &got) in noise.iter().enumerate().take(2) {
                assert!(
                    (got / want - 1.0).abs() < 0.08,
                    "σ {sigma}, variable {v}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn exact_data_has_no_noise() {
        let noise = jittered(0.0, 400).change_noise();
        assert_eq!(&noise[..2], &[0.0, 0.0]);
    }

    #[test]
    fn a_variable_every_skill_moves_has_no_noise() {
        // d, uniform on [0, 1] at every step: |d′ − d| has median 1 − 1/√2, far above half
        // of its spread.
        let noise = jittered(1e-3, 4000).change_noise();
        assert_eq!(noise[2], 0.0);
    }

    #[test]
    fn too_few_rows_give_no_estimate() {
        let noise = jittered(0.01, 30).change_noise();
        assert_eq!(noise, vec![0.0; 3]);
    }
}
