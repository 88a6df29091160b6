//! Cross-checks of our events against what the log's own sources say: the robot a referee
//! `BallLeftField` event names (`by_team`, `by_bot`) and the one a `Goal` names (`kicking_team`,
//! `kicking_bot`) should be the last robot we saw touch or kick the ball before the event; a
//! tracker's `kicked_ball` (sources with the DETECT_KICKED_BALLS capability) should match one of
//! our kicks (same robot, start within [`KICK_MATCH_S`]). The autorefs are not perfect either
//! (game-controller issue 152), so this is a check, not a truth.

use std::collections::BTreeSet;

use serde::Serialize;

use super::types::Event;
use crate::proto::{Referee, TrackerWrapperPacket, game_event};

/// A tracker kick and ours are the same when they start this close (s): the kick-time
/// tolerance the detectors are held to.
pub const KICK_MATCH_S: f64 = 0.05;
use crate::world::{RobotKey, Team};

/// One attribution by the referee.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Claim {
    /// The event's creation time (ns, Unix).
    created_ns: i64,
    robot: RobotKey,
    goal: bool,
}

/// How our attributions compare with the referee's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct CrossCheckSummary {
    /// `BallLeftField` events naming a robot, and how many name the robot we saw last.
    pub ball_left_field: u32,
    pub ball_left_field_agree: u32,
    /// `Goal` events naming a kicking robot, and how many name the robot we saw last.
    pub goals: u32,
    pub goals_agree: u32,
    /// Kicks the tracker reported (`kicked_ball`), and how many we found too.
    pub tracker_kicks: u32,
    pub tracker_kicks_agree: u32,
}

/// Collects the referee's attributions and compares them with our events.
#[derive(Debug, Default)]
pub struct RefereeCrossCheck {
    seen: BTreeSet<String>,
    claims: Vec<Claim>,
    /// (time, robot) of every touch and kick, in time order.
    touches: Vec<(i64, RobotKey)>,
    /// Start time (ns) and kicker of every kick the tracker reported.
    tracker_kicks: Vec<(i64, Option<RobotKey>)>,
    /// Start time (ns) and kicker of every kick we found.
    kicks: Vec<(i64, RobotKey)>,
}

fn team(value: Option<i32>) -> Option<Team> {
    match value {
        Some(1) => Some(Team::Yellow),
        Some(2) => Some(Team::Blue),
        _ => None,
    }
}

impl RefereeCrossCheck {
    /// Takes a referee message (game events are repeated in every packet: each counts once).
    pub fn push_referee(&mut self, referee: &Referee) {
        for event in &referee.game_events {
            let key = event
                .id
                .clone()
                .unwrap_or_else(|| format!("{:?}/{:?}", event.r#type, event.created_timestamp));
            if !self.seen.insert(key) {
                continue;
            }
            let created_ns = event.created_timestamp.unwrap_or(0) as i64 * 1000;
            let claim = match &event.event {
                Some(
                    game_event::Event::BallLeftFieldTouchLine(e)
                    | game_event::Event::BallLeftFieldGoalLine(e),
                ) => team(e.by_team)
                    .zip(e.by_bot)
                    .map(|(team, id)| (RobotKey { team, id }, false)),
                Some(game_event::Event::Goal(e)) => team(e.kicking_team)
                    .zip(e.kicking_bot)
                    .map(|(team, id)| (RobotKey { team, id }, true)),
                _ => None,
            };
            if let Some((robot, goal)) = claim {
                self.claims.push(Claim {
                    created_ns,
                    robot,
                    goal,
                });
            }
        }
    }

    /// Takes a tracker packet (each kick is reported in many frames with one start time: it
    /// counts once).
    pub fn push_tracker(&mut self, packet: &TrackerWrapperPacket) {
        let Some(kick) = packet
            .tracked_frame
            .as_ref()
            .and_then(|f| f.kicked_ball.as_ref())
        else {
            return;
        };
        let Some(start) = kick.start_timestamp else {
            return;
        };
        let start_ns = (start * 1e9).round() as i64;
        if self.tracker_kicks.iter().any(|(t, _)| *t == start_ns) {
            return;
        }
        let robot = kick.robot_id.as_ref().and_then(|r| {
            team(r.team)
                .zip(r.id)
                .map(|(team, id)| RobotKey { team, id })
        });
        self.tracker_kicks.push((start_ns, robot));
    }

    /// Takes one of our events.
    pub fn push_event(&mut self, event: &Event) {
        match event {
            Event::Touch(t) => self.touches.push((t.log_time_ns, t.robot)),
            Event::Kick(k) => {
                self.touches.push((k.log_time_ns, k.kicker));
                self.kicks.push((k.log_time_ns, k.kicker));
            }
            Event::Possession(_) => {}
        }
    }

    /// Compares every claim with the last robot we saw touch the ball before it.
    pub fn summary(&self) -> CrossCheckSummary {
        let mut touches = self.touches.clone();
        touches.sort_by_key(|(t, _)| *t);
        let mut summary = CrossCheckSummary::default();
        for claim in &self.claims {
            let last = touches
                .iter()
                .take_while(|(t, _)| *t <= claim.created_ns)
                .last()
                .map(|(_, robot)| *robot);
            let agree = u32::from(last == Some(claim.robot));
            if claim.goal {
                summary.goals += 1;
                summary.goals_agree += agree;
            } else {
                summary.ball_left_field += 1;
                summary.ball_left_field_agree += agree;
            }
        }
        for (start_ns, robot) in &self.tracker_kicks {
            summary.tracker_kicks += 1;
            let found = self.kicks.iter().any(|(t, kicker)| {
                ((t - start_ns) as f64 * 1e-9).abs() <= KICK_MATCH_S
                    && robot.is_none_or(|r| r == *kicker)
            });
            summary.tracker_kicks_agree += u32::from(found);
        }
        summary
    }
}
