//! Test scenes for the event detectors: robots, frames at 60 Hz and a full detector run.

use nalgebra::Vector2;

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

/// A holds the ball at (0.1115, 0) and kicks it at 4 m/s along +x at t = 0.5.
pub fn kicked_ball(t: f64) -> (f64, f64, f64, f64) {
    if t < 0.5 {
        (0.1115, 0.0, 0.0, 0.0)
    } else {
        (0.1115 + 4.0 * (t - 0.5), 0.0, 4.0, 0.0)
    }
}

/// A kicks at t = 0.5 toward `other`, which waits at (`x`, 0) facing A; the ball stops on
/// its dribbler. Returns the events and when the ball arrived.
pub fn kick_onto(other: RobotKey, x: f64, end: f64) -> (Vec<Event>, f64) {
    let stop_x = x - 0.1115;
    let arrive = 0.5 + (stop_x - 0.1115) / 4.0;
    let events = run(end, |t| {
        let ball = if t < arrive {
            kicked_ball(t)
        } else {
            (stop_x, 0.0, 0.0, 0.0)
        };
        frame(
            t,
            ball,
            vec![
                robot(A, 0.0, 0.0, 0.0),
                robot(other, x, 0.0, std::f64::consts::PI),
            ],
            true,
        )
    });
    (events, arrive)
}
