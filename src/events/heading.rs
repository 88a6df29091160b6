//! [`HeadingWatch`]: notices a source whose robots report no heading (some exports write 0
//! for every robot) and stands in for the missing headings, so that the tests that need one —
//! the kicker's heading, the ball on the dribbler, the maneuver's turn — still mean something.
//!
//! A real source never reports exactly 0 rad for every robot frame after frame: vision adds
//! noise to every heading (σ ≈ 0.02 rad) and kickoff formations face both ways. So once
//! [`DECIDE_FRAMES`] frames with at least two robots all had every heading exactly 0, the
//! headings are taken as missing, and from then on each robot is taken to face the ball (the
//! direction in which a robot that kicks, holds or dribbles it does face). Any non-zero
//! heading first decides that headings are present.

use crate::world::Frame;

/// Frames (with at least two robots each) whose headings must all be exactly 0 before the
/// source is taken to report none: 10 frames (1/6 s at 60 Hz) of independent noise.
pub const DECIDE_FRAMES: u32 = 10;

/// What is known about the source's headings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Headings {
    /// Not decided yet.
    Unknown {
        zero_frames: u32,
    },
    Present,
    Missing,
}

/// See the module documentation.
#[derive(Clone, Debug)]
pub struct HeadingWatch {
    state: Headings,
}

impl Default for HeadingWatch {
    fn default() -> Self {
        HeadingWatch {
            state: Headings::Unknown { zero_frames: 0 },
        }
    }
}

/// The warning given once when headings are missing.
pub const MISSING_HEADINGS_WARNING: &str = "the robots report no heading (every heading is \
     exactly 0): the kicker's heading test, the ball-on-the-dribbler test and the maneuver's \
     turn could not run as defined; each robot is taken to face the ball instead";

impl HeadingWatch {
    pub fn state(&self) -> Headings {
        self.state
    }

    /// Looks at the next frame and, once headings are known to be missing, replaces every
    /// robot's heading by its bearing to the ball (turn rate 0). Returns `true` at the frame
    /// that decided headings are missing (warn once then).
    pub fn push(&mut self, frame: &mut Frame) -> bool {
        let mut decided_now = false;
        if let Headings::Unknown { zero_frames } = self.state
            && frame.robots.len() >= 2
        {
            if frame.robots.iter().any(|r| r.theta_rad != 0.0) {
                self.state = Headings::Present;
            } else if zero_frames + 1 >= DECIDE_FRAMES {
                self.state = Headings::Missing;
                decided_now = true;
            } else {
                self.state = Headings::Unknown {
                    zero_frames: zero_frames + 1,
                };
            }
        }
        if self.state == Headings::Missing
            && let Some(ball) = frame.ball
        {
            for robot in &mut frame.robots {
                let to_ball = ball.pos - robot.pos;
                if to_ball.norm() > 1e-9 {
                    robot.theta_rad = to_ball.y.atan2(to_ball.x);
                }
                robot.omega_radps = 0.0;
            }
        }
        decided_now
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, C, DT, frame, kicks, possessions, robot};
    use crate::events::{EventConfig, EventDetector};

    /// A holds the ball on its +y side and kicks it along +y at 0.5 s (4 m/s, sliding at
    /// 3 m/s²); C stands far off. The source reports heading 0 for both.
    fn scene(t: f64) -> Frame {
        let ball = if t < 0.5 {
            (0.0, 0.1115, 0.0, 0.0)
        } else {
            let tau = t - 0.5;
            (
                0.0,
                0.1115 + 4.0 * tau - 1.5 * tau * tau,
                0.0,
                4.0 - 3.0 * tau,
            )
        };
        frame(
            t,
            ball,
            vec![robot(A, 0.0, 0.0, 0.0), robot(C, 2.0, -2.0, 0.0)],
            true,
        )
    }

    #[test]
    fn missing_headings_are_noticed_once_and_the_kick_still_found() {
        let config = EventConfig::default();
        let mut watch = HeadingWatch::default();
        let (mut plain, mut watched) = (
            EventDetector::new(config.clone()),
            EventDetector::new(config),
        );
        let (mut plain_out, mut watched_out, mut warnings) = (Vec::new(), Vec::new(), 0);
        for k in 0..=60 {
            let mut f = scene(f64::from(k) * DT);
            plain.push(&f, &mut plain_out);
            warnings += usize::from(watch.push(&mut f));
            watched.push(&f, &mut watched_out);
        }
        plain.finish(&mut plain_out);
        watched.finish(&mut watched_out);
        assert_eq!(warnings, 1);
        assert_eq!(watch.state(), Headings::Missing);
        // Taken at face value, heading 0 puts the ball beside A, not on its dribbler, and the
        // kick along +y 90° off its heading: no possession, no kick.
        assert!(kicks(&plain_out).is_empty(), "{plain_out:?}");
        assert!(possessions(&plain_out).is_empty(), "{plain_out:?}");
        let found = kicks(&watched_out);
        assert_eq!(found.len(), 1, "{watched_out:?}");
        assert_eq!(found[0].kicker, A);
        assert_eq!(possessions(&watched_out)[0].robot, A);
    }

    #[test]
    fn real_headings_are_left_alone() {
        let mut watch = HeadingWatch::default();
        let mut f = scene(0.0);
        f.robots[1].theta_rad = 0.25;
        let before = f.clone();
        assert!(!watch.push(&mut f));
        assert_eq!(watch.state(), Headings::Present);
        for k in 1..=30 {
            let mut g = scene(f64::from(k) * DT);
            let before = g.clone();
            assert!(!watch.push(&mut g));
            assert_eq!(g, before);
        }
        assert_eq!(f, before);
    }
}
