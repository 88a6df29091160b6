//! [`KickDetector`]: when a kick starts, who kicked and how fast.
//!
//! 1. **Onset**: the ball speed rises by more than [`EventConfig::kick_speed_jump_mps`] within
//!    [`EventConfig::kick_window_s`] to between the minimum and maximum kick speed.
//! 2. **Kicker**: of the robots that touched or held the ball within the last
//!    [`EventConfig::kick_contact_memory_s`], one that stands behind the ball on its path
//!    (within [`EventConfig::kicker_distance_m`] of the backward ray) and faces the ball's
//!    direction (within [`EventConfig::kick_heading_tolerance_rad`]), and had the ball on its
//!    front before the rise (TIGERs' `InFrontValidator` zone: `FRONT_MIN_AHEAD_M` ahead,
//!    `FRONT_HALF_WIDTH_M` to the side there, widening at 45°); of several, the one
//!    nearest to the backward ray, whose front the ball came from. An opponent pressing beside
//!    the ball touches it too but is off its path, so it does not hide the kicker. If no
//!    toucher fits, the rise is no kick (a held ball's jitter, a ball squeezed between two
//!    robots); a robot lined up behind the ball that never touched it is never the kicker.
//! 3. **Confirmation**: over the next [`EventConfig::kick_speed_fit_s`] the speed relative to
//!    the kicker stays above [`EventConfig::kick_min_speed_mps`] on every frame (a robot that
//!    drives into the ball, or pushes it ahead of its dribbler, moves it fast over the ground
//!    but slowly away from itself) and the ball moves away from the
//!    kicker on every frame, ending farther than [`EventConfig::kick_leave_distance_m`] from
//!    its centre. The window lasts at least [`EventConfig::kick_confirm_s`], unless another
//!    robot touches the ball, the ball turns or it leaves the field first: then two samples
//!    after the rise suffice (a kick into a robot standing 0.1–0.2 m in front of the kicker is
//!    a kick, blocked at once). A single-sample spike, a camera seam's alternation and a
//!    dribbled ball fail: each comes back on its second sample or never leaves the front.
//!    A ball that came in against the kicker's front must leave it faster, relative to the
//!    kicker and along its heading, than it could bounce off (`REBOUND_RESTITUTION` times
//!    the speed it came in with): a pass that meets a receiver driving into it bounces back
//!    fast over the ground with no kick.
//! 4. **Speed and time**: a least-squares line through the ball positions of the confirmation
//!    window gives the speed, corrected to the kick time by the sliding deceleration; the kick
//!    time is when that line leaves the kicker's front (robot radius + ball radius). The line
//!    too must lie within [`EventConfig::kick_heading_tolerance_rad`] of the kicker's heading
//!    (TIGERs' `DirectionValidator` tests the fitted direction).
//!
//! After a kick the kicker's earlier contacts are forgotten, so the ball leaving it is not a
//! second kick; the next kick needs a new contact.

use std::collections::VecDeque;

use nalgebra::Vector2;

use super::config::EventConfig;
use super::contact::{angle_between, contacts, in_robot_frame};
use super::moment::Moment;
use crate::world::{BallState, Frame, RobotKey};

/// The ball sits this far (m) in front of the centre of the robot that holds it: robot radius
/// 0.09 + ball radius 0.0215 (the rules' maximum robot radius; kick back-extrapolation).
const BALL_HELD_OFFSET_M: f64 = 0.1115;
/// While a kick is confirmed the ball may come this much (m) closer to the kicker between two
/// frames and still count as moving away: the vision position error (ER-Force `hasBall`,
/// 5 mm).
const DISTANCE_NOISE_M: f64 = 0.005;

/// A sample this much (s) older than [`EventConfig::kick_window_s`] still belongs to the
/// onset window: half a 60 Hz frame. The window is a number of frames (three at 60 Hz, TIGERs
/// `EarlyKickDetector`), and capture times jitter, so the sample three frames back can lie a
/// fraction of a millisecond beyond 0.05 s; without the allowance the pre-kick speed drops out
/// of the window exactly when a source's velocity takes two frames to rise.
const WINDOW_JITTER_S: f64 = 0.5 / 60.0;

/// The largest coefficient of restitution of a ball against a robot: 0.5–0.6 against the
/// hull, 0.1–0.2 against the front plate (`simulators.md` §5, measured values of the open
/// simulators). A ball that meets a robot leaves it, relative to the robot and across its
/// front, at most this fraction of the speed it came in with; a faster ball got its speed from
/// the kicker.
const REBOUND_RESTITUTION: f64 = 0.6;

/// The zone in front of a robot from which its kicker can strike the ball (TIGERs'
/// `InFrontValidator`): the ball's centre at least this far (m) ahead of the robot's centre
/// along its heading...
const FRONT_MIN_AHEAD_M: f64 = 0.07;
/// ... and at most this far (m) to the side there, widening by 1 m per m further ahead.
const FRONT_HALF_WIDTH_M: f64 = 0.04;

/// A kick as first seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickStart {
    pub kicker: RobotKey,
    /// When the ball left the kicker (back-extrapolated) and where the ball was when the rise
    /// was seen.
    pub at: Moment,
    /// The ball's velocity at the kick (m/s): the fitted speed along the fitted direction.
    pub vel: Vector2<f64>,
}

/// A speed rise waiting for confirmation.
#[derive(Clone, Debug)]
struct Pending {
    kicker: RobotKey,
    onset: Moment,
    /// Ball samples since the onset: time, position.
    samples: Vec<(f64, Vector2<f64>)>,
    /// Ball distance from the kicker's centre at the last sample.
    distance_m: f64,
    /// The kicker's centre and heading at the onset.
    kicker_pos: Vector2<f64>,
    kicker_theta_rad: f64,
    kicker_vel: Vector2<f64>,
    /// The fastest (m/s) a ball that came in as this one did could bounce off the kicker's
    /// front, relative to the kicker along its heading.
    rebound_mps: f64,
    /// The ball's sliding deceleration (m/s²) from the stream's geometry: corrects the fitted
    /// speed back to the kick.
    slide_decel_mps2: f64,
}

/// The recent ball samples and contacts, the kick being confirmed and the last kick.
#[derive(Debug)]
pub struct KickDetector {
    /// The ball over the onset window: time, position, velocity.
    window: VecDeque<(f64, Vector2<f64>, Vector2<f64>)>,
    /// Robots that touched or held the ball recently: (time, robot).
    contacts: VecDeque<(f64, RobotKey)>,
    previous_ball: Option<Vector2<f64>>,
    pending: Option<Pending>,
    last_kick_s: f64,
}

impl Default for KickDetector {
    fn default() -> Self {
        KickDetector {
            window: VecDeque::new(),
            contacts: VecDeque::new(),
            previous_ball: None,
            pending: None,
            last_kick_s: f64::NEG_INFINITY,
        }
    }
}

impl KickDetector {
    /// Whether a speed rise is being confirmed (possession should not move meanwhile).
    pub fn is_pending(&self) -> bool {
        self.pending.is_some()
    }

    /// Takes the ball of the next frame (the game running, the ball in the field); returns the
    /// kick confirmed here, if one is.
    pub fn push(
        &mut self,
        frame: &Frame,
        ball: &BallState,
        config: &EventConfig,
    ) -> Option<KickStart> {
        let t = frame.t_s;
        let found = contacts(
            &frame.robots,
            ball.pos,
            self.previous_ball,
            &frame.geometry,
            config,
        );
        self.previous_ball = Some(ball.pos);
        for contact in found.iter().filter(|c| c.touching || c.holds_to_keep) {
            self.contacts.push_back((t, contact.robot));
        }
        while self
            .contacts
            .front()
            .is_some_and(|(tc, _)| t - tc > config.kick_contact_memory_s + 1e-9)
        {
            self.contacts.pop_front();
        }
        let speed = ball.vel.norm();
        self.window.push_back((t, ball.pos, ball.vel));
        while self
            .window
            .front()
            .is_some_and(|(ts, _, _)| t - ts > config.kick_window_s + WINDOW_JITTER_S)
        {
            self.window.pop_front();
        }
        if let Some(pending) = self.pending.take() {
            return self.confirm(pending, frame, ball, &found, config);
        }
        // The ball before the rise: the slowest sample of the window.
        let &(t_before, at_before, v_before) = self
            .window
            .iter()
            .min_by(|a, b| a.2.norm().total_cmp(&b.2.norm()))?;
        let slowest = v_before.norm();
        if speed >= config.kick_min_speed_mps
            && speed <= config.kick_max_speed_mps
            && speed - slowest >= config.kick_speed_jump_mps
            && t - self.last_kick_s >= config.kick_refractory_s
            && let Some(kicker) = self.kicker(frame, ball, (t_before, at_before), config)
            && let Some(state) = frame.robot(kicker)
        {
            // The ball as it was before the rise (the oldest velocity of the onset window),
            // relative to the kicker, coming in against its front.
            let heading = Vector2::new(state.theta_rad.cos(), state.theta_rad.sin());
            let before = self.window.front().map_or(ball.vel, |(_, _, v)| *v);
            let approach = -(before - state.vel).dot(&heading);
            self.pending = Some(Pending {
                kicker,
                onset: Moment {
                    t_s: t,
                    log_time_ns: frame.log_time_ns,
                    ball: ball.pos,
                },
                samples: vec![(t, ball.pos)],
                distance_m: (ball.pos - state.pos).norm(),
                kicker_pos: state.pos,
                kicker_theta_rad: state.theta_rad,
                kicker_vel: state.vel,
                rebound_mps: REBOUND_RESTITUTION * approach.max(0.0),
                slide_decel_mps2: frame.geometry.ball_model.acc_slide_mps2,
            });
        }
        None
    }

    /// The rise being confirmed as a kick now, if the ball already left the kicker's front:
    /// for a ball that leaves the field (or meets something that ends the window) before
    /// [`EventConfig::kick_confirm_s`] is over.
    pub fn take_pending(&mut self, config: &EventConfig) -> Option<KickStart> {
        let pending = self.pending.take()?;
        if pending.samples.len() < 2 || pending.distance_m < config.kick_leave_distance_m {
            return None;
        }
        let start = fit(&pending, config)?;
        self.last_kick_s = pending.onset.t_s;
        self.contacts.clear();
        self.window.clear();
        Some(start)
    }

    /// Forgets the recent ball samples, contacts and any rise being confirmed (a stoppage, the
    /// ball out, a recording gap): the next rise starts afresh.
    pub fn reset(&mut self) {
        self.window.clear();
        self.contacts.clear();
        self.previous_ball = None;
        self.pending = None;
    }

    /// The kicker: of the robots that touched or held the ball within the contact memory,
    /// the one that stands behind the ball on its path and faces its direction, nearest to
    /// the ball's backward path when several do. A robot beside the ball that touched it too
    /// (an opponent pressing the dribbler, or running alongside it) is off the line the ball
    /// came along, so it does not hide the robot whose front sent it; a robot that never
    /// touched the ball is never the kicker, nor one that had it beside its front (a ball
    /// squeezed out past its corner) rather than on it at `before` (time, ball position).
    fn kicker(
        &self,
        frame: &Frame,
        ball: &BallState,
        before: (f64, Vector2<f64>),
        config: &EventConfig,
    ) -> Option<RobotKey> {
        let direction = ball.vel.try_normalize(1e-9)?;
        let mut best: Option<(f64, RobotKey)> = None;
        for &(_, key) in &self.contacts {
            let Some(robot) = frame.robot(key) else {
                continue;
            };
            // The ball was on the robot's front before the rise: where it was then, seen from
            // where the robot was then (the ball moved on by the robot's motion since).
            let (t_before, p) = before;
            let local = in_robot_frame(robot, p + robot.vel * (frame.t_s - t_before));
            if local.x < FRONT_MIN_AHEAD_M
                || local.y.abs() > FRONT_HALF_WIDTH_M + (local.x - FRONT_MIN_AHEAD_M)
            {
                continue;
            }
            let rel = robot.pos - ball.pos;
            let back = -rel.dot(&direction);
            let lateral = (rel + direction * back).norm();
            let heading_ok = angle_between(robot.theta_rad, direction.y.atan2(direction.x))
                <= config.kick_heading_tolerance_rad;
            if (0.0..=config.kicker_search_m).contains(&back)
                && lateral <= config.kicker_distance_m
                && heading_ok
                && best.is_none_or(|(l, _)| lateral < l)
            {
                best = Some((lateral, key));
            }
        }
        best.map(|(_, key)| key)
    }

    /// One more frame of a rise being confirmed.
    fn confirm(
        &mut self,
        mut pending: Pending,
        frame: &Frame,
        ball: &BallState,
        found: &[super::contact::Contact],
        config: &EventConfig,
    ) -> Option<KickStart> {
        let t = frame.t_s;
        let kicker = frame.robot(pending.kicker);
        let kicker_pos = kicker.map_or(pending.kicker_pos, |r| r.pos);
        let distance = (ball.pos - kicker_pos).norm();
        // Kick speed relative to the kicker: a robot that drives into the ball bounces it off
        // at up to (1 + e) times its own speed, and a dribbler's ball rolls ahead of it at
        // about its speed, but relative to the robot either leaves slower than a kick.
        let kicker_vel = kicker.map_or(Vector2::zeros(), |r| r.vel);
        let sustained = (ball.vel - kicker_vel).norm() >= config.kick_min_speed_mps;
        let leaving = distance >= pending.distance_m - DISTANCE_NOISE_M;
        // The window ends early when the ball stops or turns (it met something) or another
        // robot touches it; it counts as a kick only if it had lasted long enough by then.
        let ended_early = if sustained && leaving {
            pending.samples.push((t, ball.pos));
            pending.distance_m = distance;
            found
                .iter()
                .any(|c| c.robot != pending.kicker && (c.touching || c.holds_to_gain))
        } else {
            true
        };
        let elapsed = pending.samples.last().map_or(0.0, |s| s.0) - pending.onset.t_s;
        if elapsed + 1e-9 < config.kick_speed_fit_s && !ended_early {
            self.pending = Some(pending);
            return None;
        }
        // A window cut short by a robot or a turn keeps the rule of a ball that leaves the
        // field first ([`Self::take_pending`]): two samples after the rise, both leaving at
        // kick speed, already past the kicker's front. A single-sample spike or a seam's
        // alternation comes back on its second sample and never gets there.
        let long_enough = if ended_early {
            pending.samples.len() >= 2
        } else {
            elapsed + 1e-9 >= config.kick_confirm_s
        };
        if !long_enough || pending.distance_m < config.kick_leave_distance_m {
            return None;
        }
        let start = fit(&pending, config)?;
        self.last_kick_s = pending.onset.t_s;
        self.contacts.clear();
        self.window.clear();
        self.window.push_back((t, ball.pos, ball.vel));
        Some(start)
    }
}

/// The kick from a least-squares line through the confirmation window's ball positions.
fn fit(pending: &Pending, config: &EventConfig) -> Option<KickStart> {
    let samples = &pending.samples;
    let first = samples.first()?.1;
    let direction = (samples.last()?.1 - first).try_normalize(1e-9)?;
    // TIGERs' `DirectionValidator` tests the fitted direction, not the first velocity sample:
    // a ball squeezed out past the kicker's side can start within 45° of its heading and
    // leave beyond it.
    if angle_between(pending.kicker_theta_rad, direction.y.atan2(direction.x))
        > config.kick_heading_tolerance_rad
    {
        return None;
    }
    let n = samples.len() as f64;
    let t_mean = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let s_of = |p: Vector2<f64>| (p - first).dot(&direction);
    let s_mean = samples.iter().map(|s| s_of(s.1)).sum::<f64>() / n;
    let (mut stt, mut sts) = (0.0, 0.0);
    for &(t, p) in samples {
        stt += (t - t_mean) * (t - t_mean);
        sts += (t - t_mean) * (s_of(p) - s_mean);
    }
    if stt <= 0.0 {
        return None;
    }
    let v_mean = sts / stt;
    if v_mean <= 0.0 {
        return None;
    }
    // Where the line leaves the kicker's front: its distance from the kicker's centre along
    // the line is the held offset.
    let centre = first + direction * s_mean;
    let behind = (pending.kicker_pos - centre).dot(&direction);
    let from_front = (-behind - BALL_HELD_OFFSET_M).max(0.0);
    let t_kick = (t_mean - from_front / v_mean)
        .min(pending.onset.t_s)
        .max(pending.onset.t_s - config.kick_contact_memory_s);
    let speed = v_mean + pending.slide_decel_mps2 * (t_mean - t_kick);
    // A ball that came in fast and left no faster than it could bounce off the robot's front
    // (a pass meeting a receiver that drives into it) got no speed from a kicker.
    let heading = Vector2::new(
        pending.kicker_theta_rad.cos(),
        pending.kicker_theta_rad.sin(),
    );
    if (direction * speed - pending.kicker_vel).dot(&heading) <= pending.rebound_mps {
        return None;
    }
    let ns_kick = pending.onset.log_time_ns - ((pending.onset.t_s - t_kick) * 1e9).round() as i64;
    Some(KickStart {
        kicker: pending.kicker,
        at: Moment {
            t_s: t_kick,
            log_time_ns: ns_kick,
            ball: pending.onset.ball,
        },
        vel: direction * speed,
    })
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::events::scenes::{A, B, C, DT, frame, robot};
    use crate::world::RobotState;
    use std::f64::consts::FRAC_PI_2;

    /// Runs the kick detector alone over frames at 60 Hz from 0 to `end` s.
    fn starts(end: f64, scene: impl Fn(f64) -> Frame) -> Vec<KickStart> {
        let mut detector = KickDetector::default();
        let config = EventConfig::default();
        let mut found = Vec::new();
        for k in 0..=(end / DT).round() as u32 {
            let f = scene(f64::from(k) * DT);
            let ball = f.ball.unwrap();
            found.extend(detector.push(&f, &ball, &config));
        }
        found
    }

    /// A ball kicked along +x from A's front (0.1115, 0) at `t0` with `v0`, sliding at
    /// 3 m/s² (the two-phase model's first phase; TIGERs `DIV_A`).
    fn sliding(t: f64, t0: f64, v0: f64) -> (f64, f64, f64, f64) {
        if t < t0 {
            return (0.1115, 0.0, 0.0, 0.0);
        }
        let tau = t - t0;
        let v = (v0 - 3.0 * tau).max(0.0);
        (0.1115 + v0 * tau - 1.5 * tau * tau, 0.0, v, 0.0)
    }

    fn holder_and(others: &[RobotState]) -> Vec<RobotState> {
        let mut robots = vec![robot(A, 0.0, 0.0, 0.0)];
        robots.extend_from_slice(others);
        robots
    }

    #[test]
    fn a_kick_is_found_once_with_its_kicker_time_and_the_speed_reached() {
        let found = starts(1.0, |t| {
            frame(t, sliding(t, 0.5, 4.0), holder_and(&[]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
        assert!((found[0].at.t_s - 0.5).abs() < DT, "{}", found[0].at.t_s);
        // A straight line through 0.1 s of a sliding ball, corrected by the known
        // deceleration: exact up to the 60 Hz sampling.
        assert!(
            (found[0].vel.norm() - 4.0).abs() < 0.02,
            "{}",
            found[0].vel.norm()
        );
    }

    #[test]
    fn a_robot_facing_away_is_no_kicker() {
        // B stands where A stood but faces −x: the ball leaves its back.
        let found = starts(1.0, |t| {
            frame(
                t,
                sliding(t, 0.5, 4.0),
                vec![robot(B, 0.0, 0.0, std::f64::consts::PI)],
                true,
            )
        });
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn the_speed_is_the_one_the_ball_reaches_not_the_first_lagging_sample() {
        // A tracker's velocity lags a kick: 1.63 m/s on the first sample after the rise,
        // then 3.9, while the positions show a ball leaving at 5.15 m/s.
        let found = starts(1.0, |t| {
            let mut ball = sliding(t, 0.5, 5.15);
            let since = t - 0.5;
            if (0.0..DT / 2.0).contains(&since) {
                ball.2 = 1.63;
            } else if (DT / 2.0..1.5 * DT).contains(&since) {
                ball.2 = 3.9;
            }
            frame(t, ball, holder_and(&[]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(
            (found[0].vel.norm() - 5.15).abs() < 0.05,
            "{}",
            found[0].vel.norm()
        );
    }

    #[test]
    fn a_vision_speed_refined_after_the_kick_is_still_one_kick() {
        // The ball filter restarts its track at 2.5 m/s and refines it to 5 m/s 58 ms later
        // (the positions are those of a 5 m/s kick throughout).
        let found = starts(1.0, |t| {
            let mut ball = sliding(t, 0.5, 5.0);
            if (0.5..0.558).contains(&t) {
                ball.2 = 2.5;
            }
            frame(t, ball, holder_and(&[]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert!((found[0].vel.norm() - 5.0).abs() < 0.05);
    }

    #[test]
    fn a_slow_kick_whose_reported_speed_rises_over_two_frames_is_found() {
        // A 2 m/s kick at 0.4497 s; the source's velocity lags: 0 at the kick's frame, then
        // 0.9, 0.85 and 1.75 m/s on the three frames after it (a vision filter near a robot,
        // as on match-11v11). The frame at rest lies 0.0503 s before the third: three frames
        // back, beyond the 0.05 s window by capture jitter.
        let t0 = 0.4497;
        let times = (0..=60).map(|k| {
            let t = f64::from(k) * DT;
            if k == 27 { t0 } else { t }
        });
        let mut detector = KickDetector::default();
        let config = EventConfig::default();
        let mut found = Vec::new();
        for t in times {
            let mut ball = sliding(t, t0, 2.0);
            let lagging = [(t0, 0.0), (0.4667, 0.9), (0.4833, 0.85), (0.5, 1.75)];
            if let Some(&(_, v)) = lagging.iter().find(|(tl, _)| (t - tl).abs() < 1e-3) {
                ball.2 = v;
            }
            let f = frame(t, ball, holder_and(&[]), true);
            let b = f.ball.unwrap();
            found.extend(detector.push(&f, &b, &config));
        }
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
        assert!((found[0].at.t_s - t0).abs() < DT, "{}", found[0].at.t_s);
        // The fit window starts three frames after the kick, so the line through the sliding
        // ball is taken further back than in the test above: 0.05 m/s, as for the lagging
        // tracker, is 3 m/s² × 17 ms, one frame of error in the kick time.
        assert!(
            (found[0].vel.norm() - 2.0).abs() < 0.05,
            "{}",
            found[0].vel.norm()
        );
    }

    /// Velocities (m/s along x) of a dribbled ball's position jitter, repeating every six
    /// frames: 0.39 m/s, then jumps to 1.67 m/s back toward the dribbler and forward.
    const JITTER_MPS: [f64; 6] = [0.39, -0.39, 0.39, -1.67, -0.39, 1.67];

    /// The jittering ball at frame `k`: 0.14 m ahead of A (within 3° of its heading) plus the
    /// integrated jitter.
    fn jittering(k: usize) -> (f64, f64, f64, f64) {
        let offset: f64 = (0..=k % 6).map(|i| JITTER_MPS[i] * DT).sum();
        (0.14 + offset, 0.005, JITTER_MPS[k % 6], 0.0)
    }

    #[test]
    fn a_dribbled_balls_jitter_is_no_kick_not_even_by_an_aligned_opponent() {
        // Opponent C stands 0.53 m beyond the ball facing A: lined up behind the ball whenever
        // the jitter points the ball's velocity back at A.
        let found = starts(2.0, |t| {
            let k = (t / DT).round() as usize;
            let c = robot(C, 0.14 + 0.53, 0.0, std::f64::consts::PI);
            frame(t, jittering(k), holder_and(&[c]), true)
        });
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn a_seam_alternation_is_no_kick() {
        // Two cameras disagree by 56 mm: the ball resting on A's dribbler is reported by one,
        // then the other, two frames each; each switch shows as a 3.4 m/s speed for a frame.
        let found = starts(2.0, |t| {
            let k = (t / DT).round() as usize;
            let side = |k: usize| [1.0, -1.0, -1.0, 1.0][k % 4];
            let x = 0.1395 + 0.028 * side(k);
            let vx = 0.028 * (side(k) - side(k + 3)) / DT;
            frame(t, (x, 0.0, vx, 0.0), holder_and(&[]), true)
        });
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn a_single_sample_spike_is_no_kick() {
        // One frame at 0.5 s reports the held ball moving at 3 m/s, 50 mm ahead.
        let found = starts(1.5, |t| {
            let spike = (t - 0.5).abs() < DT / 2.0;
            let ball = if spike {
                (0.1615, 0.0, 3.0, 0.0)
            } else {
                (0.1115, 0.0, 0.0, 0.0)
            };
            frame(t, ball, holder_and(&[]), true)
        });
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn a_dribbling_robot_speeding_up_is_no_kick() {
        // A pushes the ball ahead and accelerates to 1.2 m/s within 50 ms: the ball's speed
        // rises, but it stays on A's dribbler.
        let found = starts(2.0, |t| {
            let v = ((t - 0.5) / 0.05).clamp(0.0, 1.0) * 1.2;
            let x = if t < 0.5 {
                0.0
            } else if t < 0.55 {
                0.5 * (1.2 / 0.05) * (t - 0.5).powi(2)
            } else {
                0.03 + 1.2 * (t - 0.55)
            };
            let mut a = robot(A, x, 0.0, 0.0);
            a.vel.x = v;
            frame(t, (x + 0.1115, 0.0, v, 0.0), vec![a], true)
        });
        assert!(found.is_empty(), "{found:?}");
    }

    /// A driving along +x at `v_robot` from x = −0.5 at t = 0 (its front reaches x = 0.2615
    /// at 0.5 s), and the ball, resting there until then, sliding off at `v_ball` (3 m/s²).
    fn driving_into_the_ball(t: f64, v_robot: f64, v_ball: f64) -> Frame {
        let x = -0.5 + v_robot * t;
        let mut a = robot(A, x, 0.0, 0.0);
        a.vel.x = v_robot;
        let front = -0.5 + v_robot * 0.5 + 0.1115;
        // `sliding` starts the ball at A's resting front (0.1115, 0); shift it to where A is.
        let (bx, y, v, vy) = sliding(t, 0.5, v_ball);
        let ball = (bx - 0.1115 + front, y, v, vy);
        frame(t, ball, vec![a], true)
    }

    #[test]
    fn a_robot_driving_into_the_ball_bumps_it_and_does_not_kick() {
        // A meets the resting ball at 1.3 m/s and it bounces off at 2.0 m/s ((1 + e) times the
        // robot's speed, e ≈ 0.5): a jump of 2 m/s that ends 0.167 m from A's centre after
        // 0.1 s, but relative to A the ball leaves at 0.7 m/s, slower than any kick.
        let found = starts(1.0, |t| driving_into_the_ball(t, 1.3, 2.0));
        assert!(found.is_empty(), "{found:?}");
        // Fired on contact at 2 m/s on top of the robot's 1.3 m/s, it is a kick, at the
        // ball's speed over the ground.
        let found = starts(1.0, |t| driving_into_the_ball(t, 1.3, 3.3));
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
        assert!(
            (found[0].vel.norm() - 3.3).abs() < 0.02,
            "{}",
            found[0].vel.norm()
        );
    }

    /// A drives along +x at 1.5 m/s and meets, at 0.5 s, a ball coming the other way at
    /// 1.5 m/s; from then on the ball leaves A's front along +x at `v_out` over the ground.
    fn meeting_a_pass(t: f64, v_out: f64) -> Frame {
        let x = -0.5 + 1.5 * t;
        let mut a = robot(A, x, 0.0, 0.0);
        a.vel.x = 1.5;
        let contact = 0.25 + 0.1115;
        let ball = if t < 0.5 {
            (contact - 1.5 * (t - 0.5), 0.0, -1.5, 0.0)
        } else {
            (contact + v_out * (t - 0.5), 0.0, v_out, 0.0)
        };
        frame(t, ball, vec![a], true)
    }

    #[test]
    fn a_pass_bouncing_off_a_robot_driving_into_it_is_no_kick() {
        // It comes in at 3 m/s relative to A. Bounced off at e = 0.5 it leaves at 1.5 m/s
        // relative to A, 3 m/s over the ground: a jump of 1.5 m/s, and faster than a kick's
        // 1 m/s relative to A, but no faster than a bounce (0.6 × 3 = 1.8 m/s).
        let found = starts(1.0, |t| meeting_a_pass(t, 3.0));
        assert!(found.is_empty(), "{found:?}");
        // Kicked at once at 3 m/s relative to A (4.5 m/s over the ground), it is a kick.
        let found = starts(1.0, |t| meeting_a_pass(t, 4.5));
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
    }

    #[test]
    fn a_ball_squeezed_out_past_a_robots_front_corner_is_not_its_kick() {
        // C holds the ball on its dribbler, facing −y; A's front corner presses it, 61 mm
        // ahead of A's centre and 87 mm to its side (outside the zone a kicker strikes, 40 mm
        // wide at 70 mm ahead), touching A's hull. At 0.5 s the ball squirts out at 2.5 m/s
        // 16° off A's heading: within 45° of it, and A's centre lies 0.1 m from its backward
        // path. Off A's dribbler (0.1115 m ahead) the same ball is A's kick.
        let squeezed = |start: (f64, f64)| {
            let (c, s) = ((-16f64).to_radians().cos(), (-16f64).to_radians().sin());
            starts(1.0, |t| {
                let (x, _, v, _) = sliding(t, 0.5, 2.5);
                let along = x - 0.1115;
                let ball = (start.0 + along * c, start.1 + along * s, v * c, v * s);
                let holder = robot(C, start.0, start.1 + 0.1115, -FRAC_PI_2);
                frame(t, ball, holder_and(&[holder]), true)
            })
        };
        let found = squeezed((0.061, 0.087));
        assert!(found.is_empty(), "{found:?}");
        let found = squeezed((0.1115, 0.0));
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
    }

    #[test]
    fn a_ball_that_leaves_beyond_45_degrees_of_the_heading_is_no_kick() {
        // The ball leaves A's front at 3 m/s along `path_deg` from A's heading while its
        // reported velocity points 40° off (a filter's first estimates of a squeezed ball):
        // the first sample passes the 45° test, the positions' line decides.
        let leaving = |path_deg: f64| {
            let (c, s) = (path_deg.to_radians().cos(), path_deg.to_radians().sin());
            let (vc, vs) = (40f64.to_radians().cos(), 40f64.to_radians().sin());
            starts(1.0, |t| {
                let (x, _, v, _) = sliding(t, 0.5, 3.0);
                let along = x - 0.1115;
                let ball = (0.1115 + along * c, along * s, v * vc, v * vs);
                frame(t, ball, holder_and(&[]), true)
            })
        };
        assert!(leaving(50.0).is_empty(), "{:?}", leaving(50.0));
        let found = leaving(40.0);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
    }

    #[test]
    fn an_opponent_pressing_alongside_does_not_hide_the_kicker() {
        // C runs alongside A's ball, facing the same way, its hull on the ball (0.115 m from
        // its centre, within the 0.1215 m touch distance); A kicks along +x between two
        // frames. On the first frame after, both touched the ball and C is the nearer (0.117
        // against 0.131 m), but the ball's path leads back to A's front, not to C.
        let found = starts(1.0, |t| {
            let c = robot(C, 0.1115, 0.115, 0.0);
            frame(t, sliding(t, 0.49, 3.0), holder_and(&[c]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
    }

    #[test]
    fn a_kick_into_a_robot_just_ahead_is_a_kick() {
        // C stands facing A with its hull 0.22 m from A's front: a 3 m/s ball reaches it
        // between the second and third frame after the rise and bounces back at half speed.
        // Three samples leave A at kick speed and the last is 0.21 m from A's centre, beyond
        // the 0.16 m: a kick, blocked at once, though the window was cut short of 0.05 s.
        let contact_x = 0.22;
        let found = starts(1.0, |t| {
            let (x, y, v, vy) = sliding(t, 0.5, 3.0);
            let ball = if x > contact_x {
                (contact_x - 0.5 * (x - contact_x), y, -0.5 * v, vy)
            } else {
                (x, y, v, vy)
            };
            let c = robot(C, contact_x + 0.1115, 0.0, std::f64::consts::PI);
            frame(t, ball, holder_and(&[c]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
        assert!((found[0].at.t_s - 0.5).abs() < DT, "{}", found[0].at.t_s);
        // The line through three samples of the sliding ball, corrected by the known
        // deceleration, is exact: 3 − 3·DT, plus 3 m/s² × DT back to the kick.
        assert!(
            (found[0].vel.norm() - 3.0).abs() < 0.02,
            "{}",
            found[0].vel.norm()
        );
    }

    #[test]
    fn the_robot_holding_the_ball_kicks_not_one_lined_up_further_away() {
        // A dribbles with jitter, then kicks at 1.5 s; C stands lined up 0.53 m beyond.
        let found = starts(2.0, |t| {
            let k = (t / DT).round() as usize;
            let ball = if t < 1.5 {
                jittering(k)
            } else {
                sliding(t, 1.5, 3.0)
            };
            let c = robot(C, 0.14 + 0.53, 0.0, std::f64::consts::PI);
            frame(t, ball, holder_and(&[c]), true)
        });
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kicker, A);
    }
}
