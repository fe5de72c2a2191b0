//! Facts about the simulated make-coffee task with its default windows and noise.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::coffee::{
    BUTTON_AREA, BUTTON_PRESSED, BUTTON_X, CUP_AREA, CUP_X, Coffee, CoffeeParams, CoffeeSkill,
    CupPlace, NOT_SEEN, PAPER_TRIALS, STATE_NAMES, Situation, Start, TAG1_X, goal_reached,
    observed_goal, paper_dataset, paper_dataset_with,
};
use pamdp_core::{Environment, SkillId, rng::rng};

fn env() -> Coffee {
    Coffee::new(CoffeeParams::default()).unwrap()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Runs `skill(x)` from `start` on a fresh environment; returns the environment and the step.
fn run_from(
    start: Start,
    skill: CoffeeSkill,
    theta: &[f64],
    seed: u64,
) -> (Coffee, pamdp_core::Step) {
    let mut e = env();
    let mut r = rng(seed);
    e.place(start.situation(0.0), &mut r);
    let step = e.execute(skill.id(), theta, &mut r).unwrap();
    (e, step)
}

#[test]
fn unlock_works_exactly_inside_its_window() {
    for phi in [66.0, 67.5, 69.0, 71.0, 72.0] {
        let (e, step) = run_from(Start::ClosedLocked, CoffeeSkill::UnlockCabinet, &[phi], 1);
        assert!(step.executed && !e.situation().locked, "φ = {phi}");
        // The handle tag rests turned: it moved by more than DBSCAN's ε = 0.9.
        let moved = dist(&step.next[TAG1_X..TAG1_X + 2], &[2.0, 1.4]);
        assert!(moved > 0.9, "φ = {phi}: tag 1 moved {moved}");
    }
    for phi in [0.0, 30.0, 65.9, 72.1, 90.0] {
        let (e, step) = run_from(Start::ClosedLocked, CoffeeSkill::UnlockCabinet, &[phi], 2);
        assert!(step.executed && e.situation().locked, "φ = {phi}");
        assert!(dist(&step.next[TAG1_X..TAG1_X + 2], &[2.0, 1.4]) < 0.4);
    }
    // With the door open the handle is out of reach.
    let (_, step) = run_from(Start::OpenCupInside, CoffeeSkill::UnlockCabinet, &[69.0], 3);
    assert!(!step.executed);
}

#[test]
fn open_needs_the_cabinet_unlocked_and_reveals_the_cup() {
    let mut e = env();
    let mut r = rng(4);
    let before = e.place(Start::ClosedLocked.situation(0.0), &mut r);
    let step = e
        .execute(CoffeeSkill::OpenCabinet.id(), &[], &mut r)
        .unwrap();
    assert!(!step.executed);
    assert_eq!(step.next, before, "a skill that cannot run changes nothing");
    assert_eq!(step.reward, 0.0);
    assert!(!e.situation().open);

    let (e, step) = run_from(Start::ClosedUnlocked, CoffeeSkill::OpenCabinet, &[], 5);
    assert!(step.executed && e.situation().open);
    assert_eq!(step.reward, -1.0);
    assert!(step.next[CUP_AREA] > 0.5, "the cup is seen on its shelf");
    assert!(step.next[CUP_X] < 2.0);
}

#[test]
fn the_cup_is_invisible_while_the_cabinet_is_closed() {
    let mut e = env();
    for seed in 0..50 {
        let mut r = rng(seed);
        let s = e.reset(&mut r);
        assert_eq!(s[CUP_X..CUP_X + 3], NOT_SEEN);
        // Unlocking (in or out of the window) keeps the door closed and the cup hidden.
        let phi = if seed % 2 == 0 { 69.0 } else { 20.0 };
        let step = e
            .execute(CoffeeSkill::UnlockCabinet.id(), &[phi], &mut r)
            .unwrap();
        assert_eq!(step.next[CUP_X..CUP_X + 3], NOT_SEEN);
        let step = e.execute(CoffeeSkill::NoOp.id(), &[], &mut r).unwrap();
        assert_eq!(step.next[CUP_X..CUP_X + 3], NOT_SEEN);
    }
}

#[test]
fn pick_place_covers_the_button_outside_its_window() {
    for theta in [-15.0, -5.0, 0.0, 12.0] {
        let (e, step) = run_from(Start::OpenCupInside, CoffeeSkill::PickPlaceCup, &[theta], 6);
        assert!(step.executed);
        assert_eq!(
            e.situation().cup,
            CupPlace::Machine {
                covers_button: false
            },
            "θ = {theta}"
        );
        assert!(step.next[BUTTON_AREA] > 0.1 && step.next[CUP_X] > 4.0);
    }
    for theta in [-90.0, -15.1, 12.1, 45.0, 90.0] {
        let (e, step) = run_from(Start::OpenCupInside, CoffeeSkill::PickPlaceCup, &[theta], 7);
        assert!(step.executed);
        assert_eq!(
            e.situation().cup,
            CupPlace::Machine {
                covers_button: true
            },
            "θ = {theta}"
        );
        assert_eq!(step.next[BUTTON_X..BUTTON_X + 3], NOT_SEEN);
    }
    // The cup must be visible on its shelf.
    let (_, step) = run_from(Start::ClosedLocked, CoffeeSkill::PickPlaceCup, &[0.0], 8);
    assert!(!step.executed);
}

#[test]
fn press_button_fails_when_the_cup_covers_it() {
    let (e, step) = run_from(Start::CupCoveringButton, CoffeeSkill::PressButton, &[], 9);
    assert!(!step.executed);
    assert_eq!(step.next[BUTTON_PRESSED], 0.0);
    assert!(!goal_reached(e.situation()));

    let (e, step) = run_from(Start::CupPlaced, CoffeeSkill::PressButton, &[], 10);
    assert!(step.executed && goal_reached(e.situation()));
    assert_eq!(step.next[BUTTON_PRESSED], 1.0);
    assert!(observed_goal(&step.next).unwrap() && e.is_terminal(&step.next));
}

#[test]
fn the_switch_is_momentary() {
    let mut e = env();
    let mut r = rng(11);
    e.place(Start::OpenCupInside.situation(0.0), &mut r);
    let s = e
        .execute(CoffeeSkill::PressButton.id(), &[], &mut r)
        .unwrap();
    assert_eq!(s.next[BUTTON_PRESSED], 1.0);
    let s = e
        .execute(CoffeeSkill::PickPlaceCup.id(), &[0.0], &mut r)
        .unwrap();
    assert_eq!(s.next[BUTTON_PRESSED], 0.0);
    assert!(
        !goal_reached(e.situation()),
        "the press must come after the cup"
    );
}

#[test]
fn the_papers_plan_reaches_the_goal_from_every_start() {
    let plan = [
        (CoffeeSkill::UnlockCabinet, vec![69.0]),
        (CoffeeSkill::OpenCabinet, vec![]),
        (CoffeeSkill::PickPlaceCup, vec![0.0]),
        (CoffeeSkill::PressButton, vec![]),
    ];
    let mut e = env();
    for seed in 0..200 {
        let mut r = rng(seed);
        let mut s = e.reset(&mut r);
        assert!(!e.is_terminal(&s));
        for (skill, theta) in &plan {
            assert!(!goal_reached(e.situation()));
            let step = e.execute(skill.id(), theta, &mut r).unwrap();
            assert!(step.executed, "seed {seed}: {skill:?} did not run");
            s = step.next;
        }
        assert!(goal_reached(e.situation()) && observed_goal(&s).unwrap());
        assert!(e.is_terminal(&s));
    }
}

#[test]
fn reset_draws_the_tasks_start() {
    let mut e = env();
    let mut r = rng(12);
    for _ in 0..20 {
        e.reset(&mut r);
        let s = e.situation();
        assert!(s.locked && !s.open && s.cup == CupPlace::Cabinet && !s.button_pressed);
        assert!(s.cup_offset.abs() <= 0.15);
    }
    assert!(matches!(
        e.reset_to(&vec![0.0; 15]),
        Err(pamdp_core::Error::Unsupported(_))
    ));
}

#[test]
fn start_situations_lie_far_apart_for_dbscan() {
    // Noise-free observations of every start and of the goal differ by more than ε = 0.9.
    let mut situations: Vec<Situation> = [
        Start::ClosedLocked,
        Start::ClosedUnlocked,
        Start::OpenCupInside,
        Start::CupPlaced,
        Start::CupCoveringButton,
    ]
    .map(|s| s.situation(0.0))
    .to_vec();
    let mut goal = Start::CupPlaced.situation(0.0);
    goal.button_pressed = true;
    situations.push(goal);
    for (i, a) in situations.iter().enumerate() {
        for b in &situations[i + 1..] {
            let d = dist(&a.expected_observation(), &b.expected_observation());
            assert!(d > 0.9, "{a:?} vs {b:?}: {d}");
        }
    }
}

#[test]
fn noise_is_as_documented() {
    // Sample standard deviation of cup.x on the open shelf over many looks: 0.08 within 10 %.
    let p = CoffeeParams::default();
    let s = Start::OpenCupInside.situation(0.0);
    let mut r = rng(13);
    let xs: Vec<f64> = (0..4000).map(|_| s.observe(&p, &mut r)[CUP_X]).collect();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt();
    assert!((mean - 1.6).abs() < 0.01, "mean {mean}");
    assert!((sd - 0.08).abs() < 0.008, "sd {sd}");
    // The switch is read without error.
    assert_eq!(s.observe(&p, &mut r)[BUTTON_PRESSED], 0.0);
}

#[test]
fn paper_dataset_has_the_papers_counts() {
    let data = paper_dataset(0).unwrap();
    assert_eq!(data.len(), 202);
    assert_eq!(data.state_space().names(), STATE_NAMES);
    let names: Vec<&str> = data.skills().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "UnlockCabinet",
            "OpenCabinet",
            "PickPlaceCup",
            "PressButton",
            "NoOp"
        ]
    );
    assert_eq!(data.skills(), env().skills());
    let count = |s: CoffeeSkill| data.skill_ids().iter().filter(|&&i| i == s.id()).count();
    assert_eq!(count(CoffeeSkill::PressButton), 34);
    assert_eq!(count(CoffeeSkill::OpenCabinet), 44);
    assert_eq!(count(CoffeeSkill::PickPlaceCup), 40);
    assert_eq!(count(CoffeeSkill::UnlockCabinet), 54);
    assert_eq!(count(CoffeeSkill::NoOp), 30);
    // Every trial is its own one-step episode.
    let mut eps = data.episodes().to_vec();
    eps.sort_unstable();
    assert_eq!(eps, (0..202).collect::<Vec<u64>>());
    assert!(data.steps().iter().all(|&s| s == 0));
}

#[test]
fn paper_dataset_runs_follow_the_trial_design() {
    for seed in 0..5 {
        let data = paper_dataset(seed).unwrap();
        for (skill, starts) in PAPER_TRIALS {
            let d = data.skill_data(skill.id()).unwrap();
            // Runnable starts per skill, from the design table.
            let runnable: usize = starts
                .iter()
                .filter(|(s, _)| {
                    let mut e = env();
                    e.place(s.situation(0.0), &mut rng(0));
                    e.can_run(skill)
                })
                .map(|(_, k)| k)
                .sum();
            assert_eq!(
                d.executed.iter().filter(|&&x| x).count(),
                runnable,
                "{skill:?}"
            );
        }
        // Enough successes for DBSCAN's min 5: unlocks that moved the handle tag, placements
        // beside the button, and placements over it.
        let u = data.skill_data(CoffeeSkill::UnlockCabinet.id()).unwrap();
        let unlocked = (0..u.len())
            .filter(|&i| u.executed[i] && u.before[[i, TAG1_X]] < 2.5 && u.after[[i, TAG1_X]] > 2.5)
            .count();
        let in_window = (0..u.len())
            .filter(|&i| u.executed[i] && u.before[[i, TAG1_X]] < 2.5)
            .filter(|&i| (66.0..=72.0).contains(&u.theta[[i, 0]]))
            .count();
        assert_eq!(unlocked, in_window, "seed {seed}");
        assert!(unlocked >= 5, "seed {seed}: {unlocked} unlocks");
        let p = data.skill_data(CoffeeSkill::PickPlaceCup.id()).unwrap();
        let placed = |covered: bool| {
            (0..p.len())
                .filter(|&i| p.executed[i] && (p.after[[i, BUTTON_AREA]] == 0.0) == covered)
                .count()
        };
        assert!(placed(false) >= 5 && placed(true) >= 5, "seed {seed}");
        // θ stays in the skills' bounds.
        assert!(p.theta.iter().all(|t| (-90.0..=90.0).contains(t)));
        assert!(u.theta.iter().all(|t| (0.0..=90.0).contains(t)));
    }
}

#[test]
fn paper_dataset_is_the_same_with_one_and_two_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| paper_dataset(42).unwrap())
    };
    let (a, b) = (run(1), run(2));
    let bits = |d: &pamdp_core::Dataset| {
        d.before()
            .iter()
            .chain(d.after().iter())
            .chain(d.theta().iter())
            .map(|v| v.to_bits())
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    // And a different seed gives different data.
    assert_ne!(bits(&a), bits(&paper_dataset(43).unwrap()));
}

#[test]
fn bad_theta_and_skills_are_typed_errors() {
    let mut e = env();
    let mut r = rng(14);
    e.reset(&mut r);
    let err = e
        .execute(CoffeeSkill::PickPlaceCup.id(), &[90.5], &mut r)
        .unwrap_err();
    assert!(matches!(
        err,
        pamdp_core::Error::ThetaOutOfBounds { ref skill, dim: 0, .. } if skill == "PickPlaceCup"
    ));
    let err = e
        .execute(CoffeeSkill::UnlockCabinet.id(), &[-1.0], &mut r)
        .unwrap_err();
    assert!(matches!(err, pamdp_core::Error::ThetaOutOfBounds { .. }));
    let err = e
        .execute(CoffeeSkill::UnlockCabinet.id(), &[f64::NAN], &mut r)
        .unwrap_err();
    assert!(matches!(err, pamdp_core::Error::ThetaOutOfBounds { .. }));
    let err = e
        .execute(CoffeeSkill::PickPlaceCup.id(), &[], &mut r)
        .unwrap_err();
    assert!(matches!(err, pamdp_core::Error::DimensionMismatch { .. }));
    let err = e
        .execute(CoffeeSkill::PressButton.id(), &[1.0], &mut r)
        .unwrap_err();
    assert!(matches!(err, pamdp_core::Error::DimensionMismatch { .. }));
    let err = e.execute(SkillId(5), &[], &mut r).unwrap_err();
    assert!(matches!(err, pamdp_core::Error::UnknownSkill(_)));
    // A bad call leaves the situation alone.
    assert!(e.situation().locked);
}

#[test]
fn observed_goal_refuses_bad_states() {
    assert!(matches!(
        observed_goal(&[0.0; 14]),
        Err(domains::Error::State(
            pamdp_core::Error::DimensionMismatch { got: 14, .. }
        ))
    ));
    let mut s = vec![0.0; 15];
    s[3] = f64::INFINITY;
    assert!(matches!(
        observed_goal(&s),
        Err(domains::Error::State(pamdp_core::Error::NonFinite { .. }))
    ));
}

#[test]
fn bad_params_are_refused() {
    let bad = [
        CoffeeParams {
            unlock_window: [72.0, 66.0],
            ..Default::default()
        },
        CoffeeParams {
            unlock_window: [80.0, 95.0],
            ..Default::default()
        },
        CoffeeParams {
            pick_window: [-100.0, 0.0],
            ..Default::default()
        },
        CoffeeParams {
            pick_window: [f64::NAN, 0.0],
            ..Default::default()
        },
        CoffeeParams {
            blob_position_noise: -0.1,
            ..Default::default()
        },
        CoffeeParams {
            blob_area_noise: f64::INFINITY,
            ..Default::default()
        },
        CoffeeParams {
            tag_noise: f64::NAN,
            ..Default::default()
        },
        CoffeeParams {
            cup_spread: 0.5,
            ..Default::default()
        },
    ];
    for p in bad {
        assert!(
            matches!(p.check(), Err(domains::Error::InvalidParameter { .. })),
            "{p:?}"
        );
        assert!(matches!(
            Coffee::new(p.clone()),
            Err(domains::Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            paper_dataset_with(&p, 0),
            Err(domains::Error::InvalidParameter { .. })
        ));
    }
    assert!(CoffeeParams::default().check().is_ok());
}

#[test]
fn windows_follow_the_params() {
    let p = CoffeeParams {
        unlock_window: [10.0, 20.0],
        ..Default::default()
    };
    let mut e = Coffee::new(p).unwrap();
    let mut r = rng(15);
    e.reset(&mut r);
    e.execute(CoffeeSkill::UnlockCabinet.id(), &[69.0], &mut r)
        .unwrap();
    assert!(e.situation().locked);
    e.execute(CoffeeSkill::UnlockCabinet.id(), &[15.0], &mut r)
        .unwrap();
    assert!(!e.situation().locked);
}
