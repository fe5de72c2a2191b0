//! The catapult's hyperparameters: geometry, materials, launch and simulation settings.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Everything that defines the catapult scene and its simulation. Lengths in metres, masses
/// through densities in kg/m² (rapier's 2-D bodies), angles in radians, times in seconds.
///
/// The defaults are the geometry documented in `docs/catapult.md`, chosen so that the θ
/// windows of the paper's experiment exist (§IV-A): wall 1 toppled, a farther wall toppled by a
/// lob, wall 1 pushed against obstacle 1 but left standing, and misses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CatapultParams {
    /// Speed of the ball at launch. Default 12.0 m/s.
    pub launch_speed: f64,
    /// Height of the launch point above the ground, at x = 0. Default 0.5 m.
    pub launch_height: f64,
    /// Ball radius. Default 0.2 m.
    pub ball_radius: f64,
    /// Ball density. Default 8.0 kg/m² (a 1.0 kg ball).
    pub ball_density: f64,
    /// Angular damping of the ball: its rolling resistance on the ground (it spins only when it
    /// rolls, so the flight is unaffected). Default 3.0 1/s.
    pub ball_angular_damping: f64,
    /// Centre x of each standing wall in the canonical pose. Default [4, 8, 12] m.
    pub wall_x: [f64; 3],
    /// Wall thickness (along x). Default 0.2 m.
    pub wall_width: f64,
    /// Wall height. Default 2.0 m.
    pub wall_height: f64,
    /// Wall density. Default 10.0 kg/m² (a 4 kg wall).
    pub wall_density: f64,
    /// Gap between a wall's far face and its obstacle's near face, walls 1 and 2. Default 0.3 m.
    pub obstacle_gap: f64,
    /// Obstacle thickness (along x). Default 0.2 m.
    pub obstacle_width: f64,
    /// Obstacle height. Default 1.5 m: tall, so a wall pushed against it stays near upright
    /// (φ ≤ 0.35), and thin, so a wall on it once it has fallen lies nearly flat (φ ≥ 1.35).
    pub obstacle_height: f64,
    /// Obstacle density. Default 60.0 kg/m² (an 18 kg obstacle: a wall struck against it
    /// does not tip it, a wall falling onto it does).
    pub obstacle_density: f64,
    /// Friction coefficient of every collider (rapier averages the two). Default 0.6.
    pub friction: f64,
    /// Restitution of every collider. Default 0.1.
    pub restitution: f64,
    /// Half-width of the uniform start distribution of wall 1's x around `wall_x[0]`
    /// (the paper's Figure 4a samples wall 1's position). Default 0.05 m.
    pub start_spread: f64,
    /// Physics time step. Default 1/60 s.
    pub dt: f64,
    /// Solver iterations per step. Default 4.
    pub solver_iterations: usize,
    /// A shot ends when every body sleeps and the ball is gone or asleep, or at this simulated
    /// time. Default 6.0 s.
    pub time_cap: f64,
    /// Time a body must stay still before it sleeps. Default 0.3 s.
    pub time_until_sleep: f64,
    /// The ball is removed once it leaves [-1, `arena_end`] in x; the ground spans
    /// [-`arena_end`/2, 3·`arena_end`/2]. Default 20.0 m.
    pub arena_end: f64,
    /// The ball is removed once slower than this: it can no longer move a wall. Default 0.5 m/s.
    pub ball_spent_speed: f64,
    /// A body whose pose changed by less than this in a shot (metres, and radians for the
    /// angle, every coordinate) keeps its old pose: contact settling of bodies the ball never
    /// moved, and nudges of a few centimetres, are not changes of the scene (they would make
    /// effects that change one coordinate of a lying wall). Default 0.05.
    pub rest_tolerance: f64,
    /// Shots per episode before a reset, unless all walls are down earlier. Default 10.
    pub max_shots: u32,
}

impl Default for CatapultParams {
    fn default() -> Self {
        Self {
            launch_speed: 12.0,
            launch_height: 0.5,
            ball_radius: 0.2,
            ball_density: 8.0,
            ball_angular_damping: 3.0,
            wall_x: [4.0, 8.0, 12.0],
            wall_width: 0.2,
            wall_height: 2.0,
            wall_density: 10.0,
            obstacle_gap: 0.3,
            obstacle_width: 0.2,
            obstacle_height: 1.5,
            obstacle_density: 60.0,
            friction: 0.6,
            restitution: 0.1,
            start_spread: 0.05,
            dt: 1.0 / 60.0,
            solver_iterations: 4,
            time_cap: 6.0,
            time_until_sleep: 0.3,
            arena_end: 20.0,
            ball_spent_speed: 0.5,
            rest_tolerance: 0.05,
            max_shots: 10,
        }
    }
}

fn positive(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(name, v, "must be finite and positive"))
    }
}

impl CatapultParams {
    /// Checks every value before any simulation.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad value: a non-positive size, density,
    /// speed or time; friction or restitution outside [0, 1]; walls not in increasing order,
    /// overlapping their obstacles or their neighbours; a start spread that reaches the launcher
    /// or obstacle 1; a time step larger than the time cap; zero iterations or shots.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("launch_speed", self.launch_speed),
            ("launch_height", self.launch_height),
            ("ball_radius", self.ball_radius),
            ("ball_density", self.ball_density),
            ("wall_width", self.wall_width),
            ("wall_height", self.wall_height),
            ("wall_density", self.wall_density),
            ("obstacle_gap", self.obstacle_gap),
            ("obstacle_width", self.obstacle_width),
            ("obstacle_height", self.obstacle_height),
            ("obstacle_density", self.obstacle_density),
            ("dt", self.dt),
            ("time_cap", self.time_cap),
            ("time_until_sleep", self.time_until_sleep),
            ("ball_spent_speed", self.ball_spent_speed),
            ("rest_tolerance", self.rest_tolerance),
        ] {
            positive(name, v)?;
        }
        if !(self.ball_angular_damping.is_finite() && self.ball_angular_damping >= 0.0) {
            return Err(Error::invalid(
                "ball_angular_damping",
                self.ball_angular_damping,
                "must be finite and non-negative",
            ));
        }
        for (name, v) in [
            ("friction", self.friction),
            ("restitution", self.restitution),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::invalid(name, v, "must lie in [0, 1]"));
            }
        }
        if !(self.start_spread.is_finite() && self.start_spread >= 0.0) {
            return Err(Error::invalid(
                "start_spread",
                self.start_spread,
                "must be finite and non-negative",
            ));
        }
        if self.start_spread >= self.obstacle_gap {
            return Err(Error::invalid(
                "start_spread",
                self.start_spread,
                "must be smaller than obstacle_gap, or wall 1 could start inside obstacle 1",
            ));
        }
        if self.dt > self.time_cap {
            return Err(Error::invalid("dt", self.dt, "must not exceed time_cap"));
        }
        if self.solver_iterations == 0 {
            return Err(Error::invalid("solver_iterations", 0, "must be at least 1"));
        }
        if self.max_shots == 0 {
            return Err(Error::invalid("max_shots", 0, "must be at least 1"));
        }
        let clear = self.ball_radius + self.wall_width / 2.0 + self.start_spread;
        if !(self.wall_x[0].is_finite() && self.wall_x[0] > clear) {
            return Err(Error::invalid(
                "wall_x[0]",
                self.wall_x[0],
                "wall 1 must stand clear of the launcher at x = 0",
            ));
        }
        // A toppled wall lies flat beyond its obstacle; the next wall must stand clear of it.
        let reach = self.wall_height + self.obstacle_gap + self.obstacle_height;
        for i in 1..3 {
            let step = self.wall_x[i] - self.wall_x[i - 1];
            if !(step.is_finite() && step > reach) {
                return Err(Error::invalid(
                    &format!("wall_x[{i}]"),
                    self.wall_x[i],
                    &format!(
                        "must exceed wall_x[{}] by more than wall_height + obstacle_gap + \
                         obstacle_height = {reach}",
                        i - 1
                    ),
                ));
            }
        }
        if !(self.arena_end.is_finite() && self.arena_end > self.wall_x[2] + self.wall_height) {
            return Err(Error::invalid(
                "arena_end",
                self.arena_end,
                "must lie beyond wall 3 lying flat",
            ));
        }
        Ok(())
    }

    /// Centre x of obstacle `i` (0 or 1) in the canonical pose: `obstacle_gap` beyond the far
    /// face of wall `i` at its canonical x.
    pub fn obstacle_x(&self, i: usize) -> f64 {
        self.wall_x[i] + self.wall_width / 2.0 + self.obstacle_gap + self.obstacle_width / 2.0
    }
}
