//! The skill intersection decides θ where the next skill's precondition does (§III): a push
//! leaves a block at x ≈ θ, and a grasp can run only when the block lies in [0.4, 0.6]. Every θ
//! has the same effect ("the block moved"), so the outcome alone cannot choose θ; the
//! intersection Inter(push, θ, grasp) can.
#![allow(clippy::unwrap_used)]

use pamdp_core::{
    Environment, Error, ParameterSpace, Result, Skill, SkillId, State, StateSpace, Step,
};
use parasym::pipeline::{Overrides, Predicate, Preset};
use rand::{Rng, RngExt, SeedableRng};

/// State: `block.x`, `block.held` (0 or 1). `push(θ)`, θ ∈ [0, 1], puts a block that is not
/// held at x = θ ± 0.01; `grasp()` holds a block that lies in [0.4, 0.6] and cannot run
/// otherwise. Episodes start with the block at x = −1 ± 0.01.
#[derive(Clone)]
struct PushGrasp {
    space: StateSpace,
    skills: Vec<Skill>,
    state: [f64; 2],
}

impl PushGrasp {
    fn new() -> Self {
        Self {
            space: StateSpace::new(["block.x", "block.held"]).unwrap(),
            skills: vec![
                Skill::new("push", ParameterSpace::new([("to", 0.0, 1.0)]).unwrap()).unwrap(),
                Skill::new("grasp", ParameterSpace::none()).unwrap(),
            ],
            state: [-1.0, 0.0],
        }
    }
}

impl Environment for PushGrasp {
    fn state_space(&self) -> &StateSpace {
        &self.space
    }
    fn skills(&self) -> &[Skill] {
        &self.skills
    }
    fn reset(&mut self, rng: &mut dyn Rng) -> State {
        self.state = [-1.0 + rng.random_range(-0.01..0.01), 0.0];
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
        let held = self.state[1] > 0.5;
        let executed = match skill.0 {
            0 if !held => {
                self.state[0] = theta[0] + rng.random_range(-0.01..0.01);
                true
            }
            1 if !held && (0.4..=0.6).contains(&self.state[0]) => {
                self.state[1] = 1.0;
                true
            }
            _ => false,
        };
        Ok(Step {
            next: self.state.to_vec(),
            reward: -1.0,
            executed,
        })
    }
}

fn dataset(seed: u64) -> pamdp_core::Dataset {
    let params = pamdp_core::CollectParams {
        transitions: 4000,
        max_steps_per_episode: 4,
        seed,
        batch: 16,
    };
    pamdp_core::collect(&PushGrasp::new(), &params, &|_| {}).unwrap()
}

/// The share of `runs` open-loop executions of `plan` (θ uniform in each step's range) that
/// end with the block held.
fn measure(plan: &pamdp_core::Plan, runs: usize) -> f64 {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut env = PushGrasp::new();
    let mut ok = 0;
    for _ in 0..runs {
        env.reset(&mut rng);
        let mut state = Vec::new();
        for step in &plan.steps {
            let r = &step.theta_range;
            let theta: Vec<f64> = (0..r.dim())
                .map(|d| rng.random_range(r.lower()[d]..=r.upper()[d]))
                .collect();
            state = env.execute(step.skill, &theta, &mut rng).unwrap().next;
        }
        ok += usize::from(state.get(1).is_some_and(|&h| h > 0.5));
    }
    ok as f64 / runs as f64
}

#[test]
fn the_next_skills_precondition_chooses_the_push() {
    let data = dataset(3);
    let goal = [Predicate::parse("block.held > 0.5").unwrap()];
    let learn = |intersection: bool, cells: bool| {
        let mut pipe = Preset::Auto
            .builder(&Overrides::default())
            .unwrap()
            .name("push-grasp")
            .initiation_cells(cells.then(partition::CellParams::default))
            .seed(1)
            .build()
            .unwrap();
        pipe.intersection = intersect::CutParams {
            enabled: intersection,
            ..*pipe.intersection.params()
        }
        .check()
        .unwrap();
        let learned = pipe.learn(&data).unwrap();
        let plan = pipe.plan(&learned, &goal, None).map(|(_, p)| p);
        (learned, plan)
    };
    let (learned, plan) = learn(true, true);
    let plan = plan.unwrap();
    let push = &plan.steps[0];
    assert_eq!(learned.model.skills[push.skill.index()], "push", "{plan:?}");
    let (a, b) = (push.theta_range.lower()[0], push.theta_range.upper()[0]);
    assert!(0.4 <= a && b <= 0.6 && b - a > 0.1, "push range [{a}, {b}]");
    let with = measure(&plan, 300);
    assert!(with >= 0.95, "measured {with}");
    // The cut is recorded: the push partition that sets the grasp up says so.
    assert!(learned.partitions.iter().any(|p| !p.cut_by.is_empty()));

    // The grasp's initiation cell alone (the block's x cut at [0.4, 0.6], so the pushes that
    // land there are an outcome and a symbol of their own) tells it too.
    let (_, cells_only) = learn(false, true);
    let m = measure(&cells_only.unwrap(), 300);
    assert!(m >= 0.95, "the cells alone {m}");

    // The outcome alone ("the block moved", over all of Θ) cannot tell: either no plan, or a
    // push over the whole range that sets the grasp up a fifth of the time.
    let (_, without) = learn(false, false);
    if let Ok(plan) = without {
        let m = measure(&plan, 300);
        assert!(m < 0.5 && m < with, "without the intersection {m}");
    }
}

/// Theorem 3's bound of a plan is Lemma 1's `√d·K·Δ/2` summed over its steps. K and Δ come
/// from the θ search of the step's partition (K̂ of the kernel estimate of its curve, Δ the
/// spacing its curve was sampled at, read here from the curve: K̂·Δ/2 ≤ ε), from the Inter(θ)
/// search of a piece the intersection cut (whose own bound is then the step's), or from the
/// box search of a goal or subgoal operator.
#[test]
fn a_plans_bound_is_lemma_1_summed_over_its_steps() {
    let data = dataset(3);
    let goal = [Predicate::parse("block.held > 0.5").unwrap()];
    let pipe = Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .name("push-grasp")
        .seed(1)
        .build()
        .unwrap();
    let learned = pipe.learn(&data).unwrap();
    let (_, plan) = pipe.plan(&learned, &goal, None).unwrap();
    let bound = learned.plan_bound(&plan);
    assert_eq!(bound.steps.len(), plan.steps.len());
    let mut by_hand = 0.0;
    let mut bounded = 0;
    for (step, b) in plan.steps.iter().zip(&bound.steps) {
        let op = learned.model.operator(&step.operator).unwrap();
        let part = &learned.partitions[op.partitions[0] as usize];
        assert_eq!(b.dim, step.theta_range.dim());
        let curve = &part.theta_curve;
        let cut = part
            .cut_by
            .iter()
            .find_map(|c| Some((c.lipschitz?, c.bound?)));
        let expected = if curve.len() >= 2 {
            // K̂ is the kernel estimate's largest slope, per unit of the range's width; Δ is
            // the curve's grid spacing in those units, set from ε = 0.01 by Lemma 1 (a range
            // n·Δ wide is sampled at n points, a little closer together), so K̂·Δ/2 ≤ ε.
            let (got_k, got_delta) = b.lipschitz.unwrap();
            let range = &part.partition.theta_range;
            let width = range.upper()[0] - range.lower()[0];
            let spacing = (curve[1].0[0] - curve[0].0[0]) / width;
            assert!(
                spacing <= got_delta + 1e-12 && got_delta - spacing <= 0.05 * got_delta,
                "Δ {got_delta} vs the spacing {spacing}"
            );
            assert!(
                got_k > 0.0 && got_k * got_delta / 2.0 <= 0.01 + 1e-12,
                "K {got_k}"
            );
            got_k * got_delta / 2.0
        } else if let Some(((k, delta), cut_bound)) = cut {
            assert_eq!(b.lipschitz, Some((k, delta)));
            assert!((cut_bound - k * delta / 2.0).abs() < 1e-9);
            cut_bound
        } else if let Some((k, delta)) = part.theta_lipschitz {
            // A goal or subgoal operator's partition: its θ box came from Inter on Lemma 1's
            // grid for ε = 0.01 ([`intersect::high_box`]).
            assert_eq!(b.lipschitz, Some((k, delta)), "{}", step.operator);
            let bound = intersect::lemma1_bound(b.dim.max(1), k, delta).unwrap();
            assert!(bound <= 0.01 + 1e-12, "{}: {bound}", step.operator);
            bound
        } else {
            assert_eq!(b.lipschitz, None, "{}", step.operator);
            0.0
        };
        assert!(
            (b.bound - expected).abs() < 1e-9,
            "{} vs {expected}",
            b.bound
        );
        bounded += usize::from(b.lipschitz.is_some());
        by_hand += expected;
    }
    // The push's range came from a search, so at least its step is bounded.
    assert!(bounded > 0, "no step of {plan:?} bounded");
    assert!((bound.total - by_hand.min(1.0)).abs() < 1e-9);
}

/// Lemma 1's ε sets the grid: with a smaller ε every bounded step's Theorem 3 bound is at
/// most that ε, so the plan's bound shrinks with it. An ε outside (0, 1] is refused by name,
/// and so is one given beside a θ search of one's own.
#[test]
fn the_bound_shrinks_with_epsilon() {
    let data = dataset(3);
    let goal = [Predicate::parse("block.held > 0.5").unwrap()];
    let bound = |eps: f64| {
        let o = Overrides {
            theta_epsilon: Some(eps),
            ..Overrides::default()
        };
        let pipe = Preset::Auto.builder(&o).unwrap().seed(1).build().unwrap();
        let learned = pipe.learn(&data).unwrap();
        assert_eq!(learned.theta_epsilon, eps);
        let (_, plan) = pipe.plan(&learned, &goal, None).unwrap();
        let b = learned.plan_bound(&plan);
        assert!(b.steps.iter().any(|s| s.lipschitz.is_some()), "{plan:?}");
        for s in &b.steps {
            assert!(
                s.bound <= eps + 1e-12,
                "step bound {} over ε = {eps}",
                s.bound
            );
        }
        b.total
    };
    let (coarse, fine) = (bound(0.05), bound(0.002));
    assert!(fine < coarse, "ε 0.002 gives {fine}, ε 0.05 gives {coarse}");
    for bad in [0.0, -0.1, 1.5, f64::NAN] {
        let o = Overrides {
            theta_epsilon: Some(bad),
            ..Overrides::default()
        };
        let err = Preset::Auto.builder(&o).unwrap().build().unwrap_err();
        assert!(err.to_string().contains("theta_epsilon"), "{err}");
    }
    let own = Preset::Auto
        .builder(&Overrides::default())
        .unwrap()
        .theta_search(intersect::BoostedThetaSearch::default())
        .theta_epsilon(0.05)
        .build()
        .unwrap_err();
    assert!(own.to_string().contains("theta_search"), "{own}");
}
