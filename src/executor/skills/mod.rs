//! The paper's four skills (§3.2–3.4): [`kick`] (K), [`align`] (A-D), [`rotate`] (D-R) and
//! [`dribble_move`] (D-M, Algorithm 2). Each keeps its own state between ticks and answers a
//! [`Situation`] with a command and its [`Progress`]; [`Running`] holds whichever one the SDA
//! chose.

pub mod align;
pub mod dribble_move;
pub mod kick;
pub mod rotate;

use nalgebra::Vector2;

use super::command::{Motion, RobotCommand};
use super::contact::Contact;
use super::motion::{Ramp, command, toward_pose};
use super::params::ExecutorParams;
use super::planner::{Bounds, Obstacle, Planner};
use super::robot::RobotSpec;
use super::status::Progress;
use crate::labels::Skill;
use crate::world::{BallState, Frame, RobotState};

/// Everything a skill sees at one tick.
#[derive(Clone, Copy, Debug)]
pub struct Situation<'a> {
    pub frame: &'a Frame,
    pub me: &'a RobotState,
    pub ball: &'a BallState,
    /// p_t.
    pub target: Vector2<f64>,
    /// The speed (m/s) the ball should leave the kicker at toward p_t.
    pub kick_speed_mps: f64,
    pub now_s: f64,
    /// Where this tick's acceleration limit starts (the robot's last command while it is in
    /// force), over the time since the previous tick.
    pub ramp: Ramp,
    pub contact: Contact,
    /// Every other robot, inflated for the planner.
    pub obstacles: &'a [Obstacle],
    pub bounds: Bounds,
    pub params: &'a ExecutorParams,
}

impl Situation<'_> {
    /// The unit direction from the ball to p_t (the robot's heading when the ball is on top
    /// of the target).
    pub fn kick_direction(&self) -> Vector2<f64> {
        direction(self.ball.pos, self.target, self.me.theta_rad)
    }

    pub fn command(&self, motion: Motion, kick_speed_mps: f64, dribbler: bool) -> RobotCommand {
        RobotCommand {
            robot: self.me.key,
            motion,
            kick_speed_mps,
            kick_angle_deg: 0.0,
            dribbler_speed_rpm: if dribbler {
                self.params.robot.dribbler_rpm
            } else {
                0.0
            },
        }
    }

    pub fn timed_out(&self, started_s: f64, timeout_s: f64) -> bool {
        self.now_s - started_s > timeout_s
    }
}

/// The unit vector from `from` to `to`, or the heading `fallback_rad` when they coincide.
pub fn direction(from: Vector2<f64>, to: Vector2<f64>, fallback_rad: f64) -> Vector2<f64> {
    (to - from)
        .try_normalize(1e-9)
        .unwrap_or_else(|| unit(fallback_rad))
}

/// The unit vector at `angle_rad`.
pub fn unit(angle_rad: f64) -> Vector2<f64> {
    Vector2::new(angle_rad.cos(), angle_rad.sin())
}

/// The angle of `v` (rad).
pub fn angle_of(v: Vector2<f64>) -> f64 {
    v.y.atan2(v.x)
}

/// Where the robot's centre goes to put the ball on its dribbler: on the line from the ball
/// to the robot (the closest such point, `p_b + (p_ρ − p_b)·r/|p_ρ − p_b|`), 1 cm inside the
/// resting distance so the dribbler presses on the ball.
pub fn ball_approach(me: &RobotState, ball: Vector2<f64>, spec: &RobotSpec) -> Vector2<f64> {
    let from_ball = direction(ball, me.pos, me.theta_rad + std::f64::consts::PI);
    ball + from_ball * (spec.ball_hold_distance_m() - BALL_PRESS_M)
}

/// How far (m) inside the resting distance the robot aims when taking the ball.
const BALL_PRESS_M: f64 = 0.01;

/// The motion that drives straight at the ball, facing it, to take it on the dribbler.
pub fn take_ball(
    me: &RobotState,
    ball: Vector2<f64>,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> Motion {
    let goal = ball_approach(me, ball, &params.robot);
    let limits = params.robot.limits();
    let wanted = toward_pose(me, goal, angle_of(ball - me.pos), &limits);
    command(me, wanted, &limits, ramp)
}

/// The skill the SDA chose, with its state.
#[derive(Clone, Debug)]
pub enum Running {
    Kick(kick::Kick),
    Align(align::Align),
    Rotate(rotate::Rotate),
    Move(dribble_move::DribbleMove),
}

impl Running {
    pub fn start(skill: Skill, s: &Situation) -> Running {
        match skill {
            Skill::Kick => Running::Kick(kick::Kick::new(s)),
            Skill::AlignNonDribbling => Running::Align(align::Align::new(s)),
            Skill::DribblingRotate => Running::Rotate(rotate::Rotate::new(s)),
            Skill::DribblingMove => Running::Move(dribble_move::DribbleMove::new(s)),
        }
    }

    pub fn skill(&self) -> Skill {
        match self {
            Running::Kick(_) => Skill::Kick,
            Running::Align(_) => Skill::AlignNonDribbling,
            Running::Rotate(_) => Skill::DribblingRotate,
            Running::Move(_) => Skill::DribblingMove,
        }
    }

    /// The maneuver the last step executed, as the paper counts it: the running skill's,
    /// except that A-D driving straight in from behind the ball is K.
    pub fn executed(&self) -> Skill {
        match self {
            Running::Align(a) => a.executed(),
            other => other.skill(),
        }
    }

    pub fn step(&mut self, s: &Situation, planner: &mut Planner) -> (RobotCommand, Progress) {
        match self {
            Running::Kick(k) => k.step(s),
            Running::Align(a) => a.step(s),
            Running::Rotate(r) => r.step(s),
            Running::Move(m) => m.step(s, planner),
        }
    }
}
