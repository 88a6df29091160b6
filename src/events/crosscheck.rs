//! Cross-checks of our events against what the log's own sources say: the robot a referee
//! `BallLeftField` event names (`by_team`, `by_bot`) and the one a `Goal` names (`kicking_team`,
//! `kicking_bot`) should be the last robot we saw touch or kick the ball before the event; a
//! tracker's `kicked_ball` (sources with the DETECT_KICKED_BALLS capability) should match one of
//! our kicks (same robot, start within [`KICK_MATCH_S`]). The autorefs are not perfect either
//! (game-controller issue 152), so this is a check, not a truth.
//!
//! Times: game events carry the game controller's clock (`created_timestamp`), tracker kicks
//! their tracker's (`start_timestamp`), our events the receive clock. Each sender's offset is
//! estimated with [`ClockSync`] from its own packets (referee `packet_timestamp`, tracker frame
//! `timestamp`, one clock per tracker uuid) against their receive times, and sender times are
//! moved onto the receive clock before they are compared (a real log had its vision and
//! tracker clocks 18 s ahead of the recorder).

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::types::Event;
use crate::proto::{Referee, TrackerWrapperPacket, game_event};
use crate::world::clock::ClockSync;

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
    /// The game controller's clock.
    referee_clock: ClockSync,
    /// Each tracker source's clock, by uuid.
    tracker_clocks: BTreeMap<String, ClockSync>,
    /// (uuid, start time bits) of every tracker kick seen.
    tracker_kick_keys: BTreeSet<(String, u64)>,
}

/// Seconds on a sender clock to ns on the receive clock, through `clock` (fed with this
/// packet's own sender and receive times).
fn to_receive_ns(clock: &ClockSync, sender_s: f64) -> i64 {
    ((sender_s + clock.offset_s()) * 1e9).round() as i64
}

fn team(value: Option<i32>) -> Option<Team> {
    match value {
        Some(1) => Some(Team::Yellow),
        Some(2) => Some(Team::Blue),
        _ => None,
    }
}

impl RefereeCrossCheck {
    /// Takes a referee message received at `receive_ns` (game events are repeated in every
    /// packet: each counts once).
    pub fn push_referee(&mut self, referee: &Referee, receive_ns: i64) {
        if let Some(sent_us) = referee.packet_timestamp {
            self.referee_clock
                .to_receive_clock(receive_ns as f64 * 1e-9, sent_us as f64 * 1e-6);
        }
        for event in &referee.game_events {
            let key = event
                .id
                .clone()
                .unwrap_or_else(|| format!("{:?}/{:?}", event.r#type, event.created_timestamp));
            if !self.seen.insert(key) {
                continue;
            }
            let created_ns = to_receive_ns(
                &self.referee_clock,
                event.created_timestamp.unwrap_or(0) as f64 * 1e-6,
            );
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

    /// Takes a tracker packet received at `receive_ns` (each kick is reported in many frames
    /// with one start time: it counts once).
    pub fn push_tracker(&mut self, packet: &TrackerWrapperPacket, receive_ns: i64) {
        let Some(frame) = packet.tracked_frame.as_ref() else {
            return;
        };
        let clock = self
            .tracker_clocks
            .entry(packet.uuid().to_owned())
            .or_default();
        if let Some(timestamp) = frame.timestamp.filter(|t| t.is_finite()) {
            clock.to_receive_clock(receive_ns as f64 * 1e-9, timestamp);
        }
        let Some(kick) = frame.kicked_ball.as_ref() else {
            return;
        };
        let Some(start) = kick.start_timestamp.filter(|t| t.is_finite()) else {
            return;
        };
        // One kick, many frames: the same start time on the sender's clock (the offset
        // estimate may move between the frames).
        let key = (packet.uuid().to_owned(), start.to_bits());
        if !self.tracker_kick_keys.insert(key) {
            return;
        }
        let start_ns = to_receive_ns(clock, start);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::proto::{GameEvent, KickedBall, RobotId, TrackedFrame};

    const KICKER: RobotKey = RobotKey {
        team: Team::Blue,
        id: 3,
    };

    /// A tracker frame at sender time `sent_s` carrying a kick that started at `start_s`.
    fn tracker(sent_s: f64, start_s: f64) -> TrackerWrapperPacket {
        TrackerWrapperPacket {
            uuid: Some("u".into()),
            source_name: Some("t".into()),
            tracked_frame: Some(TrackedFrame {
                timestamp: Some(sent_s),
                kicked_ball: Some(KickedBall {
                    start_timestamp: Some(start_s),
                    robot_id: Some(RobotId {
                        id: Some(3),
                        team: Some(2),
                    }),
                    ..Default::default()
                }),
                ..Default::default()
            }),
        }
    }

    #[test]
    fn senders_18_s_ahead_are_moved_onto_the_receive_clock() {
        // Receive clock: our kick at 1000.000 s, our last touch before the event at 1001.0 s.
        // Both senders run 18 s ahead and arrive 5 ms after sending.
        let ahead = 18.0;
        let mut check = RefereeCrossCheck::default();
        for i in 0..10 {
            let t = 1000.0 + f64::from(i) / 60.0;
            check.push_tracker(
                &tracker(t + ahead, 1000.002 + ahead),
                ((t + 0.005) * 1e9) as i64,
            );
        }
        let referee = |sent_s: f64, events: Vec<GameEvent>| Referee {
            packet_timestamp: Some((sent_s * 1e6) as u64),
            game_events: events,
            ..Default::default()
        };
        check.push_referee(&referee(1001.5 + ahead, Vec::new()), 1_001_505_000_000);
        let left = GameEvent {
            id: Some("e1".into()),
            created_timestamp: Some(((1001.2 + ahead) * 1e6) as u64),
            event: Some(game_event::Event::BallLeftFieldTouchLine(
                game_event::BallLeftField {
                    by_team: Some(2),
                    by_bot: Some(3),
                    location: None,
                },
            )),
            ..Default::default()
        };
        check.push_referee(&referee(1001.6 + ahead, vec![left]), 1_001_605_000_000);
        check.kicks.push((1_000_000_000_000, KICKER));
        check.touches.push((1_000_000_000_000, KICKER));
        // Another robot touches 0.5 s after the event: it must not count as the last toucher.
        check.touches.push((
            1_001_700_000_000,
            RobotKey {
                team: Team::Yellow,
                id: 1,
            },
        ));
        let summary = check.summary();
        assert_eq!((summary.tracker_kicks, summary.tracker_kicks_agree), (1, 1));
        assert_eq!(
            (summary.ball_left_field, summary.ball_left_field_agree),
            (1, 1)
        );
    }

    #[test]
    fn synchronised_senders_keep_their_times() {
        let mut check = RefereeCrossCheck::default();
        check.push_tracker(&tracker(1000.1, 1000.1), 1_000_105_000_000);
        check.kicks.push((1_000_000_000_000, KICKER));
        // 0.1 s apart: beyond the 50 ms match tolerance.
        assert_eq!(check.summary().tracker_kicks_agree, 0);
    }
}
