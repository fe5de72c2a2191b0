//! The pipeline with the paper's make-coffee settings on the simulated task's 202 trials
//! (§IV-B): the symbols of the cup's position, the paper's four-step plan with θ ranges inside
//! the simulator's true windows, and the plan run back in the simulator.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use domains::coffee::{self, Coffee, CoffeeParams, CoffeeSkill};
use pamdp_core::{Environment, rng};
use parasym::pipeline::execute::{Start, run_open_loop, state_symbols, success_rate};
use parasym::pipeline::{Error, Learned, Pipeline, Predicate};

fn goal() -> Vec<Predicate> {
    vec![
        Predicate::parse("button.pressed > 0.5").unwrap(),
        Predicate::parse("cup.area > 0.5").unwrap(),
        Predicate::parse("cup.x > 3.2").unwrap(),
    ]
}

fn learn(seed: u64) -> (Pipeline, Learned) {
    let data = coffee::paper_dataset(seed).unwrap();
    let pipe = Pipeline::builder()
        .unwrap()
        .coffee()
        .unwrap()
        .seed(seed)
        .build()
        .unwrap();
    let learned = pipe.learn(&data).unwrap();
    (pipe, learned)
}

/// The means of the symbols over the factor holding `cup.x`, `cup.y`, `cup.area`, sorted by x.
fn cup_symbols(learned: &Learned) -> Vec<[f64; 3]> {
    let names = learned.state_space.names();
    let vars: Vec<usize> = ["cup.x", "cup.y", "cup.area"]
        .iter()
        .map(|n| names.iter().position(|v| v == n).unwrap())
        .collect();
    let mut out: Vec<[f64; 3]> = learned
        .groundings
        .iter()
        .filter(|g| learned.factors[g.factor].variables == vars)
        .map(|g| {
            let m = |c: usize| g.samples.column(c).mean().unwrap();
            [m(0), m(1), m(2)]
        })
        .collect();
    out.sort_by(|a, b| a[0].total_cmp(&b[0]));
    out
}

#[test]
fn the_cup_has_three_symbols_hidden_on_the_shelf_and_in_the_machine() {
    let (_, learned) = learn(1);
    let cup = cup_symbols(&learned);
    assert_eq!(cup.len(), 3, "{}", parasym::inspect::describe(&learned));
    let near =
        |got: [f64; 3], want: [f64; 3]| got.iter().zip(want).all(|(g, w)| (g - w).abs() < 0.1);
    // Unseen (the detector's exact zeros), the shelf (x ≈ 1.6 ± the shelf spread), the machine.
    assert_eq!(cup[0], coffee::NOT_SEEN);
    assert!(near(cup[1], coffee::CUP_IN_CABINET), "{:?}", cup[1]);
    assert!(near(cup[2], coffee::CUP_IN_MACHINE), "{:?}", cup[2]);
}

#[test]
fn the_papers_plan_with_ranges_inside_the_true_windows_and_it_works_when_run() {
    let (pipe, learned) = learn(1);
    let params = CoffeeParams::default();
    let env = Coffee::new(params.clone()).unwrap();
    let start = env.clone().reset(&mut rng::rng(7));
    let symbols = state_symbols(&learned, &start);
    let (problem, plan) = pipe.plan(&learned, &goal(), Some(&symbols)).unwrap();
    let skills: Vec<CoffeeSkill> = plan
        .steps
        .iter()
        .map(|s| CoffeeSkill::from_id(s.skill).unwrap())
        .collect();
    assert_eq!(
        skills,
        [
            CoffeeSkill::UnlockCabinet,
            CoffeeSkill::OpenCabinet,
            CoffeeSkill::PickPlaceCup,
            CoffeeSkill::PressButton
        ]
    );
    let inside = |k: usize, [a, b]: [f64; 2]| {
        let r = &plan.steps[k].theta_range;
        a <= r.lower()[0] && r.upper()[0] <= b && r.lower()[0] < r.upper()[0]
    };
    assert!(inside(0, params.unlock_window), "{:?}", plan.steps[0]);
    assert!(inside(2, params.pick_window), "{:?}", plan.steps[2]);
    // Inside its windows the simulated robot always succeeds: every run reaches the goal.
    let (rate, runs) = success_rate(&env, 100, 11, &|e: &mut Coffee, seed| {
        run_open_loop(
            e,
            &Start::Reset,
            &plan,
            &|s| coffee::observed_goal(s).unwrap(),
            seed,
        )
    })
    .unwrap();
    assert_eq!(rate, 1.0);
    assert!(runs.iter().all(|r| r.thetas.len() == 4));
    // Equation 2 from the data's images, from 200 sampled starts, says the same within its
    // Monte-Carlo error; so do the data's own start states in the start situation.
    let starts: Vec<_> = (0..200)
        .map(|i| env.clone().reset(&mut rng::task_rng(5, i)))
        .collect();
    let params = parasym::pipeline::images::ImageParams::default();
    let from_images = learned
        .image_open_loop(&problem, &plan, Some(&starts), &params)
        .unwrap();
    assert!(from_images.success >= 0.97, "{from_images:?}");
    assert_eq!(from_images.per_step.len(), 4);
    assert!(from_images.untried_steps.is_empty());
    let from_data = learned
        .image_open_loop(&problem, &plan, None, &params)
        .unwrap();
    assert!(from_data.success >= 0.97, "{from_data:?}");
}

#[test]
fn a_bad_start_clustering_is_refused_before_learning() {
    let err = Pipeline::builder()
        .unwrap()
        .coffee()
        .unwrap()
        .start_clusters(partition::DbscanParams {
            eps: -1.0,
            min_samples: 5,
        })
        .build()
        .unwrap_err();
    assert!(
        matches!(&err, Error::Params(m) if m.contains("start_clusters") && m.contains("eps")),
        "{err}"
    );
}
