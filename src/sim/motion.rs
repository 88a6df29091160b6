//! The robot's drive: a velocity set-point from the command (local or global velocity, clamped
//! to the robot's speed limits, with actuation noise) and the force and torque that track it
//! within the acceleration limits. The drive pushes with a finite force, so two robots driving
//! into each other stall instead of passing through or teleporting.

use nalgebra::{Rotation2, Vector2};

use super::params::RobotParams;
use crate::executor::Motion;

/// The velocity a robot tries to reach (field frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SetPoint {
    pub vel: Vector2<f64>,
    pub omega_radps: f64,
}

/// The set-point a motion command asks for, clamped to the robot's limits; `None` for wheel
/// velocities, which this simulator does not take (like the ER-Force simulator, which accepts
/// local velocity only): the robot then stops.
pub fn set_point(robot: &RobotParams, motion: &Motion, theta_rad: f64) -> Option<SetPoint> {
    let (vel, omega) = match *motion {
        Motion::Local {
            forward_mps,
            left_mps,
            angular_radps,
        } => (
            Rotation2::new(theta_rad) * Vector2::new(forward_mps, left_mps),
            angular_radps,
        ),
        Motion::Global {
            vx_mps,
            vy_mps,
            angular_radps,
        } => (Vector2::new(vx_mps, vy_mps), angular_radps),
        Motion::Wheels { .. } => return None,
    };
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    let vel = Vector2::new(finite(vel.x), finite(vel.y));
    let speed = vel.norm();
    let vel = if speed > robot.max_speed_mps {
        vel * (robot.max_speed_mps / speed)
    } else {
        vel
    };
    Some(SetPoint {
        vel,
        omega_radps: finite(omega).clamp(-robot.max_omega_radps, robot.max_omega_radps),
    })
}

/// Applies one actuation-noise draw (`rel`, `abs` standard normal samples per axis) to a
/// set-point.
pub fn with_noise(robot: &RobotParams, sp: SetPoint, normals: [f64; 3]) -> SetPoint {
    let noisy = |x: f64, n: f64| x * (1.0 + robot.velocity_noise_rel * n);
    let abs = robot.velocity_noise_abs;
    let moving = sp.vel.norm() > 0.0 || sp.omega_radps != 0.0;
    if !moving {
        // A robot told to stand still stands still (its motors are off).
        return sp;
    }
    SetPoint {
        vel: Vector2::new(
            noisy(sp.vel.x, normals[0]) + abs * normals[0],
            noisy(sp.vel.y, normals[1]) + abs * normals[1],
        ),
        omega_radps: noisy(sp.omega_radps, normals[2]) + abs * normals[2],
    }
}

/// The drive force (N, field frame) and torque (N·m) that move the body from `vel`, `omega`
/// toward the set-point within one step `dt`, limited by the acceleration limits (speeding up
/// and braking differ).
pub fn drive(
    robot: &RobotParams,
    sp: &SetPoint,
    vel: Vector2<f64>,
    omega: f64,
    dt: f64,
) -> (Vector2<f64>, f64) {
    let dv = sp.vel - vel;
    // Braking when the change opposes the current motion.
    let limit = if dv.dot(&vel) < 0.0 {
        robot.brake_mps2
    } else {
        robot.accel_mps2
    };
    let accel = dv / dt;
    let norm = accel.norm();
    let accel = if norm > limit {
        accel * (limit / norm)
    } else {
        accel
    };
    let alpha =
        ((sp.omega_radps - omega) / dt).clamp(-robot.max_alpha_radps2, robot.max_alpha_radps2);
    (accel * robot.mass_kg, alpha * robot.inertia_kgm2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_velocity_turns_with_the_heading_and_is_clamped() {
        let robot = RobotParams::default();
        let motion = Motion::Local {
            forward_mps: 5.0,
            left_mps: 0.0,
            angular_radps: 40.0,
        };
        let sp = set_point(&robot, &motion, std::f64::consts::FRAC_PI_2).unwrap();
        assert!(
            sp.vel.x.abs() < 1e-12 && (sp.vel.y - 3.7).abs() < 1e-12,
            "{sp:?}"
        );
        assert_eq!(sp.omega_radps, 26.2);
    }

    #[test]
    fn wheel_commands_are_refused() {
        let motion = Motion::Wheels {
            front_right_mps: 1.0,
            back_right_mps: 1.0,
            back_left_mps: 1.0,
            front_left_mps: 1.0,
        };
        assert!(set_point(&RobotParams::default(), &motion, 0.0).is_none());
    }

    #[test]
    fn the_drive_force_is_capped_at_mass_times_the_acceleration_limit() {
        let robot = RobotParams::default();
        let sp = SetPoint {
            vel: Vector2::new(2.0, 0.0),
            omega_radps: 0.0,
        };
        let (f, _) = drive(&robot, &sp, Vector2::zeros(), 0.0, 1.0 / 240.0);
        assert!((f.x - 2.3 * 4.7).abs() < 1e-9, "{f:?}");
        // Braking from 2 m/s to 0 uses the braking limit.
        let stop = SetPoint::default();
        let (f, _) = drive(&robot, &stop, Vector2::new(2.0, 0.0), 0.0, 1.0 / 240.0);
        assert!((f.x + 2.3 * 5.9).abs() < 1e-9, "{f:?}");
        // A small change within one step is reached exactly.
        let near = SetPoint {
            vel: Vector2::new(0.01, 0.0),
            omega_radps: 0.0,
        };
        let (f, _) = drive(&robot, &near, Vector2::zeros(), 0.0, 1.0 / 240.0);
        assert!((f.x - 2.3 * 0.01 * 240.0).abs() < 1e-9, "{f:?}");
    }

    #[test]
    fn a_robot_told_to_stop_gets_no_noise() {
        let robot = RobotParams::default();
        let sp = with_noise(&robot, SetPoint::default(), [1.0, -1.0, 2.0]);
        assert_eq!(sp, SetPoint::default());
    }
}
