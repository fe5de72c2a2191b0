//! The collector: deterministic for a seed whatever the thread count.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::{
    CollectParams, DatasetBuilder, Environment, Error, ParameterSpace, Result, Skill, SkillId,
    State, StateSpace, Step, Transition, collect,
};
use rand::{Rng, RngExt};

/// A noisy 2-D walker: `step(θ)` moves by θ plus noise; `rest` does nothing and can run only
/// when x > 0. The episode ends when the walker leaves the unit disc around the origin.
#[derive(Clone)]
struct Walker {
    space: StateSpace,
    skills: Vec<Skill>,
    pos: [f64; 2],
}

impl Walker {
    fn new() -> Self {
        Walker {
            space: StateSpace::new(["x", "y"]).unwrap(),
            skills: vec![
                Skill::new(
                    "step",
                    ParameterSpace::new([("dx", -0.5, 0.5), ("dy", -0.5, 0.5)]).unwrap(),
                )
                .unwrap(),
                Skill::new("rest", ParameterSpace::none()).unwrap(),
            ],
            pos: [0.0; 2],
        }
    }
}

impl Environment for Walker {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }
    fn skills(&self) -> &[Skill] {
        &self.skills
    }
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.pos = [rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)];
        self.pos.to_vec()
    }
    fn execute(&mut self, skill: SkillId, theta: &[f64], rng: &mut dyn Rng) -> Result<Step> {
        let info = self
            .skills
            .get(skill.index())
            .ok_or_else(|| Error::UnknownSkill(skill.to_string()))?;
        info.check_theta(theta)?;
        if skill.0 == 1 {
            let executed = self.pos[0] > 0.0;
            return Ok(Step {
                next: self.pos.to_vec(),
                reward: 0.0,
                executed,
            });
        }
        self.pos[0] += theta[0] + 0.01 * rng.random::<f64>();
        self.pos[1] += theta[1] + 0.01 * rng.random::<f64>();
        Ok(Step {
            next: self.pos.to_vec(),
            reward: -1.0,
            executed: true,
        })
    }
    fn is_terminal(&self, s: &State) -> bool {
        s[0].hypot(s[1]) > 1.0
    }
}

fn run(threads: usize, params: &CollectParams) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let data = pool
        .install(|| collect(&Walker::new(), params, &|_| {}))
        .unwrap();
    rmp_serde::to_vec(&data).unwrap()
}

#[test]
fn one_and_two_threads_give_byte_identical_datasets() {
    let params = CollectParams {
        transitions: 2_000,
        max_steps_per_episode: 15,
        seed: 42,
        batch: 16,
    };
    let one = run(1, &params);
    let two = run(2, &params);
    assert_eq!(one, two);
    let other_seed = run(2, &CollectParams { seed: 43, ..params });
    assert_ne!(one, other_seed);
}

#[test]
fn the_batch_size_does_not_change_the_dataset() {
    let params = CollectParams {
        transitions: 1_003,
        max_steps_per_episode: 15,
        seed: 5,
        batch: 16,
    };
    let reference = run(2, &params);
    for batch in [1, 3, 64, 10_000] {
        assert_eq!(
            run(2, &CollectParams { batch, ..params }),
            reference,
            "batch {batch}"
        );
    }
}

#[test]
fn collection_stops_at_the_requested_count_and_respects_episodes() {
    let params = CollectParams {
        transitions: 777,
        max_steps_per_episode: 6,
        seed: 1,
        batch: 5,
    };
    let seen = std::sync::Mutex::new(Vec::new());
    let data = collect(&Walker::new(), &params, &|p| seen.lock().unwrap().push(p)).unwrap();
    assert_eq!(data.len(), 777);
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.last().map(|p| (p.done, p.total)), Some((777, 777)));
    assert!(seen.windows(2).all(|w| w[0].done < w[1].done));
    for i in 0..data.len() {
        let t = data.transition(i);
        assert!(t.step < 6);
        // Steps within an episode are consecutive and chain s′ to the next s.
        if i + 1 < data.len() {
            let u = data.transition(i + 1);
            if u.episode == t.episode {
                assert_eq!(u.step, t.step + 1);
                assert_eq!(u.before, t.after);
            } else {
                assert_eq!(u.step, 0);
            }
        }
        // θ is drawn inside Θ_o; `rest` runs only when x > 0.
        assert!(data.skills()[t.skill.index()].parameters.contains(&t.theta));
        if t.skill.0 == 1 {
            assert_eq!(t.executed, t.before[0] > 0.0);
        }
    }
}

#[test]
fn bad_collect_params_are_refused() {
    for p in [
        CollectParams {
            transitions: 0,
            ..Default::default()
        },
        CollectParams {
            max_steps_per_episode: 0,
            ..Default::default()
        },
        CollectParams {
            batch: 0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            collect(&Walker::new(), &p, &|_| {}),
            Err(Error::InvalidParameter { .. })
        ));
    }
}

#[test]
fn effect_masks_mark_changed_variables() {
    let data = collect(
        &Walker::new(),
        &CollectParams {
            transitions: 200,
            max_steps_per_episode: 8,
            seed: 3,
            batch: 4,
        },
        &|_| {},
    )
    .unwrap();
    let masks = data.effect_masks(1e-12);
    let step = data.skill_data(SkillId(0)).unwrap();
    let rest = data.skill_data(SkillId(1)).unwrap();
    assert_eq!(step.len() + rest.len(), data.len());
    assert_eq!(step.theta.ncols(), 2);
    assert_eq!(rest.theta.ncols(), 0);
    for (i, &row) in rest.rows.iter().enumerate() {
        assert!(
            masks.row(row).iter().all(|&m| !m),
            "rest changes nothing (row {i})"
        );
    }
    // A step moves both coordinates (θ plus positive noise is never exactly zero).
    for m in step.effect_masks(1e-12) {
        assert_eq!(m, vec![true, true]);
    }
}

#[test]
fn episode_starts_are_each_episodes_smallest_step_wherever_it_stands() {
    let env = Walker::new();
    let mut data = DatasetBuilder::new(env.state_space().clone(), env.skills().to_vec(), 5);
    // Episode 7 numbered from 1 and written out of order; episode 3 from 0; episode 7 again.
    let row = |episode, step, x: f64| Transition {
        episode,
        step,
        skill: SkillId(1),
        theta: vec![],
        before: vec![x, 0.0],
        after: vec![x, 0.0],
        reward: 0.0,
        executed: true,
    };
    for t in [
        row(7, 2, 0.2),
        row(7, 1, 0.1),
        row(3, 0, 3.0),
        row(3, 1, 3.1),
        row(7, 3, 0.3),
    ] {
        data.push(&t).unwrap();
    }
    assert_eq!(data.finish().episode_starts(), vec![1, 2]);
}
