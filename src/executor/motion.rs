//! Turning a wanted pose or velocity into a [`Motion`] within speed and acceleration limits: a
//! time-optimal (bang-bang) approach, `v = min(v_max, √(2·a·d))`, and an acceleration limit on
//! the change over one control period from where the [`Ramp`] starts: the robot's last command
//! while it is in force ([`LastCommands`]), else its measured velocity. Commands are sent in
//! the robot's frame (the protocol's default, and the only form ER-Force's simulator takes).

use std::collections::BTreeMap;

use nalgebra::Vector2;

use super::command::{Motion, RobotCommand};
use super::params::ControlParams;
use crate::world::units::wrap_angle;
use crate::world::{Frame, RobotKey, RobotState};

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
    /// The robot's measured velocity.
    pub fn of(robot: &RobotState) -> Velocity {
        Velocity {
            linear: robot.vel,
            angular_radps: robot.omega_radps,
        }
    }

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

/// Where one tick's acceleration limit starts: the velocity (field frame) the change is
/// measured from, and the time (s) the change may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    pub from: Velocity,
    pub period_s: f64,
}

impl Ramp {
    /// A ramp from the robot's measured velocity: no command of ours is in force.
    pub fn measured(robot: &RobotState, period_s: f64) -> Ramp {
        Ramp {
            from: Velocity::of(robot),
            period_s,
        }
    }

    /// The angular velocity (rad/s) this ramp reaches toward `wanted` within the angular
    /// acceleration of `limits`.
    pub fn angular(&self, wanted: f64, limits: &Limits) -> f64 {
        let step = limits.angular_accel_radps2 * self.period_s;
        let from = self.from.angular_radps;
        from + (wanted - from).clamp(-step, step)
    }
}

/// The command (field frame) each robot was last sent, and when: where its next [`Ramp`]
/// starts. A set-point ramp starts from its own last set-point, not from the measured
/// velocity, which trails the robot by the perception's delay: ramped from a stale speed,
/// each command was only a × period above it, and robots in the embedded simulator sped up at
/// about 0.7 m/s² instead of 3 (`docs/executor.md`). Falcons' velocity control (RoboCup MSL)
/// likewise starts its set-point generator from the previous set-point
/// (`weightFactorClosedLoopVel` 0) and forgets it when the robot is told to stop. Here a
/// command is no longer in force once it is older than `control.max_period_s` (ER-Force's
/// simulator stops a robot after 0.1 s without commands) or when it was a stop (the
/// simulator's motors are off), and the ramp then starts from the measured velocity.
#[derive(Clone, Debug, Default)]
pub struct LastCommands {
    sent: BTreeMap<RobotKey, (f64, Velocity)>,
}

impl LastCommands {
    /// The velocity `robot`'s next command ramps from at `now_s`.
    pub fn from(&self, robot: &RobotState, now_s: f64, control: &ControlParams) -> Velocity {
        match self.sent.get(&robot.key) {
            Some(&(at_s, velocity)) if now_s >= at_s && now_s - at_s <= control.max_period_s => {
                velocity
            }
            _ => Velocity::of(robot),
        }
    }

    /// The ramp of a stateless behaviour's tick for `robot` (the nominal control period);
    /// from rest for a robot not in `frame` (its behaviour stops it).
    pub fn ramp(
        &self,
        frame: &Frame,
        robot: RobotKey,
        now_s: f64,
        control: &ControlParams,
    ) -> Ramp {
        Ramp {
            from: frame
                .robot(robot)
                .map_or(Velocity::zero(), |me| self.from(me, now_s, control)),
            period_s: control.period_s,
        }
    }

    /// Remembers `commands`, sent at `now_s` for the robots of `frame` (whose headings turn
    /// the robot-frame commands into field velocities).
    pub fn record(&mut self, frame: &Frame, commands: &[RobotCommand], now_s: f64) {
        for command in commands {
            let velocity = frame
                .robot(command.robot)
                .map(|r| field_velocity(r.theta_rad, &command.motion));
            match velocity {
                Some(v) if v.linear != Vector2::zeros() || v.angular_radps != 0.0 => {
                    self.sent.insert(command.robot, (now_s, v));
                }
                _ => {
                    self.sent.remove(&command.robot);
                }
            }
        }
    }
}

/// `wanted` limited to what `limits` allow within one `ramp`, as a command in the robot's
/// frame.
pub fn command(robot: &RobotState, wanted: Velocity, limits: &Limits, ramp: &Ramp) -> Motion {
    let mut linear = wanted.linear;
    let speed = linear.norm();
    if speed > limits.speed_mps {
        linear *= limits.speed_mps / speed;
    }
    let from = ramp.from;
    let change = linear - from.linear;
    let max_change = limits.accel_mps2 * ramp.period_s;
    if change.norm() > max_change {
        linear = from.linear + change * (max_change / change.norm());
    }
    let angular = ramp.angular(
        wanted
            .angular_radps
            .clamp(-limits.angular_radps, limits.angular_radps),
        limits,
    );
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
    use crate::executor::testkit::{ME, frame, robot as tk_robot, v};
    use crate::world::{RobotKey, Team};
    use std::f64::consts::FRAC_PI_2;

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
        let m = command(&r, wanted, &LIMITS, &Ramp::measured(&r, 1.0 / 60.0));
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
        let v = field_velocity(
            0.0,
            &command(&r, wanted, &LIMITS, &Ramp::measured(&r, 1.0 / 60.0)),
        );
        assert!((v.linear.x - 0.05).abs() < 1e-12, "{v:?}");
        assert!((v.angular_radps - 10.0 / 60.0).abs() < 1e-12, "{v:?}");
    }
    fn sent(frame: &Frame, forward_mps: f64, now_s: f64) -> LastCommands {
        let mut last = LastCommands::default();
        let command = RobotCommand {
            motion: Motion::Local {
                forward_mps,
                left_mps: 0.0,
                angular_radps: 0.0,
            },
            ..RobotCommand::stop(ME)
        };
        last.record(frame, &[command], now_s);
        last
    }

    #[test]
    fn the_ramp_starts_from_the_last_command_while_it_is_in_force() {
        // Measured at rest, last told 1 m/s forward (facing +y): the next command may be
        // 3 m/s² · 1/60 s = 0.05 m/s above the command, not above the measurement.
        let f = frame(v(1.0, 1.0), vec![tk_robot(ME, 0.0, 0.0, FRAC_PI_2)]);
        let control = ControlParams::default();
        let last = sent(&f, 1.0, 0.0);
        let ramp = last.ramp(&f, ME, 1.0 / 60.0, &control);
        assert!((ramp.from.linear - v(0.0, 1.0)).norm() < 1e-12, "{ramp:?}");
        let me = f.robot(ME).unwrap();
        let wanted = Velocity {
            linear: v(0.0, 2.0),
            angular_radps: 0.0,
        };
        let next = field_velocity(me.theta_rad, &command(me, wanted, &LIMITS, &ramp));
        assert!((next.linear - v(0.0, 1.05)).norm() < 1e-12, "{next:?}");
    }

    #[test]
    fn an_old_command_or_a_stop_is_not_in_force() {
        let f = frame(v(1.0, 1.0), vec![tk_robot(ME, 0.0, 0.0, 0.0)]);
        let control = ControlParams::default();
        let me = f.robot(ME).unwrap();
        let last = sent(&f, 1.0, 0.0);
        // Within max_period_s (0.1 s) the command holds; after it, the measurement (rest).
        assert_eq!(last.from(me, 0.1, &control).linear, v(1.0, 0.0));
        assert_eq!(last.from(me, 0.1 + 1e-9, &control).linear, Vector2::zeros());
        // A stop forgets the command; so does a robot never commanded.
        let stopped = sent(&f, 0.0, 0.0);
        assert_eq!(stopped.from(me, 0.0, &control), Velocity::zero());
        let missing = RobotKey { id: 7, ..ME };
        assert_eq!(last.ramp(&f, missing, 0.0, &control).from, Velocity::zero());
    }

    #[test]
    fn a_lagging_measurement_does_not_slow_the_ramp() {
        // A perfect drive seen five frames (83 ms) late, more than the online world model's delay: from
        // rest toward 2 m/s the command still gains 3 m/s² · t, so 1.5 m/s after 0.5 s.
        let control = ControlParams::default();
        let dt = control.period_s;
        let mut f = frame(v(5.0, 0.0), vec![tk_robot(ME, 0.0, 0.0, 0.0)]);
        let mut last = LastCommands::default();
        let mut true_speeds = vec![0.0; 5];
        let wanted = Velocity {
            linear: v(2.0, 0.0),
            angular_radps: 0.0,
        };
        for tick in 0..30 {
            let now = f64::from(tick) * dt;
            f.robots[0].vel = v(true_speeds[true_speeds.len() - 5], 0.0);
            let me = f.robots[0];
            let ramp = last.ramp(&f, ME, now, &control);
            let cmd = RobotCommand {
                motion: command(&me, wanted, &LIMITS, &ramp),
                ..RobotCommand::stop(ME)
            };
            last.record(&f, &[cmd], now);
            true_speeds.push(field_velocity(0.0, &cmd.motion).linear.x);
        }
        let reached = *true_speeds.last().unwrap();
        assert!((reached - 1.5).abs() < 1e-9, "{reached}");
    }
}
