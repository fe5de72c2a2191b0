//! Physical facts about the catapult scene with its default geometry.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::catapult::{
    Catapult, CatapultParams, all_walls_down, goals::DOWN_PHI, wall_down, wall1_against_obstacle1,
};
use pamdp_core::{Environment, SkillId, collect, rng};

fn env() -> Catapult {
    Catapult::new(CatapultParams::default()).unwrap()
}

/// θ on an even grid of `n` points over [0, 1.57].
fn sweep(n: usize) -> Vec<f64> {
    (0..n).map(|k| 1.57 * k as f64 / (n - 1) as f64).collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Outcome {
    Wall1Down,
    FartherWallDown,
    Wall1PushedStanding,
    NothingMoved,
    Other,
}

fn classify(before: &[f64], after: &[f64]) -> Outcome {
    let down = |i| wall_down(after, i).unwrap();
    let moved = |i: usize| max_diff(&before[3 * i..3 * i + 3], &after[3 * i..3 * i + 3]) > 0.05;
    if down(0) {
        Outcome::Wall1Down
    } else if down(1) || down(2) {
        Outcome::FartherWallDown
    } else if moved(0) {
        Outcome::Wall1PushedStanding
    } else if max_diff(before, after) < 1e-6 {
        Outcome::NothingMoved
    } else {
        Outcome::Other
    }
}

#[test]
fn sweep_with_all_walls_standing_has_four_outcome_classes() {
    let base = env();
    let start = base.state();
    let mut counts = std::collections::HashMap::new();
    for theta in sweep(80) {
        let mut e = base.clone();
        let after = e.shoot(theta).unwrap();
        *counts.entry(classify(&start, &after)).or_insert(0) += 1;
    }
    for class in [
        Outcome::Wall1Down,
        Outcome::FartherWallDown,
        Outcome::Wall1PushedStanding,
        Outcome::NothingMoved,
    ] {
        // A window, not a lucky point: at least two neighbouring grid points (0.04 rad).
        assert!(
            counts.get(&class).copied().unwrap_or(0) >= 2,
            "{class:?}: {counts:?}"
        );
    }
}

#[test]
fn an_obstacle_never_falls_while_its_wall_stands() {
    let base = env();
    let mut after_wall1 = base.clone();
    after_wall1.shoot(0.3).unwrap();
    assert!(wall_down(&after_wall1.state(), 0).unwrap());
    let mut checked = 0;
    for start in [&base, &after_wall1] {
        for theta in sweep(60) {
            let mut e = start.clone();
            let t = e.shoot_traced(theta).unwrap();
            let state = t.after.state();
            for i in 0..2 {
                if !wall_down(&state, i).unwrap() {
                    let phi = t.after.obstacles[i].phi();
                    assert!(phi.abs() < DOWN_PHI, "θ {theta}: obstacle {i} at φ {phi}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 100);
}

#[test]
fn three_shots_from_the_sweep_knock_all_walls_down_across_the_start_spread() {
    let p = CatapultParams::default();
    for dx in [-p.start_spread, 0.0, p.start_spread] {
        let mut e = env();
        e.reset_canonical(p.wall_x[0] + dx);
        let s1 = e.shoot(0.3).unwrap();
        assert!(
            wall_down(&s1, 0).unwrap() && !wall_down(&s1, 1).unwrap(),
            "{s1:?}"
        );
        let s2 = e.shoot(0.4).unwrap();
        assert!(
            wall_down(&s2, 1).unwrap() && !wall_down(&s2, 2).unwrap(),
            "{s2:?}"
        );
        let s3 = e.shoot(0.6).unwrap();
        assert!(all_walls_down(&s3).unwrap(), "{s3:?}");
        assert!(e.is_terminal(&s3));
    }
}

#[test]
fn the_wall1_topple_window_succeeds_across_the_start_spread() {
    let p = CatapultParams::default();
    let (mut ok, mut n) = (0, 0);
    for k in 0..11 {
        let theta = 0.2 + 0.02 * f64::from(k);
        for dx in [-0.05, -0.025, 0.0, 0.025, 0.05] {
            let mut e = env();
            e.reset_canonical(p.wall_x[0] + dx);
            let s = e.shoot(theta).unwrap();
            ok += usize::from(wall_down(&s, 0).unwrap() && !wall_down(&s, 1).unwrap());
            n += 1;
        }
    }
    assert!(ok as f64 / n as f64 >= 0.95, "{ok} of {n}");
}

#[test]
fn wall1_against_obstacle1_is_reached_in_one_shot_from_a_window() {
    let p = CatapultParams::default();
    let canonical = env().state();
    assert!(!wall1_against_obstacle1(&canonical, &p).unwrap());
    let (mut ok, mut n) = (0, 0);
    // θ ∈ [0.08, 0.13]: the ball lands short of wall 1, rolls into its foot and slides it
    // upright against obstacle 1.
    for k in 0..6 {
        let theta = 0.08 + 0.01 * f64::from(k);
        for dx in [-0.05, -0.025, 0.0, 0.025, 0.05] {
            let mut e = env();
            e.reset_canonical(p.wall_x[0] + dx);
            let s = e.shoot(theta).unwrap();
            ok += usize::from(wall1_against_obstacle1(&s, &p).unwrap());
            n += 1;
        }
    }
    assert!(ok as f64 / n as f64 >= 0.95, "{ok} of {n}");
}

#[test]
fn a_miss_leaves_the_state_unchanged() {
    // θ 0.8 flies over all three walls. Stated tolerance: exact, because contact settling
    // below `rest_tolerance` (0.05) is not a change of the scene.
    let mut e = env();
    let before = e.state();
    let scene = e.scene().clone();
    let after = e.shoot(0.8).unwrap();
    assert!(max_diff(&before, &after) == 0.0, "{before:?} → {after:?}");
    assert_eq!(e.scene(), &scene);
}

#[test]
fn shots_are_bit_identical_on_repeat_and_on_clones() {
    let base = env();
    let mut a = base.clone();
    let mut b = base.clone();
    for theta in [0.3, 0.4, 0.6, 1.27] {
        let sa = a.shoot(theta).unwrap();
        let sb = b.shoot(theta).unwrap();
        assert_eq!(
            sa.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            sb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
    // The original was not touched by its clones.
    assert_eq!(base.state(), env().state());
}

#[test]
fn reset_to_a_state_reproduces_the_scene_it_came_from() {
    let mut e = env();
    let s0 = e.reset(&mut rng::rng(3));
    let mut f = env();
    assert_eq!(f.reset_to(&s0).unwrap(), s0);
    let x = e.shoot(0.3).unwrap();
    let y = f.shoot(0.3).unwrap();
    assert_eq!(x, y);
}

#[test]
fn reset_draws_wall1_x_from_the_start_spread() {
    let p = CatapultParams::default();
    let mut e = env();
    let mut r = rng::rng(11);
    let xs: Vec<f64> = (0..200).map(|_| e.reset(&mut r)[0]).collect();
    assert!(
        xs.iter()
            .all(|x| (x - p.wall_x[0]).abs() <= p.start_spread + 1e-6)
    );
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    assert!((mean - p.wall_x[0]).abs() < 0.01, "{mean}");
    assert!(xs.iter().any(|x| x - p.wall_x[0] > 0.03) && xs.iter().any(|x| p.wall_x[0] - x > 0.03));
}

fn dataset_with_threads(threads: usize) -> pamdp_core::Dataset {
    let e = env();
    let mut params = e.paper_collect_params(17);
    params.transitions = 300;
    params.batch = 16;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| collect(&e, &params, &|_| {}).unwrap())
}

#[test]
fn one_seed_gives_bit_identical_datasets_with_one_and_two_threads() {
    let one = dataset_with_threads(1);
    let two = dataset_with_threads(2);
    assert_eq!(one.len(), 300);
    let bits = |d: &pamdp_core::Dataset| {
        d.after()
            .iter()
            .chain(d.before().iter())
            .chain(d.theta().iter())
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one, two);
    // Episodes start from the start distribution and carry the scene over between shots.
    let d = &one;
    for i in 1..d.len() {
        if d.episodes()[i] == d.episodes()[i - 1] {
            assert_eq!(d.before().row(i), d.after().row(i - 1));
        }
    }
}

#[test]
fn bad_calls_are_refused_with_the_right_error() {
    let mut e = env();
    let mut r = rng::rng(0);
    assert!(matches!(
        e.execute(SkillId(0), &[1.6], &mut r),
        Err(pamdp_core::Error::ThetaOutOfBounds { dim: 0, .. })
    ));
    assert!(matches!(
        e.execute(SkillId(0), &[f64::NAN], &mut r),
        Err(pamdp_core::Error::ThetaOutOfBounds { .. })
    ));
    assert!(matches!(
        e.execute(SkillId(0), &[0.1, 0.2], &mut r),
        Err(pamdp_core::Error::DimensionMismatch { .. })
    ));
    assert!(matches!(
        e.execute(SkillId(1), &[0.1], &mut r),
        Err(pamdp_core::Error::UnknownSkill(_))
    ));
    assert!(matches!(
        e.shoot(-0.1),
        Err(pamdp_core::Error::ThetaOutOfBounds { .. })
    ));
    assert!(matches!(
        e.reset_to(&vec![0.0; 8]),
        Err(pamdp_core::Error::DimensionMismatch {
            expected: 9,
            got: 8,
            ..
        })
    ));
    let mut s = e.state();
    s[4] = f64::INFINITY;
    assert!(matches!(
        e.reset_to(&s),
        Err(pamdp_core::Error::NonFinite { .. })
    ));
    assert!(matches!(
        wall_down(&e.state(), 3),
        Err(domains::Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        all_walls_down(&[0.0; 3]),
        Err(domains::Error::State(_))
    ));
    assert!(matches!(
        wall1_against_obstacle1(&[0.0; 10], &CatapultParams::default()),
        Err(domains::Error::State(_))
    ));
}

#[test]
fn bad_parameters_are_refused() {
    type Spoil = Box<dyn Fn(&mut CatapultParams)>;
    let bad: Vec<(&str, Spoil)> = vec![
        ("launch_speed", Box::new(|p| p.launch_speed = 0.0)),
        ("ball_radius", Box::new(|p| p.ball_radius = -1.0)),
        ("wall_height", Box::new(|p| p.wall_height = f64::NAN)),
        ("friction", Box::new(|p| p.friction = 1.5)),
        ("restitution", Box::new(|p| p.restitution = -0.1)),
        ("start_spread", Box::new(|p| p.start_spread = 0.5)),
        ("dt", Box::new(|p| p.dt = 10.0)),
        ("solver_iterations", Box::new(|p| p.solver_iterations = 0)),
        ("max_shots", Box::new(|p| p.max_shots = 0)),
        ("wall_x[0]", Box::new(|p| p.wall_x[0] = 0.1)),
        ("wall_x[1]", Box::new(|p| p.wall_x[1] = 5.0)),
        ("wall_x[2]", Box::new(|p| p.wall_x[2] = 9.0)),
        ("arena_end", Box::new(|p| p.arena_end = 13.0)),
        (
            "ball_angular_damping",
            Box::new(|p| p.ball_angular_damping = -1.0),
        ),
    ];
    assert!(CatapultParams::default().check().is_ok());
    for (name, f) in bad {
        let mut p = CatapultParams::default();
        f(&mut p);
        match Catapult::new(p) {
            Err(domains::Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn plans_continue_from_a_state_given_to_reset_to() {
    // The state after wall 1 fell, handed to a fresh environment: the next shots of the plan
    // still knock down walls 2 and 3.
    let mut e = env();
    let after_wall1 = e.shoot(0.3).unwrap();
    let mut f = env();
    f.reset_to(&after_wall1).unwrap();
    assert_eq!(f.state(), after_wall1);
    let s2 = f.shoot(0.4).unwrap();
    assert!(wall_down(&s2, 1).unwrap(), "{s2:?}");
    let s3 = f.shoot(0.6).unwrap();
    assert!(all_walls_down(&s3).unwrap(), "{s3:?}");
}

#[test]
fn the_default_geometry_is_the_documented_one() {
    let p = CatapultParams::default();
    assert_eq!(p.wall_x, [4.0, 8.0, 12.0]);
    // Obstacle centres: wall x + half wall (0.1) + gap (0.3) + half obstacle (0.1).
    assert!((p.obstacle_x(0) - 4.5).abs() < 1e-12);
    assert!((p.obstacle_x(1) - 8.5).abs() < 1e-12);
    // Masses in kg from density × area: ball 1.0, wall 4, obstacle 18.
    let ball = p.ball_density * std::f64::consts::PI * p.ball_radius.powi(2);
    assert!((ball - 1.005).abs() < 1e-3);
    assert!((p.wall_density * p.wall_width * p.wall_height - 4.0).abs() < 1e-12);
    assert!((p.obstacle_density * p.obstacle_width * p.obstacle_height - 18.0).abs() < 1e-9);
    // The canonical state: walls upright, centres at half height.
    assert_eq!(
        env().state(),
        vec![4.0, 1.0, 0.0, 8.0, 1.0, 0.0, 12.0, 1.0, 0.0]
    );
}
