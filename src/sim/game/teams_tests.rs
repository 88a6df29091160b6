//! Tests of the free-play teams' spots: stoppages, kick-offs, the defence area, off the ball.

use super::*;
use crate::world::Division;

#[test]
fn a_stoppage_spot_is_reached_round_the_ball_never_through_it() {
    let v = Vector2::new;
    let ball = v(0.0, 0.0);
    // The way passes 0.7 m from the ball: straight there.
    assert_eq!(
        round_the_ball(v(-1.0, 0.7), ball, v(1.0, 0.7), 0.6),
        v(1.0, 0.7)
    );
    // A free kick's taker on the far side of the ball, just above the line, its spot
    // 0.6 m behind the ball: a quarter turn round the ball, the shorter way (over the
    // top), 0.6 m out.
    let via = round_the_ball(v(0.6, 0.01), ball, v(-0.6, 0.0), 0.6);
    assert!((via.norm() - 0.6).abs() < 1e-9, "{via}");
    assert!(via.x.abs() < 0.02 && via.y > 0.0, "{via}");
    // Inside the 0.6 m: straight out first.
    let out = round_the_ball(v(0.1, 0.0), ball, v(-0.6, 0.0), 0.6);
    assert!((out - v(0.6, 0.0)).norm() < 1e-9, "{out}");
    // A kick-off's kicker, whose spot is 0.25 m from the ball, goes there straight.
    assert_eq!(
        round_the_ball(v(-1.0, 0.0), ball, v(-0.25, 0.0), 0.6),
        v(-0.25, 0.0)
    );
}

#[test]
fn a_robot_off_the_ball_never_heads_into_its_reach() {
    let v = Vector2::new;
    let ball = v(0.0, 0.0);
    let reach = 0.1415;
    // A spot 0.1 m from the ball (beside a teammate's dribbler) moves out to the reach.
    let to = off_the_ball(v(0.5, 0.0), ball, v(0.1, 0.0), reach);
    assert!((to - v(reach, 0.0)).norm() < 1e-9, "{to}");
    // A spot on the ball: out toward the robot.
    let to = off_the_ball(v(0.0, 0.5), ball, ball, reach);
    assert!((to - v(0.0, reach)).norm() < 1e-9, "{to}");
    // A spot beyond the ball: round it, not through it (a quarter turn at the reach).
    let to = off_the_ball(v(-0.5, 0.01), ball, v(0.5, 0.0), reach);
    assert!((to.norm() - reach).abs() < 1e-9 && to.y > 0.0, "{to}");
    // Clear of the ball: the spot itself.
    assert_eq!(
        off_the_ball(v(-0.5, 0.5), ball, v(0.5, 0.5), reach),
        v(0.5, 0.5)
    );
}

#[test]
fn kickoff_spots_keep_every_robot_in_its_half_and_defenders_outside_the_circle() {
    let g = Division::B.geometry();
    for team in [Team::Yellow, Team::Blue] {
        for kicking in [Team::Yellow, Team::Blue] {
            for id in 0..ROBOTS_PER_TEAM {
                let key = RobotKey { team, id };
                let (spot, _) = kickoff_spot(key, kicking, Team::Blue, &g);
                let s = attack_sign(team, Team::Blue);
                assert!(spot.x * s < 0.0, "{key:?} at {spot:?} not in its half");
                if team != kicking {
                    assert!(spot.norm() > 0.5, "{key:?} inside the centre circle");
                }
            }
        }
    }
    // Blue defends +x: its kicker waits 0.25 m on the +x side of the centre.
    let blue_1 = RobotKey {
        team: Team::Blue,
        id: 1,
    };
    let (spot, heading) = kickoff_spot(blue_1, Team::Blue, Team::Blue, &g);
    assert_eq!(spot, Vector2::new(0.25, 0.0));
    assert_eq!(heading, std::f64::consts::PI);
}

#[test]
fn defence_area_bounds() {
    let g = Division::B.geometry();
    assert!(in_defence_area(Vector2::new(-4.2, 0.5), -1.0, &g));
    assert!(!in_defence_area(Vector2::new(-3.4, 0.5), -1.0, &g));
    assert!(!in_defence_area(Vector2::new(-4.2, 1.1), -1.0, &g));
    assert!(!in_defence_area(Vector2::new(4.2, 0.5), -1.0, &g));
    assert!(in_defence_area(Vector2::new(4.2, 0.5), 1.0, &g));
}
