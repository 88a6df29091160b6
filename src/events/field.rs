//! Field geometry tests the detectors share: out of the field, inside a goal, which goal a
//! team attacks, and where a ray crosses a goal line.

use nalgebra::Vector2;

use crate::world::{Geometry, RefereeState, Team};

/// Whether the ball has left the field: its centre is more than one ball radius beyond a
/// field line (the rules' "completely crossed the line").
pub fn is_out(pos: Vector2<f64>, geometry: &Geometry) -> bool {
    pos.x.abs() > geometry.field_length_m / 2.0 + geometry.ball_radius_m
        || pos.y.abs() > geometry.field_width_m / 2.0 + geometry.ball_radius_m
}

/// The goal (sign of its x: +1 or −1) the ball is in, when it crossed a goal line between the
/// posts (the whole ball inside the goal mouth).
pub fn goal_entered(pos: Vector2<f64>, geometry: &Geometry) -> Option<f64> {
    let beyond = pos.x.abs() > geometry.field_length_m / 2.0 + geometry.ball_radius_m;
    let inside = pos.y.abs() < geometry.goal_width_m / 2.0 - geometry.ball_radius_m;
    (beyond && inside).then(|| pos.x.signum())
}

/// The sign of x of the goal `team` attacks, when the referee says which half it defends.
pub fn attacked_goal_sign(team: Team, referee: &RefereeState) -> Option<f64> {
    referee
        .positive_half
        .map(|defends_positive| if defends_positive == team { -1.0 } else { 1.0 })
}

/// Where a ray from `origin` along `direction` crosses the goal line at x = `sign · L/2`
/// (its y), if it goes that way.
pub fn goal_line_crossing(
    origin: Vector2<f64>,
    direction: Vector2<f64>,
    sign: f64,
    geometry: &Geometry,
) -> Option<f64> {
    let line_x = sign * geometry.field_length_m / 2.0;
    if direction.x * sign <= 1e-9 {
        return None;
    }
    let s = (line_x - origin.x) / direction.x;
    (s > 0.0).then(|| origin.y + s * direction.y)
}
