//! [`Moment`]: a time in the log and where the ball was then, the stamp every event the
//! detectors settle carries.

use nalgebra::Vector2;

/// A time (seconds since the first message and receive-clock ns) and the ball's position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moment {
    pub t_s: f64,
    pub log_time_ns: i64,
    pub ball: Vector2<f64>,
}
