//! The rapier2d adapter: the robot as a dynamic body driven by two
//! force-limited wheels, the obstacles, friction zones and pushes, and the
//! sensors the supervisor reads.
//!
//! # Robot model
//! Top view, no gravity in the plane. Each wheel's speed controller pushes
//! with `F = m/2 · (a_ff + k_wheel · (v_wheel_cmd − v_contact))` (the
//! feedforward `a_ff` is the plan's acceleration), clamped by the wheel's
//! force limit and by friction `μ m g / 2` (μ from the friction zone under
//! the robot, else the tyre's). The two forces act along the heading at the
//! wheels' contact points: a net force and a yaw torque `(F_r − F_l) track/2`.
//! Sideways slip at the axle is resisted by an impulse that would cancel it,
//! limited by friction `μ m g dt`: on ice the robot slides; against a wall it
//! stalls. Forces are reset every step (rapier keeps user forces otherwise).
//!
//! # Determinism
//! Fixed 1 ms step (from the world), fixed insertion order (robot, then
//! obstacles in file order), no parallel solver. rapier2d's
//! `enhanced-determinism` feature is left off: it makes runs identical
//! *across platforms* by routing math through libm, at a cost in speed;
//! runs here must be identical for the same binary on the same machine,
//! which the default build already is (tested).
//!
//! # Sensors
//! The supervisor never sees the true state: [`Sensors`] turns it into the
//! readings a robot has (see [`sensors`]); the true state is kept for
//! metrics.

pub mod sensors;

use std::collections::VecDeque;

use rapier2d::prelude::*;

use crate::path::Pose;
use crate::world::geometry::{self, Solid};
use crate::world::{DisturbanceSpec, Footprint, World, GRAVITY};

/// Bandwidth of each wheel's speed controller, 1/s.
pub const WHEEL_SPEED_GAIN: f64 = 40.0;

/// Wheel speed setpoints (rad/s) and the acceleration feedforward of the
/// drive (m/s²), which the wheel controllers add to their speed feedback.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelCommand {
    /// Left wheel, rad/s.
    pub left: f64,
    /// Right wheel, rad/s.
    pub right: f64,
    /// Forward acceleration feedforward, m/s².
    pub accel: f64,
}

/// The robot's true state, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueState {
    /// Pose.
    pub pose: Pose,
    /// Velocity along the heading, m/s.
    pub v_forward: f64,
    /// Velocity across the heading (slip), m/s, positive to the left.
    pub v_lateral: f64,
    /// Yaw rate, rad/s.
    pub omega: f64,
    /// Acceleration along the heading over the last step, m/s².
    pub a_forward: f64,
}

pub use sensors::{Reading, Sensors};

struct Push {
    step: u64,
    impulse: Vector,
    angular: f32,
}

/// The physics world around one robot.
pub struct Sim {
    physics: PhysicsWorld,
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    mass: f64,
    track: f64,
    wheel_radius: f64,
    wheel_force_max: f64,
    wheel_speed_max: f64,
    tyre_friction: f64,
    zones: Vec<(Vec<parry2d::math::Vector>, f64)>,
    pushes: Vec<Push>,
    actuator_delay: VecDeque<WheelCommand>,
    delay_steps: usize,
    dt: f64,
    step: u64,
    v_forward_prev: f64,
    a_forward: f64,
}

/// Friction of the robot's body against obstacles when it touches one
/// (rapier's Coulomb coefficient); the tyres' grip is `robot.tyre_friction`.
pub const BODY_FRICTION: f32 = 0.3;

fn vec2(x: f64, y: f64) -> Vector {
    Vector::new(x as f32, y as f32)
}

impl Sim {
    /// The obstacles' colliders read back as solids (f32 precision), in
    /// the order they were built: what the robot can hit. For tests of the
    /// world's geometry against the physics.
    #[doc(hidden)]
    pub fn obstacle_solids(&self) -> Vec<Solid> {
        let f = |v: f32| v as f64;
        self.physics
            .colliders
            .iter()
            .filter(|(handle, _)| *handle != self.robot_collider)
            .filter_map(|(_, c)| {
                let (t, angle) = (c.translation(), c.rotation().angle());
                let centre = [f(t.x), f(t.y)];
                if let Some(cuboid) = c.shape().as_cuboid() {
                    let h = cuboid.half_extents;
                    Some(Solid::Rectangle {
                        centre,
                        half: [f(h.x), f(h.y)],
                        angle: f(angle),
                    })
                } else {
                    c.shape().as_ball().map(|b| Solid::Disc {
                        centre,
                        radius: f(b.radius),
                    })
                }
            })
            .collect()
    }

    /// Builds the physics world of `world`, robot at its start pose.
    pub fn new(world: &World) -> Sim {
        let spec = &world.spec;
        let r = &spec.robot;
        let dt = spec.sim.dt;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::ZERO;
        physics.integration_parameters.dt = dt as f32;
        let (robot, robot_collider) = insert_robot(&mut physics, world);
        insert_obstacles(&mut physics, world);
        let Disturbances {
            zones,
            pushes,
            delay_steps,
        } = Disturbances::of(world);
        Sim {
            physics,
            robot,
            robot_collider,
            mass: r.mass,
            track: r.wheel_track,
            wheel_radius: r.wheel_radius,
            wheel_force_max: r.wheel_force_max,
            wheel_speed_max: r.wheel_speed_max,
            tyre_friction: r.tyre_friction,
            zones,
            pushes,
            actuator_delay: VecDeque::from(vec![WheelCommand::default(); delay_steps]),
            delay_steps,
            dt,
            step: 0,
            v_forward_prev: world.spec.start.v,
            a_forward: world.spec.start.a,
        }
        .with_start_velocity(world)
    }

    fn with_start_velocity(mut self, world: &World) -> Self {
        let theta = world.start_pose.theta;
        let v = world.spec.start.v;
        let body = &mut self.physics.bodies[self.robot];
        body.set_linvel(vec2(v * theta.cos(), v * theta.sin()), true);
        self
    }

    /// Physics steps taken so far.
    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// The friction coefficient under the robot.
    pub fn friction_here(&self) -> f64 {
        let p = self.physics.bodies[self.robot].translation();
        for (poly, mu) in &self.zones {
            if parry2d::utils::point_in_poly2d(p, poly) {
                return *mu;
            }
        }
        self.tyre_friction
    }

    /// Advances one physics step with `command` (after the actuator delay).
    pub fn step(&mut self, command: WheelCommand) {
        let command = if self.delay_steps > 0 {
            self.actuator_delay.push_back(command);
            self.actuator_delay.pop_front().unwrap_or_default()
        } else {
            command
        };
        let mu = self.friction_here();
        let (mass, track, dt) = (self.mass, self.track, self.dt);
        let body = &mut self.physics.bodies[self.robot];
        body.reset_forces(false);
        body.reset_torques(false);
        let theta = body.rotation().angle() as f64;
        let (c, s) = (theta.cos(), theta.sin());
        let linvel = body.linvel();
        let (vx, vy) = (linvel.x as f64, linvel.y as f64);
        let omega = body.angvel() as f64;
        let v_forward = vx * c + vy * s;
        let v_lateral = -vx * s + vy * c;

        // Wheels: speed control, force and friction limits.
        let grip = mu * mass * GRAVITY / 2.0;
        let limit = self.wheel_force_max.min(grip);
        let accel = command.accel;
        let wheel = |cmd: f64, contact: f64| {
            let cmd = cmd.clamp(-self.wheel_speed_max, self.wheel_speed_max) * self.wheel_radius;
            (mass / 2.0 * (accel + WHEEL_SPEED_GAIN * (cmd - contact))).clamp(-limit, limit)
        };
        let f_left = wheel(command.left, v_forward - omega * track / 2.0);
        let f_right = wheel(command.right, v_forward + omega * track / 2.0);
        let force = f_left + f_right;
        body.add_force(vec2(force * c, force * s), true);
        body.add_torque(((f_right - f_left) * track / 2.0) as f32, true);

        // Sideways grip: cancel the slip, up to friction.
        let lateral =
            (-mass * v_lateral).clamp(-mu * mass * GRAVITY * dt, mu * mass * GRAVITY * dt);
        body.apply_impulse(vec2(-lateral * s, lateral * c), true);

        while let Some(push) = self.pushes.first() {
            if push.step > self.step {
                break;
            }
            let push = self.pushes.remove(0);
            body.apply_impulse(push.impulse, true);
            body.apply_torque_impulse(push.angular, true);
        }

        self.physics.step();
        self.step += 1;
        let v_new = self.true_state_raw().1;
        self.a_forward = (v_new - self.v_forward_prev) / dt;
        self.v_forward_prev = v_new;
    }

    fn true_state_raw(&self) -> (Pose, f64, f64, f64) {
        let body = &self.physics.bodies[self.robot];
        let p = body.translation();
        let theta = body.rotation().angle() as f64;
        let v = body.linvel();
        let (c, s) = (theta.cos(), theta.sin());
        let (vx, vy) = (v.x as f64, v.y as f64);
        (
            Pose {
                x: p.x as f64,
                y: p.y as f64,
                theta,
            },
            vx * c + vy * s,
            -vx * s + vy * c,
            body.angvel() as f64,
        )
    }

    /// The true state, for metrics only.
    pub fn true_state(&self) -> TrueState {
        let (pose, v_forward, v_lateral, omega) = self.true_state_raw();
        TrueState {
            pose,
            v_forward,
            v_lateral,
            omega,
            a_forward: self.a_forward,
        }
    }

    /// Whether the robot touches an obstacle.
    pub fn in_contact(&self) -> bool {
        self.physics
            .narrow_phase
            .contact_pairs_with(self.robot_collider)
            .any(|pair| pair.has_any_active_contact())
    }
}

/// The robot's body and collider, at the start pose.
fn insert_robot(physics: &mut PhysicsWorld, world: &World) -> (RigidBodyHandle, ColliderHandle) {
    let r = &world.spec.robot;
    let start = world.start_pose;
    let body = RigidBodyBuilder::dynamic()
        .translation(vec2(start.x, start.y))
        .rotation(start.theta as f32)
        .additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            r.mass as f32,
            world.yaw_inertia as f32,
        ))
        .can_sleep(false);
    let robot = physics.bodies.insert(body);
    let collider = match r.footprint {
        Footprint::Box { length, width } => {
            ColliderBuilder::cuboid(length as f32 / 2.0, width as f32 / 2.0)
        }
        Footprint::Circle { radius } => ColliderBuilder::ball(radius as f32),
    }
    .density(0.0)
    .friction(BODY_FRICTION);
    let robot_collider = physics
        .colliders
        .insert_with_parent(collider, robot, &mut physics.bodies);
    (robot, robot_collider)
}

/// The obstacles' solids, fixed to the ground.
fn insert_obstacles(physics: &mut PhysicsWorld, world: &World) {
    let ground = physics.bodies.insert(RigidBodyBuilder::fixed());
    for solid in world.spec.obstacles.iter().flat_map(geometry::solids) {
        let builder = match solid {
            Solid::Rectangle {
                centre,
                half,
                angle,
            } => ColliderBuilder::cuboid(half[0] as f32, half[1] as f32)
                .translation(vec2(centre[0], centre[1]))
                .rotation(angle as f32),
            Solid::Disc { centre, radius } => {
                ColliderBuilder::ball(radius as f32).translation(vec2(centre[0], centre[1]))
            }
        };
        physics
            .colliders
            .insert_with_parent(builder, ground, &mut physics.bodies);
    }
}

/// The disturbances the physics applies: friction zones, pushes by
/// physics step, and the actuator delay in steps.
struct Disturbances {
    zones: Vec<(Vec<parry2d::math::Vector>, f64)>,
    pushes: Vec<Push>,
    delay_steps: usize,
}

impl Disturbances {
    fn of(world: &World) -> Self {
        let dt = world.spec.sim.dt;
        let mut zones = Vec::new();
        let mut pushes = Vec::new();
        let mut delay_steps = 0;
        for d in &world.spec.disturbances {
            match d {
                DisturbanceSpec::FrictionZone { polygon, friction } => zones.push((
                    polygon
                        .iter()
                        .map(|p| parry2d::math::Vector::new(p[0] as f32, p[1] as f32))
                        .collect(),
                    *friction,
                )),
                DisturbanceSpec::Impulse {
                    time,
                    impulse,
                    angular,
                } => pushes.push(Push {
                    step: (time / dt).round() as u64,
                    impulse: vec2(impulse[0], impulse[1]),
                    angular: *angular as f32,
                }),
                DisturbanceSpec::ActuatorDelay { delay } => {
                    delay_steps = (delay / dt).round() as usize
                }
                DisturbanceSpec::SensorNoise(_) => {}
            }
        }
        pushes.sort_by_key(|p| p.step);
        Disturbances {
            zones,
            pushes,
            delay_steps,
        }
    }
}
