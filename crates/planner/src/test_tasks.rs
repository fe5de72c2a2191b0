//! The task the unit tests' random strategies build from their parts.

use pamdp_core::task::{Action, Condition, Effect, Lit, Task};

/// A task of `atoms` atoms `(a0)`, `(a1)`, …, actions `(act0)`, `(act1)`, … with the
/// preconditions and effects given, and no goal reward or metric.
pub(crate) fn random_task(
    atoms: u32,
    actions: Vec<(Vec<Lit>, Effect)>,
    init: Vec<u32>,
    goal: Condition,
) -> Task {
    Task {
        name: "random".into(),
        domain: "random".into(),
        atoms: (0..atoms).map(|i| format!("(a{i})")).collect(),
        actions: actions
            .into_iter()
            .enumerate()
            .map(|(i, (precondition, effect))| Action {
                name: format!("(act{i})"),
                precondition,
                effect,
            })
            .collect(),
        init,
        goal,
        goal_reward: None,
        metric: None,
    }
}
