//! The two sides of a free-play game: each team's name in the referee messages (the
//! `opponent` that `label` and `fit-threat` tell teams apart by) and how fast its robots are.
//! A team's *speed scale* multiplies every linear motion limit of its robots at once: the
//! executor's planned top speed and acceleration without the ball ([`RobotSpec`]) and the
//! simulated drive's caps (top speed, speed-up and braking, [`RobotParams`]). A faster team is
//! a faster robot, not a faster plan on the same motors, and the headroom between what the
//! executor plans and what the drive can do stays as it is at 1. The limits with the ball
//! (the dribbler's grip), turning and the kicker are the same for both teams.

use crate::executor::ExecutorParams;
#[cfg(doc)]
use crate::executor::RobotSpec;
use crate::sim::params::RobotParams;
use crate::world::Team;

use super::{BLUE_NAME, YELLOW_NAME};

/// The slowest speed scale: the executor then plans at 2 m/s (2/3 of its 3 m/s), the bottom
/// of the 2–4 m/s SSL robots reach (`shared/simulators.md` §4: the league's "unknown robot"
/// default 2 m/s, real robots 2.8 m/s, the measured spec 3.7 m/s).
pub const MIN_SPEED_SCALE: f64 = 2.0 / 3.0;
/// The fastest speed scale: the executor then plans at 4 m/s and 4 m/s², the top of that
/// range (and grSim's default acceleration); the simulated drive caps at 4.9 m/s (grSim's
/// `VelAbsoluteMax` is 5 m/s), speeds up at 6.3 m/s² and brakes at 7.9 m/s², the order of
/// the 6 m/s² real robots brake at (`simulators.md` §4). Beyond it the robots would be
/// faster than any the league fields.
pub const MAX_SPEED_SCALE: f64 = 4.0 / 3.0;

/// One team of a game.
#[derive(Clone, Debug, PartialEq)]
pub struct Side {
    /// Its name in the referee messages.
    pub name: String,
    /// Its robots' linear motion limits relative to the configured ones (1: as configured).
    pub speed_scale: f64,
}

impl Side {
    /// This team's executor constants: `base` with the robot's limits scaled.
    pub fn executor(&self, base: &ExecutorParams) -> ExecutorParams {
        ExecutorParams {
            robot: base.robot.with_speed_scale(self.speed_scale),
            ..base.clone()
        }
    }

    /// This team's simulated drive: `base` with its caps scaled.
    pub fn drive(&self, base: &RobotParams) -> RobotParams {
        base.with_speed_scale(self.speed_scale)
    }
}

/// Both teams of a game.
#[derive(Clone, Debug, PartialEq)]
pub struct Lineup {
    pub yellow: Side,
    pub blue: Side,
}

impl Default for Lineup {
    /// [`YELLOW_NAME`] and [`BLUE_NAME`], both at the configured speed.
    fn default() -> Self {
        let side = |name: &str| Side {
            name: name.to_owned(),
            speed_scale: 1.0,
        };
        Lineup {
            yellow: side(YELLOW_NAME),
            blue: side(BLUE_NAME),
        }
    }
}

impl Lineup {
    pub fn side(&self, team: Team) -> &Side {
        match team {
            Team::Yellow => &self.yellow,
            Team::Blue => &self.blue,
        }
    }

    pub fn side_mut(&mut self, team: Team) -> &mut Side {
        match team {
            Team::Yellow => &mut self.yellow,
            Team::Blue => &mut self.blue,
        }
    }
}

/// `scale` if it is a speed scale SSL robots can have
/// ([`MIN_SPEED_SCALE`]..=[`MAX_SPEED_SCALE`]).
pub fn check_speed_scale(scale: f64) -> Result<f64, String> {
    if (MIN_SPEED_SCALE..=MAX_SPEED_SCALE).contains(&scale) {
        Ok(scale)
    } else {
        Err(format!(
            "a speed scale must be within {MIN_SPEED_SCALE:.3}–{MAX_SPEED_SCALE:.3} \
             (planned top speeds of 2–4 m/s, as SSL robots reach), not {scale}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_speed_scale_scales_the_plan_and_the_drive_alike() {
        let side = Side {
            name: "fast".to_owned(),
            speed_scale: 1.25,
        };
        let executor = side.executor(&ExecutorParams::default());
        assert_eq!(executor.robot.max_speed_mps, 3.75);
        assert_eq!(executor.robot.max_accel_mps2, 3.75);
        // The limits with the ball are the dribbler's and stay.
        assert_eq!(executor.dribble, ExecutorParams::default().dribble);
        let drive = side.drive(&RobotParams::default());
        assert!((drive.max_speed_mps - 3.7 * 1.25).abs() < 1e-12);
        assert!((drive.accel_mps2 - 4.7 * 1.25).abs() < 1e-12);
        assert!((drive.brake_mps2 - 5.9 * 1.25).abs() < 1e-12);
        assert_eq!(drive.mass_kg, RobotParams::default().mass_kg);
        // At 1 nothing changes, bit for bit.
        let same = Lineup::default();
        assert_eq!(
            same.yellow.executor(&ExecutorParams::default()),
            ExecutorParams::default()
        );
        assert_eq!(
            same.blue.drive(&RobotParams::default()),
            RobotParams::default()
        );
    }

    #[test]
    fn speed_scales_outside_what_robots_reach_are_refused() {
        assert_eq!(check_speed_scale(1.3), Ok(1.3));
        assert!(check_speed_scale(MAX_SPEED_SCALE).is_ok());
        assert!(check_speed_scale(1.5).is_err());
        assert!(check_speed_scale(0.5).is_err());
        assert!(check_speed_scale(f64::NAN).is_err());
    }
}
