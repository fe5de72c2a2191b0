//! The pipeline end to end on a skill with a θ of two and of three dimensions: the partitioner
//! cuts Θ into boxes, the plan's θ box lies inside the true window, and the plan works when run
//! back, as its prediction says.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::{
    Environment, Error, ParameterSpace, Result, Skill, SkillId, State, StateSpace, Step,
};
use parasym::pipeline::Predicate;
use parasym::pipeline::execute::{Start, run_open_loop, run_open_loop_recorded, success_rate};
use rand::{Rng, RngExt};

/// The true window of `fire` with two parameters: a standing target falls only for θ in this
/// box.
const WINDOW: [(f64, f64); 2] = [(0.8, 1.4), (0.5, 1.2)];

/// The window with three parameters.
const WINDOW3: [(f64, f64); 3] = [(0.8, 1.6), (0.5, 1.3), (0.4, 1.4)];

/// A cannon aimed by one parameter per dimension of its window (θ ∈ [0, 2]^d): `fire` knocks a
/// standing target down (x + 1 ± 0.05) when θ lies in the window, else nothing changes;
/// `lift()` stands a fallen target up again at x = 5 ± 0.05 and cannot run when it stands.
#[derive(Clone)]
struct AimedCannon {
    space: StateSpace,
    skills: Vec<Skill>,
    window: Vec<(f64, f64)>,
    state: [f64; 2],
}

impl AimedCannon {
    fn with_window(window: &[(f64, f64)]) -> Self {
        let names = ["yaw", "pitch", "charge"];
        let aim =
            ParameterSpace::new(names.iter().take(window.len()).map(|&n| (n, 0.0, 2.0))).unwrap();
        Self {
            space: StateSpace::new(["target.x", "target.down"]).unwrap(),
            skills: vec![
                Skill::new("fire", aim).unwrap(),
                Skill::new("lift", ParameterSpace::none()).unwrap(),
            ],
            window: window.to_vec(),
            state: [5.0, 0.0],
        }
    }
}

impl Environment for AimedCannon {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }
    fn skills(&self) -> &[Skill] {
        &self.skills
    }
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.state = [5.0 + rng.random_range(-0.05..0.05), 0.0];
        self.state.to_vec()
    }
    fn reset_to(&mut self, s: &State) -> Result<State> {
        self.space.check(s)?;
        self.state = [s[0], s[1]];
        Ok(s.clone())
    }
    fn execute(&mut self, skill: SkillId, theta: &[f64], rng: &mut dyn Rng) -> Result<Step> {
        let info = self
            .skills
            .get(skill.index())
            .ok_or_else(|| Error::UnknownSkill(skill.to_string()))?;
        info.check_theta(theta)?;
        let down = self.state[1] > 0.5;
        let executed = match skill.0 {
            0 => {
                let inside = theta
                    .iter()
                    .zip(&self.window)
                    .all(|(&t, &(a, b))| (a..=b).contains(&t));
                if !down && inside {
                    self.state = [self.state[0] + 1.0 + rng.random_range(-0.05..0.05), 1.0];
                }
                true
            }
            _ => {
                if down {
                    self.state = [5.0 + rng.random_range(-0.05..0.05), 0.0];
                }
                down
            }
        };
        Ok(Step {
            next: self.state.to_vec(),
            reward: -1.0,
            executed,
        })
    }
}

fn pipeline(seed: u64) -> parasym::pipeline::Pipeline {
    parasym::pipeline::Pipeline::builder()
        .unwrap()
        .name("aimed-cannon")
        .dbscan(partition::DbscanParams {
            eps: 0.3,
            min_samples: 10,
        })
        .unwrap()
        .precondition(
            classify::SvmPreconditionLearner::new(classify::SvmLearnerParams::fast()).unwrap(),
        )
        .seed(seed)
        .build()
        .unwrap()
}

#[test]
fn a_two_dimensional_skill_learns_and_plans_with_a_box_inside_its_window() {
    plans_inside_the_window(&WINDOW, 4_000, 5);
}

#[test]
fn a_three_dimensional_skill_learns_and_plans_with_a_box_inside_its_window() {
    plans_inside_the_window(&WINDOW3, 6_000, 5);
}

/// Learns from `transitions` random tries of the cannon with `window`, plans "target down" and
/// checks the plan's box against the window, its measured success and its prediction.
fn plans_inside_the_window(window: &[(f64, f64)], transitions: usize, seed: u64) {
    let d = window.len();
    let params = pamdp_core::CollectParams {
        transitions,
        max_steps_per_episode: 6,
        seed,
        batch: 16,
    };
    let env = AimedCannon::with_window(window);
    let data = pamdp_core::collect(&env, &params, &|_| {}).unwrap();
    let pipe = pipeline(seed);
    let learned = pipe.learn(&data).unwrap();
    let described = parasym::inspect::describe(&learned);
    // Nothing is left out: the skill has partitions with boxes of its dimension.
    assert!(
        learned
            .partitions
            .iter()
            .any(|p| p.partition.theta_range.dim() == d),
        "{described}"
    );
    let goal = vec![Predicate::parse("target.down > 0.5").unwrap()];
    let (problem, plan) = pipe.plan(&learned, &goal, None).unwrap();
    assert_eq!(plan.steps.len(), 1, "{plan:?}\n{described}");
    let step = &plan.steps[0];
    assert_eq!(learned.skills[step.skill.index()].name, "fire");
    let range = &step.theta_range;
    assert_eq!(range.dim(), d);
    for (k, &(a, b)) in window.iter().enumerate() {
        let (lo, hi) = (range.lower()[k], range.upper()[k]);
        assert!(
            lo >= a - 0.01 && hi <= b + 0.01 && hi - lo > 0.5 * (b - a),
            "θ box {range} against the window, dimension {k}\n{described}"
        );
    }
    let is_goal = |s: &Vec<f64>| s[1] > 0.5;
    let (open, _) = success_rate(&env, 100, 11, &|e: &mut AimedCannon, seed| {
        run_open_loop(e, &Start::Reset, &plan, &is_goal, seed)
    })
    .unwrap();
    assert!(open >= 0.95, "open-loop success {open}");
    // The recorded run is the same run; its transitions are the steps it took, numbered in order.
    for seed in 0..5 {
        let run = run_open_loop(&mut env.clone(), &Start::Reset, &plan, &is_goal, seed).unwrap();
        let (same, steps) =
            run_open_loop_recorded(&mut env.clone(), &Start::Reset, &plan, &is_goal, seed).unwrap();
        assert_eq!(same, run);
        assert_eq!(steps.len(), plan.steps.len());
        for (k, (t, p)) in steps.iter().zip(&plan.steps).enumerate() {
            assert_eq!((t.episode, t.step, t.skill), (0, k as u32, p.skill));
            assert_eq!(t.theta, run.thetas[k]);
        }
        assert_eq!(steps.last().unwrap().after, run.final_state);
    }
    // The prediction holds within max(0.05, Theorem 3's bound), the bound carrying √d.
    let predicted = learned
        .model
        .open_loop_success(&problem.start, &problem.goal, &plan);
    let bound = learned.plan_bound(&plan);
    assert_eq!(bound.steps[0].dim, d);
    if let Some((k, delta)) = bound.steps[0].lipschitz {
        let by_hand = (d as f64).sqrt() * k * delta / 2.0;
        assert!((bound.total - by_hand.min(1.0)).abs() < 1e-9, "{bound:?}");
    }
    assert!(
        (predicted - open).abs() <= bound.total.max(0.05),
        "predicted {predicted}, measured {open}, bound {bound:?}"
    );
    // So does Equation 2 through the data's tries with θ in the box.
    let images = learned
        .image_open_loop(
            &problem,
            &plan,
            None,
            &parasym::pipeline::images::ImageParams::default(),
        )
        .unwrap();
    assert!(
        (images.success - open).abs() <= bound.total.max(0.05),
        "from the images {images:?}, measured {open}"
    );
}
