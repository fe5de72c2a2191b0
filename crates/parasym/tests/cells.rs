//! A spot where a skill can run, inside a continuous spread of where another skill leaves its
//! object, becomes a symbol (`Pipeline::initiation_cells`). `Slide(θ)` leaves an object at
//! x ≈ θ anywhere on [0, 1]; `Pick` runs only with x in [0.4, 0.6]; `Reset` puts it back on
//! its spot at 0; every reading carries noise. (On one θ the intersection's pair cut finds the
//! window too; on the 2-D push-to-grasp scene of `docs/physics.md` only the cells do.)
#![allow(clippy::unwrap_used)]

use pamdp_core::{Dataset, ParameterSpace, Skill, SkillId, StateSpace, Transition};
use parasym::pipeline::{Learned, Overrides, Pipeline, Predicate, Preset};

/// A small deterministic generator (SplitMix64), uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Roughly normal, σ = `sigma` (a sum of four uniforms).
    fn noise(&mut self, sigma: f64) -> f64 {
        let s: f64 = (0..4).map(|_| self.next() - 0.5).sum();
        s * sigma * 3f64.sqrt()
    }
}

fn data() -> Dataset {
    let mut rng = Rng(7);
    let mut rows = Vec::new();
    for episode in 0..3000u64 {
        let mut x = rng.noise(0.003);
        let mut read = x + rng.noise(0.002);
        for step in 0..6u32 {
            let k = (rng.next() * 3.0) as u32;
            let theta = if k == 0 { vec![rng.next()] } else { Vec::new() };
            let executed = match k {
                0 => x.abs() < 0.05,
                1 => (0.4..=0.6).contains(&x),
                _ => x.abs() >= 0.05,
            };
            if executed {
                x = match k {
                    0 => theta[0] + rng.noise(0.005),
                    1 => 2.0,
                    _ => rng.noise(0.003),
                };
            }
            let after = x + rng.noise(0.002);
            rows.push(Transition {
                episode,
                step,
                skill: SkillId(k),
                theta,
                before: vec![read],
                after: vec![after],
                reward: -1.0,
                executed,
            });
            read = after;
        }
    }
    let skills = vec![
        Skill::new("Slide", ParameterSpace::new([("to", 0.0, 1.0)]).unwrap()).unwrap(),
        Skill::new("Pick", ParameterSpace::none()).unwrap(),
        Skill::new("Reset", ParameterSpace::none()).unwrap(),
    ];
    Dataset::from_transitions(StateSpace::new(["x"]).unwrap(), skills, &rows).unwrap()
}

/// The same in two dimensions: `Slide(θx, θy)` leaves the object at (θx, θy) from its spot,
/// `Nudge(θ)` moves only its y by θ (so x and y are separate factors), and `Pick` runs only
/// within 0.1 of (0.5, 0.5).
fn data_2d() -> Dataset {
    let mut rng = Rng(11);
    let mut rows = Vec::new();
    for episode in 0..4000u64 {
        let mut s = [rng.noise(0.003), rng.noise(0.003)];
        let mut read = [s[0] + rng.noise(0.002), s[1] + rng.noise(0.002)];
        for step in 0..6u32 {
            let k = (rng.next() * 4.0) as u32;
            let theta = match k {
                0 => vec![rng.next(), rng.next()],
                1 => vec![rng.next() * 0.2 - 0.1],
                _ => Vec::new(),
            };
            let home = s[0].abs() < 0.05 && s[1].abs() < 0.05;
            let executed = match k {
                0 => home,
                1 => s[0] < 1.5,
                2 => (s[0] - 0.5).hypot(s[1] - 0.5) <= 0.1,
                _ => !home,
            };
            if executed {
                s = match k {
                    0 => [theta[0] + rng.noise(0.005), theta[1] + rng.noise(0.005)],
                    1 => [s[0], s[1] + theta[0]],
                    2 => [2.0, 2.0],
                    _ => [rng.noise(0.003), rng.noise(0.003)],
                };
            }
            let after = [s[0] + rng.noise(0.002), s[1] + rng.noise(0.002)];
            rows.push(Transition {
                episode,
                step,
                skill: SkillId(k),
                theta,
                before: read.to_vec(),
                after: after.to_vec(),
                reward: -1.0,
                executed,
            });
            read = after;
        }
    }
    let skills = vec![
        Skill::new(
            "Slide",
            ParameterSpace::new([("x", 0.0, 1.0), ("y", 0.0, 1.0)]).unwrap(),
        )
        .unwrap(),
        Skill::new("Nudge", ParameterSpace::new([("dy", -0.1, 0.1)]).unwrap()).unwrap(),
        Skill::new("Pick", ParameterSpace::none()).unwrap(),
        Skill::new("Reset", ParameterSpace::none()).unwrap(),
    ];
    Dataset::from_transitions(StateSpace::new(["x", "y"]).unwrap(), skills, &rows).unwrap()
}

fn pipeline(cells: Option<partition::CellParams>) -> Pipeline {
    Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .initiation_cells(cells)
        .seed(0)
        .build()
        .unwrap()
}

/// The symbols on x whose every sample lies in [lo, hi].
fn symbols_within(l: &Learned, lo: f64, hi: f64) -> usize {
    l.groundings
        .iter()
        .filter(|g| g.samples.iter().all(|&x| (lo..=hi).contains(&x)))
        .count()
}

#[test]
fn the_spot_a_skill_runs_on_is_a_symbol_and_the_plan_slides_there() {
    let data = data();
    let pipe = pipeline(Some(partition::CellParams::default()));
    let l = pipe.learn(&data).unwrap();
    assert!(symbols_within(&l, 0.38, 0.62) >= 1, "{:?}", l.groundings);
    let plan = pipe
        .plan_goal(&l, &[Predicate::parse("x > 1.5").unwrap()], None)
        .unwrap();
    let steps = &plan.plan.steps;
    assert_eq!(steps.len(), 2, "{steps:?}");
    assert_eq!(steps[0].skill, SkillId(0));
    let (lo, hi) = (
        steps[0].theta_range.lower()[0],
        steps[0].theta_range.upper()[0],
    );
    assert!(lo >= 0.38 && hi <= 0.62, "Slide({lo}, {hi})");
    assert_eq!(steps[1].skill, SkillId(1));
}

#[test]
fn a_two_dimensional_window_gets_its_subgoal_operator() {
    let data = data_2d();
    let pipe = pipeline(Some(partition::CellParams::default()));
    let l = pipe.learn(&data).unwrap();
    // Inter(Slide, θ, Pick) from the spot: an operator over a θ box inside the disk's box.
    let sub: Vec<_> = l
        .model
        .operators
        .iter()
        .filter(|o| o.name.starts_with("s0-2-"))
        .collect();
    assert!(
        !sub.is_empty(),
        "{:?}",
        l.model
            .operators
            .iter()
            .map(|o| &o.name)
            .collect::<Vec<_>>()
    );
    for o in &sub {
        let (lo, hi) = (o.theta_range.lower(), o.theta_range.upper());
        assert!(
            lo[0] >= 0.38 && hi[0] <= 0.62 && lo[1] >= 0.38 && hi[1] <= 0.62,
            "{o:?}"
        );
        assert!(!o.outcomes.is_empty() && o.tries > 0);
    }
    let plan = pipe
        .plan_goal(&l, &[Predicate::parse("x > 1.5").unwrap()], None)
        .unwrap();
    let steps = &plan.plan.steps;
    assert_eq!(
        steps.first().map(|s| s.skill),
        Some(SkillId(0)),
        "{steps:?}"
    );
    assert_eq!(steps.last().map(|s| s.skill), Some(SkillId(2)), "{steps:?}");
    let (lo, hi) = (steps[0].theta_range.lower(), steps[0].theta_range.upper());
    // Every θ of the box lands inside the disk: its corners are within 0.1 of the centre.
    for x in [lo[0], hi[0]] {
        for y in [lo[1], hi[1]] {
            assert!((x - 0.5).hypot(y - 0.5) <= 0.11, "Slide({lo:?}, {hi:?})");
        }
    }
    // `subgoal_operators = None` adds none.
    let mut without = pipeline(Some(partition::CellParams::default()));
    without.subgoal_operators = None;
    let l0 = without.learn(&data).unwrap();
    assert!(l0.model.operators.iter().all(|o| !o.name.starts_with('s')));
}

#[test]
fn bad_subgoal_settings_set_after_build_are_refused_by_learn() {
    let data = data_2d();
    let mut pipe = pipeline(Some(partition::CellParams::default()));
    pipe.subgoal_operators = Some(parasym::pipeline::reach::ReachParams {
        min_probability: 0.0,
        ..Default::default()
    });
    let err = pipe.learn(&data).unwrap_err();
    assert!(matches!(err, parasym::pipeline::Error::Params(_)), "{err}");
    assert!(err.to_string().contains("min_probability = 0"), "{err}");
}

#[test]
fn bad_cell_settings_are_refused_by_the_builder() {
    let e = Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .initiation_cells(Some(partition::CellParams {
            min_misses: 0,
            ..Default::default()
        }))
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("initiation_cells"), "{e}");
    assert!(e.to_string().contains("min_misses"), "{e}");
}
