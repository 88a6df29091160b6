//! [`PossessionTracker`]: per-robot possession segments. A robot gains possession when it gains
//! the ball on its dribbler and nobody has it, or takes it from the possessor; the possessor
//! keeps the ball while nobody else takes it (so a robot circling the resting ball still has
//! it) and loses it to a robot that holds it while the possessor does not, or that holds it
//! clearly better for [`EventConfig::steal_hold_s`] while both touch it (a contest: the paper's
//! definition of a steal, §4.2); the take then dates from when the challenger's hold began.
//! A possessor that lets go of the ball while a challenger holds it loses it from the moment
//! its own front stopped touching the ball (not from when it left the wider keep margin,
//! which rides out noise only while nobody else holds the ball), or from the challenger's
//! first hold if that came later. The first possession after a restart command starts at the
//! command.

use super::config::EventConfig;
use super::contact::Contact;
use super::moment::Moment;
use super::types::{Event, Possession, PossessionEnd, PossessionStart};
use crate::world::{Frame, RobotKey, RobotState};

#[derive(Clone, Debug)]
struct OpenPossession {
    robot: RobotKey,
    start: PossessionStart,
    from: Moment,
}

/// The open possession and the restart command waiting for its first possession.
#[derive(Debug, Default)]
pub struct PossessionTracker {
    open: Option<OpenPossession>,
    restart: Option<(f64, i64)>,
    /// A robot holding the ball clearly better than the possessor, which still holds it too,
    /// and since when.
    challenger: Option<(RobotKey, Moment)>,
    /// Since when the possessor's front has not touched the ball (gap beyond
    /// [`EventConfig::hold_gain_margin_m`]); `None` while it touches.
    released: Option<Moment>,
    /// The robot other than the possessor holding the ball best (within the gain margin),
    /// and since when it has held it without a break.
    rival: Option<(RobotKey, Moment)>,
}

impl PossessionTracker {
    /// The game (re)started at `t`: the next collected ball is a possession from then.
    pub fn restart_at(&mut self, t_s: f64, log_time_ns: i64) {
        self.restart = Some((t_s, log_time_ns));
    }

    /// Forgets the pending restart (a stoppage).
    pub fn clear_restart(&mut self) {
        self.restart = None;
    }

    /// Ends the open possession, if any, at `at`.
    pub fn close(
        &mut self,
        at: Moment,
        end: PossessionEnd,
        kick: Option<usize>,
        taken_by: Option<RobotKey>,
        out: &mut Vec<Event>,
    ) {
        self.challenger = None;
        if let Some(open) = self.open.take() {
            out.push(Event::Possession(Possession {
                robot: open.robot,
                t_start_s: open.from.t_s,
                t_end_s: at.t_s.max(open.from.t_s),
                log_time_start_ns: open.from.log_time_ns,
                log_time_end_ns: at.log_time_ns.max(open.from.log_time_ns),
                start: open.start,
                end,
                start_pos: open.from.ball,
                end_pos: at.ball,
                kick,
                taken_by,
            }));
        }
    }

    /// Opens a possession for `robot` at `at` (or at the pending restart command).
    pub fn open(&mut self, robot: RobotKey, at: Moment, start: PossessionStart) {
        let (from, start) = match self.restart.take() {
            Some((t_s, log_time_ns)) if start == PossessionStart::Collected => (
                Moment {
                    t_s,
                    log_time_ns,
                    ball: at.ball,
                },
                PossessionStart::Restart,
            ),
            _ => (at, start),
        };
        self.open = Some(OpenPossession { robot, start, from });
        self.released = None;
        self.rival = None;
    }

    /// `kicker` kicked at `at` (kick number `index`): whoever had the ball loses it to the
    /// kicker, whose possession ends with the kick.
    pub fn kicked_by(&mut self, kicker: RobotKey, at: Moment, index: usize, out: &mut Vec<Event>) {
        match &self.open {
            Some(open) if open.robot == kicker => {}
            Some(open) => {
                let end = if open.robot.team == kicker.team {
                    PossessionEnd::Lost
                } else {
                    PossessionEnd::Stolen
                };
                let start = if end == PossessionEnd::Stolen {
                    PossessionStart::Stolen
                } else {
                    PossessionStart::Collected
                };
                self.close(at, end, None, Some(kicker), out);
                self.open(kicker, at, start);
            }
            None => self.open(kicker, at, PossessionStart::Collected),
        }
        self.close(at, PossessionEnd::Kick, Some(index), None, out);
    }

    /// Takes the contacts of a frame with no ball in flight.
    pub fn update(
        &mut self,
        frame: &Frame,
        found: &[Contact],
        at: Moment,
        config: &EventConfig,
        out: &mut Vec<Event>,
    ) {
        // The robot holding the ball best among those that could gain it.
        let gaining = |except: Option<RobotKey>| {
            found
                .iter()
                .filter(|c| c.holds_to_gain && Some(c.robot) != except)
                .min_by(|a, b| a.dribbler_gap_m.total_cmp(&b.dribbler_gap_m))
                .copied()
        };
        let Some(open) = &self.open else {
            if let Some(first) = gaining(None) {
                self.open(first.robot, at, PossessionStart::Collected);
            }
            return;
        };
        let holder = open.robot;
        let own = found
            .iter()
            .find(|c| c.robot == holder && c.holds_to_keep)
            .copied();
        self.released = match own {
            Some(own) if own.holds_to_gain => None,
            _ => self.released.or(Some(at)),
        };
        let rival = gaining(Some(holder));
        self.rival = rival.map(|other| match self.rival {
            Some((robot, since)) if robot == other.robot => (robot, since),
            _ => (other.robot, at),
        });
        let better = rival.filter(|other| match own {
            None => true,
            Some(own) => other.dribbler_gap_m + config.takeover_margin_m < own.dribbler_gap_m,
        });
        // A possessor that lost its hold while the challenger holds the ball lost it when its
        // front stopped touching the ball, or when the challenger's hold began if later. While
        // the possessor still holds the ball, a better hold is a contest until it has lasted
        // `steal_hold_s`; then the take dates from the challenger's first better hold.
        let takeover = match (better, own) {
            (Some(other), None) => {
                let held_since = self.rival.map_or(at, |(_, since)| since);
                let let_go = self.released.unwrap_or(at);
                Some((other.robot, later(let_go, held_since)))
            }
            (Some(other), Some(_)) => {
                let since = match self.challenger {
                    Some((robot, since)) if robot == other.robot => since,
                    _ => at,
                };
                self.challenger = Some((other.robot, since));
                (at.t_s - since.t_s >= config.steal_hold_s - 1e-9).then_some((other.robot, since))
            }
            (None, _) => {
                self.challenger = None;
                None
            }
        };
        if let Some((robot, since)) = takeover {
            let stolen = robot.team != holder.team;
            let (end, start) = if stolen {
                (PossessionEnd::Stolen, PossessionStart::Stolen)
            } else {
                (PossessionEnd::Lost, PossessionStart::Collected)
            };
            self.close(since, end, None, Some(robot), out);
            self.open(robot, since, start);
            return;
        }
        if own.is_none()
            && frame
                .robot(holder)
                .is_some_and(|r: &RobotState| (r.pos - at.ball).norm() > config.lost_distance_m)
        {
            self.close(at, PossessionEnd::Lost, None, None, out);
        }
    }
}

/// The later of two moments.
fn later(a: Moment, b: Moment) -> Moment {
    if b.t_s > a.t_s { b } else { a }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector2;

    use crate::events::scenes::{A, B, C, DT, frame, kicks, possessions, robot, run};
    use crate::events::{Event, Possession, PossessionEnd, PossessionStart};

    /// A contest without kicks that ends in two possessions, A's taken by C: the two.
    fn stolen_from_a_by_c(events: &[Event]) -> Vec<&Possession> {
        assert!(kicks(events).is_empty());
        let p = possessions(events);
        assert_eq!(p.len(), 2, "{p:?}");
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Stolen, Some(C))
        );
        p
    }

    #[test]
    fn two_robots_on_the_ball_then_one_takes_it() {
        // A holds the ball; from 0.5 s opponent C presses into it from the front (both touch);
        // at 1.0 s A backs off and C keeps the ball.
        let events = run(1.6, |t| {
            let a_x = if t < 1.0 { 0.0 } else { -0.5 * (t - 1.0) };
            let c_x = if t < 0.5 { 0.6 } else { 0.223 };
            frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![
                    robot(A, a_x, 0.0, 0.0),
                    robot(C, c_x, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        let p = stolen_from_a_by_c(&events);
        // A keeps the ball while both hold it equally and loses it when its front stops
        // touching the ball: backing off at 0.5 m/s, the gap passes the 5 mm gain margin
        // within the first frame (8.3 mm at 1.0167 s), though A leaves its 30 mm keep margin
        // only at 1.0667 s.
        assert!((p[0].t_end_s - (1.0 + DT)).abs() < 1e-6, "{}", p[0].t_end_s);
        assert_eq!(
            (p[1].robot, p[1].start, p[1].end),
            (C, PossessionStart::Stolen, PossessionEnd::Stopped)
        );
    }

    /// A holds the ball; opponent C presses into it from the front, the ball squeezed closer to
    /// C's dribbler than to A's, from 0.5 s until `until`; A never lets go.
    fn contest(until: f64) -> Vec<crate::events::Possession> {
        let events = run(2.5, |t| {
            let c_x = if (0.5..until).contains(&t) { 0.2 } else { 0.6 };
            frame(
                t,
                (0.1115, 0.0, 0.0, 0.0),
                vec![
                    robot(A, 0.0, 0.0, 0.0),
                    robot(C, c_x, 0.0, std::f64::consts::PI),
                ],
                true,
            )
        });
        possessions(&events).into_iter().cloned().collect()
    }

    #[test]
    fn a_contest_shorter_than_a_steal_leaves_the_possession_alone() {
        // 0.3 s of pressing (the paper's steal needs 1 s): one possession, A's.
        let p = contest(0.8);
        assert_eq!(p.len(), 1, "{p:?}");
        assert_eq!(p[0].robot, A);
    }

    #[test]
    fn a_contest_held_for_a_second_is_a_steal_from_its_start() {
        // C holds the ball better from 0.5 s to 2.0 s: stolen, dated from 0.5 s.
        // When C backs off at 2.0 s, A, still at the ball, has it again.
        let p = contest(2.0);
        assert_eq!(p.len(), 3, "{p:?}");
        assert_eq!((p[2].robot, p[2].start), (A, PossessionStart::Stolen));
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Stolen, Some(C))
        );
        assert!((p[0].t_end_s - 0.5).abs() <= DT + 1e-9, "{}", p[0].t_end_s);
        assert_eq!((p[1].robot, p[1].start), (C, PossessionStart::Stolen));
        assert!(
            (p[1].t_start_s - 0.5).abs() <= DT + 1e-9,
            "{}",
            p[1].t_start_s
        );
    }

    #[test]
    fn a_pushing_contest_ends_when_the_challenger_pulls_the_ball_away() {
        // A holds the ball at (0.1115, 0) facing +x. From 0.5 s opponent C presses into it from
        // 60° to the side, the ball on both dribblers (centre distance 0.193 m, both gaps 0):
        // a contest, shorter than a steal. At 1.0 s C backs away along its own axis at 0.5 m/s
        // with the ball on its dribbler; A stays. The ball, s = 0.5 (t − 1) along (cos 60°,
        // sin 60°), is |ball − A| = √(0.1115² + 0.1115 s + s²) from A: gap 4.4 mm at 1.0167 s,
        // 9.2 mm at 1.0333 s (past the 5 mm gain margin: A's front no longer touches it), and
        // past the 30 mm keep margin only at 1.1 s (s = 0.05: 31.7 mm). The steal dates from
        // 1.0333 s.
        let (sin, cos) = 60f64.to_radians().sin_cos();
        let events = run(1.6, |t| {
            let s = 0.5 * (t - 1.0).max(0.0);
            let moving = t > 1.0;
            let ball = (0.1115 + s * cos, s * sin);
            let mut c = if t < 0.5 {
                robot(C, 0.6, 0.6, std::f64::consts::PI)
            } else {
                robot(
                    C,
                    ball.0 + 0.1115 * cos,
                    ball.1 + 0.1115 * sin,
                    (240f64).to_radians(),
                )
            };
            if moving {
                c.vel = Vector2::new(0.5 * cos, 0.5 * sin);
            }
            let (vx, vy) = if moving {
                (0.5 * cos, 0.5 * sin)
            } else {
                (0.0, 0.0)
            };
            frame(
                t,
                (ball.0, ball.1, vx, vy),
                vec![robot(A, 0.0, 0.0, 0.0), c],
                true,
            )
        });
        let p = stolen_from_a_by_c(&events);
        assert!(
            (p[0].t_end_s - (1.0 + 2.0 * DT)).abs() < 1e-6,
            "{}",
            p[0].t_end_s
        );
        assert_eq!((p[1].robot, p[1].start), (C, PossessionStart::Stolen));
        assert_eq!(p[1].t_start_s, p[0].t_end_s);
    }

    #[test]
    fn a_ball_dribbled_then_released_stays_in_possession() {
        // A drives with the ball at 1 m/s for 1 s, then stops and backs off 0.2 m, then
        // teammate B collects the resting ball at 3 s.
        let events = run(3.5, |t| {
            let x = t.min(1.0);
            let back = if t > 1.2 {
                (0.5 * (t - 1.2)).min(0.2)
            } else {
                0.0
            };
            let moving = t < 1.0;
            let ball_x = x + 0.1115;
            let mut a = robot(A, x - back, 0.0, 0.0);
            a.vel = Vector2::new(if moving { 1.0 } else { 0.0 }, 0.0);
            let b_x = if t < 3.0 {
                ball_x + 1.5
            } else {
                ball_x + 0.1115
            };
            frame(
                t,
                (ball_x, 0.0, if moving { 1.0 } else { 0.0 }, 0.0),
                vec![a, robot(B, b_x, 0.0, std::f64::consts::PI)],
                true,
            )
        });
        assert!(
            kicks(&events).is_empty(),
            "a dribble and a release are no kick"
        );
        let p = possessions(&events);
        assert_eq!(
            (p[0].robot, p[0].end, p[0].taken_by),
            (A, PossessionEnd::Lost, Some(B))
        );
        assert!(
            (p[0].t_end_s - 3.0).abs() <= DT + 1e-9,
            "A kept the ball until B took it: {}",
            p[0].t_end_s
        );
    }
}
