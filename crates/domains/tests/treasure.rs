//! Facts about the Treasure Game port: the JAIR plan, initiation sets, the state's range, the
//! collector's protocol and its independence of the thread count.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::treasure::{
    CollectParams, GOAL_PREDICATES, HEIGHT, STATE_NAMES, Treasure,
    TreasureOption::{self, *},
    WIDTH, collect, collect_with, goal_reached,
};
use pamdp_core::{Dataset, Environment, rng};

/// The hand-written plan of JAIR §6.2 (fetch the key, open the bolt, take the coin, climb back),
/// as options with the cell each should end in. `Interact` on a handle is repeated until the
/// doors change (a handle only wiggles one time in five).
const PLAN: &[(TreasureOption, (i64, i64))] = &[
    (DownLadder, (4, 1)),
    (GoLeft, (1, 1)),
    (Interact, (1, 1)), // top door opens, middle door shuts
    (GoRight, (4, 1)),
    (GoRight, (10, 1)),
    (DownLadder, (10, 4)),
    (GoRight, (12, 4)),
    (Interact, (12, 4)), // middle door opens, top door shuts
    (GoLeft, (10, 4)),
    (GoLeft, (8, 4)),
    (DownLeft, (7, 6)),
    (JumpLeft, (6, 5)),
    (JumpLeft, (4, 4)),
    (GoLeft, (1, 4)), // the key
    (GoRight, (4, 4)),
    (DownRight, (5, 6)),
    (GoLeft, (3, 6)),
    (DownLadder, (3, 11)),
    (GoLeft, (1, 11)),
    (Interact, (1, 11)), // the bolt opens, and with it the treasure's door
    (GoRight, (3, 11)),
    (GoRight, (7, 11)),
    (JumpRight, (8, 10)),
    (JumpRight, (9, 9)),
    (JumpRight, (10, 8)),
    (GoRight, (12, 8)), // the coin
    (GoLeft, (10, 8)),
    (DownLeft, (9, 9)),
    (DownLeft, (8, 10)),
    (DownLeft, (7, 11)),
    (GoLeft, (3, 11)),
    (UpLadder, (3, 6)),
    (GoRight, (5, 6)),
    (JumpRight, (6, 5)),
    (JumpRight, (8, 4)),
    (GoRight, (10, 4)),
    (GoRight, (12, 4)),
    (Interact, (12, 4)), // the top door opens again
    (GoLeft, (10, 4)),
    (UpLadder, (10, 1)),
    (GoLeft, (4, 1)),
    (UpLadder, (4, 0)),
];

enum PlanRun {
    Goal,
    /// A jump fell short: the only other way the plan goes off course.
    JumpFellShort,
}

fn run_plan(seed: u64) -> PlanRun {
    let mut env = Treasure::new().unwrap();
    let mut r = rng::rng(seed);
    env.reset(&mut r);
    for (k, &(option, cell)) in PLAN.iter().enumerate() {
        assert!(
            env.can_run(option),
            "seed {seed}, step {k}: {option:?} cannot run"
        );
        let doors = |e: &Treasure| [e.door_closed(0), e.door_closed(1)];
        let before = doors(&env);
        let at_handle = option == Interact && env.player_cell().1 != 11;
        let mut step = env.execute(option.id(), &[], &mut r).unwrap();
        for _ in 0..20 {
            if !at_handle || doors(&env) != before {
                break;
            }
            step = env.execute(option.id(), &[], &mut r).unwrap();
        }
        assert!(step.executed);
        if env.player_cell() != cell {
            assert!(
                matches!(option, JumpLeft | JumpRight),
                "seed {seed}, step {k}: {option:?} ended in {:?}, not {cell:?}",
                env.player_cell()
            );
            return PlanRun::JumpFellShort;
        }
        assert_eq!(env.is_terminal(&step.next), k + 1 == PLAN.len(), "step {k}");
    }
    assert!(env.has_gold() && !env.has_key());
    PlanRun::Goal
}

#[test]
fn the_jair_plan_reaches_the_goal_unless_a_jump_falls_short() {
    let goals = (0..40)
        .filter(|&seed| matches!(run_plan(seed), PlanRun::Goal))
        .count();
    // Seven jumps of which each lands about three times in four or more: some runs succeed.
    assert!(goals >= 4, "{goals} of 40 runs reached the goal");
}

#[test]
fn only_the_ladder_down_can_run_at_the_start() {
    let mut env = Treasure::new().unwrap();
    let mut r = rng::rng(0);
    let start = env.reset(&mut r);
    assert_eq!(env.available(), vec![DownLadder]);
    for option in TreasureOption::ALL.into_iter().filter(|&o| o != DownLadder) {
        let step = env.execute(option.id(), &[], &mut r).unwrap();
        assert!(!step.executed, "{option:?}");
        assert_eq!(step.next, start);
        assert_eq!(step.reward, 0.0);
        assert_eq!(env.state(), start);
    }
}

#[test]
fn a_bad_call_is_an_error_naming_it() {
    let mut env = Treasure::new().unwrap();
    let mut r = rng::rng(0);
    env.reset(&mut r);
    assert!(env.execute(pamdp_core::SkillId(9), &[], &mut r).is_err());
    assert!(env.execute(GoLeft.id(), &[0.5], &mut r).is_err());
    assert!(env.reset_to(&vec![0.0; 8]).is_err());
    assert!(goal_reached(&[0.0; 3]).is_err());
    assert!(collect(0, 10, 0).is_err());
    assert!(collect(1, 0, 0).is_err());
}

#[test]
fn reset_is_determined_by_the_generator() {
    let mut a = Treasure::new().unwrap();
    let mut b = Treasure::new().unwrap();
    let sa = a.reset(&mut rng::rng(11));
    let sb = b.reset(&mut rng::rng(11));
    assert_eq!(sa, sb);
    assert_eq!(a.player_cell(), (4, 0));
}

fn small() -> Dataset {
    collect(10, 300, 5).unwrap()
}

/// The used key sits off the level at cell (−1, −1), as in the game.
fn key_used(s: &[f64]) -> bool {
    s[4] == -48.0 / WIDTH as f64 && s[5] == -48.0 / HEIGHT as f64
}

#[test]
fn state_variables_lie_in_the_unit_interval_save_the_used_key_and_the_ladder_top() {
    let data = small();
    let mut used = 0;
    for s in data.before().outer_iter().chain(data.after().outer_iter()) {
        for (i, &v) in s.iter().enumerate() {
            let ok = (0.0..=1.0).contains(&v)
                || ((4..=5).contains(&i) && key_used(s.as_slice().unwrap()))
                // Climbing the top ladder can overshoot the top by up to 2 px.
                || (i == 1 && v >= -2.0 / HEIGHT as f64);
            assert!(ok, "{} = {v}", STATE_NAMES[i]);
        }
        used += usize::from(key_used(s.as_slice().unwrap()));
    }
    assert!(used > 0, "the key was never used in the sample");
}

#[test]
fn the_collector_follows_the_jair_protocol() {
    let data = small();
    let mut executed_per_episode = [0usize; 10];
    for i in 0..data.len() {
        let t = data.transition(i);
        if t.executed {
            executed_per_episode[t.episode as usize] += 1;
        } else {
            assert_eq!(t.before, t.after, "row {i}");
        }
        if i + 1 < data.len() {
            let next = data.transition(i + 1);
            if next.episode == t.episode {
                assert_eq!(next.step, t.step + 1);
                assert_eq!(next.before, t.after, "row {i}: rows chain");
            } else {
                assert_eq!(next.step, 0);
                // An episode ends at the goal or after its 300 options.
                assert!(
                    executed_per_episode[t.episode as usize] == 300
                        || goal_reached(&t.after).unwrap()
                );
            }
        }
    }
    assert!(executed_per_episode.iter().all(|&n| n > 0 && n <= 300));
    let unrecorded = collect_with(&CollectParams {
        record_unavailable: false,
        ..CollectParams::jair(10, 300, 5)
    })
    .unwrap();
    assert!(unrecorded.executed().iter().all(|&e| e));
    assert_eq!(
        unrecorded.len(),
        data.executed().iter().filter(|&&e| e).count()
    );
}

#[test]
fn reset_to_puts_back_every_collected_state() {
    let data = small();
    let mut env = Treasure::new().unwrap();
    for s in data.after().outer_iter().step_by(37) {
        let s = s.to_vec();
        assert_eq!(env.reset_to(&s).unwrap(), s);
    }
}

/// `name op value` of [`GOAL_PREDICATES`], read by hand.
fn predicate_holds(text: &str, s: &[f64]) -> bool {
    let mut parts = text.split_whitespace();
    let (name, op, value) = (
        parts.next().unwrap(),
        parts.next().unwrap(),
        parts.next().unwrap(),
    );
    let v = s[STATE_NAMES.iter().position(|n| *n == name).unwrap()];
    let value: f64 = value.parse().unwrap();
    match op {
        "<" => v < value,
        ">" => v > value,
        _ => panic!("{op}"),
    }
}

#[test]
fn the_goal_predicates_agree_with_the_goal_test() {
    let data = collect(20, 1000, 2).unwrap();
    let mut goals = 0;
    for s in data.after().outer_iter() {
        let s = s.as_slice().unwrap();
        let by_predicates = GOAL_PREDICATES.iter().all(|p| predicate_holds(p, s));
        assert_eq!(by_predicates, goal_reached(s).unwrap(), "{s:?}");
        goals += usize::from(by_predicates);
    }
    assert!(goals > 0, "no episode reached the goal");
}

#[test]
fn handles_are_coupled_and_the_bolt_only_opens() {
    let data = small();
    for (s, sp) in data.before().outer_iter().zip(data.after().outer_iter()) {
        assert_ne!(
            sp[2] > 0.15,
            sp[3] > 0.15,
            "one handle up, one down: {sp:?}"
        );
        assert!(!(s[6] < 0.5 && sp[6] > 0.5), "the bolt never locks again");
    }
}

#[test]
fn the_data_set_is_the_same_with_one_and_two_threads() {
    let run = |threads: usize| {
        let data = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| collect(8, 200, 9).unwrap());
        let mut bytes = Vec::new();
        pamdp_core::io::write_csv_to(&data, &mut bytes).unwrap();
        bytes
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn no_option_of_a_random_walk_is_cut_short() {
    use rand::RngExt;
    let mut env = Treasure::new().unwrap();
    let mut r = rng::rng(21);
    for _ in 0..10 {
        env.reset(&mut r);
        for _ in 0..300 {
            let available = env.available();
            let option = available[r.random_range(0..available.len())];
            let run = env.run_option(option, &mut r).unwrap();
            assert!(!run.cut_short && run.frames > 0, "{option:?}: {run:?}");
        }
    }
}

#[test]
fn reset_to_refuses_states_the_game_never_produces() {
    let mut env = Treasure::new().unwrap();
    let start = env.reset(&mut rng::rng(4));
    let mut both_up = start.clone();
    both_up[3] = 0.9;
    assert!(env.reset_to(&both_up).is_err());
    let mut key_elsewhere = start.clone();
    key_elsewhere[4] = 0.5;
    assert!(env.reset_to(&key_elsewhere).is_err());
    let mut nan = start.clone();
    nan[0] = f64::NAN;
    assert!(env.reset_to(&nan).is_err());
    assert_eq!(env.reset_to(&start).unwrap(), start);
}
