//! Facts of the chain worlds' rules, on a world written by hand and on drawn ones.

use domains::chain::{
    ChainEnv, ChainWorld, DeadEnd, IdleSkill, Link, PlanStep, START_SPOT_SHARE, parse_plan,
};
use pamdp_core::{Environment, SkillId, collect, rng::rng};

type TestResult = Result<(), Box<dyn std::error::Error>>;

fn link(i: usize, window: Vec<[f64; 2]>, start: f64, done: f64) -> Link {
    Link {
        name: format!("Skill{i}Push"),
        lower: vec![0.0; window.len()],
        upper: vec![2.0; window.len()],
        window,
        var: format!("obj{i}.pos"),
        start,
        done,
        noise: 0.01,
        miss: start + 0.3 * (done - start),
    }
}

/// Two links, the first with θ ∈ [0, 2] and window [0.5, 1.0], the second without θ; one
/// distractor; `Idle0`, with sensors `ResetObjects`; `Force` breaking the first object above
/// θ = 0.7. Skills: 0 `Skill0Push`, 1 `Skill1Push`, 2 `Idle0`, (3 `ResetObjects`,) then `Force`.
fn hand_made(sensors: bool) -> ChainWorld {
    let mut idle = vec![IdleSkill {
        name: "Idle0".into(),
        lower: vec![],
        upper: vec![],
        reset: false,
    }];
    if sensors {
        idle.push(IdleSkill {
            name: "ResetObjects".into(),
            lower: vec![],
            upper: vec![],
            reset: true,
        });
    }
    ChainWorld {
        seed: 0,
        sensors,
        links: vec![
            link(0, vec![[0.5, 1.0]], 0.0, 3.0),
            link(1, vec![], 0.5, -2.0),
        ],
        idle,
        dead_end: Some(DeadEnd {
            name: "Force".into(),
            threshold: 0.7,
        }),
        vars: ["obj0.pos", "obj1.pos", "obj0.broken", "noise0"]
            .map(String::from)
            .into(),
        distractors: vec!["noise0".into()],
    }
}

const SKILL0: SkillId = SkillId(0);
const SKILL1: SkillId = SkillId(1);

#[test]
fn the_goal_is_the_last_link_within_a_quarter_of_done() {
    let w = hand_made(false);
    assert_eq!(
        w.goal_predicates(),
        ["obj1.pos > -2.25", "obj1.pos < -1.75"]
    );
    assert_eq!(w.goal_reached(&[0.0, -1.8, 0.0, 0.5]).ok(), Some(true));
    assert_eq!(w.goal_reached(&[0.0, -1.7, 0.0, 0.5]).ok(), Some(false));
    assert!(w.goal_reached(&[0.0, -1.8]).is_err());
    assert!(w.goal_reached(&[0.0, f64::NAN, 0.0, 0.5]).is_err());
    let plan = w.reference_plan();
    assert_eq!(plan[0].lower, [0.5]);
    assert_eq!(plan[0].upper, [1.0]);
    assert!(plan[1].lower.is_empty());
}

#[test]
fn a_skill_runs_only_after_the_previous_one_is_done() -> TestResult {
    let mut env = ChainEnv::new(hand_made(false))?;
    let mut r = rng(3);
    let start = env.reset(&mut r);
    let step = env.execute(SKILL1, &[], &mut r)?;
    assert!(!step.executed);
    assert_eq!(step.next, start, "a skill that cannot run changes nothing");
    assert_eq!(step.reward, -1.0);
    // θ in the middle of the window: the first object reaches done.
    let step = env.execute(SKILL0, &[0.75], &mut r)?;
    assert!(step.executed);
    assert!(env.world().link_done(&step.next, 0)?);
    assert_ne!(step.next[3], start[3], "the distractor is drawn afresh");
    // Done links do not run again; the next one does, and reaches the goal.
    assert!(!env.execute(SKILL0, &[0.75], &mut r)?.executed);
    let step = env.execute(SKILL1, &[], &mut r)?;
    assert!(step.executed && step.reward == 0.0);
    assert!(env.is_terminal(&step.next));
    Ok(())
}

#[test]
fn a_theta_outside_the_window_misses() -> TestResult {
    let mut env = ChainEnv::new(hand_made(false))?;
    let mut r = rng(4);
    for theta in [0.0, 0.3, 1.3, 2.0] {
        env.reset(&mut r);
        let s = env.execute(SKILL0, &[theta], &mut r)?.next;
        // The plain world's miss is 30 % of the way, 0.9, with noise σ = 0.01.
        assert!((s[0] - 0.9).abs() < 0.06, "θ = {theta}: {}", s[0]);
        assert!(!env.world().link_done(&s, 0)?);
    }
    Ok(())
}

#[test]
fn force_above_its_threshold_breaks_the_first_object_for_good() -> TestResult {
    let mut env = ChainEnv::new(hand_made(false))?;
    let force = SkillId(3);
    let mut r = rng(5);
    env.reset(&mut r);
    let s = env.execute(force, &[0.6], &mut r)?.next;
    assert_eq!(s[2], 0.0);
    let s = env.execute(force, &[0.8], &mut r)?.next;
    assert_eq!(s[2], 1.0);
    assert!(!env.execute(SKILL0, &[0.75], &mut r)?.executed);
    // Once the first object is done, Force breaks nothing.
    env.reset(&mut r);
    env.execute(SKILL0, &[0.75], &mut r)?;
    let s = env.execute(force, &[0.9], &mut r)?.next;
    assert_eq!(s[2], 0.0);
    Ok(())
}

#[test]
fn with_sensors_a_skill_needs_its_object_on_its_start_spot() -> TestResult {
    let mut env = ChainEnv::new(hand_made(true))?;
    let mut r = rng(6);
    // 20 % of the way to done: off the start spot (within 10 %, 0.3 here).
    assert_eq!(START_SPOT_SHARE, 0.1);
    env.reset_to(&vec![0.6, 0.5, 0.0, 0.5])?;
    assert!(!env.execute(SKILL0, &[0.75], &mut r)?.executed);
    env.reset_to(&vec![0.25, 0.5, 0.0, 0.5])?;
    assert!(env.execute(SKILL0, &[0.75], &mut r)?.executed);
    assert!(env.world().link_done(env.true_state(), 0)?);
    Ok(())
}

#[test]
fn with_sensors_a_miss_goes_less_far_the_further_theta_is() -> TestResult {
    let mut env = ChainEnv::new(hand_made(true))?;
    let mut r = rng(7);
    let mut reached = Vec::new();
    // The window [0.5, 1.0] is 0.5 wide: θ = 1.05 lies 0.1 widths out, 1.5 and 2.0 one or more.
    for theta in [1.05, 1.5, 2.0] {
        env.reset_to(&vec![0.0, 0.5, 0.0, 0.5])?;
        env.execute(SKILL0, &[theta], &mut r)?;
        reached.push(env.true_state()[0] / 3.0);
    }
    // Shares 0.65, 0.2 and 0.2, each ± 0.05 and the noise.
    assert!((reached[0] - 0.65).abs() < 0.07, "{reached:?}");
    assert!((reached[1] - 0.2).abs() < 0.07 && (reached[2] - 0.2).abs() < 0.07);
    Ok(())
}

#[test]
fn reset_objects_returns_the_undone_objects_to_their_start() -> TestResult {
    let mut env = ChainEnv::new(hand_made(true))?;
    let reset = SkillId(3);
    assert_eq!(env.skills()[3].name, "ResetObjects");
    let mut r = rng(8);
    env.reset_to(&vec![3.05, -0.5, 1.0, 0.5])?;
    assert!(env.execute(reset, &[], &mut r)?.executed);
    let s = env.true_state().clone();
    assert_eq!(s[0], 3.05, "a done object stays");
    assert!(
        (s[1] - 0.5).abs() < 0.01,
        "back to 0.5 with σ = 0.002: {}",
        s[1]
    );
    assert_eq!(s[2], 1.0, "a broken object stays broken");
    Ok(())
}

#[test]
fn with_sensors_every_reading_is_noisy_and_chains_from_row_to_row() -> TestResult {
    let env = ChainEnv::new(ChainWorld::new(11, true))?;
    let data = collect(&env, &env.collect_params(2_000), &|_| {})?;
    let (before, after) = (data.before(), data.after());
    for i in 1..data.len() {
        let same_episode = data.transition(i).episode == data.transition(i - 1).episode;
        if same_episode {
            assert_eq!(before.row(i), after.row(i - 1), "row {i}");
        }
        // A skill that could not run still gives a fresh reading.
        assert_ne!(before.row(i), after.row(i), "row {i}");
    }
    // The plain world records the state itself: a skill that could not run changes nothing.
    let plain = ChainEnv::new(ChainWorld::new(11, false))?;
    let data = collect(&plain, &plain.collect_params(2_000), &|_| {})?;
    for i in (0..data.len()).filter(|&i| !data.executed()[i]) {
        assert_eq!(data.before().row(i), data.after().row(i), "row {i}");
    }
    Ok(())
}

#[test]
fn episodes_end_at_the_goal_or_after_their_steps() -> TestResult {
    for sensors in [false, true] {
        let world = ChainWorld::new(28, sensors);
        let steps = (if sensors { 8 } else { 4 }) * world.links.len() as u32 + 6;
        let env = ChainEnv::new(world)?;
        let params = env.collect_params(5_000);
        assert_eq!(params.max_steps_per_episode, steps);
        let data = collect(&env, &params, &|_| {})?;
        let mut goals = 0;
        for i in 0..data.len() {
            let t = data.transition(i);
            assert!(t.step < steps);
            if t.reward == 0.0 {
                goals += 1;
                let next = (i + 1 < data.len()).then(|| data.transition(i + 1).episode);
                assert_ne!(next, Some(t.episode), "row {i} reached the goal");
            }
        }
        assert!(goals > 0, "sensors {sensors}");
    }
    Ok(())
}

#[test]
fn collection_is_the_same_whatever_the_thread_count() -> TestResult {
    for sensors in [false, true] {
        let env = ChainEnv::new(ChainWorld::new(105, sensors))?;
        let params = env.collect_params(3_000);
        let with = |threads| -> Result<_, Box<dyn std::error::Error>> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?;
            Ok(pool.install(|| collect(&env, &params, &|_| {}))?)
        };
        let one = with(1)?;
        assert_eq!(one, with(2)?);
        assert_eq!(one, with(3)?);
    }
    Ok(())
}

#[test]
fn the_reference_plan_works_on_most_seeds() -> TestResult {
    for sensors in [false, true] {
        let rates: Vec<f64> = (0..40)
            .map(|seed| {
                let w = ChainWorld::new(seed, sensors);
                w.success_rate(&w.reference_plan(), 200, 1)
            })
            .collect::<Result<_, _>>()?;
        let good = rates.iter().filter(|&&p| p >= 0.9).count();
        assert!(
            good >= 36,
            "sensors {sensors}: {good} of 40 at 0.9 or more: {rates:?}"
        );
    }
    Ok(())
}

#[test]
fn a_world_is_its_seed_and_sensors_add_only_reset_objects() {
    let (a, b) = (ChainWorld::new(211, false), ChainWorld::new(211, true));
    assert_eq!(a, ChainWorld::new(211, false));
    assert_eq!(a.links, b.links);
    assert_eq!(a.vars, b.vars);
    assert_eq!(b.idle.len(), a.idle.len() + 1);
    assert!(
        b.idle
            .last()
            .is_some_and(|u| u.reset && u.name == "ResetObjects")
    );
    assert_ne!(a.links, ChainWorld::new(212, false).links);
    for seed in 0..50 {
        let w = ChainWorld::new(seed, false);
        assert!(w.check().is_ok());
        assert!((3..=4).contains(&w.links.len()));
        if w.links.len() == 4 {
            assert!(!w.links[0].window.is_empty(), "seed {seed}");
        }
        for l in &w.links {
            assert!(l.window.len() <= 2);
            for (&[a, b], &hi) in l.window.iter().zip(&l.upper) {
                let share = (b - a) / hi;
                assert!((0.148..=0.502).contains(&share), "seed {seed}: {share}");
            }
        }
    }
}

#[test]
fn plans_read_as_parasym_plan_prints_them_or_as_lists() -> TestResult {
    let cli = r#"{"plan":[{"skill":"Skill0Push","theta_range":[[0.6],[0.9]],"operator":"p0-c1","tries":3},
                          {"skill":"Skill1Push","theta_range":[[],[]]}],"predicted_success":0.9}"#;
    let list = r#"[["Skill0Push",[0.6],[0.9]],["Skill1Push",null,null]]"#;
    let want = vec![
        PlanStep {
            skill: "Skill0Push".into(),
            lower: vec![0.6],
            upper: vec![0.9],
        },
        PlanStep {
            skill: "Skill1Push".into(),
            lower: vec![],
            upper: vec![],
        },
    ];
    assert_eq!(parse_plan(cli)?, want);
    assert_eq!(parse_plan(list)?, want);
    let w = hand_made(false);
    assert!(w.success_rate(&want, 100, 2)? >= 0.99);
    for (bad, says) in [
        (r#"{"steps": []}"#, "without `plan`"),
        (r#"[["Skill0Push",[0.6]]]"#, "step 1"),
        (r#"[["Skill0Push",[0.6],["x"]]]"#, "upper ends"),
        ("plan", "not JSON"),
    ] {
        let e = parse_plan(bad)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(says), "{bad}: {e}");
    }
    for (plan, says) in [
        (r#"[["Skill9Push",[],[]]]"#, "unknown skill `Skill9Push`"),
        (
            r#"[["Skill0Push",[],[]]]"#,
            "0 dimension(s) for a skill of 1",
        ),
        (r#"[["Skill0Push",[0.5],[2.5]]]"#, "does not lie in"),
    ] {
        let e = w
            .success_rate(&parse_plan(plan)?, 10, 0)
            .err()
            .map(|e| e.to_string());
        assert!(e.as_deref().unwrap_or("").contains(says), "{plan}: {e:?}");
    }
    Ok(())
}

#[test]
fn a_world_that_does_not_hold_together_is_refused() {
    let mut w = hand_made(false);
    w.vars.pop();
    assert!(ChainEnv::new(w).is_err());
    let mut w = hand_made(false);
    w.links[0].window = vec![[1.5, 2.5]];
    assert!(ChainEnv::new(w).is_err());
    let mut w = hand_made(false);
    w.links.clear();
    assert!(w.check().is_err());
}
