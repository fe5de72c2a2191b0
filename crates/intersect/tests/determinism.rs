//! A seed fixes every number, whatever the thread count.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use intersect::{Intersection, SearchParams, SearchResult, theta_grid_search};
use ndarray::ArrayView1;
use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
use pamdp_core::{State, ThetaRange};
use rand::{Rng, RngExt};

/// s′ = s + (θ₀ − θ₁², θ₁) + uniform noise.
struct Shift;
impl ImageModel for Shift {
    fn theta_dim(&self) -> usize {
        2
    }
    fn sample_next(&self, s: &[f64], theta: &[f64], rng: &mut dyn Rng) -> State {
        vec![
            s[0] + theta[0] - theta[1] * theta[1] + rng.random_range(-0.2..0.2),
            s[1] + theta[1] + rng.random_range(-0.2..0.2),
        ]
    }
}

#[derive(Debug)]
struct Disc;
impl PreconditionModel for Disc {
    fn variables(&self) -> &[usize] {
        &[0, 1]
    }
    fn probability(&self, s: ArrayView1<'_, f64>) -> f64 {
        1.0 / (1.0 + (4.0 * (s[0] * s[0] + s[1] * s[1] - 0.5)).exp())
    }
}

struct Start;
impl StateDistribution for Start {
    fn sample(&self, rng: &mut dyn Rng) -> State {
        vec![rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)]
    }
}

fn search_in_pool(threads: usize, crn: bool) -> SearchResult {
    search_with(threads, crn, None)
}

fn search_with(threads: usize, crn: bool, pilot: Option<usize>) -> SearchResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let inter = Intersection::new(&Shift, &Disc, &Start).with_source_precondition(&Disc);
    let params = SearchParams {
        delta: 0.1,
        samples: 200,
        seed: 42,
        common_random_numbers: crn,
        bootstrap: 50,
        pilot_samples: pilot,
        ..SearchParams::default()
    };
    let range = ThetaRange::new(vec![-1.0, -1.0], vec![1.0, 1.0]).unwrap();
    pool.install(|| theta_grid_search(&inter, &range, &params).unwrap())
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn one_and_two_threads_give_identical_searches() {
    for crn in [false, true] {
        let a = search_in_pool(1, crn);
        let b = search_in_pool(2, crn);
        assert_eq!(bits(a.curve.values()), bits(b.curve.values()));
        assert_eq!(bits(a.curve.std_errors()), bits(b.curve.std_errors()));
        let (ka, kb) = (a.lipschitz.clone().unwrap(), b.lipschitz.clone().unwrap());
        assert_eq!(ka.k.to_bits(), kb.k.to_bits());
        assert_eq!(ka.std_error.to_bits(), kb.std_error.to_bits());
        assert_eq!(a, b);
        assert_eq!(a.curve.len(), 400);
        assert!(a.curve.samples().iter().all(|&n| n == 200));
    }
}

#[test]
fn different_seeds_give_different_estimates_and_the_same_seed_the_same() {
    let inter = Intersection::new(&Shift, &Disc, &Start);
    let a = inter.estimate(&[0.1, 0.2], 500, 1).unwrap();
    let b = inter.estimate(&[0.1, 0.2], 500, 1).unwrap();
    let c = inter.estimate(&[0.1, 0.2], 500, 2).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.value, c.value);
    assert_eq!(a.samples, 500);
}

#[test]
fn two_stage_searches_are_identical_with_one_and_two_threads() {
    let a = search_with(1, false, Some(20));
    let b = search_with(2, false, Some(20));
    assert_eq!(bits(a.curve.values()), bits(b.curve.values()));
    assert_eq!(a, b);
    assert!(a.curve.samples().contains(&20) && a.curve.samples().contains(&200));
}
