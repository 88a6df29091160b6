//! The team layer, just big enough for the paper's experiments (§4.2): the receiver ρ₂
//! *getting open* (moving within a bounded area to the spot where E of a pass to it is
//! highest) and *receiving* (meeting a free ball that rolls toward it on the ball's line), and
//! the two opponents, *Drive to ball* (go for the ball and take it on the
//! dribbler) and *Clear ball* (get to the side of the ball and kick it toward the nearest
//! touch line). Each is one stateless call per robot per tick, given where the robot's
//! acceleration [`Ramp`] starts (the caller keeps the [`super::motion::LastCommands`]); the
//! attacker ρ runs the SDA through [`super::Executor`].

use nalgebra::Vector2;

use super::command::RobotCommand;
use super::motion::{Ramp, command, toward_pose};
use super::params::ExecutorParams;
use super::skills::align::around_ball;
use super::skills::kick::Aim;
use super::skills::{angle_of, take_ball};
use crate::labels::evaluation::evaluate_pass;
use crate::world::{Frame, RobotKey};

/// A rectangle on the field (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Area {
    pub min: Vector2<f64>,
    pub max: Vector2<f64>,
}

impl Area {
    pub fn contains(&self, p: Vector2<f64>) -> bool {
        (self.min.x..=self.max.x).contains(&p.x) && (self.min.y..=self.max.y).contains(&p.y)
    }

    fn clamp(&self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            p.x.clamp(self.min.x, self.max.x),
            p.y.clamp(self.min.y, self.max.y),
        )
    }
}

/// *Drive to ball*: head for the ball and take it on the dribbler.
pub fn drive_to_ball(
    frame: &Frame,
    robot: RobotKey,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> RobotCommand {
    let (Some(me), Some(ball)) = (frame.robot(robot), frame.ball) else {
        return RobotCommand::stop(robot);
    };
    RobotCommand {
        motion: take_ball(me, ball.pos, params, ramp),
        dribbler_speed_rpm: params.robot.dribbler_rpm,
        ..RobotCommand::stop(robot)
    }
}

/// *Clear ball*: circle to the side of the ball (without touching it) and kick it as hard as
/// allowed toward the touch line nearest to it, out of bounds. A ball within a robot radius
/// of the field's long axis is about as near to both: it is kicked away from the side the
/// robot is on, so the robot need not go round it. (Decided by the ball's side alone, the
/// aim flipped with the vision noise of a ball resting on the axis, as in EXP1's start: the
/// robot's waypoint jumped between the two sides each frame, and it crept straight at the
/// ball at 0.2 m/s instead of going round.)
pub fn clear_ball(
    frame: &Frame,
    robot: RobotKey,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> RobotCommand {
    let (Some(me), Some(ball)) = (frame.robot(robot), frame.ball) else {
        return RobotCommand::stop(robot);
    };
    let side = if ball.pos.y.abs() > frame.geometry.max_robot_radius_m {
        ball.pos.y
    } else {
        ball.pos.y - me.pos.y
    };
    let aim = Aim {
        direction: Vector2::new(0.0, if side >= 0.0 { 1.0 } else { -1.0 }),
        speed_mps: params.kick.max_speed_mps,
    };
    let (motion, kick_speed_mps) = around_ball(me, ball.pos, aim, params, ramp);
    RobotCommand {
        motion,
        kick_speed_mps,
        ..RobotCommand::stop(robot)
    }
}

/// The spot in `area` where a pass from `passer` to `robot` is evaluated best: the robot's own
/// spot (clamped into the area) unless a grid point beats it by more than the hysteresis;
/// then, of the grid points within the hysteresis of the best E, the nearest to the robot.
/// Spots nearer the ball than `team.open_min_ball_distance_m` are left out (E rates the
/// shortest pass best, and a receiver beside the passer only crowds its ball).
/// Nearest among near-equals keeps the choice still from frame to frame: with the best two
/// spots mirror images of each other (a marker on the pass line), "the highest E" alone flips
/// between them with the noise and the receiver never leaves its marked spot.
pub fn open_spot(
    frame: &Frame,
    robot: RobotKey,
    passer: RobotKey,
    area: Area,
    params: &ExecutorParams,
) -> Option<Vector2<f64>> {
    let me = frame.robot(robot)?;
    let config = &params.labels;
    let clear = |spot: Vector2<f64>| {
        frame
            .ball
            .is_none_or(|b| (spot - b.pos).norm() >= params.team.open_min_ball_distance_m)
    };
    let here = area.clamp(me.pos);
    let e_here = if clear(here) {
        evaluate_pass(frame, passer, here, config)
    } else {
        f64::NEG_INFINITY
    };
    let n = params.team.open_samples_per_axis.max(2);
    let span = area.max - area.min;
    let grid: Vec<(Vector2<f64>, f64)> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| {
            area.min
                + Vector2::new(
                    span.x * i as f64 / (n - 1) as f64,
                    span.y * j as f64 / (n - 1) as f64,
                )
        })
        .filter(|&spot| clear(spot))
        .map(|spot| (spot, evaluate_pass(frame, passer, spot, config)))
        .collect();
    let best = grid
        .iter()
        .map(|&(_, e)| e)
        .fold(f64::NEG_INFINITY, f64::max);
    let hysteresis = params.team.open_hysteresis;
    if best <= e_here + hysteresis {
        return Some(here);
    }
    grid.iter()
        .filter(|&&(_, e)| e >= best - hysteresis)
        .map(|&(spot, _)| spot)
        .min_by(|a, b| (a - me.pos).norm().total_cmp(&(b - me.pos).norm()))
}

/// *Receive*: with a free ball (no other robot within robot radius + ball radius +
/// `team.receive_free_margin_m` of it) rolling toward the robot faster than
/// `team.receive_min_speed_mps`, drive to the point of the ball's line nearest the robot,
/// facing the ball with the dribbler on to trap it; `None` otherwise. Open SSL AIs meet a
/// pass on its actual line rather than wait where they stood (ibis-ssl crane `Receiver`,
/// phase MOVE_TO_ACTUAL_BALL_LINE; Dies `TryReceive`, its intercept line; RoboTeam
/// `ReceiveBall`): a kick within the kicker's aim tolerance (0.1 rad) is 0.17 m off at 1.7 m,
/// beyond a standing robot's reach.
pub fn receive(
    frame: &Frame,
    robot: RobotKey,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> Option<RobotCommand> {
    let me = frame.robot(robot)?;
    let ball = frame.ball?;
    let direction = ball.vel.try_normalize(1e-9)?;
    if ball.vel.norm() < params.team.receive_min_speed_mps {
        return None;
    }
    let ahead = (me.pos - ball.pos).dot(&direction);
    let reach = params.team.ball_reach_m(&frame.geometry);
    let held = frame
        .robots
        .iter()
        .any(|r| r.key != robot && (r.pos - ball.pos).norm() <= reach);
    if ahead <= 0.0 || held {
        return None;
    }
    let meet = ball.pos + direction * ahead;
    let limits = params.robot.limits();
    let wanted = toward_pose(me, meet, angle_of(-direction), &limits);
    Some(RobotCommand {
        motion: command(me, wanted, &limits, ramp),
        dribbler_speed_rpm: params.robot.dribbler_rpm,
        ..RobotCommand::stop(robot)
    })
}

/// *Get open*: drive to [`open_spot`], facing the ball to receive it; [`receive`] a pass
/// that is on its way.
pub fn get_open(
    frame: &Frame,
    robot: RobotKey,
    passer: RobotKey,
    area: Area,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> RobotCommand {
    if let Some(meet) = receive(frame, robot, params, ramp) {
        return meet;
    }
    match open_spot(frame, robot, passer, area, params) {
        Some(spot) => go_to(frame, robot, spot, params, ramp),
        None => RobotCommand::stop(robot),
    }
}

/// Drive to `spot` and stop there, facing the ball (to receive it, mark, guard the goal or
/// wait for a restart).
pub fn go_to(
    frame: &Frame,
    robot: RobotKey,
    spot: Vector2<f64>,
    params: &ExecutorParams,
    ramp: &Ramp,
) -> RobotCommand {
    let Some(me) = frame.robot(robot) else {
        return RobotCommand::stop(robot);
    };
    let face = frame
        .ball
        .map_or(me.theta_rad, |b| angle_of(b.pos - me.pos));
    let limits = params.robot.limits();
    let wanted = toward_pose(me, spot, face, &limits);
    RobotCommand {
        motion: command(me, wanted, &limits, ramp),
        ..RobotCommand::stop(robot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::executor::motion::field_velocity;
    use crate::executor::testkit::{ME, frame, opponent, robot, v};
    use crate::world::Team;

    /// The ramp of a robot that stands still and was sent nothing.
    fn at_rest(f: &Frame) -> Ramp {
        Ramp::measured(f.robot(ME).expect("ME in the frame"), 1.0 / 60.0)
    }

    const PASSER: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 2,
    };

    /// The receiver's 1 m × 1 m area around (3, 0).
    fn receiver_area() -> Area {
        Area {
            min: v(2.5, -0.5),
            max: v(3.5, 0.5),
        }
    }

    #[test]
    fn drive_to_ball_heads_for_it_with_the_dribbler_on() {
        let f = frame(v(0.0, 0.0), vec![robot(ME, -1.0, 0.0, 0.0)]);
        let cmd = drive_to_ball(&f, ME, &ExecutorParams::default(), &at_rest(&f));
        let vel = field_velocity(0.0, &cmd.motion).linear;
        assert!(vel.x > 0.0 && vel.y.abs() < 1e-12, "{vel:?}");
        assert!(cmd.dribbler_speed_rpm > 0.0 && cmd.kick_speed_mps == 0.0);
    }

    #[test]
    fn clear_ball_kicks_toward_the_nearest_touch_line() {
        let params = ExecutorParams::default();
        // Ball in the +y half, the robot on its −y side facing +y: kick, as hard as allowed.
        let behind = frame(
            v(0.0, 0.5),
            vec![robot(ME, 0.0, 0.5 - 0.1165, std::f64::consts::FRAC_PI_2)],
        );
        let cmd = clear_ball(&behind, ME, &params, &at_rest(&behind));
        assert_eq!(cmd.kick_speed_mps, params.kick.max_speed_mps);
        // From the +y side it goes around first, kicker disarmed.
        let front = frame(v(0.0, 0.5), vec![robot(ME, 0.0, 0.8, -1.5)]);
        assert_eq!(
            clear_ball(&front, ME, &params, &at_rest(&front)).kick_speed_mps,
            0.0
        );
        // In the −y half the kick goes toward −y: from the +y side of the ball.
        let mirrored = frame(
            v(0.0, -0.5),
            vec![robot(ME, 0.0, -0.5 + 0.1165, -std::f64::consts::FRAC_PI_2)],
        );
        assert_eq!(
            clear_ball(&mirrored, ME, &params, &at_rest(&mirrored)).kick_speed_mps,
            params.kick.max_speed_mps
        );
    }

    #[test]
    fn clear_ball_on_the_long_axis_keeps_its_side_whatever_the_noise() {
        // The ball resting on y = 0 seen a millimetre either side, the robot in front of it
        // (+x) and 20 mm to its −y side: both frames send it the same way round, to the −y
        // side, to kick toward +y.
        let params = ExecutorParams::default();
        let heading = |ball_y: f64| {
            let f = frame(
                v(0.0, ball_y),
                vec![robot(ME, 0.26, -0.02, std::f64::consts::PI)],
            );
            let vel = field_velocity(
                std::f64::consts::PI,
                &clear_ball(&f, ME, &params, &at_rest(&f)).motion,
            );
            vel.linear
        };
        for ball_y in [0.001, -0.001] {
            let vel = heading(ball_y);
            assert!(vel.y < 0.0 && vel.x < 0.0, "ball at y = {ball_y}: {vel:?}");
        }
    }

    #[test]
    fn get_open_moves_out_of_the_shadow_of_a_marker() {
        let params = ExecutorParams::default();
        let area = receiver_area();
        let marked = frame(
            v(0.11, 0.0),
            vec![
                robot(PASSER, 0.0, 0.0, 0.0),
                robot(ME, 3.0, 0.0, std::f64::consts::PI),
                opponent(5, 1.5, 0.0),
            ],
        );
        let spot = open_spot(&marked, ME, PASSER, area, &params).unwrap();
        let e = |p| evaluate_pass(&marked, PASSER, p, &params.labels);
        assert!(area.contains(spot));
        assert!(
            e(spot) > e(v(3.0, 0.0)) + params.team.open_hysteresis,
            "{spot:?}"
        );
        assert!(spot.y.abs() > 0.2, "out of the marker's shadow: {spot:?}");
        // The command drives there.
        let cmd = get_open(&marked, ME, PASSER, area, &params, &at_rest(&marked));
        let vel = field_velocity(std::f64::consts::PI, &cmd.motion).linear;
        assert!(vel.dot(&(spot - v(3.0, 0.0))) > 0.0);
        // Unmarked, the receiver's own spot is as good as any: it stays.
        let open = frame(
            v(0.11, 0.0),
            vec![
                robot(PASSER, 0.0, 0.0, 0.0),
                robot(ME, 3.0, 0.0, std::f64::consts::PI),
            ],
        );
        assert_eq!(
            open_spot(&open, ME, PASSER, area, &params),
            Some(v(3.0, 0.0))
        );
    }

    #[test]
    fn no_open_spot_lies_beside_the_ball() {
        // The passer holds the ball at (0.11, 0) and the area reaches it (a field edge pushed
        // it back onto the ball): E rates the shortest pass best, so without the limit the
        // receiver would stand next to the ball. Every spot it picks is 0.4 m away or more,
        // wherever it starts.
        let params = ExecutorParams::default();
        let area = Area {
            min: v(-0.3, -0.6),
            max: v(0.9, 0.6),
        };
        for (x, y) in [(0.25, 0.0), (0.5, 0.3), (0.8, -0.5)] {
            let f = frame(
                v(0.11, 0.0),
                vec![
                    robot(PASSER, 0.0, 0.0, 0.0),
                    robot(ME, x, y, std::f64::consts::PI),
                ],
            );
            let spot = open_spot(&f, ME, PASSER, area, &params).unwrap();
            assert!(area.contains(spot), "{spot:?}");
            assert!(
                (spot - v(0.11, 0.0)).norm() >= 0.4 - 1e-9,
                "from ({x}, {y}): {spot:?}"
            );
        }
    }

    #[test]
    fn between_two_equal_open_spots_get_open_takes_the_nearer() {
        // A marker on the pass line: the open spots left and right are mirror images, equally
        // good. The receiver 10 mm to one side goes to that side, every frame.
        let params = ExecutorParams::default();
        let area = Area {
            min: v(2.5, -1.0),
            max: v(3.5, 1.0),
        };
        for side in [1.0, -1.0] {
            let f = frame(
                v(0.11, 0.0),
                vec![
                    robot(PASSER, 0.0, 0.0, 0.0),
                    robot(ME, 3.0, 0.01 * side, std::f64::consts::PI),
                    opponent(5, 0.6, 0.0),
                ],
            );
            let spot = open_spot(&f, ME, PASSER, area, &params).unwrap();
            assert!(spot.y * side > 0.2, "side {side}: {spot:?}");
        }
    }

    #[test]
    fn a_pass_on_its_way_is_met_on_its_line() {
        // The ball rolls along +x at 3 m/s from (0.5, 0); the receiver stands at (3, 0.2),
        // 0.2 m beside the line, beyond its reach (0.09 + 0.0215 m): it drives toward
        // (3, 0), the line's point nearest it, facing the ball (−x).
        let params = ExecutorParams::default();
        let area = receiver_area();
        let mut f = frame(
            v(0.5, 0.0),
            vec![
                robot(PASSER, -0.5, 0.0, 0.0),
                robot(ME, 3.0, 0.2, std::f64::consts::PI),
            ],
        );
        f.ball.as_mut().unwrap().vel = v(3.0, 0.0);
        let cmd = receive(&f, ME, &params, &at_rest(&f)).expect("a pass on its way");
        let vel = field_velocity(std::f64::consts::PI, &cmd.motion).linear;
        assert!(vel.y < 0.0 && vel.x.abs() < 1e-9, "{vel:?}");
        assert!(cmd.dribbler_speed_rpm > 0.0 && cmd.kick_speed_mps == 0.0);
        assert_eq!(get_open(&f, ME, PASSER, area, &params, &at_rest(&f)), cmd);
        // Moving away from the receiver, slower than 0.7 m/s, or on a robot's dribbler (the
        // passer carrying it at 3 m/s, 0.11 m ahead of its centre): no pass to meet.
        let mut away = f.clone();
        away.ball.as_mut().unwrap().vel = v(-3.0, 0.0);
        let mut slow = f.clone();
        slow.ball.as_mut().unwrap().vel = v(0.6, 0.0);
        let mut carried = f.clone();
        carried.ball.as_mut().unwrap().pos = v(-0.39, 0.0);
        for (name, frame) in [("away", away), ("slow", slow), ("carried", carried)] {
            assert!(
                receive(&frame, ME, &params, &at_rest(&frame)).is_none(),
                "{name}"
            );
        }
    }
}
