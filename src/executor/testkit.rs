//! Hand-made frames for the executor's tests, and a perfect robot that moves exactly as
//! commanded.

use nalgebra::Vector2;

use super::command::RobotCommand;
use super::contact::Contact;
use super::motion::{Ramp, field_velocity};
use super::params::ExecutorParams;
use super::planner::{Bounds, Obstacle};
use super::skills::Situation;
use crate::world::units::wrap_angle;
use crate::world::{BallState, Division, Frame, RefereeState, RobotKey, RobotState, Team};

pub const ME: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 1,
};

pub fn v(x: f64, y: f64) -> Vector2<f64> {
    Vector2::new(x, y)
}

pub fn robot(key: RobotKey, x: f64, y: f64, theta: f64) -> RobotState {
    RobotState {
        key,
        pos: v(x, y),
        theta_rad: theta,
        vel: Vector2::zeros(),
        omega_radps: 0.0,
        visible: true,
    }
}

pub fn opponent(id: u32, x: f64, y: f64) -> RobotState {
    robot(
        RobotKey {
            team: Team::Blue,
            id,
        },
        x,
        y,
        std::f64::consts::PI,
    )
}

/// A Division A frame with the ball at rest at `ball`.
pub fn frame(ball: Vector2<f64>, mut robots: Vec<RobotState>) -> Frame {
    robots.sort_by_key(|r| r.key);
    Frame {
        log_time_ns: 0,
        t_s: 0.0,
        ball: Some(BallState {
            pos: ball,
            vel: Vector2::zeros(),
            height_m: None,
            apex_m: None,
            visible: true,
        }),
        robots,
        referee: RefereeState::default(),
        geometry: Division::A.geometry(),
    }
}

/// Moves the commanded robot of `frame` as its command says for `dt` seconds.
pub fn apply(frame: &mut Frame, command: &RobotCommand, dt: f64) {
    let r = frame
        .robots
        .iter_mut()
        .find(|r| r.key == command.robot)
        .expect("commanded robot in the frame");
    let velocity = field_velocity(r.theta_rad, &command.motion);
    r.pos += velocity.linear * dt;
    r.theta_rad = wrap_angle(r.theta_rad + velocity.angular_radps * dt);
    r.vel = velocity.linear;
    r.omega_radps = velocity.angular_radps;
    frame.t_s += dt;
}

/// What skill `ME` sees in `frame` at time 0, with `contact`, aiming at `target` with a 4 m/s
/// pass.
pub fn situation<'a>(
    frame: &'a Frame,
    params: &'a ExecutorParams,
    obstacles: &'a [Obstacle],
    target: Vector2<f64>,
    contact: Contact,
) -> Situation<'a> {
    Situation {
        frame,
        me: frame.robot(ME).expect("ME in the frame"),
        ball: frame.ball.as_ref().expect("a ball"),
        target,
        kick_speed_mps: 4.0,
        now_s: 0.0,
        ramp: Ramp::measured(frame.robot(ME).expect("ME in the frame"), 1.0 / 60.0),
        contact,
        obstacles,
        bounds: Bounds::field(&frame.geometry, params.robot.radius_m),
        params,
    }
}

/// The contact of a robot that has held the ball for a second without carrying it.
pub const HELD: Contact = Contact {
    held: true,
    held_for_s: 1.0,
    carried_m: 0.0,
};
