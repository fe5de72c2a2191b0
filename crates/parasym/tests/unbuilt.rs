//! Nothing is dropped silently: every partition of a learned model whose outcomes change the
//! state either has an operator or is named, with why, in a `LearnWarning::NoOperator`.
#![allow(clippy::unwrap_used)]

use domains::chain::{ChainEnv, ChainWorld};
use parasym::pipeline::{LearnWarning, Learned, Overrides, Preset};

/// A chain world collected and learned with `parasym learn`'s defaults.
fn learned(seed: u64, sensors: bool) -> Learned {
    let env = ChainEnv::new(ChainWorld::new(seed, sensors)).unwrap();
    let data = pamdp_core::collect(&env, &env.collect_params(10_000), &|_| {}).unwrap();
    let pipe = Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .seed(0)
        .build()
        .unwrap();
    pipe.learn(&data).unwrap()
}

/// The partitions of `l` whose outcomes change a variable but that no operator uses and no
/// warning names.
fn silently_dropped(l: &Learned) -> Vec<usize> {
    let used: std::collections::BTreeSet<usize> = l
        .model
        .operators
        .iter()
        .flat_map(|o| o.partitions.iter().map(|&p| p as usize))
        .collect();
    let named: std::collections::BTreeSet<usize> = l
        .warnings
        .iter()
        .filter_map(|w| match w {
            LearnWarning::NoOperator { partitions, .. } => Some(partitions.clone()),
            _ => None,
        })
        .flatten()
        .collect();
    (0..l.partitions.len())
        .filter(|i| {
            let changes = l.partitions[*i]
                .partition
                .outcomes
                .iter()
                .any(|o| !o.mask.is_empty());
            changes && !used.contains(i) && !named.contains(i)
        })
        .collect()
}

#[test]
fn every_partition_that_changes_the_state_has_an_operator_or_a_reason() {
    // Plain and with sensors; in world 131 with sensors a skill's start spot lies inside a
    // continuous spread, and nine of its partitions get no operator.
    let mut named = 0;
    for (seed, sensors) in [(11, false), (131, true)] {
        let l = learned(seed, sensors);
        assert_eq!(silently_dropped(&l), Vec::<usize>::new(), "seed {seed}");
        named += l
            .warnings
            .iter()
            .filter(|w| matches!(w, LearnWarning::NoOperator { .. }))
            .count();
    }
    assert!(named > 0, "the check was never put to the test");
}
