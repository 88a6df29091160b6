//! Tests of the whole physics on the engine: the ball's roll, the drive's limits, pushing
//! stalemates, the dribbler in turns (the property behind eq. 5), the kicker, determinism.

use nalgebra::Vector2;

use super::params::SimParams;
use super::physics::Simulator;
use super::scenario::{BallPlacement, RobotPlacement, Teleport};
use super::vision::running_referee;
use crate::executor::{Motion, RobotCommand};
use crate::world::{Division, Frame, RobotKey, Team};

const BLUE0: RobotKey = RobotKey {
    team: Team::Blue,
    id: 0,
};
const YELLOW0: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 0,
};

fn sim() -> Simulator {
    Simulator::new(SimParams::default(), Division::B.geometry(), 1)
}

fn quiet_sim() -> Simulator {
    let mut params = SimParams::default();
    params.robot.velocity_noise_abs = 0.0;
    params.robot.velocity_noise_rel = 0.0;
    params.robot.kick_speed_noise_rel = 0.0;
    params.robot.kick_direction_noise_rad = 0.0;
    Simulator::new(params, Division::B.geometry(), 1)
}

fn robot(key: RobotKey, x: f64, y: f64, theta: f64) -> RobotPlacement {
    RobotPlacement {
        key,
        pos: Vector2::new(x, y),
        theta_rad: theta,
        vel: Vector2::zeros(),
        present: true,
    }
}

fn place(
    sim: &mut Simulator,
    ball: Vector2<f64>,
    ball_vel: Vector2<f64>,
    robots: Vec<RobotPlacement>,
) {
    sim.apply(&Teleport {
        ball: Some(BallPlacement {
            pos: ball,
            vel: ball_vel,
        }),
        robots,
    });
}

fn truth(sim: &Simulator) -> Frame {
    sim.truth_frame(&running_referee())
}

fn command(key: RobotKey, motion: Motion, dribbler_rpm: f64, kick_mps: f64) -> RobotCommand {
    RobotCommand {
        robot: key,
        motion,
        kick_speed_mps: kick_mps,
        kick_angle_deg: 0.0,
        dribbler_speed_rpm: dribbler_rpm,
    }
}

fn global(vx: f64, vy: f64, w: f64) -> Motion {
    Motion::Global {
        vx_mps: vx,
        vy_mps: vy,
        angular_radps: w,
    }
}

/// Ball distance from the robot's dribbler rest point (m).
fn ball_off_bar(f: &Frame, key: RobotKey) -> f64 {
    let r = f.robot(key).unwrap();
    let ball = f.ball.unwrap().pos;
    let heading = Vector2::new(r.theta_rad.cos(), r.theta_rad.sin());
    (ball - (r.pos + heading * 0.097)).norm()
}

#[test]
fn a_rolling_ball_stops_where_the_two_phase_model_says() {
    let mut sim = sim();
    // 2 m/s from the centre along +x, no robots: slide 2 → 1.38 m/s over 0.2687 m, roll
    // 1.9044 / 0.7 = 2.7206 m; 2.989 m in all (the last 0.01 m/s is cut: 0.1 mm).
    place(
        &mut sim,
        Vector2::new(-2.0, 0.0),
        Vector2::new(2.0, 0.0),
        vec![],
    );
    for _ in 0..60 * 8 {
        sim.step_frame(&[]);
    }
    let ball = truth(&sim).ball.unwrap();
    assert_eq!(ball.vel, Vector2::zeros(), "at rest after 8 s");
    // The engine moves the ball by its speed at the start of each step: a · dt / 2 per unit
    // time, 0.35 · (1/240) / 2 · 3.9 s ≈ 3 mm over the roll (the slide adds 0.2 mm); 10 mm
    // bounds it.
    assert!((ball.pos.x - (-2.0 + 2.989)).abs() < 0.01, "{:?}", ball.pos);
}

#[test]
fn a_ball_bounces_off_the_wall_with_the_walls_restitution() {
    let mut sim = sim();
    // Toward the touch-line wall at y = 3.3 (field 3 + run-off 0.3) at 1 m/s, rolling.
    place(
        &mut sim,
        Vector2::new(0.0, 3.0),
        Vector2::new(0.0, 1.0),
        vec![],
    );
    let mut max_back = 0.0f64;
    for _ in 0..60 {
        sim.step_frame(&[]);
        max_back = max_back.min(truth(&sim).ball.unwrap().vel.y);
    }
    // By hand: it slides from 1 to 0.69 m/s over 0.0672 m, then rolls the remaining
    // 0.2113 m to the wall's face (3.2785 m for its centre): √(0.4761 − 0.7 · 0.2113) =
    // 0.573 m/s at impact, 0.5 · 0.573 = 0.287 m/s back. One physics step of friction
    // (0.35 / 240) and the step's position error bound the difference.
    assert!((-max_back - 0.287).abs() < 0.01, "rebound {max_back}");
}

#[test]
fn a_robot_accelerates_at_its_limit_and_keeps_its_top_speed() {
    let mut sim = quiet_sim();
    place(
        &mut sim,
        Vector2::new(3.0, 2.5),
        Vector2::zeros(),
        vec![robot(BLUE0, -3.5, 0.0, 0.0)],
    );
    let go = [command(BLUE0, global(5.0, 0.0, 0.0), 0.0, 0.0)];
    for _ in 0..30 {
        sim.step_frame(&go);
    }
    // 0.5 s at 4.7 m/s² = 2.35 m/s.
    let v = truth(&sim).robot(BLUE0).unwrap().vel.x;
    assert!((v - 2.35).abs() < 0.03, "{v}");
    for _ in 0..60 {
        sim.step_frame(&go);
    }
    let v = truth(&sim).robot(BLUE0).unwrap().vel.x;
    assert!((v - 3.7).abs() < 0.01, "top speed {v}");
}

#[test]
fn a_team_with_its_own_drive_is_faster_and_the_other_team_is_not() {
    let mut sim = quiet_sim();
    let faster = sim.params().robot.with_speed_scale(1.3);
    sim.set_team_drive(Team::Blue, faster);
    place(
        &mut sim,
        Vector2::new(3.0, 2.5),
        Vector2::zeros(),
        vec![
            robot(BLUE0, -3.5, 1.0, 0.0),
            robot(YELLOW0, -3.5, -1.0, 0.0),
        ],
    );
    let go = [
        command(BLUE0, global(6.0, 0.0, 0.0), 0.0, 0.0),
        command(YELLOW0, global(6.0, 0.0, 0.0), 0.0, 0.0),
    ];
    let speeds = |sim: &Simulator| {
        let f = truth(sim);
        (
            f.robot(BLUE0).unwrap().vel.x,
            f.robot(YELLOW0).unwrap().vel.x,
        )
    };
    for _ in 0..30 {
        sim.step_frame(&go);
    }
    // 0.5 s at 1.3 · 4.7 = 6.11 m/s² and at 4.7 m/s².
    let (blue, yellow) = speeds(&sim);
    assert!((blue - 3.055).abs() < 0.03, "{blue}");
    assert!((yellow - 2.35).abs() < 0.03, "{yellow}");
    for _ in 0..60 {
        sim.step_frame(&go);
    }
    // Top speeds 1.3 · 3.7 = 4.81 and 3.7 m/s.
    let (blue, yellow) = speeds(&sim);
    assert!((blue - 4.81).abs() < 0.01, "top speed {blue}");
    assert!((yellow - 3.7).abs() < 0.01, "top speed {yellow}");
}

#[test]
fn two_robots_driving_into_each_other_stall() {
    let mut sim = quiet_sim();
    place(
        &mut sim,
        Vector2::new(3.0, 2.5),
        Vector2::zeros(),
        vec![
            robot(BLUE0, -0.3, 0.0, 0.0),
            robot(YELLOW0, 0.3, 0.0, std::f64::consts::PI),
        ],
    );
    let push = [
        command(BLUE0, global(1.0, 0.0, 0.0), 0.0, 0.0),
        command(YELLOW0, global(-1.0, 0.0, 0.0), 0.0, 0.0),
    ];
    for _ in 0..120 {
        sim.step_frame(&push);
    }
    let f = truth(&sim);
    let (b, y) = (f.robot(BLUE0).unwrap(), f.robot(YELLOW0).unwrap());
    // Equal robots, equal finite forces: they meet front to front (2 × 75 mm apart) in the
    // middle and stay there.
    assert!((y.pos.x - b.pos.x - 0.15).abs() < 0.005, "{b:?} {y:?}");
    assert!(b.vel.norm() < 0.05 && y.vel.norm() < 0.05, "{b:?} {y:?}");
    assert!((b.pos.x + y.pos.x).abs() < 0.02, "stalled in the middle");
}

/// Drives a circle of radius `radius` at `speed` with the ball on the dribbler, facing
/// `offset_rad` inward of the tangent; whether the ball is still on the bar after one lap.
fn circle_keeps_ball(speed: f64, radius: f64, offset_rad: f64) -> bool {
    let mut sim = quiet_sim();
    // Robot at (0, −R) heading +x (tangent of a counter-clockwise circle about the origin),
    // turned inward by the offset; the ball on its bar.
    let theta = offset_rad;
    let start = Vector2::new(0.0, -radius);
    let ball = start + Vector2::new(theta.cos(), theta.sin()) * 0.097;
    place(
        &mut sim,
        ball,
        Vector2::zeros(),
        vec![robot(BLUE0, start.x, start.y, theta)],
    );
    let lap_s = 2.0 * std::f64::consts::PI * radius / speed;
    let frames = ((1.0 + lap_s) * 60.0) as usize;
    for k in 0..frames {
        let f = truth(&sim);
        let r = f.robot(BLUE0).unwrap();
        // Ramp up over the first second (0.5 · speed² / R of extra tangential demand at most).
        let s = speed * (k as f64 / 60.0).min(1.0);
        let around = r.pos.y.atan2(r.pos.x);
        let tangent = around + std::f64::consts::FRAC_PI_2;
        let radial_error = r.pos.norm() - radius;
        let omega = s / radius;
        let heading_error = crate::world::units::wrap_angle(tangent + offset_rad - r.theta_rad);
        let v = Vector2::new(tangent.cos(), tangent.sin()) * s
            - Vector2::new(around.cos(), around.sin()) * (2.0 * radial_error);
        sim.step_frame(&[command(
            BLUE0,
            global(v.x, v.y, omega + 5.0 * heading_error),
            1432.0,
            0.0,
        )]);
        if ball_off_bar(&truth(&sim), BLUE0) > 0.03 {
            return false;
        }
    }
    true
}

/// Eq. 5's offset φ = atan(ω²R / (μ g)) for the circle.
fn eq5_offset(speed: f64, radius: f64, mu: f64) -> f64 {
    (speed * speed / radius / (mu * 9.81)).atan()
}

#[test]
fn facing_inward_by_eq5_keeps_the_ball_where_facing_the_tangent_loses_it() {
    // The property eq. 5 rests on. Circles of 0.3 m at rising speed, ω²R from 2.0 to 4.6
    // m/s² (inside the drive's 4.7 m/s²); μ = 0.5 as the executor's default (TIGERs'
    // k = 0.02). By hand, φ = 0 needs 0.046 · ω²R across the bar, which holds 0.8 · 0.25 N:
    // lost from ω²R = 4.35 m/s²; eq. 5's offset halves the lateral demand there.
    let radius = 0.3;
    let speeds: Vec<f64> = (0..=13).map(|i| 0.78 + 0.03 * f64::from(i)).collect();
    let first_loss = |offset: &dyn Fn(f64) -> f64| {
        speeds
            .iter()
            .copied()
            .find(|&s| !circle_keeps_ball(s, radius, offset(s)))
    };
    let tangent_loss = first_loss(&|_| 0.0);
    let eq5_loss = first_loss(&|s| eq5_offset(s, radius, 0.5));
    let lost_at = tangent_loss.expect("φ = 0 loses the ball on a tight enough circle");
    assert!(
        eq5_loss.is_none_or(|s| s > lost_at),
        "φ = 0 lost it at ω²R = {:.2}, eq. 5 at {:?}",
        lost_at * lost_at / radius,
        eq5_loss.map(|s| s * s / radius)
    );
}

#[test]
fn turning_in_place_too_fast_throws_the_ball_off() {
    // In place, the roller's 0.25 N pull is the ball's only centripetal force: lost above
    // ω = √(0.25 / (0.046 · 0.097)) = 7.5 rad/s.
    let spin = |omega: f64| {
        let mut sim = quiet_sim();
        place(
            &mut sim,
            Vector2::new(0.097, 0.0),
            Vector2::zeros(),
            vec![robot(BLUE0, 0.0, 0.0, 0.0)],
        );
        for _ in 0..120 {
            sim.step_frame(&[command(BLUE0, global(0.0, 0.0, omega), 1432.0, 0.0)]);
        }
        ball_off_bar(&truth(&sim), BLUE0) < 0.03
    };
    assert!(spin(5.0), "5 rad/s keeps the ball");
    assert!(!spin(10.0), "10 rad/s loses it");
}

#[test]
fn the_kicker_fires_on_front_contact_only() {
    let mut sim = quiet_sim();
    place(
        &mut sim,
        Vector2::new(0.097, 0.0),
        Vector2::zeros(),
        vec![robot(BLUE0, 0.0, 0.0, 0.0)],
    );
    sim.step_frame(&[command(BLUE0, global(0.0, 0.0, 0.0), 0.0, 4.0)]);
    let ball = truth(&sim).ball.unwrap();
    // 4 m/s, less 4 steps of sliding friction (3.9 m/s² · 4/240 s = 0.065 m/s).
    let expected = 4.0 - 4.0 * 3.9 / 240.0;
    assert!(
        (ball.vel.x - expected).abs() < 1e-6 && ball.vel.y.abs() < 1e-6,
        "{ball:?}"
    );
    assert_eq!(sim.stats().kicks, 1);
    // Ball behind the robot: an armed kicker does nothing.
    let mut sim = quiet_sim();
    place(
        &mut sim,
        Vector2::new(-0.12, 0.0),
        Vector2::zeros(),
        vec![robot(BLUE0, 0.0, 0.0, 0.0)],
    );
    sim.step_frame(&[command(BLUE0, global(0.0, 0.0, 0.0), 0.0, 4.0)]);
    assert_eq!(sim.stats().kicks, 0);
}

#[test]
fn the_same_seed_gives_bit_identical_states() {
    let run = |seed: u64| {
        let mut sim = Simulator::new(SimParams::default(), Division::B.geometry(), seed);
        place(
            &mut sim,
            Vector2::new(0.0, 0.0),
            Vector2::new(1.5, 0.3),
            vec![robot(BLUE0, -0.5, 0.0, 0.0), robot(YELLOW0, 0.5, 0.1, 3.0)],
        );
        for _ in 0..180 {
            sim.step_frame(&[
                command(BLUE0, global(1.0, 0.2, 1.0), 1000.0, 0.0),
                command(YELLOW0, global(-1.0, 0.0, -2.0), 1000.0, 3.0),
            ]);
        }
        truth(&sim)
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}
