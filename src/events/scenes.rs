//! Test scenes for the event detectors: robots, frames at 60 Hz and a full detector run.

use nalgebra::Vector2;

use super::kinematics::ball_travel_s;
use super::{Event, EventConfig, EventDetector, Kick, Possession};
use crate::world::{
    BallState, Frame, RefereeState, RobotKey, RobotState, Team, geometry::Division,
};

pub const DT: f64 = 1.0 / 60.0;
pub const A: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 1,
};
pub const B: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 2,
};
pub const C: RobotKey = RobotKey {
    team: Team::Blue,
    id: 3,
};

pub fn robot(key: RobotKey, x: f64, y: f64, theta: f64) -> RobotState {
    RobotState {
        key,
        pos: Vector2::new(x, y),
        theta_rad: theta,
        vel: Vector2::zeros(),
        omega_radps: 0.0,
        visible: true,
    }
}

/// A Div A frame with the ball at `(x, y)` moving at `(vx, vy)`; blue defends the positive
/// half (yellow attacks +x), blue's goalkeeper is robot 0.
pub fn frame(t: f64, ball: (f64, f64, f64, f64), robots: Vec<RobotState>, running: bool) -> Frame {
    let mut robots = robots;
    robots.sort_by_key(|r| r.key);
    Frame {
        log_time_ns: (t * 1e9) as i64,
        t_s: t,
        ball: Some(BallState {
            pos: Vector2::new(ball.0, ball.1),
            vel: Vector2::new(ball.2, ball.3),
            height_m: None,
            apex_m: None,
            visible: true,
        }),
        robots,
        referee: RefereeState {
            running,
            positive_half: Some(Team::Blue),
            blue_goalkeeper: 0,
            ..RefereeState::default()
        },
        geometry: Division::A.geometry(),
    }
}

/// Runs the detector over frames at 60 Hz from t = 0 to `end`, made by `scene(t)`.
pub fn run(end: f64, scene: impl Fn(f64) -> Frame) -> Vec<Event> {
    let mut detector = EventDetector::new(EventConfig::default());
    let mut out = Vec::new();
    let mut t = 0.0;
    while t <= end {
        detector.push(&scene(t), &mut out);
        t += DT;
    }
    detector.finish(&mut out);
    out
}

pub fn kicks(events: &[Event]) -> Vec<&Kick> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Kick(k) => Some(k),
            _ => None,
        })
        .collect()
}

pub fn possessions(events: &[Event]) -> Vec<&Possession> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Possession(p) => Some(p),
            _ => None,
        })
        .collect()
}

/// A holds the ball at (0.1115, 0) and kicks it at 4 m/s along +x at t = 0.5; the ball then
/// slides and rolls as the Division A geometry's two-phase model says (3 m/s² until 0.64 of
/// the kick speed, then 0.26 m/s²), the motion the kick's speed fit assumes.
pub fn kicked_ball(t: f64) -> (f64, f64, f64, f64) {
    if t < 0.5 {
        return (0.1115, 0.0, 0.0, 0.0);
    }
    let (distance, speed) = rolled(4.0, t - 0.5);
    (0.1115 + distance, 0.0, speed, 0.0)
}

/// How far (m) a ball kicked at `v0` (m/s) has gone after `tau` s, and its speed then, under
/// the Division A geometry's two-phase model.
fn rolled(v0: f64, tau: f64) -> (f64, f64) {
    let model = Division::A.geometry().ball_model;
    let switch = v0 * model.k_switch;
    let slide_s = (v0 - switch) / model.acc_slide_mps2;
    if tau <= slide_s {
        let v = v0 - model.acc_slide_mps2 * tau;
        return ((v0 + v) / 2.0 * tau, v);
    }
    let slid = (v0 + switch) / 2.0 * slide_s;
    let roll_s = (tau - slide_s).min(switch / model.acc_roll_mps2);
    let v = switch - model.acc_roll_mps2 * roll_s;
    (slid + (switch + v) / 2.0 * roll_s, v)
}

/// A kicks at t = 0.5 toward `other`, which waits at (`x`, 0) facing A; the ball stops on
/// its dribbler. Yellow attacks +x (the kick is aimed at the goal) when `toward_goal`, else
/// −x. Returns the events and when the ball arrived.
pub fn kick_onto(other: RobotKey, x: f64, end: f64, toward_goal: bool) -> (Vec<Event>, f64) {
    let stop_x = x - 0.1115;
    let arrive = 0.5 + ball_travel_s(&Division::A.geometry().ball_model, 4.0, stop_x - 0.1115);
    let events = run(end, |t| {
        let ball = if t < arrive {
            kicked_ball(t)
        } else {
            (stop_x, 0.0, 0.0, 0.0)
        };
        let mut f = frame(
            t,
            ball,
            vec![
                robot(A, 0.0, 0.0, 0.0),
                robot(other, x, 0.0, std::f64::consts::PI),
            ],
            true,
        );
        if !toward_goal {
            f.referee.positive_half = Some(Team::Yellow);
        }
        f
    });
    (events, arrive)
}
