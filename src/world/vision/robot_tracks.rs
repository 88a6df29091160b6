//! Which detection belongs to which robot track: vision ids are not to be trusted blindly.
//!
//! * **Misreads.** Two robot centres are never closer than two robot radii (0.18 m: robots
//!   are at most 0.18 m wide by the rules). A detection labelled B that lies within one robot
//!   radius ([`MISREAD_DISTANCE_M`]) of another confirmed robot A whose track is alive (A
//!   itself is usually missing while it is misread), and not that close to B's own track, is
//!   A seen with a wrong id: it is dropped and counted, so it never moves B's track nor
//!   creates a robot on top of A.
//! * **Ghosts.** A new track is reported only once it is confirmed
//!   ([`CONFIRM_DETECTIONS`](super::robot_filter::CONFIRM_DETECTIONS) detections); a
//!   one-frame ghost expires unseen.
//! * **Jumps.** A detection far from its robot's track (beyond
//!   [`RobotFilterConfig::reset_distance_m`]) does not restart the track: it starts a second,
//!   pending hypothesis for that id, which replaces the track only once it is confirmed and
//!   the track itself got no detection since (the robot really was moved, e.g. put back on
//!   the field). A ghost with the id of a robot that is still seen elsewhere expires.
//! * **Occlusion.** A track stays for [`RobotFilterConfig::timeout_s`] without detections
//!   and keeps its identity; the frames report it only while it is predicted
//!   ([`MAX_PREDICTION_S`], `visible = false` after [`RobotFilterConfig::visible_within_s`]):
//!   past that its position is unknown, and a robot held where it was last seen while it
//!   drives on behind others is no estimate of where it is.

use std::collections::BTreeMap;

use super::robot_filter::{MAX_PREDICTION_S, RobotFilterConfig, RobotMeasurement, RobotTrack};
use crate::world::frame::{RobotKey, RobotState};

/// A detection this close (m) to another robot's track is that robot seen with a wrong id:
/// one robot radius, 0.09 m (robots ≤ 0.18 m in diameter by the rules, so two centres are
/// at least 0.18 m apart; half of that leaves room for noise and camera disagreement).
pub const MISREAD_DISTANCE_M: f64 = 0.09;

/// Counters of the association.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct AssociationStats {
    /// Robot tracks replaced after a jump or started again after a timeout.
    pub restarts: u64,
    /// Detections dropped as another robot seen with a wrong id.
    pub misreads: u64,
    /// Tracks that expired before they were confirmed (ghosts).
    pub ghosts: u64,
}

/// Every robot track, and the pending hypotheses of robots that seemed to jump.
#[derive(Debug, Default)]
pub struct RobotTracks {
    tracks: BTreeMap<RobotKey, RobotTrack>,
    pending: BTreeMap<RobotKey, RobotTrack>,
    stats: AssociationStats,
}

impl RobotTracks {
    pub fn stats(&self) -> AssociationStats {
        self.stats
    }

    /// Confirmed tracks alive at `t`.
    pub fn confirmed_at<'a>(
        &'a self,
        t: f64,
        config: &'a RobotFilterConfig,
    ) -> impl Iterator<Item = (&'a RobotKey, &'a RobotTrack)> + 'a {
        self.tracks
            .iter()
            .filter(move |(_, track)| track.confirmed() && !track.timed_out(t, config))
    }

    /// Whether `m`, labelled `key`, is another confirmed robot seen with a wrong id.
    fn misread(&self, key: RobotKey, m: &RobotMeasurement, config: &RobotFilterConfig) -> bool {
        let near = |track: &RobotTrack| (track.predicted(m.t) - m.pos).norm() < MISREAD_DISTANCE_M;
        if self.tracks.get(&key).is_some_and(near) {
            return false;
        }
        self.tracks.iter().any(|(other, track)| {
            *other != key && track.confirmed() && !track.timed_out(m.t, config) && near(track)
        })
    }

    /// Takes one detection (in capture order).
    pub fn update(&mut self, key: RobotKey, m: &RobotMeasurement, config: &RobotFilterConfig) {
        if self.misread(key, m, config) {
            self.stats.misreads += 1;
            return;
        }
        let track = match self.tracks.entry(key) {
            std::collections::btree_map::Entry::Vacant(vacant) => {
                vacant.insert(RobotTrack::new(m, config));
                return;
            }
            std::collections::btree_map::Entry::Occupied(occupied) => occupied.into_mut(),
        };
        if track.timed_out(m.t, config) {
            if !track.confirmed() {
                self.stats.ghosts += 1;
            } else {
                self.stats.restarts += 1;
            }
            *track = RobotTrack::new(m, config);
            self.pending.remove(&key);
            return;
        }
        if track.accepts(m, config) {
            track.update(m, config);
            return;
        }
        // Far from the track: a second hypothesis for this id.
        let last_seen = track.last_seen();
        let hypothesis = self
            .pending
            .entry(key)
            .and_modify(|p| {
                if p.accepts(m, config) {
                    p.update(m, config);
                } else {
                    *p = RobotTrack::new(m, config);
                }
            })
            .or_insert_with(|| RobotTrack::new(m, config));
        if hypothesis.confirmed()
            && hypothesis.first_seen() > last_seen
            && let Some(replacement) = self.pending.remove(&key)
        {
            self.tracks.insert(key, replacement);
            self.stats.restarts += 1;
        }
    }

    /// Drops what timed out by `t` and detections older than `keep_from`.
    pub fn forget(&mut self, t: f64, keep_from: f64, config: &RobotFilterConfig) {
        let mut ghosts = 0;
        self.tracks.retain(|_, track| {
            track.forget_before(keep_from);
            let keep = !track.timed_out(t, config);
            if !keep && !track.confirmed() {
                ghosts += 1;
            }
            keep
        });
        self.pending.retain(|_, p| !p.timed_out(t, config));
        self.stats.ghosts += ghosts;
    }

    /// The state of every confirmed robot at `t` that was seen within [`MAX_PREDICTION_S`]
    /// (the others keep their tracks, unreported, until they time out).
    pub fn states_at(&self, t: f64, config: &RobotFilterConfig) -> Vec<RobotState> {
        self.confirmed_at(t, config)
            .filter(|(_, track)| t - track.last_seen() <= MAX_PREDICTION_S)
            .map(|(key, track)| track.state_at(*key, t, config))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::frame::Team;
    use nalgebra::Vector2;

    const A: RobotKey = RobotKey {
        team: Team::Blue,
        id: 1,
    };
    const B: RobotKey = RobotKey {
        team: Team::Blue,
        id: 2,
    };

    fn m(t: f64, x: f64, y: f64) -> RobotMeasurement {
        RobotMeasurement {
            t,
            pos: Vector2::new(x, y),
            theta_rad: Some(0.0),
        }
    }

    /// A at (0, 0) and B at (2, 0), seen every frame for 1 s; `extra` adds detections.
    fn run(extra: impl Fn(usize, f64) -> Option<(RobotKey, RobotMeasurement)>) -> RobotTracks {
        let config = RobotFilterConfig::default();
        let mut tracks = RobotTracks::default();
        for i in 0..60 {
            let t = i as f64 / 60.0;
            tracks.update(A, &m(t, 0.0, 0.0), &config);
            tracks.update(B, &m(t + 0.001, 2.0, 0.0), &config);
            if let Some((key, detection)) = extra(i, t + 0.002) {
                tracks.update(key, &detection, &config);
            }
            let states = tracks.states_at(t + 0.002, &config);
            if i >= 2 {
                assert_eq!(states.len(), 2, "frame {i}: {states:?}");
                assert!(states[0].pos.norm() < 0.01, "A at {:?}", states[0].pos);
                assert!(
                    (states[1].pos.x - 2.0).abs() < 0.01,
                    "B at {:?}",
                    states[1].pos
                );
            }
        }
        tracks
    }

    #[test]
    fn a_robot_misread_as_another_moves_neither() {
        // Frames 20–24: A is also reported as B (wrong id) right where A is.
        let tracks = run(|i, t| (20..25).contains(&i).then(|| (B, m(t, 0.004, -0.003))));
        assert_eq!(tracks.stats().misreads, 5);
        assert_eq!(tracks.stats().restarts, 0);
    }

    #[test]
    fn a_misread_with_an_unused_id_creates_no_robot() {
        let key = RobotKey {
            team: Team::Yellow,
            id: 7,
        };
        let tracks = run(|i, t| (30..34).contains(&i).then(|| (key, m(t, 2.01, 0.0))));
        assert_eq!(tracks.stats().misreads, 4);
    }

    #[test]
    fn one_frame_ghosts_never_appear() {
        let ghost = RobotKey {
            team: Team::Yellow,
            id: 9,
        };
        // A ghost of a new id far from everyone, and one with B's id: once each.
        let tracks = run(|i, t| match i {
            10 => Some((ghost, m(t, -3.0, 1.0))),
            40 => Some((B, m(t, 4.0, -2.0))),
            _ => None,
        });
        assert_eq!(tracks.stats().restarts, 0);
    }

    #[test]
    fn a_hidden_robot_leaves_the_frames_after_its_prediction_and_comes_back_as_itself() {
        // A drives at 0.5 m/s along x and is hidden from 0.5 s to 1.1 s (behind others).
        let config = RobotFilterConfig::default();
        let mut tracks = RobotTracks::default();
        let hidden = |i: i32| (30..66).contains(&i);
        for i in 0..90 {
            let t = f64::from(i) / 60.0;
            if !hidden(i) {
                tracks.update(A, &m(t, 0.5 * t, 0.0), &config);
            }
            let states = tracks.states_at(t, &config);
            let last_seen = if hidden(i) { 29.0 / 60.0 } else { t };
            if i < 2 {
                continue;
            }
            if t - last_seen <= MAX_PREDICTION_S {
                assert_eq!(states.len(), 1, "{t}: {states:?}");
                if hidden(i) {
                    // Predicted with its velocity.
                    assert!((states[0].pos.x - 0.5 * t).abs() < 0.01, "{t}: {states:?}");
                }
            } else {
                assert!(
                    states.is_empty(),
                    "{t}: its position is unknown: {states:?}"
                );
            }
        }
        assert_eq!(tracks.stats().restarts, 0, "the track kept its identity");
    }

    #[test]
    fn a_robot_put_elsewhere_is_followed_after_confirmation() {
        let config = RobotFilterConfig::default();
        let mut tracks = RobotTracks::default();
        for i in 0..60 {
            let t = i as f64 / 60.0;
            let x = if i < 30 { 0.0 } else { 3.0 };
            tracks.update(A, &m(t, x, 0.0), &config);
            let states = tracks.states_at(t, &config);
            if i >= 33 {
                assert!((states[0].pos.x - 3.0).abs() < 0.01, "frame {i}");
            }
        }
        assert_eq!(tracks.stats().restarts, 1);
    }
}
