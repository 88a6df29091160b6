//! [`TouchTracker`]: a touch event when a robot starts to touch the ball (it did not touch it in
//! the previous frame).

use super::contact::Contact;
use super::moment::Moment;
use super::types::{Event, Touch};
use crate::world::RobotKey;

/// The robots touching the ball in the last frame.
#[derive(Debug, Default)]
pub struct TouchTracker {
    touching: Vec<RobotKey>,
}

impl TouchTracker {
    /// Reports a [`Touch`] for each robot in `found` that touches the ball now and did not before.
    pub fn push(&mut self, found: &[Contact], at: Moment, out: &mut Vec<Event>) {
        for contact in found.iter().filter(|c| c.touching) {
            if !self.touching.contains(&contact.robot) {
                out.push(Event::Touch(Touch {
                    t_s: at.t_s,
                    log_time_ns: at.log_time_ns,
                    robot: contact.robot,
                    ball_pos: at.ball,
                }));
            }
        }
        self.touching = found
            .iter()
            .filter(|c| c.touching)
            .map(|c| c.robot)
            .collect();
    }

    /// Forgets who touched: the next touch of anyone is new.
    pub fn clear(&mut self) {
        self.touching.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Team;
    use nalgebra::Vector2;

    fn contact(id: u32, touching: bool) -> Contact {
        Contact {
            robot: RobotKey {
                team: Team::Blue,
                id,
            },
            distance_m: 0.1,
            touching,
            colliding: touching,
            holds_to_gain: false,
            holds_to_keep: !touching,
            dribbler_gap_m: 0.0,
        }
    }

    #[test]
    fn a_touch_is_reported_once_when_it_starts() {
        let mut tracker = TouchTracker::default();
        let mut out = Vec::new();
        let at = |t_s| Moment {
            t_s,
            log_time_ns: 0,
            ball: Vector2::zeros(),
        };
        tracker.push(&[contact(1, true), contact(2, false)], at(0.0), &mut out);
        tracker.push(&[contact(1, true), contact(2, true)], at(0.1), &mut out);
        tracker.push(&[], at(0.2), &mut out);
        tracker.push(&[contact(1, true)], at(0.3), &mut out);
        let touches: Vec<(u32, f64)> = out
            .iter()
            .map(|e| match e {
                Event::Touch(t) => (t.robot.id, t.t_s),
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(touches, vec![(1, 0.0), (2, 0.1), (1, 0.3)]);
    }
}
