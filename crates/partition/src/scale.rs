//! The clustering scale chosen from a dataset, for data whose variables come in units of their
//! own: each state variable's resolution read off the data ([`resolutions`], by
//! [`crate::resolution()`]), the data in those units ([`Scale::rescale`]), and the clusterings
//! that work at that unit, DBSCAN ε = 1: the θ-range partitioner
//! ([`PartitionParams::unit_scale`]), a partitioner with a smaller DBSCAN minimum for a skill
//! that ran only a few times ([`Scale::for_rare_skill`]) and the start states' DBSCAN
//! ([`Scale::start_clusters`]). The partitions are those of §II-B (Definitions 5–6) found at a
//! scale that does not depend on the variables' units. `parasym`'s `AutoScale` learns with it.
//!
//! # Example
//!
//! A switch that skills leave either at 0 or at 1 (with a little jitter), beside a position
//! spread evenly over [0, 2]: the switch has two situations, and its resolution is half the
//! gap between them; the position has none, so its resolution is four times its range.
//!
//! ```
//! use pamdp_core::{Dataset, ParameterSpace, Skill, SkillId, StateSpace, Transition};
//! use partition::ResolutionParams;
//! use partition::scale::Scale;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let transitions: Vec<Transition> = (0..40)
//!     .map(|i| Transition {
//!         episode: 0,
//!         step: i,
//!         skill: SkillId(0),
//!         theta: vec![],
//!         before: vec![0.0, 1.01],
//!         after: vec![f64::from(i % 2) + 0.001 * f64::from(i % 5), 2.0 * f64::from(i) / 39.0],
//!         reward: 0.0,
//!         executed: true,
//!     })
//!     .collect();
//! let skills = vec![Skill::new("flip", ParameterSpace::none())?];
//! let data = Dataset::from_transitions(StateSpace::new(["switch", "x"])?, skills, &transitions)?;
//! let rule = ResolutionParams { min_side: 5, ..Default::default() };
//! let scale = Scale::from_data(&data, &rule, 5)?;
//! let r = scale.resolution();
//! assert!((r[0] - 0.498).abs() < 1e-9, "{r:?}"); // half the gap from 0.004 to 1.0
//! assert!((r[1] - 8.0).abs() < 1e-9, "{r:?}"); // no situations: four times the range
//! let scaled = scale.rescale(&data)?;
//! assert!((scaled.after()[[5, 0]] - 1.0 / 0.498).abs() < 1e-9); // row 5 left the switch at 1
//! # Ok(()) }
//! ```

use pamdp_core::Dataset;

use crate::{
    CutMethod, Dbscan, DbscanParams, PartitionParams, ResolutionParams, Result, ThetaPartitioner,
};

/// The least DBSCAN minimum [`Scale::for_rare_skill`] goes down to.
pub const RARE_MIN_SAMPLES: usize = 3;

/// Each state variable's resolution, by [`crate::resolution()`] with `rule` over its values in
/// every next state of an execution and every episode's first state. A variable without
/// situations (continuous, or constant) gets four times its range, so that it never splits a
/// cluster (1 when it never varies).
///
/// # Errors
/// As [`crate::resolution()`]: settings out of their domain, or a value that is not finite.
pub fn resolutions(data: &Dataset, rule: &ResolutionParams) -> Result<Vec<f64>> {
    let executed: Vec<usize> = (0..data.len()).filter(|&i| data.executed()[i]).collect();
    let starts = data.episode_starts();
    (0..data.state_space().dim())
        .map(|v| {
            let values: Vec<f64> = executed
                .iter()
                .map(|&i| data.after()[[i, v]])
                .chain(starts.iter().map(|&i| data.before()[[i, v]]))
                .collect();
            let r = crate::resolution(&values, rule)?;
            let range = crate::cells::spread(values.iter().copied());
            Ok(r.unwrap_or(if range > 0.0 { 4.0 * range } else { 1.0 }))
        })
        .collect()
}

/// The clustering scale chosen from a dataset: each variable's resolution ([`resolutions`]),
/// and the partitioner and start-state DBSCAN at the unit scale (ε = 1 in units of the
/// resolution) with DBSCAN minimum `min_samples`.
#[derive(Clone, Debug, PartialEq)]
pub struct Scale {
    resolution: Vec<f64>,
    min_samples: usize,
    cut: CutMethod,
    partitioner: ThetaPartitioner,
    start: Dbscan,
}

impl Scale {
    /// The scale of `data`: the resolutions by `rule` ([`resolutions`]), the partitioner
    /// [`PartitionParams::unit_scale`] and the start-state DBSCAN (ε = 1) with minimum
    /// `min_samples`. `rule` is used as given (`min_samples` is a good `min_side`).
    ///
    /// # Errors
    /// As [`resolutions`], and [`crate::PartitionError::InvalidParameter`] for a
    /// `min_samples` of 0.
    pub fn from_data(data: &Dataset, rule: &ResolutionParams, min_samples: usize) -> Result<Self> {
        let resolution = resolutions(data, rule)?;
        let cut = CutMethod::EffectClusters;
        let partitioner = unit_partitioner(min_samples, cut)?;
        let start = DbscanParams {
            eps: 1.0,
            min_samples,
        }
        .check()?;
        Ok(Self {
            resolution,
            min_samples,
            cut,
            partitioner,
            start,
        })
    }

    /// The same scale with Θ cut by `cut` (the partitioner's and the rare skills'
    /// [`PartitionParams::cut`]; [`CutMethod::EffectClusters`] unless set).
    ///
    /// # Errors
    /// None for a scale [`Scale::from_data`] made; the partitioner's check otherwise.
    pub fn with_cut(self, cut: CutMethod) -> Result<Self> {
        Ok(Self {
            partitioner: unit_partitioner(self.min_samples, cut)?,
            cut,
            ..self
        })
    }

    /// Each state variable's resolution, in its own units.
    pub fn resolution(&self) -> &[f64] {
        &self.resolution
    }

    /// The DBSCAN minimum of the partitioner and the start states.
    pub fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// The θ-range partitioner at the unit scale ([`PartitionParams::unit_scale`]), for data
    /// in the scale's units ([`Scale::rescale`]).
    pub fn partitioner(&self) -> &ThetaPartitioner {
        &self.partitioner
    }

    /// DBSCAN of start states at the unit scale: ε = 1, minimum [`Scale::min_samples`].
    pub fn start_clusters(&self) -> Dbscan {
        self.start
    }

    /// `data` in the scale's units: every state variable divided by its resolution
    /// ([`Dataset::with_scaled_states`]).
    ///
    /// # Errors
    /// As [`Dataset::with_scaled_states`]: a dataset of another state dimension.
    pub fn rescale(&self, data: &Dataset) -> pamdp_core::Result<Dataset> {
        let inverse: Vec<f64> = self.resolution.iter().map(|r| 1.0 / r).collect();
        data.with_scaled_states(&inverse)
    }

    /// For a skill that ran `executed` times, fewer than ten times the DBSCAN minimum: a
    /// partitioner whose minimum is a tenth of its executions, at least [`RARE_MIN_SAMPLES`],
    /// so that an outcome seen in a tenth of a rarely run skill's executions is an effect, not
    /// noise (the last skill of a chain of four, run 16 times, reaches its goal in 4 of them).
    /// `None` for a skill that ran often enough.
    pub fn for_rare_skill(&self, executed: usize) -> Option<ThetaPartitioner> {
        let min = executed.div_ceil(10).max(RARE_MIN_SAMPLES);
        (min < self.min_samples)
            .then(|| unit_partitioner(min, self.cut).ok())
            .flatten()
    }
}

/// The partitioner at the unit scale with DBSCAN minimum `min_samples`
/// ([`PartitionParams::unit_scale`]), cutting Θ by `cut`.
fn unit_partitioner(min_samples: usize, cut: CutMethod) -> Result<ThetaPartitioner> {
    PartitionParams {
        cut,
        ..PartitionParams::unit_scale(min_samples)
    }
    .check()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use pamdp_core::{ParameterSpace, Skill, SkillId, StateSpace, Transition};

    /// One episode of 60 tries over (switch, x, c) from (0, 1.5, 7): the switch ends at 0 or
    /// 10 (jittered), x spreads evenly over [0, 3], c stays 7. Every fifth try does not run,
    /// and its next state (100, 100, 100) is not read.
    fn data() -> Dataset {
        let ts: Vec<Transition> = (0..60_u32)
            .map(|i| {
                let executed = i % 5 != 4;
                let after = if executed {
                    vec![
                        10.0 * f64::from(i % 2) + 0.01 * f64::from(i % 7),
                        3.0 * f64::from(i) / 59.0,
                        7.0,
                    ]
                } else {
                    vec![100.0; 3]
                };
                Transition {
                    episode: 0,
                    step: i,
                    skill: SkillId(0),
                    theta: vec![],
                    before: vec![0.0, 1.5, 7.0],
                    after,
                    reward: 0.0,
                    executed,
                }
            })
            .collect();
        let skills = vec![Skill::new("flip", ParameterSpace::none()).unwrap()];
        Dataset::from_transitions(StateSpace::new(["switch", "x", "c"]).unwrap(), skills, &ts)
            .unwrap()
    }

    /// Variable `v` of every next state of a try that ran, and of the episode's first state.
    fn read(data: &Dataset, v: usize) -> Vec<f64> {
        (0..data.len())
            .filter(|&i| data.executed()[i])
            .map(|i| data.after()[[i, v]])
            .chain([data.before()[[0, v]]])
            .collect()
    }

    fn rule() -> ResolutionParams {
        ResolutionParams {
            min_side: 5,
            ..ResolutionParams::default()
        }
    }

    #[test]
    fn each_variable_gets_the_gap_rules_resolution_or_a_wide_one() {
        let data = data();
        let r = resolutions(&data, &rule()).unwrap();
        // The switch: the rule's resolution over what ran and the start, not the 100s.
        let switch = crate::resolution(&read(&data, 0), &rule())
            .unwrap()
            .unwrap();
        assert_eq!(r[0], switch);
        assert!((4.9..5.0).contains(&switch), "{switch}");
        // x has no situations: four times its range.
        let xs = read(&data, 1);
        assert_eq!(crate::resolution(&xs, &rule()).unwrap(), None);
        let range = crate::cells::spread(xs.iter().copied());
        assert!((range - 3.0 * 58.0 / 59.0).abs() < 1e-12, "{range}");
        assert!((r[1] - 4.0 * range).abs() < 1e-12, "{r:?}");
        // c never varies: 1.
        assert_eq!(r[2], 1.0);
    }

    #[test]
    fn the_scale_rescales_and_clusters_at_the_unit() {
        let data = data();
        let scale = Scale::from_data(&data, &rule(), 5).unwrap();
        assert_eq!(scale.resolution(), resolutions(&data, &rule()).unwrap());
        assert_eq!(scale.min_samples(), 5);
        assert_eq!(scale.start_clusters().params().eps, 1.0);
        assert_eq!(scale.start_clusters().params().min_samples, 5);
        assert_eq!(
            scale.partitioner(),
            &PartitionParams::unit_scale(5).check().unwrap()
        );
        let scaled = scale.rescale(&data).unwrap();
        for v in 0..3 {
            let r = scale.resolution()[v];
            assert!((scaled.before()[[0, v]] - data.before()[[0, v]] / r).abs() < 1e-12);
            assert!((scaled.after()[[3, v]] - data.after()[[3, v]] / r).abs() < 1e-12);
        }
        assert!(Scale::from_data(&data, &rule(), 0).is_err());
        let bad = ResolutionParams {
            min_side: 0,
            ..rule()
        };
        assert!(resolutions(&data, &bad).is_err());
    }

    #[test]
    fn a_rarely_run_skill_gets_a_smaller_minimum() {
        let scale = Scale::from_data(&data(), &rule(), 10).unwrap();
        // 16 runs: a tenth is 2, raised to the floor of 3.
        let rare = scale.for_rare_skill(16).unwrap();
        assert_eq!(rare, PartitionParams::unit_scale(3).check().unwrap());
        // 45 runs: 5.
        assert_eq!(
            scale.for_rare_skill(45).unwrap(),
            PartitionParams::unit_scale(5).check().unwrap()
        );
        // 100 runs or more: the scale's own partitioner serves.
        assert_eq!(scale.for_rare_skill(100), None);
        assert_eq!(scale.for_rare_skill(1000), None);
        // A minimum at the floor has nothing smaller to go to.
        let floor = Scale::from_data(&data(), &rule(), RARE_MIN_SAMPLES).unwrap();
        assert_eq!(floor.for_rare_skill(5), None);
    }
}
