//! D-R: dribbling-rotate (§3.3). The robot drives straight at the ball to the closest point
//! `p_b + (p_ρ − p_b)·r/|p_ρ − p_b|` facing it, dribbler on; once it has held the ball for the
//! grab time it turns toward p_t driving forward on a circle of radius R (speed s = ωR),
//! heading inward by φ = atan(ω²R/(μg)) (eq. 5) so that the dribbler's normal force supplies
//! the ball's centripetal force; when aimed it arms the kicker. All of it within the dribbling
//! limits.

use super::kick::{Aim, ball_point_velocity, compensated};
use super::{Situation, take_ball, unit};
use crate::executor::command::RobotCommand;
use crate::executor::motion::{Velocity, command, turn_rate};
use crate::executor::params::{GRAVITY_MPS2, RotateParams};
use crate::executor::status::{Failure, Progress};
use crate::world::units::wrap_angle;

/// Eq. 5: the inward heading offset φ (rad) for turning at `omega_radps` on a circle of
/// `radius_m` on a carpet of friction `mu`, capped at `max_rad`.
pub fn heading_offset_rad(omega_radps: f64, radius_m: f64, mu: f64, max_rad: f64) -> f64 {
    (omega_radps * omega_radps * radius_m / (mu * GRAVITY_MPS2))
        .atan()
        .min(max_rad)
}

/// D-R's state.
#[derive(Clone, Debug)]
pub struct Rotate {
    started_s: f64,
    had_ball: bool,
}

impl Rotate {
    pub fn new(s: &Situation) -> Rotate {
        Rotate {
            started_s: s.now_s,
            had_ball: false,
        }
    }

    pub fn step(&mut self, s: &Situation) -> (RobotCommand, Progress) {
        let p = s.params;
        if s.timed_out(self.started_s, p.rotate.timeout_s) {
            return (
                s.command(stop(s), 0.0, true),
                Progress::Failed(Failure::Timeout),
            );
        }
        if !s.contact.held {
            if self.had_ball {
                return (
                    s.command(stop(s), 0.0, true),
                    Progress::Failed(Failure::BallLost),
                );
            }
            // Straight at the ball, facing it, to put it on the dribbler.
            let motion = take_ball(s.me, s.ball.pos, p, &s.ramp);
            return (s.command(motion, 0.0, true), Progress::InProgress);
        }
        self.had_ball = true;
        let dribble = p.dribble.limits();
        if s.contact.held_for_s < p.dribble.grab_s {
            // Let the ball settle on the dribbler before turning with it.
            let motion = command(s.me, Velocity::zero(), &dribble, &s.ramp);
            return (s.command(motion, 0.0, true), Progress::InProgress);
        }
        let aim = Aim {
            direction: s.kick_direction(),
            speed_mps: s.kick_speed_mps,
        };
        let (heading, kick_speed) = compensated(
            aim,
            ball_point_velocity(s.me, s.ball.pos),
            p.kick.max_speed_mps,
        );
        let error = wrap_angle(heading - s.me.theta_rad);
        if error.abs() <= p.kick.aim_tolerance_rad {
            let motion = command(s.me, Velocity::zero(), &dribble, &s.ramp);
            return (s.command(motion, kick_speed, true), Progress::InProgress);
        }
        let wanted = circling(s, error, &p.rotate);
        let motion = command(s.me, wanted, &dribble, &s.ramp);
        (s.command(motion, 0.0, true), Progress::InProgress)
    }
}

/// The velocity that turns the robot by `error` (rad, signed) on the circle of eq. 5.
fn circling(s: &Situation, error: f64, rotate: &RotateParams) -> Velocity {
    let limits = s.params.dribble.limits();
    let max_omega = limits.angular_radps.min(limits.speed_mps / rotate.radius_m);
    let wanted = turn_rate(error, &limits).clamp(-max_omega, max_omega);
    // The angular rate this tick can reach: φ follows the ω actually commanded.
    let omega = s.ramp.angular(wanted, &limits);
    let phi = heading_offset_rad(omega, rotate.radius_m, rotate.mu, rotate.max_offset_rad);
    // Heading inward by φ: the velocity points φ outward of the heading.
    let travel = s.me.theta_rad - omega.signum() * phi;
    Velocity {
        linear: unit(travel) * (omega.abs() * rotate.radius_m),
        angular_radps: omega,
    }
}

fn stop(s: &Situation) -> crate::executor::command::Motion {
    command(s.me, Velocity::zero(), &s.params.dribble.limits(), &s.ramp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_offset_matches_eq_5() {
        // Hand-computed φ = atan(ω²R/(μg)) with g = 9.81.
        let cases = [
            // ω (rad/s), R (m), μ, φ (rad)
            (0.0, 0.2, 0.5, 0.0),
            (1.0, 0.2, 0.5, (0.2f64 / 4.905).atan()),
            (5.0, 0.2, 0.5, (5.0f64 / 4.905).atan()),
            (3.0, 0.1, 0.3, (0.9f64 / 2.943).atan()),
            (-3.0, 0.1, 0.3, (0.9f64 / 2.943).atan()),
            (2.0, 0.5, 1.0, (2.0f64 / 9.81).atan()),
        ];
        for (omega, radius, mu, phi) in cases {
            let got = heading_offset_rad(omega, radius, mu, std::f64::consts::FRAC_PI_2);
            assert!(
                (got - phi).abs() < 1e-12,
                "ω {omega} R {radius} μ {mu}: {got} vs {phi}"
            );
        }
        // 5 rad/s on 0.2 m with μ 0.5 is atan(1.0194) = 45.55°, the figure TIGERs'
        // CIRCLE_BALL gives (44–46°).
        let deg = heading_offset_rad(5.0, 0.2, 0.5, 1.5).to_degrees();
        assert!((deg - 45.55).abs() < 0.01, "{deg}");
        // The cap.
        assert_eq!(heading_offset_rad(20.0, 0.2, 0.5, 1.0), 1.0);
    }
}

#[cfg(test)]
mod skill_tests {
    use super::*;
    use crate::executor::contact::Contact;
    use crate::executor::motion::field_velocity;
    use crate::executor::params::ExecutorParams;
    use crate::executor::testkit::{HELD, ME, frame, robot, situation, v};

    /// D-R's command for `ME` holding the ball at the origin's front, already turning at
    /// `omega` toward a target 90° to its left, with `params`.
    fn command_at(omega: f64, params: &ExecutorParams, contact: Contact) -> RobotCommand {
        let mut me = robot(ME, 0.0, 0.0, 0.0);
        me.omega_radps = omega;
        let f = frame(v(0.0965, 0.0), vec![me]);
        let s = situation(&f, params, &[], v(0.0965, 3.0), contact);
        Rotate::new(&s).step(&s).0
    }

    #[test]
    fn turning_with_the_ball_heads_inward_by_eq_5() {
        for (omega, radius, mu) in [
            (1.0, 0.2, 0.5),
            (3.0, 0.2, 0.5),
            (3.0, 0.1, 0.3),
            (3.5, 0.25, 0.8),
        ] {
            let mut params = ExecutorParams::default();
            params.rotate.radius_m = radius;
            params.rotate.mu = mu;
            let cmd = command_at(omega, &params, HELD);
            let vel = field_velocity(0.0, &cmd.motion);
            let w = vel.angular_radps;
            // ω is the commanded one (ramped by at most 5 rad/s² · 1/60 s toward the turn).
            assert!(w > omega && w <= omega + 5.0 / 60.0 + 1e-12, "{w}");
            let phi = heading_offset_rad(w, radius, mu, params.rotate.max_offset_rad);
            // Turning left, the heading is φ inside the velocity: the velocity points φ right.
            let travel = vel.linear.y.atan2(vel.linear.x);
            assert!(
                (travel + phi).abs() < 1e-9,
                "ω {w} R {radius} μ {mu}: {travel} vs −{phi}"
            );
            assert!(cmd.dribbler_speed_rpm > 0.0 && cmd.kick_speed_mps == 0.0);
        }
    }

    #[test]
    fn grabs_before_turning_and_fails_once_the_ball_is_lost() {
        let params = ExecutorParams::default();
        // Contact for 0.1 s (< 0.15 s grab time): hold still.
        let cmd = command_at(
            0.0,
            &params,
            Contact {
                held_for_s: 0.1,
                ..HELD
            },
        );
        assert_eq!(
            field_velocity(0.0, &cmd.motion).linear,
            nalgebra::Vector2::zeros()
        );
        // Lost after having had it: failed.
        let mut me = robot(ME, 0.0, 0.0, 0.0);
        me.omega_radps = 1.0;
        let f = frame(v(0.0965, 0.0), vec![me]);
        let s = situation(&f, &params, &[], v(0.0965, 3.0), HELD);
        let mut rotate = Rotate::new(&s);
        assert_eq!(rotate.step(&s).1, Progress::InProgress);
        let lost = Contact {
            held: false,
            held_for_s: 0.0,
            carried_m: 0.0,
        };
        let s = situation(&f, &params, &[], v(0.0965, 3.0), lost);
        assert_eq!(rotate.step(&s).1, Progress::Failed(Failure::BallLost));
    }
}

#[cfg(test)]
mod closed_loop_tests {
    use super::*;
    use crate::executor::params::ExecutorParams;
    use crate::executor::testkit::{HELD, ME, apply, frame, robot, situation, v};

    #[test]
    fn turns_a_perfect_robot_with_the_ball_and_kicks_it_toward_the_target() {
        // The ball stays glued to the dribbler; p_t is 90° to the robot's left.
        let params = ExecutorParams::default();
        let mut f = frame(v(0.0965, 0.0), vec![robot(ME, 0.0, 0.0, 0.0)]);
        let target = v(0.0, 3.0);
        let dt = 1.0 / 60.0;
        let mut rotate = None;
        for tick in 0..300 {
            let s = situation(&f, &params, &[], target, HELD);
            let r = rotate.get_or_insert_with(|| Rotate::new(&s));
            let (cmd, progress) = r.step(&s);
            assert_eq!(progress, Progress::InProgress);
            if cmd.kick_speed_mps > 0.0 {
                // The ball leaves along the kicker plus its own velocity on the robot (the
                // robot's, and the turn's ω × r at the ball), as the simulator's kicker sends it.
                let me = f.robot(ME).unwrap();
                let ball = f.ball.unwrap().pos;
                let wanted = (target - ball).normalize() * 4.0;
                let out = unit(me.theta_rad) * cmd.kick_speed_mps + ball_point_velocity(me, ball);
                // A heading error δ ≤ the aim tolerance moves the ball's velocity by at most
                // |kick|·δ, so its direction by at most asin(|kick|·δ/|wanted|).
                let bound = (cmd.kick_speed_mps * params.kick.aim_tolerance_rad / 4.0).asin();
                let error = out.angle(&wanted);
                assert!(error <= bound + 1e-9, "tick {tick}: {error} > {bound}");
                return;
            }
            apply(&mut f, &cmd, dt);
            let me = *f.robot(ME).unwrap();
            f.ball.as_mut().unwrap().pos = me.pos + unit(me.theta_rad) * 0.0965;
            assert!(me.omega_radps.abs() <= params.dribble.angular_radps + 1e-9);
            assert!(me.vel.norm() <= params.dribble.speed_mps + 1e-9);
        }
        panic!("never aimed");
    }
}
