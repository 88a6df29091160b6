//! [`Flight`]: the ball's path after a kick and how it ended. The path ends at the first robot
//! other than the kicker that collides with the ball or gains it (the receiver), when the ball
//! rests untouched, leaves the field or the game stops; [`reception_outcome`] and
//! [`left_field_outcome`] name the outcome.

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::Contact;
use super::field::{attacked_goal_sign, goal_entered};
use super::types::{Kick, KickOutcome, KickTarget, PossessionStart};
use crate::world::{Frame, RobotKey, Team};

/// A kicked ball is not received by its own kicker within this time (s): the ball is still
/// leaving its dribbler. 0.3 s covers a 1 m/s kick clearing the 0.14 m mouth twice over.
const KICKER_BLIND_S: f64 = 0.3;

/// A ball in flight after a kick.
#[derive(Clone, Debug)]
pub struct Flight {
    pub kick: Kick,
    rest_since_s: Option<f64>,
}

/// What a frame did to a ball in flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightStep {
    /// Still going.
    Flying,
    /// This robot touched it first.
    Received(RobotKey),
    /// It rested untouched for [`EventConfig::rest_timeout_s`].
    Rested,
}

impl Flight {
    pub fn new(kick: Kick) -> Self {
        Flight {
            kick,
            rest_since_s: None,
        }
    }

    /// Takes the next frame's contacts and ball speed.
    pub fn step(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        speed: f64,
        config: &EventConfig,
    ) -> FlightStep {
        let t = frame.t_s;
        if let Some(height) = frame.ball.and_then(|b| b.height_m) {
            let chipped = self.kick.chipped.unwrap_or(false) || height > config.chip_height_m;
            self.kick.chipped = Some(chipped);
        }
        let kicker = self.kick.kicker;
        let blind = t - self.kick.t_s < KICKER_BLIND_S;
        let toucher = found
            .iter()
            .filter(|c| (c.colliding || c.holds_to_gain) && !(blind && c.robot == kicker))
            .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
            .map(|c| c.robot);
        if let Some(robot) = toucher {
            return FlightStep::Received(robot);
        }
        if speed < config.ball_rest_speed_mps {
            let since = *self.rest_since_s.get_or_insert(t);
            if t - since >= config.rest_timeout_s {
                return FlightStep::Rested;
            }
        } else {
            self.rest_since_s = None;
        }
        FlightStep::Flying
    }
}

/// The outcome of a kick whose ball left the field at `pos` (`flight` is the path in progress,
/// if any): `goal` into the goal the kicker's team attacks, `missed` for a shot outside it,
/// else `out`.
pub fn left_field_outcome(
    flight: Option<&Flight>,
    pos: Vector2<f64>,
    frame: &Frame,
) -> KickOutcome {
    match (flight, goal_entered(pos, &frame.geometry)) {
        (Some(flight), Some(goal)) => {
            let attacked = attacked_goal_sign(flight.kick.kicker.team, &frame.referee);
            if attacked.is_none_or(|sign| sign == goal) {
                KickOutcome::Goal
            } else {
                KickOutcome::Out
            }
        }
        (Some(flight), None) if flight.kick.target == KickTarget::Shot => KickOutcome::Missed,
        _ => KickOutcome::Out,
    }
}

/// The outcome of a kick whose path ended at `robot`'s touch.
pub fn reception_outcome(kick: &Kick, robot: RobotKey, frame: &Frame) -> KickOutcome {
    if robot == kick.kicker {
        return KickOutcome::Stopped;
    }
    let same_team = robot.team == kick.kicker.team;
    match kick.target {
        KickTarget::Shot if same_team => KickOutcome::Completed,
        KickTarget::Shot => {
            let goalkeeper = match robot.team {
                Team::Yellow => frame.referee.yellow_goalkeeper,
                Team::Blue => frame.referee.blue_goalkeeper,
            };
            if robot.id == goalkeeper {
                KickOutcome::Saved
            } else {
                KickOutcome::Blocked
            }
        }
        _ if same_team => KickOutcome::Completed,
        _ => KickOutcome::Intercepted,
    }
}

/// How the possession of the robot that ended a kick's path starts.
pub fn reception_start(kick: &Kick, robot: RobotKey) -> PossessionStart {
    if robot.team == kick.kicker.team {
        PossessionStart::Received
    } else {
        PossessionStart::Intercepted
    }
}

/// The kick with its path ended at `t`, at `pos`.
pub fn settle(
    mut kick: Kick,
    outcome: KickOutcome,
    receiver: Option<RobotKey>,
    t: f64,
    pos: Vector2<f64>,
) -> Kick {
    kick.outcome = outcome;
    kick.receiver = receiver;
    kick.t_end_s = t.max(kick.t_s);
    kick.end_pos = pos;
    kick
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{
        A, B, C, DT, frame, kick_onto, kicked_ball, kicks, possessions, robot, run,
    };
    use crate::events::{PossessionEnd, PossessionStart};

    #[test]
    fn a_completed_pass() {
        // B waits at 3 m facing A; the ball stops on B's dribbler.
        let (events, arrive) = kick_onto(B, 3.0, 2.0);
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
        // The scene's ball keeps 4 m/s; the kick fit assumes it slides at 3 m/s² and corrects
        // its mid-window speed back to the kick: at most 3 m/s² × the 0.1 s window more.
        assert!(
            kick.speed_mps >= 4.0 - 1e-9 && kick.speed_mps <= 4.0 + 3.0 * 0.1 + 1e-9,
            "{}",
            kick.speed_mps
        );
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
        let (events, _) = kick_onto(C, 0.5, 1.5);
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
        // The same kick three times: no height (vision), flat (z = 0), and a chip that rises
        // to 0.3 m.
        for (height, want) in [
            (None, None),
            (Some(0.0), Some(false)),
            (Some(0.3), Some(true)),
        ] {
            let events = run(1.2, |t| {
                let mut f = frame(t, kicked_ball(t), vec![robot(A, 0.0, 0.0, 0.0)], true);
                if let Some(ball) = f.ball.as_mut() {
                    ball.height_m =
                        height.map(|h: f64| if (0.6..0.9).contains(&t) { h } else { 0.0 });
                }
                f
            });
            assert_eq!(kicks(&events)[0].chipped, want, "{height:?}");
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
}
