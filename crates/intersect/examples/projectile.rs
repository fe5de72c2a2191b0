//! A closed-form parameterized skill: throw a ball at launch angle θ into a basket.
//!
//! - Start state s = (x₀): the launch site, x₀ ~ Z = Uniform(−W, W).
//! - Skill `throw(θ)`, θ ∈ [0.05, 0.75] rad: the ball lands at x′ = x₀ + R(θ),
//!   R(θ) = v²·sin(2θ)/g (a projectile on flat ground, no drag).
//! - Next skill `pickUp` can run when the ball is in the basket: a logistic window
//!   Pre(pickUp, x′) = σ((x′ − a)/b) − σ((x′ − c)/b).
//!
//! Then Inter(throw, θ, pickUp, Z) = E_{x₀}[Pre(x₀ + R(θ))] has the closed form
//! `(b/2W)·[sp((R+W−a)/b) − sp((R−W−a)/b) − sp((R+W−c)/b) + sp((R−W−c)/b)]` with sp the
//! softplus, and it is largest where R(θ) = (a + c)/2, at θ* = ½·asin(g(a + c)/(2v²)).
//!
//! Run with `cargo run -p intersect --example projectile`.

use intersect::{
    BoostParams, BoostedClassifier, Intersection, Result, SearchParams, theta_grid_search,
};
use ndarray::ArrayView1;
use pamdp_core::stages::{ImageModel, PreconditionModel, StateDistribution};
use pamdp_core::{State, ThetaRange};
use rand::{Rng, RngExt};

/// Launch speed v (m/s).
pub const SPEED: f64 = 10.0;
/// Gravity g (m/s²).
pub const GRAVITY: f64 = 9.81;
/// Half-width W of the launch-site distribution (m).
pub const SITE_HALF_WIDTH: f64 = 1.0;
/// The basket's near edge a, far edge c and edge softness b (m).
pub const BASKET: (f64, f64, f64) = (6.0, 8.0, 0.25);

/// The θ range of the throw.
pub fn theta_range() -> Result<ThetaRange> {
    Ok(ThetaRange::interval(0.05, 0.75)?)
}

/// R(θ) = v²·sin(2θ)/g.
pub fn distance(theta: f64) -> f64 {
    SPEED * SPEED * (2.0 * theta).sin() / GRAVITY
}

/// Z: the launch site x₀ ~ Uniform(−W, W).
#[derive(Debug)]
pub struct LaunchSite;

impl StateDistribution for LaunchSite {
    fn sample(&self, rng: &mut dyn Rng) -> State {
        vec![rng.random_range(-SITE_HALF_WIDTH..SITE_HALF_WIDTH)]
    }
}

/// The image of `throw(θ)`: x′ = x₀ + R(θ).
#[derive(Debug)]
pub struct Throw;

impl ImageModel for Throw {
    fn theta_dim(&self) -> usize {
        1
    }

    fn sample_next(&self, state: &[f64], theta: &[f64], _rng: &mut dyn Rng) -> State {
        vec![state[0] + distance(theta[0])]
    }
}

/// Pre(pickUp, x′) = σ((x′ − a)/b) − σ((x′ − c)/b).
#[derive(Debug)]
pub struct Basket;

fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

fn softplus(z: f64) -> f64 {
    z.max(0.0) + (-z.abs()).exp().ln_1p()
}

impl PreconditionModel for Basket {
    fn variables(&self) -> &[usize] {
        &[0]
    }

    fn probability(&self, state: ArrayView1<'_, f64>) -> f64 {
        let (a, c, b) = BASKET;
        sigmoid((state[0] - a) / b) - sigmoid((state[0] - c) / b)
    }
}

/// The closed-form Inter(throw, θ, pickUp, Z).
pub fn closed_form_intersection(theta: f64) -> f64 {
    let (a, c, b) = BASKET;
    let (r, w) = (distance(theta), SITE_HALF_WIDTH);
    b / (2.0 * w)
        * (softplus((r + w - a) / b) - softplus((r - w - a) / b) - softplus((r + w - c) / b)
            + softplus((r - w - c) / b))
}

/// dInter/dθ = (1/2W)·[Pre(R + W) − Pre(R − W)]·R′(θ), R′(θ) = 2v²·cos(2θ)/g.
pub fn closed_form_slope(theta: f64) -> f64 {
    let (a, c, b) = BASKET;
    let pre = |x: f64| sigmoid((x - a) / b) - sigmoid((x - c) / b);
    let (r, w) = (distance(theta), SITE_HALF_WIDTH);
    (pre(r + w) - pre(r - w)) / (2.0 * w) * 2.0 * SPEED * SPEED * (2.0 * theta).cos() / GRAVITY
}

/// θ* = ½·asin(g(a + c)/(2v²)): the throw that lands on the basket's centre.
pub fn analytic_optimum() -> f64 {
    let (a, c, _) = BASKET;
    0.5 * (GRAVITY * (a + c) / (2.0 * SPEED * SPEED)).asin()
}

/// The Lipschitz constant of the closed form on the θ range: max |dInter/dθ| on a fine grid.
pub fn analytic_lipschitz() -> f64 {
    let n = 100_000;
    (0..=n)
        .map(|i| closed_form_slope(0.05 + 0.7 * i as f64 / n as f64).abs())
        .fold(0.0, f64::max)
}

/// The search parameters the example uses.
pub fn params() -> SearchParams {
    SearchParams {
        delta: 0.01,
        samples: 4000,
        seed: 2018,
        common_random_numbers: true,
        ..SearchParams::default()
    }
}

fn main() -> Result<()> {
    let inter = Intersection::new(&Throw, &Basket, &LaunchSite);
    let range = theta_range()?;
    let found = theta_grid_search(&inter, &range, &params())?;

    let theta_star = analytic_optimum();
    println!(
        "throw(θ) into a basket: Inter(throw, θ, pickUp, Z), Δ = {}",
        found.delta
    );
    println!(
        "best grid θ̃ = {:.4}   analytic θ* = {:.4}   |θ̃ − θ*| = {:.4}",
        found.best_theta[0],
        theta_star,
        (found.best_theta[0] - theta_star).abs()
    );
    println!(
        "m̃ = {:.4} ± {:.4}   closed-form m = {:.4}",
        found.m_tilde,
        found.m_tilde_std_error,
        closed_form_intersection(theta_star)
    );
    if let Some(k) = &found.lipschitz {
        println!(
            "K̂ = {:.3} ± {:.3} (noise floor {:.3})   analytic K = {:.3}",
            k.k,
            k.std_error,
            k.noise_floor,
            analytic_lipschitz()
        );
    }
    if let (Some(bound), Some(plan)) = (found.bound, found.plan_bound(4)) {
        println!("Lemma 1 bound √d·K̂·Δ/2 = {bound:.4}; Theorem 3 for a 4-skill plan = {plan:.4}");
        if let Some(delta) = found.delta_for(0.01, 4)? {
            println!("Δ for a 4-skill plan error of 0.01: {delta:.5}");
        }
    }

    println!("\n    θ     Monte Carlo (independent)     closed form");
    for (i, theta) in [0.1, 0.2, 0.3, 0.38, 0.5, 0.7].into_iter().enumerate() {
        let e = inter.estimate(&[theta], 4000, pamdp_core::rng::task_seed(7, i as u64))?;
        println!(
            "  {theta:.2}   {:.4} ± {:.4}               {:.4}",
            e.value,
            e.std_error,
            closed_form_intersection(theta)
        );
    }

    println!("\nθ ranges within 0.05 of m̃:");
    for r in found.ranges(0.05)? {
        println!(
            "  {}  Inter {:.3} ± {:.3} (min {:.3})",
            r.range, r.mean, r.std_error, r.min
        );
    }

    let (thetas, labels) = inter.labelled_samples(&range, 2000, 11)?;
    let boosted = BoostedClassifier::fit(thetas.view(), &labels, &BoostParams::default())?;
    println!(
        "\nθ ranges of the gradient-boosted classifier (100 trees, p ≥ 0.5), from 2000 throws:"
    );
    for r in boosted.ranges(&range, 0.01, 0.5)? {
        println!("  {}  P(pickUp can run) {:.3}", r.range, r.mean);
    }
    Ok(())
}
