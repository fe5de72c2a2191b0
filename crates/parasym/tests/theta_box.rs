//! The pipeline end to end on a skill with a two-dimensional θ: the partitioner cuts Θ into
//! boxes, the plan's θ box lies inside the true window, and the plan works when run back.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use pamdp_core::{
    Environment, Error, ParameterSpace, Result, Skill, SkillId, State, StateSpace, Step,
};
use parasym::pipeline::Predicate;
use parasym::pipeline::execute::{Start, run_open_loop, success_rate};
use rand::{Rng, RngExt};

/// The true window of `fire`: a standing target falls only for θ in this box.
const WINDOW: [(f64, f64); 2] = [(0.8, 1.4), (0.5, 1.2)];

/// A cannon aimed by two parameters (θ ∈ [0, 2]²): `fire` knocks a standing target down (x + 1
/// ± 0.05) when θ lies in [`WINDOW`], else nothing changes; `lift()` stands a fallen target up
/// again at x = 5 ± 0.05 and cannot run when it stands.
#[derive(Clone)]
struct Cannon2 {
    space: StateSpace,
    skills: Vec<Skill>,
    state: [f64; 2],
}

impl Cannon2 {
    fn new() -> Self {
        let aim = ParameterSpace::new([("yaw", 0.0, 2.0), ("pitch", 0.0, 2.0)]).unwrap();
        Self {
            space: StateSpace::new(["target.x", "target.down"]).unwrap(),
            skills: vec![
                Skill::new("fire", aim).unwrap(),
                Skill::new("lift", ParameterSpace::none()).unwrap(),
            ],
            state: [5.0, 0.0],
        }
    }
}

impl Environment for Cannon2 {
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
                    .zip(WINDOW)
                    .all(|(&t, (a, b))| (a..=b).contains(&t));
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
        .name("cannon2")
        .dbscan(partition::DbscanParams {
            eps: 0.3,
            min_samples: 10,
        })
        .unwrap()
        .precondition(classify::SvmPreconditionLearner::new(classify::Params::fast()).unwrap())
        .seed(seed)
        .build()
        .unwrap()
}

#[test]
fn a_two_dimensional_skill_learns_and_plans_with_a_box_inside_its_window() {
    let params = pamdp_core::CollectParams {
        transitions: 4_000,
        max_steps_per_episode: 6,
        seed: 5,
        batch: 16,
    };
    let data = pamdp_core::collect(&Cannon2::new(), &params, &|_| {}).unwrap();
    let pipe = pipeline(5);
    let learned = pipe.learn(&data).unwrap();
    let described = parasym::inspect::describe(&learned);
    // Nothing is left out: the two-dimensional skill has partitions with two-dimensional boxes.
    assert!(
        learned
            .partitions
            .iter()
            .any(|p| p.partition.theta_range.dim() == 2),
        "{described}"
    );
    let goal = vec![Predicate::parse("target.down > 0.5").unwrap()];
    let (problem, plan) = pipe.plan(&learned, &goal, None).unwrap();
    assert_eq!(plan.steps.len(), 1, "{plan:?}\n{described}");
    let step = &plan.steps[0];
    assert_eq!(learned.skills[step.skill.index()].name, "fire");
    let range = &step.theta_range;
    assert_eq!(range.dim(), 2);
    for (k, (a, b)) in WINDOW.into_iter().enumerate() {
        let (lo, hi) = (range.lower()[k], range.upper()[k]);
        assert!(
            lo >= a - 0.01 && hi <= b + 0.01 && hi - lo > 0.5 * (b - a),
            "θ box {range} against the window, dimension {k}\n{described}"
        );
    }
    let env = Cannon2::new();
    let is_goal = |s: &Vec<f64>| s[1] > 0.5;
    let (open, _) = success_rate(&env, 100, 11, &|e: &mut Cannon2, seed| {
        run_open_loop(e, &Start::Reset, &plan, &is_goal, seed)
    })
    .unwrap();
    assert!(open >= 0.95, "open-loop success {open}");
    // The prediction holds within max(0.05, Theorem 3's bound), the bound carrying √2.
    let predicted = learned
        .model
        .open_loop_success(&problem.start, &problem.goal, &plan);
    let bound = learned.plan_bound(&plan);
    assert_eq!(bound.steps[0].dim, 2);
    if let Some((k, delta)) = bound.steps[0].lipschitz {
        let by_hand = 2f64.sqrt() * k * delta / 2.0;
        assert!((bound.total - by_hand.min(1.0)).abs() < 1e-9, "{bound:?}");
    }
    assert!(
        (predicted - open).abs() <= bound.total.max(0.05),
        "predicted {predicted}, measured {open}, bound {bound:?}"
    );
}
