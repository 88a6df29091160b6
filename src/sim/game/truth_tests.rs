//! Unit tests of the truth recorder on hand-made frames and contacts.

use super::*;
use crate::world::{BallState, Division, RefereeState, RobotState};

const B1: RobotKey = RobotKey {
    team: Team::Blue,
    id: 1,
};
const B2: RobotKey = RobotKey {
    team: Team::Blue,
    id: 2,
};
const Y1: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 1,
};

fn robot(key: RobotKey, x: f64) -> RobotState {
    RobotState {
        key,
        pos: Vector2::new(x, 0.0),
        theta_rad: 0.0,
        vel: Vector2::zeros(),
        omega_radps: 0.0,
        visible: true,
    }
}

/// A running frame at `t_s` with the ball at `x` moving at `v` along +x, blue 1 at 0 facing
/// +x, blue 2 at 2 m facing it (−x) and yellow 1 at `y1_x` facing +x.
fn frame(t_s: f64, x: f64, v: f64, y1_x: f64) -> Frame {
    Frame {
        log_time_ns: (t_s * 1e9) as i64,
        t_s,
        ball: Some(BallState {
            pos: Vector2::new(x, 0.0),
            vel: Vector2::new(v, 0.0),
            height_m: Some(0.0),
            apex_m: None,
            visible: true,
        }),
        robots: vec![
            robot(Y1, y1_x),
            robot(B1, 0.0),
            RobotState {
                theta_rad: std::f64::consts::PI,
                ..robot(B2, 2.0)
            },
        ],
        referee: RefereeState {
            running: true,
            positive_half: Some(Team::Yellow),
            ..RefereeState::default()
        },
        geometry: Division::B.geometry(),
    }
}

fn pass_decision(t_s: f64) -> GameDecision {
    GameDecision {
        t_s,
        robot: B1,
        behaviour: Behaviour::Sda,
        intent: Some(Intent::Pass { receiver: B2 }),
        skill: Some(Skill::Kick),
        chosen: Some(Skill::Kick),
        evaluation: Some(0.8),
        aligned: Some(true),
        threat: Some(false),
        progress: None,
    }
}

fn kick(t_s: f64) -> SimKick {
    SimKick {
        robot: B1,
        t_s,
        vel: Vector2::new(2.5, 0.0),
    }
}

fn facts<'a>(
    touches: &'a [RobotKey],
    kicks: &'a [SimKick],
    decisions: &'a [GameDecision],
) -> StepFacts<'a> {
    StepFacts {
        touches,
        kicks,
        decisions,
    }
}

/// A recorder that saw blue 1 pass to blue 2 at 1 s (yellow 1 3 m behind) and the ball leave:
/// 0.17 m from blue 1 after one frame (beyond the 0.16 m).
fn passed() -> TruthRecorder {
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    let d = [pass_decision(1.0)];
    r.push(&frame(1.0, 0.1, 0.0, -3.0), facts(&[B1], &[kick(1.0)], &d));
    r.push(&frame(1.02, 0.17, 2.5, -3.0), facts(&[], &[], &[]));
    r
}

#[test]
fn a_pass_the_teammate_takes_on_its_dribbler_is_completed() {
    let mut r = passed();
    // At blue 2's front 0.8 s later, on its dribbler, and kept there for the events' 0.1 s.
    r.push(&frame(1.8, 1.9, 1.0, -3.0), facts(&[B2], &[], &[]));
    for t in [1.85, 1.9] {
        r.push(&frame(t, 1.9, 0.0, -3.0), facts(&[B2], &[], &[]));
    }
    let truth = r.finish();
    assert_eq!(truth.blocked_kicks, 0);
    assert_eq!(truth.kicks.len(), 1);
    let k = &truth.kicks[0];
    assert_eq!(
        (k.kicker, k.intent),
        (B1, Some(Intent::Pass { receiver: B2 }))
    );
    assert_eq!(k.outcome, Some(KickOutcome::Completed));
    assert_eq!(k.receiver, Some(B2));
    // P and A on the true frame: yellow 1 is 3.1 m from the ball (no threat); blue 1
    // faces the ball 0.1 m ahead on the line to blue 2 (aligned).
    assert_eq!(truth.frames.len(), 1);
    assert!(!truth.frames[0].threat && truth.frames[0].aligned);
}

#[test]
fn a_pass_held_against_the_receivers_back_is_not_on_its_dribbler() {
    // As above, but blue 2 faces away (+x): the ball stays 0.1 m behind its centre, rolling
    // at 0.5 m/s with it, for 0.15 s and no contact. By the events' margins the ball is on no
    // dribbler, so nobody controls it, and the kick is still open when the game ends.
    let mut r = passed();
    for t in [1.8, 1.85, 1.9, 1.95] {
        let mut f = frame(t, 1.9, 0.5, -3.0);
        f.robots[2].theta_rad = 0.0;
        r.push(&f, facts(&[], &[], &[]));
    }
    let truth = r.finish();
    let k = &truth.kicks[0];
    assert_eq!((k.outcome, k.receiver), (Some(KickOutcome::Stopped), None));
}

#[test]
fn a_pass_that_comes_straight_off_the_teammates_bar_is_deflected() {
    // As above, but the ball is on blue 2's bar for one frame only and comes back off it at
    // 1 m/s, out of its reach, to rest 0.5 m in front of it: blue 2 touched it and never
    // controlled it, as the labeller reads it (events' `reception_hold_s`).
    let mut r = passed();
    r.push(&frame(1.8, 1.9, 1.0, -3.0), facts(&[B2], &[], &[]));
    r.push(&frame(1.85, 1.85, -1.0, -3.0), facts(&[], &[], &[]));
    let mut t = 1.9;
    while t < 4.0 {
        r.push(&frame(t, 1.5, 0.0, -3.0), facts(&[], &[], &[]));
        t += 0.05;
    }
    let truth = r.finish();
    let k = &truth.kicks[0];
    assert_eq!(
        (k.outcome, k.receiver),
        (Some(KickOutcome::Deflected), Some(B2))
    );
}

#[test]
fn a_firing_into_a_ball_pressed_against_an_opponent_is_no_kick() {
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    let d = [pass_decision(1.0)];
    // Yellow 1 stands 0.2 m ahead, its hull on the ball.
    r.push(
        &frame(1.0, 0.1, 0.0, 0.2),
        facts(&[B1, Y1], &[kick(1.0)], &d),
    );
    r.push(&frame(1.02, 0.1, 0.0, 0.2), facts(&[Y1], &[], &[]));
    // Still there when the events' 0.1 s confirmation window is over.
    r.push(&frame(1.12, 0.1, 0.0, 0.2), facts(&[Y1], &[], &[]));
    assert_eq!(r.truth.blocked_kicks, 1, "dropped when the window closed");
    let truth = r.finish();
    assert!(truth.kicks.is_empty());
    assert_eq!(truth.blocked_kicks, 1);
    // Yellow 1 within M_exit of the ball: a threat at that tick.
    assert!(truth.frames[0].threat);
}

#[test]
fn a_firing_that_squeezes_the_ball_out_sideways_is_no_kick() {
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    let d = [pass_decision(1.0)];
    r.push(&frame(1.0, 0.1, 0.0, -3.0), facts(&[B1], &[kick(1.0)], &d));
    // The ball comes out at right angles to blue 1's heading (+x), 0.2 m from it.
    let mut f = frame(1.02, 0.1, 0.0, -3.0);
    let ball = f.ball.as_mut().unwrap();
    (ball.pos.y, ball.vel.y) = (0.17, 1.5);
    r.push(&f, facts(&[], &[], &[]));
    let truth = r.finish();
    assert!(truth.kicks.is_empty(), "{:?}", truth.kicks);
    assert_eq!(truth.blocked_kicks, 1);
}

#[test]
fn a_firing_while_an_opponent_presses_beside_the_ball_is_a_kick() {
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    let d = [pass_decision(1.0)];
    // Yellow 1 presses from the side, its hull on the ball, when blue 1 fires.
    let beside = |mut f: Frame| {
        f.robots[0].pos = Vector2::new(0.1, 0.12);
        f
    };
    r.push(
        &beside(frame(1.0, 0.1, 0.0, 0.0)),
        facts(&[B1, Y1], &[kick(1.0)], &d),
    );
    // The ball leaves along +x all the same: 0.17 m from blue 1 after one frame.
    r.push(&beside(frame(1.02, 0.17, 2.5, 0.0)), facts(&[], &[], &[]));
    for (t, v) in [(1.8, 1.0), (1.85, 0.0), (1.9, 0.0)] {
        r.push(&beside(frame(t, 1.9, v, 0.0)), facts(&[B2], &[], &[]));
    }
    let truth = r.finish();
    assert_eq!(truth.blocked_kicks, 0);
    assert_eq!(truth.kicks.len(), 1);
    assert_eq!(truth.kicks[0].outcome, Some(KickOutcome::Completed));
}

/// The ball out over the +x goal line at 3 s, beside the goal (1.5 m off centre, beyond
/// the 0.5 m half mouth).
fn out_beside_the_goal() -> Frame {
    let mut out = frame(3.0, 4.53, 1.0, -3.0);
    out.ball.as_mut().unwrap().pos.y = 1.5;
    out
}

#[test]
fn a_pass_an_opponent_touches_and_that_then_leaves_the_field_is_deflected() {
    let mut r = passed();
    // Yellow 1 grazes it without control, then the ball is out over the +x goal line
    // beside the goal (1.5 m off centre, beyond the 0.5 m half mouth).
    r.push(&frame(1.5, 1.2, 2.0, -3.0), facts(&[Y1], &[], &[]));
    let out = out_beside_the_goal();
    r.push(&out, facts(&[], &[], &[]));
    let k = &r.finish().kicks[0];
    assert_eq!(k.outcome, Some(KickOutcome::Deflected));
    assert_eq!(k.receiver, Some(Y1));
}

#[test]
fn a_pass_an_opponent_deflects_into_the_goal_is_a_goal() {
    // As above, but the ball goes in between the posts of the goal blue attacks (+x): a
    // goal, as the events count any kick that ends in the attacked goal.
    let mut r = passed();
    r.push(&frame(1.5, 1.2, 2.0, -3.0), facts(&[Y1], &[], &[]));
    r.push(&frame(3.0, 4.53, 1.0, -3.0), facts(&[], &[], &[]));
    let k = &r.finish().kicks[0];
    assert_eq!((k.outcome, k.receiver), (Some(KickOutcome::Goal), Some(Y1)));
}

#[test]
fn a_presser_the_ball_leaves_along_is_no_deflection_until_it_lets_go() {
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    let d = [pass_decision(1.0)];
    // Yellow 1 is touching the ball when blue 1 fires, and for the next step too, as the
    // ball leaves along its hull; then the ball is out beside the +x goal.
    r.push(
        &frame(1.0, 0.1, 0.0, -3.0),
        facts(&[B1, Y1], &[kick(1.0)], &d),
    );
    r.push(&frame(1.02, 0.17, 2.5, -3.0), facts(&[Y1], &[], &[]));
    let out = out_beside_the_goal();
    r.push(&out, facts(&[], &[], &[]));
    let k = &r.finish().kicks[0];
    assert_eq!((k.outcome, k.receiver), (Some(KickOutcome::Out), None));

    // The same, but yellow 1 lets go and touches the ball again on its way: deflected.
    let mut r = TruthRecorder::new(EventConfig::default(), LabelConfig::default());
    r.push(
        &frame(1.0, 0.1, 0.0, -3.0),
        facts(&[B1, Y1], &[kick(1.0)], &d),
    );
    r.push(&frame(1.02, 0.17, 2.5, -3.0), facts(&[Y1], &[], &[]));
    r.push(&frame(1.04, 0.22, 2.5, -3.0), facts(&[], &[], &[]));
    r.push(&frame(1.5, 1.2, 2.0, -3.0), facts(&[Y1], &[], &[]));
    r.push(&out, facts(&[], &[], &[]));
    let k = &r.finish().kicks[0];
    assert_eq!(
        (k.outcome, k.receiver),
        (Some(KickOutcome::Deflected), Some(Y1))
    );
}

/// `n` ticks at 60 Hz from `t0` of `behaviour` running `skill`.
fn ticks(t0: f64, n: usize, behaviour: Behaviour, skill: Option<Skill>) -> Vec<GameDecision> {
    (0..n)
        .map(|i| GameDecision {
            behaviour,
            skill,
            ..pass_decision(t0 + i as f64 / 60.0)
        })
        .collect()
}

fn executed(parts: &[Vec<GameDecision>]) -> Option<Skill> {
    let all: Vec<&GameDecision> = parts.iter().flatten().collect();
    executed_skill_of(&all, LabelConfig::default().standoff_min_s)
}

#[test]
fn the_executed_skill_is_the_last_approach_that_ran_long_enough() {
    let sda = Behaviour::Sda;
    let a_d = ticks(0.0, 60, sda, Some(Skill::AlignNonDribbling));
    let d_r = ticks(1.0, 30, sda, Some(Skill::DribblingRotate));
    let kick = ticks(1.5, 6, sda, Some(Skill::Kick));
    // A-D for 1 s, D-R for 0.5 s, then the kick: D-R delivered it.
    assert_eq!(
        executed(&[a_d.clone(), d_r.clone(), kick.clone()]),
        Some(Skill::DribblingRotate)
    );
    // Three ticks (33 ms) of D-M after the D-R move the robot too little to count.
    let blip = ticks(1.5, 3, sda, Some(Skill::DribblingMove));
    assert_eq!(
        executed(&[a_d.clone(), d_r.clone(), blip]),
        Some(Skill::DribblingRotate)
    );
    // K alone is K; nothing but get-open ticks is nothing.
    assert_eq!(executed(std::slice::from_ref(&kick)), Some(Skill::Kick));
    assert_eq!(executed(&[ticks(0.0, 30, Behaviour::GetOpen, None)]), None);
}

#[test]
fn a_possession_ended_by_a_pressers_behaviour_has_no_executed_skill() {
    // D-R for 0.5 s, then the team lost the ball role and the robot pressed (Drive to
    // ball) for 0.5 s: no skill of the executor ended the possession.
    let d_r = ticks(0.0, 30, Behaviour::Sda, Some(Skill::DribblingRotate));
    let press = ticks(0.5, 30, Behaviour::DriveToBall, None);
    assert_eq!(executed(&[d_r.clone(), press.clone()]), None);
    // Pressing first, then the SDA's D-R: D-R.
    let d_r_later = ticks(0.5, 30, Behaviour::Sda, Some(Skill::DribblingRotate));
    let press_first = ticks(0.0, 30, Behaviour::ClearBall, None);
    assert_eq!(
        executed(&[press_first, d_r_later]),
        Some(Skill::DribblingRotate)
    );
}
