//! Turning a wanted pose or velocity into a [`Motion`] within speed and acceleration limits: a
//! time-optimal (bang-bang) approach, `v = min(v_max, √(2·a·d))`, and an acceleration limit on
//! the change from the robot's measured velocity over one control period. Commands are sent in
//! the robot's frame (the protocol's default, and the only form ER-Force's simulator takes).

use nalgebra::Vector2;

use super::command::Motion;
use crate::world::RobotState;
use crate::world::units::wrap_angle;

/// Speed and acceleration limits for one motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub speed_mps: f64,
    pub accel_mps2: f64,
    pub angular_radps: f64,
    pub angular_accel_radps2: f64,
}

/// The speed that still stops within `distance` at deceleration `accel`, capped at `max`.
pub fn braking_speed(distance: f64, accel: f64, max: f64) -> f64 {
    (2.0 * accel * distance.max(0.0)).sqrt().min(max)
}

/// A field-frame velocity and angular velocity, before the acceleration limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Velocity {
    pub linear: Vector2<f64>,
    pub angular_radps: f64,
}

impl Velocity {
    /// Standing still.
    pub fn zero() -> Velocity {
        Velocity {
            linear: Vector2::zeros(),
            angular_radps: 0.0,
        }
    }
}

/// The velocity that drives `robot` to `goal` and turns it to `heading`, arriving at rest.
pub fn toward_pose(
    robot: &RobotState,
    goal: Vector2<f64>,
    heading_rad: f64,
    limits: &Limits,
) -> Velocity {
    let offset = goal - robot.pos;
    let distance = offset.norm();
    let linear = if distance > 1e-4 {
        offset / distance * braking_speed(distance, limits.accel_mps2, limits.speed_mps)
    } else {
        Vector2::zeros()
    };
    Velocity {
        linear,
        angular_radps: turn_rate(wrap_angle(heading_rad - robot.theta_rad), limits),
    }
}

/// The angular velocity that turns through `error` (rad, signed) and arrives at rest.
pub fn turn_rate(error: f64, limits: &Limits) -> f64 {
    error.signum()
        * braking_speed(
            error.abs(),
            limits.angular_accel_radps2,
            limits.angular_radps,
        )
}

/// `wanted` limited to what `limits` allow from the robot's measured velocity within
/// `period_s`, as a command in the robot's frame.
pub fn command(robot: &RobotState, wanted: Velocity, limits: &Limits, period_s: f64) -> Motion {
    let mut linear = wanted.linear;
    let speed = linear.norm();
    if speed > limits.speed_mps {
        linear *= limits.speed_mps / speed;
    }
    let change = linear - robot.vel;
    let max_change = limits.accel_mps2 * period_s;
    if change.norm() > max_change {
        linear = robot.vel + change * (max_change / change.norm());
    }
    let angular = wanted
        .angular_radps
        .clamp(-limits.angular_radps, limits.angular_radps);
    let max_turn_change = limits.angular_accel_radps2 * period_s;
    let angular =
        robot.omega_radps + (angular - robot.omega_radps).clamp(-max_turn_change, max_turn_change);
    let (s, c) = robot.theta_rad.sin_cos();
    Motion::Local {
        forward_mps: c * linear.x + s * linear.y,
        left_mps: -s * linear.x + c * linear.y,
        angular_radps: angular,
    }
}

/// The field-frame velocity a robot at heading `theta_rad` moves with under `motion` (local or
/// global; wheel speeds are read as standing still, since the executor never sends them).
pub fn field_velocity(theta_rad: f64, motion: &Motion) -> Velocity {
    match *motion {
        Motion::Local {
            forward_mps,
            left_mps,
            angular_radps,
        } => {
            let (s, c) = theta_rad.sin_cos();
            Velocity {
                linear: Vector2::new(
                    c * forward_mps - s * left_mps,
                    s * forward_mps + c * left_mps,
                ),
                angular_radps,
            }
        }
        Motion::Global {
            vx_mps,
            vy_mps,
            angular_radps,
        } => Velocity {
            linear: Vector2::new(vx_mps, vy_mps),
            angular_radps,
        },
        Motion::Wheels { .. } => Velocity::zero(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{RobotKey, Team};

    const LIMITS: Limits = Limits {
        speed_mps: 2.0,
        accel_mps2: 3.0,
        angular_radps: 5.0,
        angular_accel_radps2: 10.0,
    };

    fn robot(theta: f64, vel: Vector2<f64>) -> RobotState {
        RobotState {
            key: RobotKey {
                team: Team::Yellow,
                id: 0,
            },
            pos: Vector2::zeros(),
            theta_rad: theta,
            vel,
            omega_radps: 0.0,
            visible: true,
        }
    }

    #[test]
    fn braking_speed_stops_in_time() {
        // √(2·3·0.24) = 1.2 m/s; far away the cap.
        assert!((braking_speed(0.24, 3.0, 2.0) - 1.2).abs() < 1e-12);
        assert_eq!(braking_speed(5.0, 3.0, 2.0), 2.0);
        assert_eq!(braking_speed(-1.0, 3.0, 2.0), 0.0);
    }

    #[test]
    fn commands_are_in_the_robot_frame_and_round_trip() {
        // Facing +y, moving at 1 m/s towards +y already: the command is 1 m/s forward.
        let r = robot(std::f64::consts::FRAC_PI_2, Vector2::new(0.0, 1.0));
        let wanted = Velocity {
            linear: Vector2::new(0.0, 1.0),
            angular_radps: 0.0,
        };
        let m = command(&r, wanted, &LIMITS, 1.0 / 60.0);
        let Motion::Local {
            forward_mps,
            left_mps,
            ..
        } = m
        else {
            panic!("local command expected");
        };
        assert!((forward_mps - 1.0).abs() < 1e-12 && left_mps.abs() < 1e-12);
        let back = field_velocity(r.theta_rad, &m);
        assert!((back.linear - wanted.linear).norm() < 1e-12);
    }

    #[test]
    fn acceleration_is_limited_per_period() {
        // At rest, asked for 2 m/s: one 1/60 s period allows 3/60 = 0.05 m/s.
        let r = robot(0.0, Vector2::zeros());
        let wanted = Velocity {
            linear: Vector2::new(2.0, 0.0),
            angular_radps: 5.0,
        };
        let v = field_velocity(0.0, &command(&r, wanted, &LIMITS, 1.0 / 60.0));
        assert!((v.linear.x - 0.05).abs() < 1e-12, "{v:?}");
        assert!((v.angular_radps - 10.0 / 60.0).abs() < 1e-12, "{v:?}");
    }
}
