//! Properties of the make-coffee task over random starts, skills and parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::coffee::{
    BUTTON_X, CUP_X, Coffee, CoffeeParams, CoffeeSkill, CupPlace, NOT_SEEN, Start, goal_reached,
};
use pamdp_core::{Environment, collect, rng::rng};
use proptest::prelude::*;

const STARTS: [Start; 5] = [
    Start::ClosedLocked,
    Start::ClosedUnlocked,
    Start::OpenCupInside,
    Start::CupPlaced,
    Start::CupCoveringButton,
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// A skill runs exactly when its initiation set holds; one that cannot run changes nothing;
    /// the unlock and pick windows decide their outcomes; blobs are unseen exactly when hidden.
    #[test]
    fn skills_follow_their_definitions(
        start in 0usize..5,
        skill in 0usize..5,
        x in 0.0f64..1.0,
        offset in -0.15f64..0.15,
        seed in any::<u64>(),
    ) {
        let p = CoffeeParams::default();
        let mut e = Coffee::new(p.clone()).unwrap();
        let mut r = rng(seed);
        let before_sit = STARTS[start].situation(offset);
        let before = e.place(before_sit, &mut r);
        let skill = CoffeeSkill::ALL[skill];
        let theta = match skill {
            CoffeeSkill::UnlockCabinet => vec![90.0 * x],
            CoffeeSkill::PickPlaceCup => vec![-90.0 + 180.0 * x],
            _ => vec![],
        };
        let can = e.can_run(skill);
        let step = e.execute(skill.id(), &theta, &mut r).unwrap();
        prop_assert_eq!(step.executed, can);
        let after = *e.situation();
        if !can {
            prop_assert_eq!(&step.next, &before);
            prop_assert_eq!(after, before_sit);
        }
        if can && skill == CoffeeSkill::UnlockCabinet {
            let inside = (66.0..=72.0).contains(&theta[0]);
            prop_assert_eq!(after.locked, before_sit.locked && !inside);
        }
        if can && skill == CoffeeSkill::PickPlaceCup {
            let inside = (-15.0..=12.0).contains(&theta[0]);
            prop_assert_eq!(after.cup, CupPlace::Machine { covers_button: !inside });
        }
        let cup_hidden = !after.open && after.cup == CupPlace::Cabinet;
        prop_assert_eq!(step.next[CUP_X..CUP_X + 3] == NOT_SEEN, cup_hidden);
        prop_assert_eq!(step.next[BUTTON_X..BUTTON_X + 3] == NOT_SEEN, !after.button_visible());
        prop_assert_eq!(goal_reached(&after), e.is_terminal(&step.next));
    }
}

#[test]
fn the_random_agent_collects_and_sometimes_reaches_the_goal() {
    let env = Coffee::new(CoffeeParams::default()).unwrap();
    let params = pamdp_core::CollectParams {
        transitions: 3000,
        max_steps_per_episode: 30,
        seed: 3,
        batch: 16,
    };
    let data = collect(&env, &params, &|_| {}).unwrap();
    assert_eq!(data.len(), 3000);
    // The collector resets at the goal: every goal state ends its episode.
    let n = data.len();
    let goals: Vec<usize> = (0..n)
        .filter(|&i| env.is_terminal(&data.after().row(i).to_vec()))
        .collect();
    assert!(!goals.is_empty());
    for &i in &goals {
        assert!(i + 1 == n || data.episodes()[i + 1] != data.episodes()[i]);
        assert_eq!(data.skill_ids()[i], CoffeeSkill::PressButton.id());
    }
}
