//! The presets (`Preset`) and the overrides on top of them (`Overrides`): what each preset sets, and
//! that every override reaches the stages it names.

#![allow(clippy::unwrap_used)]

use parasym::pipeline::{Error, Overrides, Pipeline, PipelineBuilder, Preset};

#[test]
fn names_read_back() {
    for p in Preset::ALL {
        assert_eq!(p.to_string().parse::<Preset>(), Ok(p));
    }
    assert_eq!(Preset::default(), Preset::Auto);
    assert!("cofee".parse::<Preset>().is_err());
    assert!("Catapult".parse::<Preset>().is_err());
}

#[test]
fn overrides_reach_every_dbscan() -> Result<(), Error> {
    let o = Overrides {
        eps: Some(0.3),
        min_samples: Some(10),
        min_partition_samples: None,
        fast: true,
        cuts: intersect::Cuts::Outcomes,
        theta_epsilon: Some(0.05),
        partition_cut: None,
    };
    for p in Preset::ALL {
        let pipe = p.builder(&o)?.seed(1).build()?;
        assert_eq!(pipe.seed, 1);
        let cuts = pipe.intersection.params();
        assert!(!cuts.enabled && cuts.outcomes);
        assert_eq!(pipe.theta_epsilon, 0.05);
        assert_eq!(cuts.epsilon, 0.05);
        assert_eq!(pipe.subgoal_operators.map(|r| r.region.epsilon), Some(0.05));
        assert_eq!(pipe.start_clusters.params().eps, 0.3);
        assert_eq!(pipe.start_clusters.params().min_samples, 10);
        assert_eq!(pipe.min_partition_samples, p.min_partition_samples());
        // An ε replaces the scale chosen from the data.
        assert_eq!(pipe.auto_scale, None);
    }
    Ok(())
}

#[test]
fn presets_keep_their_own_settings() -> Result<(), Error> {
    let none = Overrides::default();
    let catapult = Preset::Catapult.builder(&none)?.build()?;
    assert_eq!(
        catapult.start_clusters.params(),
        partition::DbscanParams::catapult()
    );
    assert_eq!(catapult.min_partition_samples, 20);
    let coffee = Preset::Coffee.builder(&none)?.build()?;
    assert_eq!(
        coffee.start_clusters.params(),
        partition::DbscanParams::coffee()
    );
    assert_eq!(coffee.name, "coffee");
    let auto = Preset::Auto.builder(&none)?.build()?;
    assert_eq!(auto.auto_scale.map(|a| a.min_samples()), Some(5));
    assert_eq!(auto.min_partition_samples, 3);
    let auto = Preset::Auto
        .builder(&Overrides {
            min_samples: Some(7),
            min_partition_samples: Some(9),
            ..none
        })?
        .build()?;
    assert_eq!(auto.auto_scale.map(|a| a.min_samples()), Some(7));
    assert_eq!(auto.min_partition_samples, 9);
    // The cut method reaches the scale chosen from the data; by default Θ is cut where
    // the dominant effect changes.
    let cut = |o: &Overrides| {
        Preset::Auto
            .builder(o)
            .and_then(PipelineBuilder::build)
            .map(|p| p.auto_scale.map(|a| a.cut()))
    };
    assert_eq!(
        cut(&Overrides {
            partition_cut: Some(partition::CutMethod::Regression),
            ..Overrides::default()
        })?,
        Some(partition::CutMethod::Regression)
    );
    assert_eq!(
        cut(&Overrides::default())?,
        Some(partition::CutMethod::EffectClusters)
    );
    Ok(())
}

#[test]
fn bad_settings_are_refused() {
    for (o, what) in [
        (
            Overrides {
                eps: Some(-1.0),
                ..Overrides::default()
            },
            "partition settings",
        ),
        (
            Overrides {
                min_samples: Some(0),
                ..Overrides::default()
            },
            "partition settings",
        ),
    ] {
        match Preset::Catapult.builder(&o) {
            Err(Error::Params(m)) => assert!(m.contains(what), "{m}"),
            other => panic!("{other:?}"),
        }
    }
}

/// The scale rule and the goal fraction are checked once, when made: a bad one never reaches a
/// pipeline, and the error names the setting.
#[test]
fn scale_rule_and_goal_fraction_are_checked_when_made() {
    use parasym::pipeline::{AutoScale, GoalFraction};
    let zero = AutoScale {
        min_samples: 0,
        ..AutoScale::default()
    };
    match zero.check() {
        Err(Error::Params(m)) => assert!(m.contains("min_samples"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(Pipeline::builder().unwrap().auto_scale(zero).is_err());
    let rule = AutoScale::default().check().unwrap();
    assert_eq!(rule.settings(), &AutoScale::default());
    assert_eq!(rule.min_samples(), 5);
    for bad in [0.0, -0.1, 1.5, f64::NAN, f64::INFINITY] {
        match GoalFraction::new(bad) {
            Err(parasym::pipeline::goal::GoalError(m)) => {
                assert!(m.contains("goal_fraction"), "{bad}: {m}");
            }
            other => panic!("{bad}: {other:?}"),
        }
        assert!(serde_json::from_str::<GoalFraction>(&bad.to_string()).is_err());
    }
    let share = GoalFraction::new(0.75).unwrap();
    assert_eq!(share.get(), 0.75);
    assert_eq!(serde_json::from_str::<GoalFraction>("0.75").unwrap(), share);
    let pipe = Pipeline::builder()
        .unwrap()
        .goal_fraction(share)
        .build()
        .unwrap();
    assert_eq!(pipe.goal_fraction, share);
    assert_eq!(
        Pipeline::builder().unwrap().build().unwrap().goal_fraction,
        GoalFraction::DEFAULT
    );
}

#[test]
fn catapult_floors_grow_with_the_data_beyond_ten_thousand_transitions() -> Result<(), Error> {
    let none = Overrides::default();
    let c = Preset::Catapult;
    assert_eq!(c.floors_reference(), Some(10_000));
    assert_eq!((c.min_samples(), c.min_partition_samples()), (100, 20));
    // Up to the reference, the paper's floors as they are.
    assert_eq!(c.for_data(&none, 500), none);
    assert_eq!(c.for_data(&none, 10_000), none);
    // Beyond it, in proportion, rounded up.
    let scaled = c.for_data(&none, 1_000_000);
    assert_eq!(
        (scaled.min_samples, scaled.min_partition_samples),
        (Some(10_000), Some(2_000))
    );
    let odd = c.for_data(&none, 10_001);
    assert_eq!(
        (odd.min_samples, odd.min_partition_samples),
        (Some(101), Some(21))
    );
    let near = c.for_data(&none, 999_917);
    assert_eq!(
        (near.min_samples, near.min_partition_samples),
        (Some(10_000), Some(2_000))
    );
    // A floor the user set is kept; the other one still grows; nothing else changes.
    let mine = Overrides {
        min_samples: Some(50),
        eps: Some(0.2),
        fast: true,
        ..none
    };
    let kept = c.for_data(&mine, 100_000);
    assert_eq!(
        kept,
        Overrides {
            min_partition_samples: Some(200),
            ..mine
        }
    );
    // The scaled floors reach the stages, as the overrides do.
    let pipe = c.builder(&scaled)?.build()?;
    assert_eq!(pipe.start_clusters.params().min_samples, 10_000);
    assert_eq!(pipe.min_partition_samples, 2_000);
    // No overflow on absurd sizes: the floor saturates.
    assert!(c.for_data(&none, usize::MAX).min_samples.is_some());
    Ok(())
}

#[test]
fn auto_and_coffee_keep_fixed_floors() {
    let none = Overrides::default();
    for p in [Preset::Auto, Preset::Coffee] {
        assert_eq!(p.floors_reference(), None);
        assert_eq!(p.for_data(&none, 1_000_000), none);
    }
    assert_eq!(Preset::Auto.min_samples(), 5);
    assert_eq!(Preset::Coffee.min_samples(), 5);
}
