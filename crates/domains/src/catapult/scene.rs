//! The scene and one shot of the catapult in rapier2d.
//!
//! The scene is plain data: the pose of each wall and obstacle. A shot builds a fresh rapier
//! world from it, every body asleep at rest, fires the ball, steps until everything sleeps (or
//! the time cap), and reads the poses back. So the outcome of a shot depends only on the scene
//! and θ — never on earlier shots' contact caches or on which clone of the environment runs it —
//! and a clone of the environment is a deep copy by construction.

use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

use super::CatapultParams;

/// The pose of a body in the plane: centre (x, y) and rapier's angle (counter-clockwise,
/// radians). Stored as the f32 values rapier uses, widened, so a rebuilt world is bit-identical.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyPose {
    /// Centre x, metres.
    pub x: f64,
    /// Centre y, metres.
    pub y: f64,
    /// Counter-clockwise rotation, radians.
    pub angle: f64,
}

impl BodyPose {
    fn from_rapier(body: &RigidBody) -> Self {
        let t = body.translation();
        Self {
            x: f64::from(t.x),
            y: f64::from(t.y),
            angle: f64::from(body.rotation().angle()),
        }
    }

    /// The four corners of a `width` × `height` box at this pose, counter-clockwise.
    pub fn corners(&self, width: f64, height: f64) -> [[f64; 2]; 4] {
        let (s, c) = self.angle.sin_cos();
        let (hx, hy) = (width / 2.0, height / 2.0);
        [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .map(|(u, v)| [self.x + c * u - s * v, self.y + s * u + c * v])
    }

    /// φ: the angle of the box's long axis from vertical, positive when its top leans away from
    /// the launcher (+x), in [-π/4, 3π/4). A box is symmetric under a half turn, so a wall lying
    /// flat has φ ≈ π/2 whichever way it fell; the cut at -π/4 lies where no wall rests (a
    /// backward lean of 45° with nothing to lean on).
    pub fn phi(&self) -> f64 {
        use std::f64::consts::{FRAC_PI_4, PI};
        (-self.angle + FRAC_PI_4).rem_euclid(PI) - FRAC_PI_4
    }
}

/// The situation of the catapult: every wall and obstacle pose. The state of the paper is the
/// walls' part of it ([`Scene::state`]); the obstacles carry over from shot to shot unobserved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Walls 1–3, nearest first.
    pub walls: [BodyPose; 3],
    /// Obstacles 1–2, beyond walls 1 and 2.
    pub obstacles: [BodyPose; 2],
}

impl Scene {
    /// The canonical scene with wall 1 at `wall1_x`: every body standing upright on the ground.
    pub fn canonical(p: &CatapultParams, wall1_x: f64) -> Self {
        let stand = |x: f64, h: f64| BodyPose {
            x: widen(x),
            y: widen(h / 2.0),
            angle: 0.0,
        };
        Self {
            walls: [
                stand(wall1_x, p.wall_height),
                stand(p.wall_x[1], p.wall_height),
                stand(p.wall_x[2], p.wall_height),
            ],
            obstacles: [
                stand(p.obstacle_x(0), p.obstacle_height),
                stand(p.obstacle_x(1), p.obstacle_height),
            ],
        }
    }

    /// The nine state variables: each wall's (x, y, φ), wall 1 first.
    pub fn state(&self) -> Vec<f64> {
        self.walls
            .iter()
            .flat_map(|w| [w.x, w.y, w.phi()])
            .collect()
    }
}

/// Rounds to the f32 rapier stores, so that a pose read back rebuilds the same world.
pub(crate) fn widen(v: f64) -> f64 {
    f64::from(v as f32)
}

/// What one shot did, with the ball's path for pictures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShotTrace {
    /// The firing angle θ.
    pub theta: f64,
    /// The scene before the shot.
    pub before: Scene,
    /// The scene after the shot.
    pub after: Scene,
    /// The ball's centre at every step until it was removed (empty unless traced).
    pub ball: Vec<[f64; 2]>,
    /// Physics steps simulated.
    pub steps: u32,
    /// Whether the shot ended because everything slept (false: the time cap ended it).
    pub settled: bool,
}

struct Bodies {
    walls: [RigidBodyHandle; 3],
    obstacles: [RigidBodyHandle; 2],
    ball: Option<RigidBodyHandle>,
}

fn material(p: &CatapultParams, c: ColliderBuilder) -> ColliderBuilder {
    c.friction(p.friction as f32)
        .restitution(p.restitution as f32)
}

fn resting_box(
    world: &mut PhysicsWorld,
    p: &CatapultParams,
    pose: &BodyPose,
    size: (f64, f64),
    density: f64,
) -> RigidBodyHandle {
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(pose.x as f32, pose.y as f32))
        .rotation(pose.angle as f32)
        .sleeping(true);
    let collider = material(
        p,
        ColliderBuilder::cuboid((size.0 / 2.0) as f32, (size.1 / 2.0) as f32),
    )
    .density(density as f32);
    let (h, _) = world.insert(body, collider);
    h
}

fn build(p: &CatapultParams, scene: &Scene, theta: f64) -> (PhysicsWorld, Bodies) {
    let mut world = PhysicsWorld {
        gravity: Vector::new(0.0, -9.81),
        ..PhysicsWorld::default()
    };
    world.integration_parameters.dt = p.dt as f32;
    world.integration_parameters.num_solver_iterations = p.solver_iterations;
    let ground = RigidBodyBuilder::fixed().translation(Vector::new(p.arena_end as f32 / 2.0, -0.5));
    world.insert(
        ground,
        material(p, ColliderBuilder::cuboid(p.arena_end as f32, 0.5)),
    );
    let walls = scene.walls.map(|w| {
        resting_box(
            &mut world,
            p,
            &w,
            (p.wall_width, p.wall_height),
            p.wall_density,
        )
    });
    let obstacles = scene.obstacles.map(|o| {
        resting_box(
            &mut world,
            p,
            &o,
            (p.obstacle_width, p.obstacle_height),
            p.obstacle_density,
        )
    });
    let (s, c) = theta.sin_cos();
    let ball = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, p.launch_height as f32))
        .linvel(Vector::new(
            (p.launch_speed * c) as f32,
            (p.launch_speed * s) as f32,
        ))
        .angular_damping(p.ball_angular_damping as f32)
        .ccd_enabled(true);
    let collider =
        material(p, ColliderBuilder::ball(p.ball_radius as f32)).density(p.ball_density as f32);
    let (ball, _) = world.insert(ball, collider);
    for h in walls.iter().chain(&obstacles).chain([&ball]) {
        if let Some(b) = world.bodies.get_mut(*h) {
            b.activation_mut().time_until_sleep = p.time_until_sleep as f32;
        }
    }
    (
        world,
        Bodies {
            walls,
            obstacles,
            ball: Some(ball),
        },
    )
}

/// Whether the ball is spent: slower than `ball_spent_speed` (it can no longer move a wall; it
/// would only roll for a long time), or past every body and moving away.
fn spent(world: &PhysicsWorld, h: RigidBodyHandle, p: &CatapultParams, beyond: f64) -> bool {
    world.bodies.get(h).is_none_or(|b| {
        let v = b.linvel();
        let past = f64::from(b.translation().x) > beyond && v.x >= 0.0;
        past || f64::from(v.length()) < p.ball_spent_speed
    })
}

/// Simulates one shot at θ from `scene`; records the ball's path when `trace` is set.
pub(crate) fn shoot(p: &CatapultParams, scene: &Scene, theta: f64, trace: bool) -> ShotTrace {
    let (mut world, mut bodies) = build(p, scene, theta);
    let max_steps = (p.time_cap / p.dt).ceil() as u32;
    let mut path = Vec::new();
    let mut steps = 0;
    let mut settled = false;
    // Nothing stands beyond this x: a ball past it and moving away can never come back.
    let beyond = scene
        .walls
        .iter()
        .map(|w| (w, p.wall_width, p.wall_height))
        .chain(
            scene
                .obstacles
                .iter()
                .map(|o| (o, p.obstacle_width, p.obstacle_height)),
        )
        .flat_map(|(b, w, h)| b.corners(w, h))
        .map(|c| c[0])
        .fold(f64::NEG_INFINITY, f64::max)
        + p.ball_radius
        + 0.1;
    while steps < max_steps {
        world.step();
        steps += 1;
        if let Some(h) = bodies.ball {
            let (x, y, asleep) = match world.bodies.get(h) {
                Some(b) => (b.translation().x, b.translation().y, b.is_sleeping()),
                None => (f32::NAN, f32::NAN, true),
            };
            if trace && x.is_finite() {
                path.push([f64::from(x), f64::from(y)]);
            }
            if asleep
                || spent(&world, h, p, beyond)
                || !(-1.0..=p.arena_end as f32).contains(&x)
                || y < -1.0
            {
                world.remove_body(h);
                bodies.ball = None;
            }
        }
        let still = bodies
            .walls
            .iter()
            .chain(&bodies.obstacles)
            .all(|h| world.bodies.get(*h).is_none_or(RigidBody::is_sleeping));
        if still && bodies.ball.is_none() {
            settled = true;
            break;
        }
    }
    // Building a world settles every resting contact by rapier's allowed penetration (about
    // 1e-4 m) even when nothing touched the body; such slop is not a change of the scene.
    let pose = |h: &RigidBodyHandle, old: &BodyPose| {
        let new = world.bodies.get(*h).map_or(*old, BodyPose::from_rapier);
        let slop = (new.x - old.x)
            .abs()
            .max((new.y - old.y).abs())
            .max((new.angle - old.angle).abs());
        if slop < p.rest_tolerance { *old } else { new }
    };
    let after = Scene {
        walls: [0, 1, 2].map(|i| pose(&bodies.walls[i], &scene.walls[i])),
        obstacles: [0, 1].map(|i| pose(&bodies.obstacles[i], &scene.obstacles[i])),
    };
    ShotTrace {
        theta,
        before: scene.clone(),
        after,
        ball: path,
        steps,
        settled,
    }
}
