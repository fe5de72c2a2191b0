//! The domains' goals as predicate texts hold exactly where their goal tests do.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use density::goal::Predicate;
use domains::{catapult, coffee, treasure};
use pamdp_core::Environment;
use rand::RngExt;

fn holds(texts: &[String], space: &pamdp_core::StateSpace, s: &[f64]) -> bool {
    texts
        .iter()
        .all(|t| Predicate::parse(t).unwrap().holds_in(space, s).unwrap())
}

#[test]
fn the_catapult_predicates_are_all_walls_down() {
    let env = catapult::Catapult::new(catapult::CatapultParams::default()).unwrap();
    let texts = catapult::goals::all_walls_down_predicates();
    assert_eq!(texts[0], "|wall1.phi| > 1.2");
    let mut r = pamdp_core::rng::rng(5);
    let mut seen = [0usize; 2];
    for _ in 0..5_000 {
        // φ near the threshold half the time, so both answers are met.
        let s: Vec<f64> = (0..9)
            .map(|i| {
                if i % 3 == 2 {
                    r.random_range(-1.6..1.6)
                } else {
                    r.random_range(0.0..10.0)
                }
            })
            .collect();
        let want = catapult::all_walls_down(&s).unwrap();
        assert_eq!(holds(&texts, env.state_space(), &s), want, "{s:?}");
        seen[usize::from(want)] += 1;
    }
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
}

#[test]
fn the_coffee_predicates_are_the_observed_goal() {
    let env = coffee::Coffee::new(coffee::CoffeeParams::default()).unwrap();
    let texts = coffee::goal_predicates();
    let mut r = pamdp_core::rng::rng(6);
    let mut seen = [0usize; 2];
    for _ in 0..5_000 {
        let mut s: Vec<f64> = (0..coffee::STATE_NAMES.len())
            .map(|_| r.random_range(0.0..5.0))
            .collect();
        s[coffee::BUTTON_PRESSED] = f64::from(u8::from(r.random::<bool>()));
        s[coffee::CUP_AREA] = r.random_range(0.0..1.0);
        let want = coffee::observed_goal(&s).unwrap();
        assert_eq!(holds(&texts, env.state_space(), &s), want, "{s:?}");
        seen[usize::from(want)] += 1;
    }
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
}

#[test]
fn the_treasure_predicates_name_its_variables() {
    let env = treasure::Treasure::new().unwrap();
    let start = env.clone().reset(&mut pamdp_core::rng::rng(1));
    let texts: Vec<String> = treasure::GOAL_PREDICATES.map(String::from).to_vec();
    assert!(!holds(&texts, env.state_space(), &start));
    assert_eq!(
        holds(&texts, env.state_space(), &start),
        treasure::goal_reached(&start).unwrap()
    );
}
