//! Tests of a kicked ball's path: targets, receptions, deflections and outcomes.

use super::*;
use crate::events::scenes::{
    A, B, C, DT, frame, kick_onto, kicked_ball, kicks, possessions, robot, run,
};
use crate::events::{Event, PossessionEnd, PossessionStart};
use crate::world::RobotState;
use nalgebra::Vector2;

#[test]
fn a_completed_pass() {
    // B waits at 3 m facing A; the ball stops on B's dribbler. Yellow attacks −x, so the
    // kick is aimed at B, not at a goal.
    let (events, arrive) = kick_onto(B, 3.0, 2.0, false);
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1);
    let kick = kick[0];
    assert_eq!(
        (kick.kicker, kick.target, kick.intended_receiver),
        (A, KickTarget::Pass, Some(B))
    );
    assert_eq!(
        (kick.outcome, kick.receiver),
        (KickOutcome::Completed, Some(B))
    );
    assert!((kick.t_s - 0.5).abs() < DT, "kick at {}", kick.t_s);
    // The scene's ball slides at the 3 m/s² the kick fit corrects for: the fitted line
    // through 0.1 s of it, taken back to the kick, is 4 m/s up to the 60 Hz sampling.
    assert!((kick.speed_mps - 4.0).abs() < 0.02, "{}", kick.speed_mps);
    let p = possessions(&events);
    assert_eq!(p[0].robot, A);
    // The game runs from the first frame: no restart command was seen being given.
    assert_eq!(
        (p[0].start, p[0].end),
        (PossessionStart::Collected, PossessionEnd::Kick)
    );
    assert!((p[0].t_end_s - kick.t_s).abs() < 1e-9);
    assert_eq!((p[1].robot, p[1].start), (B, PossessionStart::Received));
    assert!((p[1].t_start_s - arrive).abs() <= DT + 1e-9);
}

#[test]
fn a_kick_straight_into_an_opponent() {
    // C stands 0.5 m ahead of A, facing it; the ball stops against C.
    let (events, _) = kick_onto(C, 0.5, 1.5, true);
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1);
    // The ray from (0.11, 0) along +x hits the goal at +6 m that yellow attacks: a shot,
    // blocked by a field player.
    assert_eq!(
        (kick[0].target, kick[0].outcome, kick[0].receiver),
        (KickTarget::Shot, KickOutcome::Blocked, Some(C))
    );
    let p = possessions(&events);
    assert_eq!((p[1].robot, p[1].start), (C, PossessionStart::Intercepted));
}

#[test]
fn chips_are_told_from_flat_kicks_where_the_height_is_known() {
    // The same kick four times: no height (vision without camera positions), flat
    // (z = 0), a chip that rises to 0.3 m, and a chip recognised on its way down (seen at
    // 0.1 m with its flight's fitted apex at 0.25 m).
    for (height, apex, want) in [
        (None, None, None),
        (Some(0.0), None, Some(false)),
        (Some(0.3), None, Some(true)),
        (Some(0.1), Some(0.25), Some(true)),
    ] {
        let events = run(1.2, |t| {
            let mut f = frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], true);
            if let Some(ball) = f.ball.as_mut() {
                let flying = (0.6..0.9).contains(&t);
                ball.height_m = height.map(|h: f64| if flying { h } else { 0.0 });
                ball.apex_m = apex.filter(|_| flying);
            }
            f
        });
        assert_eq!(kicks(&events)[0].chipped, want, "{height:?} {apex:?}");
    }
}

#[test]
fn a_stoppage_ends_the_pass_in_flight() {
    let events = run(1.5, |t| {
        frame(
            t,
            kicked_ball(t),
            vec![
                robot(A, 0.0, 0.0, 0.0),
                robot(B, 5.0, 0.0, std::f64::consts::PI),
            ],
            t < 0.8,
        )
    });
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1);
    assert_eq!(
        (kick[0].outcome, kick[0].receiver),
        (KickOutcome::Stopped, None)
    );
    assert!((kick[0].t_end_s - 0.8).abs() <= DT + 1e-9);
}

#[test]
fn a_ball_leaving_the_field_ends_everything() {
    // Kicked along +y from (0, 4.4): the touch line of a Div A field is at 4.5 m.
    let events = run(1.2, |t| {
        let ball = if t < 0.5 {
            (0.0, 4.4115, 0.0, 0.0)
        } else {
            (0.0, 4.4115 + 3.0 * (t - 0.5), 0.0, 3.0)
        };
        frame(
            t,
            ball,
            vec![robot(A, 0.0, 4.3, std::f64::consts::FRAC_PI_2)],
            true,
        )
    });
    let kick = kicks(&events);
    assert_eq!(
        (kick[0].target, kick[0].outcome),
        (KickTarget::Clear, KickOutcome::Out)
    );
    assert!(kick[0].end_pos.y > 4.5 + 0.0215);
}

/// The ball on A's dribbler at (0.1115, `y`) until 0.5 s, then kicked along +x at `speed`
/// (m/s), without friction.
fn kicked_along_x(t: f64, y: f64, speed: f64) -> (f64, f64, f64, f64) {
    if t < 0.5 {
        (0.1115, y, 0.0, 0.0)
    } else {
        (0.1115 + speed * (t - 0.5), y, speed, 0.0)
    }
}

/// A kicks along +x at 4 m/s (`kicked_ball`) among `robots`, and the ball comes to rest
/// against whatever stands at x = 3 m (its centre a robot radius plus a ball radius short of
/// it). Returns the events and when the ball arrived there.
fn kicked_to_rest_at_3_m(robots: Vec<RobotState>) -> (Vec<Event>, f64) {
    let stop_x = 3.0 - 0.1115;
    let arrive = 0.5 + (stop_x - 0.1115) / 4.0;
    let events = run(2.0, |t| {
        let ball = if t < arrive {
            kicked_ball(t)
        } else {
            (stop_x, 0.0, 0.0, 0.0)
        };
        frame(t, ball, robots.clone(), true)
    });
    (events, arrive)
}

#[test]
fn a_brush_is_no_reception_and_the_ball_goes_on() {
    // A shoots along +x. B stands 1.5 m ahead, 0.115 m beside the line (not in the ball's
    // way, which is within 0.1115 m), facing across it: the ball brushes it (its path comes
    // within the touch distance, 0.1215 m) and rolls on to C, which takes
    // it at 3 m: the shot was blocked by C, not received by B.
    let (events, arrive) = kicked_to_rest_at_3_m(vec![
        robot(A, 0.0, 0.0, 0.0),
        robot(B, 1.5, 0.115, std::f64::consts::FRAC_PI_2),
        robot(C, 3.0, 0.0, std::f64::consts::PI),
    ]);
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1);
    assert_eq!(
        (kick[0].target, kick[0].outcome, kick[0].receiver),
        (KickTarget::Shot, KickOutcome::Blocked, Some(C)),
        "{kick:?}"
    );
    assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9);
}

#[test]
fn a_deflection_that_ends_uncontrolled_is_deflected() {
    // A clears along y = 1.2 (beside the goal mouth); opponent C, 0.1 m beside the line,
    // brushes the ball, which rolls on over the goal line: `deflected`, C touched it.
    let events = run(3.0, |t| {
        let ball = kicked_along_x(t, 1.2, 4.0);
        frame(
            t,
            ball,
            vec![
                robot(A, 0.0, 1.2, 0.0),
                robot(C, 1.5, 1.3, std::f64::consts::FRAC_PI_2),
            ],
            true,
        )
    });
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1);
    assert_eq!(
        (kick[0].target, kick[0].outcome, kick[0].receiver),
        (KickTarget::Clear, KickOutcome::Deflected, Some(C)),
        "{kick:?}"
    );
}

/// A passes along +x at 4 m/s (`kicked_ball`) to B, 2 m ahead facing it, until the first
/// frame (60 Hz) at which the ball would be past B's front; from then on the ball is
/// `after(time since, front x)`. Returns the events and that frame's time.
fn pass_to_b(
    end_after: f64,
    after: impl Fn(f64, f64) -> (f64, f64, f64, f64),
) -> (Vec<Event>, f64) {
    let front = 2.0 - 0.1115;
    let arrive = (0..600)
        .map(|k| f64::from(k) * DT)
        .find(|&t| kicked_ball(t).0 >= front)
        .unwrap();
    let events = run(arrive + end_after, |t| {
        let ball = if t < arrive {
            kicked_ball(t)
        } else {
            after(t - arrive, front)
        };
        frame(
            t,
            ball,
            vec![
                robot(A, 0.0, 0.0, 0.0),
                robot(B, 2.0, 0.0, std::f64::consts::PI),
            ],
            true,
        )
    });
    (events, arrive)
}

#[test]
fn a_pass_that_bounces_off_the_dribbler_is_not_received() {
    // The ball reaches teammate B's dribbler and comes straight back off it at 0.8 m/s,
    // out of B's keep margin after three frames, and rests 0.32 m in front of it: B
    // touched it and never had it, a deflection. (A single frame on the dribbler used to
    // count as a reception.)
    let (events, _) = pass_to_b(2.5, |since, front| {
        if since < 0.4 {
            (front - 0.8 * since, 0.0, -0.8, 0.0)
        } else {
            (front - 0.32, 0.0, 0.0, 0.0)
        }
    });
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1, "{kick:?}");
    assert_eq!(
        (kick[0].outcome, kick[0].receiver),
        (KickOutcome::Deflected, Some(B)),
        "{kick:?}"
    );
}

#[test]
fn a_receiver_that_kicks_on_at_once_received_the_pass_at_its_first_touch() {
    // B stops the ball on its dribbler and kicks it back along −x at 3 m/s two frames
    // later, before the reception's 0.1 s hold is over: the pass was completed when the
    // ball reached B, and B's possession starts there.
    let fired = 2.0 * DT;
    let (events, arrive) = pass_to_b(1.0 + fired, |since, front| {
        if since < fired {
            (front, 0.0, 0.0, 0.0)
        } else {
            (front - 3.0 * (since - fired), 0.0, -3.0, 0.0)
        }
    });
    let kick = kicks(&events);
    assert_eq!(kick.len(), 2, "{kick:?}");
    assert_eq!(
        (kick[0].outcome, kick[0].receiver, kick[1].kicker),
        (KickOutcome::Completed, Some(B), B),
        "{kick:?}"
    );
    assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9, "{kick:?}");
    let p = possessions(&events);
    let b = p.iter().find(|p| p.robot == B).expect("B's possession");
    assert_eq!(b.start, PossessionStart::Received);
    assert!((b.t_start_s - arrive).abs() <= DT + 1e-9, "{p:?}");
}

#[test]
fn a_ball_stopping_against_a_robot_is_received() {
    // The ball stops against B's side (not on its dribbler): B controls it.
    let (events, arrive) = kicked_to_rest_at_3_m(vec![
        robot(A, 0.0, 0.0, 0.0),
        robot(B, 3.0, 0.0, std::f64::consts::FRAC_PI_2),
    ]);
    let kick = kicks(&events);
    assert_eq!(
        (kick[0].outcome, kick[0].receiver),
        (KickOutcome::Completed, Some(B)),
        "{kick:?}"
    );
    assert!((kick[0].t_end_s - arrive).abs() <= DT + 1e-9);
    let p = possessions(&events);
    assert_eq!((p[1].robot, p[1].start), (B, PossessionStart::Received));
}

#[test]
fn the_target_comes_from_the_path_before_anyone_else_touched_the_ball() {
    // A passes along +x at 3 m/s to B, 1.5 m ahead on the line. The ball grazes the back
    // of opponent C (facing away), 0.1 m beside the line 0.6 m ahead, after 0.16 s and
    // goes off at (1.5, −2) m/s. The target decided over the whole 0.15 s would read a
    // line bent by C's touch, which misses B; what A aimed at is the line up to C: a
    // pass to B, deflected by C.
    let graze = 0.5 + (0.6 - 0.1115) / 3.0;
    let events = run(3.0, |t| {
        let ball = if t < graze {
            kicked_along_x(t, 0.0, 3.0)
        } else if t < graze + 0.4 {
            let since = t - graze;
            (0.6 + 1.5 * since, -2.0 * since, 1.5, -2.0)
        } else {
            (1.2, -0.8, 0.0, 0.0)
        };
        let robots = vec![
            robot(A, 0.0, 0.0, 0.0),
            robot(B, 1.5, 0.0, std::f64::consts::PI),
            robot(C, 0.6, 0.1, std::f64::consts::FRAC_PI_2),
        ];
        frame(t, ball, robots, true)
    });
    let kick = kicks(&events);
    assert_eq!(kick.len(), 1, "{kick:?}");
    assert_eq!(
        (kick[0].target, kick[0].intended_receiver, kick[0].outcome),
        (KickTarget::Pass, Some(B), KickOutcome::Deflected),
        "{kick:?}"
    );
}

#[test]
fn the_target_comes_from_the_first_part_of_the_path() {
    // A kicks along +x; B stands 1 m beside the line 3 m ahead while the target is
    // decided (0.15 s), then runs onto the line at 2 m/s from 0.8 s: what B did later does
    // not make the kick a pass; the ray also misses the goal mouth (y = 1.5): a clear.
    let events = run(1.5, |t| {
        let ball = kicked_along_x(t, 1.5, 4.0);
        let mut b = robot(B, 3.0, 2.5, std::f64::consts::PI);
        if t >= 0.8 {
            b.pos.y -= (2.0 * (t - 0.8)).min(1.0);
            b.vel = Vector2::new(0.0, -2.0);
        }
        frame(t, ball, vec![robot(A, 0.0, 1.5, 0.0), b], true)
    });
    let kick = kicks(&events);
    assert_eq!(
        (kick[0].target, kick[0].intended_receiver),
        (KickTarget::Clear, None),
        "{kick:?}"
    );
}

#[test]
fn a_graze_is_a_deflection_once_the_ball_turns() {
    // A clears along y = 1.2 (beside the goal mouth); opponent C stands 1.5 m ahead, 0.113 m
    // beside the line on the goal's side, its back to the line: the ball's path between two frames stays beyond the bodies' reach
    // (0.1115 m) but within the touch distance (0.1215 m), as a graze between frames shows on
    // vision.
    // Past C the ball goes on over the goal line, turned away from C by `turn`. A ball rolls
    // straight unless something touches it: turned by more than 30°, C deflected it; straight
    // on, or turned by less than 30°, it went out untouched.
    let pass_c = 0.5 + (1.5 - 0.1115) / 4.0;
    for (turn_deg, want) in [
        (40.0, (KickOutcome::Deflected, Some(C))),
        (20.0, (KickOutcome::Out, None)),
        (0.0, (KickOutcome::Out, None)),
    ] {
        let turn = f64::to_radians(turn_deg);
        let events = run(3.0, |t| {
            let ball = if t < pass_c {
                kicked_along_x(t, 1.2, 4.0)
            } else {
                let (vx, vy) = (4.0 * turn.cos(), 4.0 * turn.sin());
                (1.5 + vx * (t - pass_c), 1.2 + vy * (t - pass_c), vx, vy)
            };
            frame(
                t,
                ball,
                vec![
                    robot(A, 0.0, 1.2, 0.0),
                    robot(C, 1.5, 1.087, -std::f64::consts::FRAC_PI_2),
                ],
                true,
            )
        });
        let kick = kicks(&events);
        assert_eq!(kick.len(), 1, "{turn_deg}°");
        assert_eq!(
            (kick[0].target, (kick[0].outcome, kick[0].receiver)),
            (KickTarget::Clear, want),
            "{turn_deg}°: {kick:?}"
        );
    }
}
