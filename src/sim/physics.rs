//! The simulated field on `rapier2d-f64` (top-down, no gravity, `enhanced-determinism`):
//! robots as 90 mm discs cut flat at the dribbler with a low-restitution front plate, the ball
//! as a 21.5 mm disc with continuous collision detection, and the field walls and goals as
//! fixed boxes. Each physics step the drive forces, the dribbler grip and the kicker act
//! (`motion`, `dribbler`, `kicker`), the engine resolves contacts, and the ball's ground
//! friction (`ball`) is applied. Lock-step: time moves only in [`Simulator::step_frame`].

use std::collections::BTreeMap;

use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;
use rapier2d_f64::math::{Pose, Vector as RVec};
use rapier2d_f64::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, MassProperties, PhysicsWorld,
    RigidBodyBuilder, RigidBodyHandle,
};

use super::ball::BallFriction;
use super::dribbler::{self, Contact};
use super::kicker::{self, Body, KickNoise};
use super::motion::{self, SetPoint};
use super::params::{RobotParams, SimParams};
use super::scenario::Teleport;
use crate::executor::{RobotCommand, RobotFeedback};
use crate::world::{BallState, Frame, Geometry, RefereeState, RobotKey, RobotState, Team};

/// Points on the robot's round hull polygon. 24: the chord error of a 90 mm circle is then
/// 0.8 mm, under the ball's vision noise.
const HULL_SEGMENTS: usize = 24;
/// Thickness (m) of the front plate that sticks out of the hull's flat face. 2 mm.
const PLATE_THICKNESS_M: f64 = 0.002;
/// Wall thickness (m) of the field boundary and the goals. 0.02: the goal walls by the rules;
/// the boundary walls are thickened inward-free (they only need to be solid).
const WALL_THICKNESS_M: f64 = 0.02;

/// Counters of what the simulator refused or did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct SimStats {
    /// Commands for robots that are not on the field.
    pub unknown_robot_commands: u64,
    /// Commands in a form the simulator does not take (wheel velocities).
    pub unsupported_commands: u64,
    /// Kicks fired.
    pub kicks: u64,
}

/// A kick the kicker fired during the last frame: the true event, not a detection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimKick {
    pub robot: RobotKey,
    /// Simulated time of the physics step that fired it (s).
    pub t_s: f64,
    /// The ball's velocity the kick gave it (m/s, field frame).
    pub vel: Vector2<f64>,
}

#[derive(Debug)]
struct Robot {
    key: RobotKey,
    body: RigidBodyHandle,
    command: RobotCommand,
    set_point: SetPoint,
    last_kick_s: f64,
    /// Acceleration over the last step (field frame), for the dribbler's point acceleration.
    accel: Vector2<f64>,
    alpha: f64,
}

/// The simulated field.
pub struct Simulator {
    params: SimParams,
    /// Each team's drive constants (set-point clamp, actuation noise, drive force):
    /// `params.robot` unless [`Simulator::set_team_drive`] gave a team its own.
    drives: BTreeMap<Team, RobotParams>,
    geometry: Geometry,
    world: PhysicsWorld,
    ball: RigidBodyHandle,
    ball_collider: ColliderHandle,
    ball_friction: BallFriction,
    robots: Vec<Robot>,
    rng: Pcg64,
    time_s: f64,
    stats: SimStats,
    /// Robots whose body was in contact with the ball in any step of the last frame.
    touches: Vec<RobotKey>,
    /// Kicks fired in the last frame.
    kicks: Vec<SimKick>,
}

impl std::fmt::Debug for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulator")
            .field("time_s", &self.time_s)
            .field("robots", &self.robots.len())
            .field("stats", &self.stats)
            .finish()
    }
}

fn rvec(v: Vector2<f64>) -> RVec {
    RVec::new(v.x, v.y)
}

fn nvec(v: RVec) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

impl Simulator {
    /// An empty field (ball at the centre, no robots); `seed` drives all noise.
    pub fn new(params: SimParams, geometry: Geometry, seed: u64) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = RVec::ZERO;
        world.integration_parameters.dt = params.step_s();
        let ball_params = &params.ball;
        let ball_body = RigidBodyBuilder::dynamic()
            .ccd_enabled(true)
            .lock_rotations()
            .can_sleep(false);
        // The ball's coefficients multiply the other's: ball–X contacts take X's restitution
        // and X's friction (the ball's ground friction is the two-phase model, applied apart).
        // The front plate's friction is the bar's μ_bar, so a ball squeezed between two robots
        // is held across the bar by μ_bar times the real squeeze force, as a rubber bar holds
        // it; with frictionless contacts any small wedge between the two fronts squirted the
        // ball out at twice the closing speed.
        let ball_collider = ColliderBuilder::ball(ball_params.radius_m)
            .mass(ball_params.mass_kg)
            .friction(1.0)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .restitution(1.0)
            .restitution_combine_rule(CoefficientCombineRule::Multiply);
        let (ball, ball_collider) = world.insert(ball_body, ball_collider);
        add_walls(&mut world, &geometry, ball_params.wall_restitution);
        let ball_friction = BallFriction::launched(ball_params, 0.0);
        let drives = [Team::Yellow, Team::Blue]
            .into_iter()
            .map(|team| (team, params.robot.clone()))
            .collect();
        Simulator {
            params,
            drives,
            geometry,
            world,
            ball,
            ball_collider,
            ball_friction,
            robots: Vec::new(),
            rng: Pcg64::seed_from_u64(seed),
            time_s: 0.0,
            stats: SimStats::default(),
            touches: Vec::new(),
            kicks: Vec::new(),
        }
    }

    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Gives `team`'s robots their own drive constants (free play with a faster team): the
    /// speed clamp of the set-point, the actuation noise and the drive's acceleration limits
    /// come from `robot`; the body, dribbler and kicker keep `params.robot`.
    pub fn set_team_drive(&mut self, team: Team, robot: RobotParams) {
        self.drives.insert(team, robot);
    }

    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Simulated time (s) since the simulator was made.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    pub fn stats(&self) -> SimStats {
        self.stats
    }

    /// The robots whose body (hull or front plate) touched the ball in any physics step of the
    /// last [`Simulator::step_frame`], in (team, id) order: the engine's contacts, so a touch
    /// between two vision frames is not missed.
    pub fn touches(&self) -> &[RobotKey] {
        &self.touches
    }

    /// The kicks fired in the last [`Simulator::step_frame`].
    pub fn kicks(&self) -> &[SimKick] {
        &self.kicks
    }

    /// Places the ball and robots; robots not named keep their place, robots marked absent
    /// leave the field.
    pub fn apply(&mut self, teleport: &Teleport) {
        if let Some(ball) = &teleport.ball {
            let body = &mut self.world.bodies[self.ball];
            body.set_translation(rvec(ball.pos), true);
            body.set_linvel(rvec(ball.vel), true);
            self.ball_friction = BallFriction::launched(&self.params.ball, ball.vel.norm());
        }
        for placement in &teleport.robots {
            let index = self.robots.binary_search_by(|r| r.key.cmp(&placement.key));
            match (index, placement.present) {
                (Ok(i), true) => {
                    let body = &mut self.world.bodies[self.robots[i].body];
                    body.set_position(Pose::new(rvec(placement.pos), placement.theta_rad), true);
                    body.set_linvel(rvec(placement.vel), true);
                    body.set_angvel(0.0, true);
                    self.robots[i].command = RobotCommand::stop(placement.key);
                    self.robots[i].set_point = SetPoint::default();
                }
                (Ok(i), false) => {
                    let robot = self.robots.remove(i);
                    self.world.remove_body(robot.body);
                }
                (Err(i), true) => {
                    let body = self.add_robot_body(placement.pos, placement.theta_rad);
                    self.world.bodies[body].set_linvel(rvec(placement.vel), true);
                    self.robots.insert(
                        i,
                        Robot {
                            key: placement.key,
                            body,
                            command: RobotCommand::stop(placement.key),
                            set_point: SetPoint::default(),
                            last_kick_s: f64::NEG_INFINITY,
                            accel: Vector2::zeros(),
                            alpha: 0.0,
                        },
                    );
                }
                (Err(_), false) => {}
            }
        }
    }

    fn add_robot_body(&mut self, pos: Vector2<f64>, theta: f64) -> RigidBodyHandle {
        let robot = &self.params.robot;
        let r = robot.radius_m;
        let face = robot.center_to_dribbler_m - PLATE_THICKNESS_M;
        // The arc from one corner of the flat face around the back to the other.
        let corner = (face / r).acos();
        let mut points = Vec::with_capacity(HULL_SEGMENTS + 1);
        for i in 0..=HULL_SEGMENTS {
            let a = corner
                + (2.0 * std::f64::consts::PI - 2.0 * corner) * i as f64 / HULL_SEGMENTS as f64;
            points.push(RVec::new(r * a.cos(), r * a.sin()));
        }
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::new(rvec(pos), theta))
            .can_sleep(false);
        // Mass and inertia set explicitly (a uniform disc), so the drive's torque law and the
        // body agree.
        let hull = ColliderBuilder::convex_hull(&points)
            .expect("a circle cut by a chord is a convex polygon")
            .mass_properties(MassProperties::new(
                RVec::ZERO,
                robot.mass_kg,
                robot.inertia_kgm2(),
            ))
            .friction(robot.hull_friction)
            .restitution(robot.hull_restitution)
            .restitution_combine_rule(CoefficientCombineRule::Multiply);
        let (handle, _) = self.world.insert(body, hull);
        let half_width = (r * r - face * face).sqrt();
        let plate = ColliderBuilder::cuboid(0.5 * PLATE_THICKNESS_M, half_width)
            .translation(RVec::new(face + 0.5 * PLATE_THICKNESS_M, 0.0))
            .density(0.0)
            .friction(robot.dribbler_friction)
            .restitution(robot.front_restitution)
            .restitution_combine_rule(CoefficientCombineRule::Multiply);
        self.world
            .colliders
            .insert_with_parent(plate, handle, &mut self.world.bodies);
        handle
    }

    /// Takes the commands for the next frame and simulates one frame (1 / vision rate).
    pub fn step_frame(&mut self, commands: &[RobotCommand]) {
        self.touches.clear();
        self.kicks.clear();
        for command in commands {
            let Ok(i) = self.robots.binary_search_by(|r| r.key.cmp(&command.robot)) else {
                self.stats.unknown_robot_commands += 1;
                continue;
            };
            let theta = self.world.bodies[self.robots[i].body].rotation().angle();
            let drive = &self.drives[&command.robot.team];
            let set_point = match motion::set_point(drive, &command.motion, theta) {
                Some(sp) => sp,
                None => {
                    self.stats.unsupported_commands += 1;
                    SetPoint::default()
                }
            };
            let normals = [self.normal(), self.normal(), self.normal()];
            let drive = &self.drives[&command.robot.team];
            self.robots[i].set_point = motion::with_noise(drive, set_point, normals);
            self.robots[i].command = *command;
        }
        for _ in 0..self.params.substeps.max(1) {
            self.step();
        }
    }

    fn normal(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
    }

    fn body(&self, handle: RigidBodyHandle) -> Body {
        let b = &self.world.bodies[handle];
        Body {
            pos: nvec(b.translation()),
            theta_rad: b.rotation().angle(),
            vel: nvec(b.linvel()),
            omega_radps: b.angvel(),
        }
    }

    fn ball_pos_vel(&self) -> (Vector2<f64>, Vector2<f64>) {
        let b = &self.world.bodies[self.ball];
        (nvec(b.translation()), nvec(b.linvel()))
    }

    fn step(&mut self) {
        let dt = self.params.step_s();
        let robot_params = self.params.robot.clone();
        let ball_radius = self.params.ball.radius_m;
        let ball_mass = self.params.ball.mass_kg;
        let mut before = Vec::with_capacity(self.robots.len());
        let mut held = false;
        for i in 0..self.robots.len() {
            let body = self.body(self.robots[i].body);
            before.push(body);
            let (mut force, mut torque) = motion::drive(
                &self.drives[&self.robots[i].key.team],
                &self.robots[i].set_point,
                body.vel,
                body.omega_radps,
                dt,
            );
            let (ball_pos, ball_vel) = self.ball_pos_vel();
            let command = self.robots[i].command;
            // Kicker first: a kick leaves the bar at once.
            let charged =
                self.time_s - self.robots[i].last_kick_s >= robot_params.kicker_recharge_s;
            if command.kick_speed_mps > 0.0 && charged {
                let noise = KickNoise {
                    speed_rel: robot_params.kick_speed_noise_rel * self.normal(),
                    direction_rad: robot_params.kick_direction_noise_rad * self.normal(),
                };
                if let Some(v) = kicker::kick(
                    &robot_params,
                    ball_radius,
                    &body,
                    ball_pos,
                    command.kick_speed_mps,
                    charged,
                    noise,
                ) {
                    self.world.bodies[self.ball].set_linvel(rvec(v), true);
                    self.ball_friction = BallFriction::launched(&self.params.ball, v.norm());
                    self.robots[i].last_kick_s = self.time_s;
                    self.stats.kicks += 1;
                    self.kicks.push(SimKick {
                        robot: self.robots[i].key,
                        t_s: self.time_s,
                        vel: v,
                    });
                    apply_drive(&mut self.world, self.robots[i].body, force, torque);
                    continue;
                }
            }
            let grip = dribbler::grip(&robot_params, command.dribbler_speed_rpm);
            let r = ball_pos - body.pos;
            let point_accel = self.robots[i].accel + self.robots[i].alpha * Vector2::new(-r.y, r.x)
                - body.omega_radps * body.omega_radps * r;
            let contact = Contact {
                pos: body.to_local(ball_pos),
                rel_vel: body.vector_to_local(ball_vel - body.point_velocity(ball_pos)),
                point_accel: body.vector_to_local(point_accel),
            };
            if let Some(local) =
                dribbler::force(&robot_params, ball_radius, ball_mass, grip, &contact)
            {
                let f = body.to_field(local);
                held = true;
                self.world.bodies[self.ball].add_force(rvec(f), true);
                // The reaction acts on the robot at the ball.
                force -= f;
                torque -= r.x * f.y - r.y * f.x;
            }
            apply_drive(&mut self.world, self.robots[i].body, force, torque);
        }
        self.world.step();
        self.record_touches();
        for (robot, b) in self.robots.iter_mut().zip(&before) {
            let body = &mut self.world.bodies[robot.body];
            robot.accel = (nvec(body.linvel()) - b.vel) / dt;
            robot.alpha = (body.angvel() - b.omega_radps) / dt;
            body.reset_forces(false);
            body.reset_torques(false);
        }
        let ball = &mut self.world.bodies[self.ball];
        let vel = self
            .ball_friction
            .apply(&self.params.ball, nvec(ball.linvel()), dt, held);
        ball.set_linvel(rvec(vel), true);
        ball.reset_forces(false);
        self.time_s += dt;
    }

    /// Adds the robots in contact with the ball after this step to [`Simulator::touches`].
    fn record_touches(&mut self) {
        let world = &self.world;
        for pair in world.contact_pairs_with(self.ball_collider) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let other = if pair.collider1 == self.ball_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            let Some(body) = world.colliders.get(other).and_then(|c| c.parent()) else {
                continue;
            };
            if let Some(robot) = self.robots.iter().find(|r| r.body == body)
                && let Err(i) = self.touches.binary_search(&robot.key)
            {
                self.touches.insert(i, robot.key);
            }
        }
    }

    /// The true state as a frame (no noise), for judging episodes and for tests.
    pub fn truth_frame(&self, referee: &RefereeState) -> Frame {
        let (pos, vel) = self.ball_pos_vel();
        let robots = self
            .robots
            .iter()
            .map(|r| {
                let b = self.body(r.body);
                RobotState {
                    key: r.key,
                    pos: b.pos,
                    theta_rad: crate::world::units::wrap_angle(b.theta_rad),
                    vel: b.vel,
                    omega_radps: b.omega_radps,
                    visible: true,
                }
            })
            .collect();
        Frame {
            log_time_ns: (self.time_s * 1e9).round() as i64,
            t_s: self.time_s,
            ball: Some(BallState {
                pos,
                vel,
                height_m: Some(0.0),
                apex_m: None,
                visible: true,
            }),
            robots,
            referee: referee.clone(),
            geometry: self.geometry,
        }
    }

    /// What each robot's dribbler reports: whether the ball touches the bar.
    pub fn feedback(&self) -> Vec<RobotFeedback> {
        let (ball_pos, _) = self.ball_pos_vel();
        self.robots
            .iter()
            .map(|r| {
                let body = self.body(r.body);
                RobotFeedback {
                    robot: r.key,
                    dribbler_ball_contact: Some(dribbler::on_bar(
                        &self.params.robot,
                        self.params.ball.radius_m,
                        body.to_local(ball_pos),
                    )),
                }
            })
            .collect()
    }
}

fn apply_drive(
    world: &mut PhysicsWorld,
    handle: RigidBodyHandle,
    force: Vector2<f64>,
    torque: f64,
) {
    let body = &mut world.bodies[handle];
    body.add_force(rvec(force), true);
    body.add_torque(torque, true);
}

/// Field boundary walls (at the outer edge of the run-off area) and the two goals (back wall
/// and side walls, open toward the field).
fn add_walls(world: &mut PhysicsWorld, g: &Geometry, restitution: f64) {
    let t = WALL_THICKNESS_M;
    let half_l = 0.5 * g.field_length_m;
    let half_w = 0.5 * g.field_width_m;
    let outer_x = half_l + g.boundary_width_m;
    let outer_y = half_w + g.boundary_width_m;
    let mut boxes = vec![
        // (centre x, centre y, half x, half y)
        (0.0, outer_y + 0.5 * t, outer_x + t, 0.5 * t),
        (0.0, -outer_y - 0.5 * t, outer_x + t, 0.5 * t),
        (outer_x + 0.5 * t, 0.0, 0.5 * t, outer_y + t),
        (-outer_x - 0.5 * t, 0.0, 0.5 * t, outer_y + t),
    ];
    let half_goal = 0.5 * g.goal_width_m;
    for side in [-1.0, 1.0] {
        let back = side * (half_l + g.goal_depth_m + 0.5 * t);
        boxes.push((back, 0.0, 0.5 * t, half_goal + t));
        let mid = side * (half_l + 0.5 * g.goal_depth_m);
        boxes.push((mid, half_goal + 0.5 * t, 0.5 * g.goal_depth_m, 0.5 * t));
        boxes.push((mid, -half_goal - 0.5 * t, 0.5 * g.goal_depth_m, 0.5 * t));
    }
    for (x, y, hx, hy) in boxes {
        let collider = ColliderBuilder::cuboid(hx, hy)
            .translation(RVec::new(x, y))
            .friction(0.3)
            .restitution(restitution);
        world.colliders.insert(collider);
    }
}
