//! `parasym::inspect::inter_curve`: the paper's Inter(o_i, θ, o_j, Z) by Monte Carlo on a
//! learned model's images, against the cannon's known answer, and its errors.

#![allow(clippy::unwrap_used)]

mod common;

use parasym::inspect::{InterParams, inter_curve, write_inter};
use parasym::pipeline::Error;

/// `lift` can run exactly when `fire` knocked the target down, which it does for θ in
/// [0.4, 0.6]: on 10 cells of [0, 1], Inter is 1 at the two inside and 0 at those clear of
/// the window.
#[test]
fn inter_after_fire_is_high_where_fire_knocks_the_target_down() {
    let learned = common::pipeline(1)
        .learn(&common::dataset(3000, 1))
        .unwrap();
    let ops = &learned.model.operators;
    let skill_of = |o: &pamdp_core::Operator| learned.skills[o.skill.index()].name.clone();
    let lift = ops.iter().find(|o| skill_of(o) == "lift").unwrap();
    let params = InterParams {
        points: 10,
        samples: 200,
        seed: 3,
    };
    // The fire operators that can run from the start states (the target standing).
    let curves: Vec<_> = ops
        .iter()
        .filter(|o| skill_of(o) == "fire")
        .filter_map(|o| {
            let curve = inter_curve(&learned, &o.name, &lift.name, &params).ok()?;
            // The same seed gives the same curve.
            assert_eq!(
                inter_curve(&learned, &o.name, &lift.name, &params).ok()?,
                curve
            );
            Some(curve)
        })
        .collect();
    assert!(!curves.is_empty());
    for curve in &curves {
        assert_eq!(curve.len(), 10);
        for p in curve {
            let t = p.theta[0];
            let v = p.estimate.value;
            if (0.4..=0.6).contains(&t) {
                assert!(v > 0.9, "θ = {t}: {v}");
            } else if !(0.3..=0.7).contains(&t) {
                assert!(v < 0.1, "θ = {t}: {v}");
            }
            assert!(p.estimate.std_error <= 0.04, "{p:?}");
        }
    }
    let table = write_inter("fire", "lift", &curves[0]);
    assert_eq!(table.lines().count(), 12, "{table}");
    assert!(
        table.lines().nth(2).unwrap().starts_with("0.0500\t"),
        "{table}"
    );
}

#[test]
fn inter_errors_name_what_is_wrong() {
    let learned = common::pipeline(1)
        .learn(&common::dataset(1500, 2))
        .unwrap();
    let skill_of = |o: &pamdp_core::Operator| learned.skills[o.skill.index()].name.clone();
    let ops = &learned.model.operators;
    let name = ops
        .iter()
        .find(|o| skill_of(o) == "lift")
        .unwrap()
        .name
        .clone();
    let message = |r: Result<_, Error>| match r {
        Err(Error::Model(m)) => m,
        other => panic!("{other:?}"),
    };
    let m = message(inter_curve(
        &learned,
        "nope",
        &name,
        &InterParams::default(),
    ));
    assert!(m.contains("no operator `nope`"), "{m}");
    let m = message(inter_curve(
        &learned,
        &name,
        "nope",
        &InterParams::default(),
    ));
    assert!(m.contains("`nope`"), "{m}");
    let fire = ops
        .iter()
        .find(|o| skill_of(o) == "fire")
        .unwrap()
        .name
        .clone();
    for (points, samples, what) in [
        (0, 100, "points"),
        (20_000, 100, "points"),
        (5, 1, "samples"),
    ] {
        let p = InterParams {
            points,
            samples,
            seed: 0,
        };
        let m = message(inter_curve(&learned, &fire, &name, &p));
        assert!(m.contains(what), "{points} {samples}: {m}");
    }
    // `lift` cannot run where the episodes start (the target stands): no start state weighs.
    let m = message(inter_curve(&learned, &name, &fire, &InterParams::default()));
    assert!(m.contains("Inter("), "{m}");
    let mut old = learned.clone();
    old.images = None;
    let m = message(inter_curve(&old, &fire, &name, &InterParams::default()));
    assert!(m.contains("images"), "{m}");
}
