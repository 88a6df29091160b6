//! The fake simulator's world: a tiny kinematic model, deliberately simpler than `sim`. Robots
//! follow their commanded velocity under grSim's default speed and acceleration limits; the
//! ball rolls with a constant deceleration, bounces off a robot's front sphere and the field
//! boundary, sticks to a running dribbler (grSim's glue model) and leaves a kicker at the
//! commanded speed (capped at the rules' 6.5 m/s). No robot–robot collisions, no noise.
//! Constants are grSim's defaults (`shared/simulators.md` §1.1) unless a comment says otherwise.

use nalgebra::{Rotation2, Vector2};

use crate::proto;
use crate::world::geometry::Division;
use crate::world::units::wrap_angle;
use crate::world::{Geometry, RobotKey, Team};

/// The world's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FakeParams {
    /// Robot radius (m): 0.09, grSim's chassis and the rules' maximum.
    pub robot_radius_m: f64,
    /// Centre to the kicker face (m): grSim's `CenterFromKicker` 0.073; the ball collides with a
    /// sphere of this radius, as in grSim.
    pub center_to_dribbler_m: f64,
    /// Ball radius (m): 0.0215 (rules: 43 mm diameter).
    pub ball_radius_m: f64,
    /// Rolling deceleration (m/s²): grSim's `BallFriction` 0.05 × g = 0.49; the ER-Force
    /// simulator applies the same 0.49.
    pub ball_decel_mps2: f64,
    /// Speed limit (m/s): grSim's `VelAbsoluteMax` 5.
    pub max_speed_mps: f64,
    /// Acceleration limit (m/s²): grSim's speed-up and brake limit 4.
    pub max_acc_mps2: f64,
    /// Angular speed limit (rad/s): grSim's `VelAngularMax` 20.
    pub max_omega_radps: f64,
    /// Angular acceleration limit (rad/s²): grSim's 50.
    pub max_alpha_radps2: f64,
    /// Kick speed cap (m/s): the rules' 6.5 m/s ball speed limit.
    pub max_kick_mps: f64,
    /// How far beyond touching the kicker face the ball still counts as on the dribbler (m):
    /// grSim's 2 × 5 mm kicker-box thickness.
    pub contact_depth_m: f64,
    /// Half the dribbler width (m): grSim's 80 mm kicker box, ±40 mm.
    pub contact_half_width_m: f64,
    /// A robot that hears nothing for this long stops (s): grSim's 1 s.
    pub command_timeout_s: f64,
    /// Restitution of the ball on robots and walls: grSim's ball bounce 0.5.
    pub restitution: f64,
}

impl Default for FakeParams {
    fn default() -> Self {
        FakeParams {
            robot_radius_m: 0.09,
            center_to_dribbler_m: 0.073,
            ball_radius_m: 0.0215,
            ball_decel_mps2: 0.49,
            max_speed_mps: 5.0,
            max_acc_mps2: 4.0,
            max_omega_radps: 20.0,
            max_alpha_radps2: 50.0,
            max_kick_mps: 6.5,
            contact_depth_m: 0.01,
            contact_half_width_m: 0.04,
            command_timeout_s: 1.0,
            restitution: 0.5,
        }
    }
}

/// A robot's latest command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Order {
    /// Desired velocity in the field frame (m/s) and angular velocity (rad/s).
    pub vel: Vector2<f64>,
    pub omega_radps: f64,
    /// Local velocity, re-rotated each step (so a turning robot keeps moving "forward").
    pub local: Option<Vector2<f64>>,
    pub kick_speed_mps: f64,
    pub dribbler_on: bool,
    /// World time it arrived (s).
    pub at_s: f64,
}

/// One robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FakeRobot {
    pub key: RobotKey,
    pub pos: Vector2<f64>,
    pub theta_rad: f64,
    pub vel: Vector2<f64>,
    pub omega_radps: f64,
    pub order: Option<Order>,
}

/// The ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FakeBall {
    pub pos: Vector2<f64>,
    pub vel: Vector2<f64>,
}

/// The whole world.
#[derive(Clone, Debug, PartialEq)]
pub struct FakeWorld {
    pub params: FakeParams,
    pub geometry: Geometry,
    /// World time since the start (s).
    pub t_s: f64,
    /// Robots sorted by key.
    pub robots: Vec<FakeRobot>,
    pub ball: FakeBall,
    /// Kicks fired so far.
    pub kicks: u64,
}

/// Integration step (s): 5 ms, the ER-Force simulator's sub-step.
pub const STEP_S: f64 = 0.005;

impl FakeWorld {
    /// An empty Division B field with the ball at the centre.
    pub fn new(params: FakeParams) -> FakeWorld {
        FakeWorld {
            params,
            geometry: Division::B.geometry(),
            t_s: 0.0,
            robots: Vec::new(),
            ball: FakeBall {
                pos: Vector2::zeros(),
                vel: Vector2::zeros(),
            },
            kicks: 0,
        }
    }

    pub fn robot(&self, key: RobotKey) -> Option<&FakeRobot> {
        self.robots.iter().find(|r| r.key == key)
    }

    /// Puts a robot at rest at a place (adding it if new).
    pub fn place_robot(&mut self, key: RobotKey, pos: Vector2<f64>, theta_rad: f64) {
        let robot = FakeRobot {
            key,
            pos,
            theta_rad: wrap_angle(theta_rad),
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            order: None,
        };
        match self.robots.binary_search_by(|r| r.key.cmp(&key)) {
            Ok(i) => self.robots[i] = robot,
            Err(i) => self.robots.insert(i, robot),
        }
    }

    pub fn remove_robot(&mut self, key: RobotKey) {
        self.robots.retain(|r| r.key != key);
    }

    /// Takes a command; `Err` with the reason when it cannot be followed.
    pub fn command(&mut self, team: Team, command: &proto::RobotCommand) -> Result<(), String> {
        use proto::robot_move_command::Command;
        let id = command.id.ok_or("a robot command without id")?;
        let t_s = self.t_s;
        let robot = self
            .robots
            .iter_mut()
            .find(|r| r.key == RobotKey { team, id })
            .ok_or_else(|| format!("robot {} {id} is not on the field", team.name()))?;
        let (local, vel, omega) = match command
            .move_command
            .as_ref()
            .and_then(|m| m.command.as_ref())
        {
            None => (None, Vector2::zeros(), 0.0),
            Some(Command::LocalVelocity(v)) => {
                let local = Vector2::new(f64::from(v.forward()), f64::from(v.left()));
                (
                    Some(local),
                    Rotation2::new(robot.theta_rad) * local,
                    f64::from(v.angular()),
                )
            }
            Some(Command::GlobalVelocity(v)) => (
                None,
                Vector2::new(f64::from(v.x()), f64::from(v.y())),
                f64::from(v.angular()),
            ),
            // As the ER-Force simulator: only velocities are understood.
            Some(Command::WheelVelocity(_)) => {
                return Err("wheel velocities are not supported".into());
            }
        };
        let finite = vel.iter().all(|v| v.is_finite()) && omega.is_finite();
        if !finite {
            return Err("a non-finite velocity".into());
        }
        robot.order = Some(Order {
            vel,
            omega_radps: omega,
            local,
            kick_speed_mps: f64::from(command.kick_speed()).max(0.0),
            dribbler_on: command.dribbler_speed() > 0.0,
            at_s: t_s,
        });
        Ok(())
    }

    /// The ball in the robot's frame: (distance ahead of the centre, to the left).
    fn ball_local(&self, robot: &FakeRobot) -> Vector2<f64> {
        Rotation2::new(-robot.theta_rad) * (self.ball.pos - robot.pos)
    }

    /// Whether the ball touches a robot's dribbler (grSim's "touching" test).
    pub fn ball_on_dribbler(&self, robot: &FakeRobot) -> bool {
        let p = &self.params;
        let local = self.ball_local(robot);
        let face = p.center_to_dribbler_m + p.ball_radius_m;
        local.x >= face - p.contact_depth_m
            && local.x <= face + p.contact_depth_m
            && local.y.abs() < p.contact_half_width_m
    }

    /// Advances the world by `dt` seconds in [`STEP_S`] steps.
    pub fn advance(&mut self, dt: f64) {
        let end = self.t_s + dt.max(0.0);
        while self.t_s + 1e-12 < end {
            let h = STEP_S.min(end - self.t_s);
            self.step(h);
            self.t_s += h;
        }
    }

    fn step(&mut self, h: f64) {
        let p = self.params;
        let t_s = self.t_s;
        for robot in &mut self.robots {
            let order = robot.order.filter(|o| t_s - o.at_s <= p.command_timeout_s);
            let (want, want_omega) = match order {
                Some(o) => (
                    o.local
                        .map_or(o.vel, |l| Rotation2::new(robot.theta_rad) * l),
                    o.omega_radps,
                ),
                None => (Vector2::zeros(), 0.0),
            };
            let want = cap(want, p.max_speed_mps);
            robot.vel += cap(want - robot.vel, p.max_acc_mps2 * h);
            let want_omega = want_omega.clamp(-p.max_omega_radps, p.max_omega_radps);
            robot.omega_radps += (want_omega - robot.omega_radps)
                .clamp(-p.max_alpha_radps2 * h, p.max_alpha_radps2 * h);
            robot.pos += robot.vel * h;
            robot.theta_rad = wrap_angle(robot.theta_rad + robot.omega_radps * h);
        }
        self.step_ball(h);
    }

    fn step_ball(&mut self, h: f64) {
        let p = self.params;
        let t_s = self.t_s;
        let holder = self.robots.iter().copied().find(|r| {
            self.ball_on_dribbler(r)
                && r.order.is_some_and(|o| {
                    t_s - o.at_s <= p.command_timeout_s && (o.dribbler_on || o.kick_speed_mps > 0.0)
                })
        });
        if let Some(robot) = holder {
            let order = robot.order.expect("the holder has an order");
            let heading = Vector2::new(robot.theta_rad.cos(), robot.theta_rad.sin());
            let arm = heading * (p.center_to_dribbler_m + p.ball_radius_m);
            if order.kick_speed_mps > 0.0 {
                self.ball.pos = robot.pos + arm;
                self.ball.vel = robot.vel + heading * order.kick_speed_mps.min(p.max_kick_mps);
                self.kicks += 1;
                // Disarm: one kick per command, as a kicker needs recharging.
                if let Some(o) = self
                    .robots
                    .iter_mut()
                    .find(|r| r.key == robot.key)
                    .and_then(|r| r.order.as_mut())
                {
                    o.kick_speed_mps = 0.0;
                }
            } else {
                // Glued to the dribbler, moving with the robot (grSim's hinge joint).
                self.ball.pos = robot.pos + arm;
                self.ball.vel = robot.vel + Vector2::new(-arm.y, arm.x) * robot.omega_radps;
                return;
            }
        }
        let speed = self.ball.vel.norm();
        if speed > 0.0 {
            let slower = (speed - p.ball_decel_mps2 * h).max(0.0);
            self.ball.vel *= slower / speed;
        }
        self.ball.pos += self.ball.vel * h;
        for robot in &self.robots {
            let reach = p.center_to_dribbler_m + p.ball_radius_m;
            let offset = self.ball.pos - robot.pos;
            let dist = offset.norm();
            if dist >= reach || dist == 0.0 {
                continue;
            }
            let normal = offset / dist;
            self.ball.pos = robot.pos + normal * reach;
            let relative = self.ball.vel - robot.vel;
            let into = relative.dot(&normal);
            if into < 0.0 {
                self.ball.vel -= normal * into * (1.0 + p.restitution);
            }
        }
        let g = &self.geometry;
        let half = Vector2::new(
            g.field_length_m / 2.0 + g.boundary_width_m - p.ball_radius_m,
            g.field_width_m / 2.0 + g.boundary_width_m - p.ball_radius_m,
        );
        for axis in 0..2 {
            if self.ball.pos[axis].abs() > half[axis] {
                self.ball.pos[axis] = half[axis].copysign(self.ball.pos[axis]);
                self.ball.vel[axis] *= -p.restitution;
            }
        }
    }

    /// The camera's view: one detection frame in millimetres, as ssl-vision and the
    /// simulators send it.
    pub fn detection(&self, frame_number: u32, t_capture_s: f64) -> proto::SslDetectionFrame {
        let robot = |r: &FakeRobot| proto::SslDetectionRobot {
            confidence: Some(1.0),
            robot_id: Some(r.key.id),
            x: Some((r.pos.x * 1e3) as f32),
            y: Some((r.pos.y * 1e3) as f32),
            orientation: Some(r.theta_rad as f32),
            pixel_x: Some(0.0),
            pixel_y: Some(0.0),
            height: Some(150.0),
        };
        let team = |team: Team| {
            self.robots
                .iter()
                .filter(|r| r.key.team == team)
                .map(robot)
                .collect()
        };
        proto::SslDetectionFrame {
            frame_number: Some(frame_number),
            t_capture: Some(t_capture_s),
            t_sent: Some(t_capture_s),
            t_capture_camera: None,
            camera_id: Some(0),
            balls: vec![proto::SslDetectionBall {
                confidence: Some(1.0),
                area: None,
                x: Some((self.ball.pos.x * 1e3) as f32),
                y: Some((self.ball.pos.y * 1e3) as f32),
                z: Some(0.0),
                pixel_x: Some(0.0),
                pixel_y: Some(0.0),
            }],
            robots_yellow: team(Team::Yellow),
            robots_blue: team(Team::Blue),
        }
    }

    /// The field as a geometry packet (mm).
    pub fn geometry_packet(&self) -> proto::SslGeometryData {
        let g = &self.geometry;
        let mm = |m: f64| Some((m * 1e3).round() as i32);
        proto::SslGeometryData {
            field: Some(proto::SslGeometryFieldSize {
                field_length: mm(g.field_length_m),
                field_width: mm(g.field_width_m),
                goal_width: mm(g.goal_width_m),
                goal_depth: mm(g.goal_depth_m),
                boundary_width: mm(g.boundary_width_m),
                penalty_area_depth: mm(g.penalty_area_depth_m),
                penalty_area_width: mm(g.penalty_area_width_m),
                ball_radius: Some((g.ball_radius_m * 1e3) as f32),
                max_robot_radius: Some((g.max_robot_radius_m * 1e3) as f32),
                ..Default::default()
            }),
            calib: Vec::new(),
            models: None,
        }
    }
}

/// `v` shortened to at most `max`.
fn cap(v: Vector2<f64>, max: f64) -> Vector2<f64> {
    let n = v.norm();
    if n > max && n > 0.0 { v * (max / n) } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::{Motion, RobotCommand};
    use std::f64::consts::PI;

    const BLUE_0: RobotKey = RobotKey {
        team: Team::Blue,
        id: 0,
    };

    fn local(forward: f64, left: f64, angular: f64) -> proto::RobotCommand {
        RobotCommand {
            motion: Motion::Local {
                forward_mps: forward,
                left_mps: left,
                angular_radps: angular,
            },
            ..RobotCommand::stop(BLUE_0)
        }
        .to_proto()
    }

    #[test]
    fn a_robot_accelerates_at_the_limit_and_cruises() {
        let mut world = FakeWorld::new(FakeParams::default());
        world.place_robot(BLUE_0, Vector2::zeros(), PI / 2.0);
        world.command(Team::Blue, &local(2.0, 0.0, 0.0)).unwrap();
        // 4 m/s² reaches 2 m/s after 0.5 s, covering 0.5 m; then 0.5 s at 2 m/s adds 1 m.
        world.advance(1.0);
        let robot = world.robot(BLUE_0).unwrap();
        assert!(
            (robot.vel - Vector2::new(0.0, 2.0)).norm() < 1e-9,
            "{:?}",
            robot.vel
        );
        // Semi-implicit Euler moves with the new velocity, ahead of the exact path by
        // a·h·t/2 = 4 × 0.005 × 0.5 / 2 = 5 mm over the acceleration phase.
        let euler_lead = 0.5 * 4.0 * STEP_S * 0.5;
        assert!(
            (robot.pos - Vector2::new(0.0, 1.5)).norm() <= euler_lead + 1e-9,
            "{:?}",
            robot.pos
        );
    }

    #[test]
    fn a_silent_robot_stops_after_the_timeout() {
        let mut world = FakeWorld::new(FakeParams::default());
        world.place_robot(BLUE_0, Vector2::zeros(), 0.0);
        world.command(Team::Blue, &local(1.0, 0.0, 0.0)).unwrap();
        world.advance(1.0);
        assert!((world.robot(BLUE_0).unwrap().vel.x - 1.0).abs() < 1e-9);
        // 1 s after the command it is dropped; braking at 4 m/s² takes 0.25 s.
        world.advance(0.3);
        assert_eq!(world.robot(BLUE_0).unwrap().vel, Vector2::zeros());
    }

    #[test]
    fn the_ball_rolls_with_constant_deceleration() {
        let mut world = FakeWorld::new(FakeParams::default());
        world.ball.vel = Vector2::new(0.98, 0.0);
        // v = 0.98 − 0.49 t stops at t = 2 s after 0.98 m.
        world.advance(3.0);
        assert_eq!(world.ball.vel, Vector2::zeros());
        assert!(
            (world.ball.pos.x - 0.98).abs() < 0.005,
            "{}",
            world.ball.pos.x
        );
    }

    #[test]
    fn dribbling_holds_and_kicking_fires_at_the_capped_speed() {
        let mut world = FakeWorld::new(FakeParams::default());
        world.place_robot(BLUE_0, Vector2::zeros(), 0.0);
        world.ball.pos = Vector2::new(0.0945, 0.0);
        assert!(world.ball_on_dribbler(world.robot(BLUE_0).unwrap()));
        let mut dribble = local(0.0, 0.0, 2.0);
        dribble.dribbler_speed = Some(1000.0);
        world.command(Team::Blue, &dribble).unwrap();
        world.advance(0.5);
        let robot = *world.robot(BLUE_0).unwrap();
        assert!(robot.theta_rad > 0.5, "turned {}", robot.theta_rad);
        assert!(
            world.ball_on_dribbler(&robot),
            "the ball stays on the dribbler"
        );
        let mut kick = local(0.0, 0.0, 0.0);
        kick.kick_speed = Some(8.0);
        world.command(Team::Blue, &kick).unwrap();
        world.advance(STEP_S);
        assert_eq!(world.kicks, 1);
        let speed = world.ball.vel.norm();
        // Capped at 6.5 m/s plus the turning robot's residual speed at the ball, minus one step
        // of rolling deceleration.
        assert!((speed - 6.5).abs() < 0.2, "{speed}");
        let direction = world.ball.vel.y.atan2(world.ball.vel.x);
        assert!((direction - robot.theta_rad).abs() < 0.1);
    }

    #[test]
    fn a_ball_rolling_into_a_robot_bounces_back() {
        let mut world = FakeWorld::new(FakeParams::default());
        world.place_robot(BLUE_0, Vector2::new(1.0, 0.0), PI);
        world.ball.pos = Vector2::new(0.5, 0.0);
        world.ball.vel = Vector2::new(2.0, 0.0);
        world.advance(0.5);
        assert!(world.ball.vel.x < 0.0, "{:?}", world.ball.vel);
        assert!(world.ball.pos.x < 1.0 - 0.0945 + 1e-9);
    }

    #[test]
    fn refused_commands_say_why() {
        let mut world = FakeWorld::new(FakeParams::default());
        assert!(
            world
                .command(Team::Blue, &local(1.0, 0.0, 0.0))
                .unwrap_err()
                .contains("not on the field")
        );
        world.place_robot(BLUE_0, Vector2::zeros(), 0.0);
        let wheels = RobotCommand {
            motion: Motion::Wheels {
                front_right_mps: 1.0,
                back_right_mps: 1.0,
                back_left_mps: 1.0,
                front_left_mps: 1.0,
            },
            ..RobotCommand::stop(BLUE_0)
        };
        assert!(world.command(Team::Blue, &wheels.to_proto()).is_err());
        assert!(
            world
                .command(Team::Blue, &local(f64::NAN, 0.0, 0.0))
                .is_err()
        );
    }
}
