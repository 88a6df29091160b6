//! Pass and shot evaluation E(p_t) ∈ [0, 1]: the paper's "open angle, opponent interception
//! time, and pass/shoot distance, which combine to create a probability of succeeding".
//!
//! E = open × no-interception × distance, where
//! - **open**: for a pass, the fraction of the receiver's catch window (its body width seen from
//!   the ball) not shadowed by opponents between; for a shot, the widest open part of the goal
//!   mouth, `min(open angle / open_angle_full_rad, 1)` (TIGERs `AngleRangeRater`);
//! - **no-interception**: the smallest over opponents of `σ(margin)` — the most dangerous
//!   opponent decides, as in TIGERs' `PassInterceptionMovingRobotRater` (min over opponents)
//!   and Thunderbots' `ratePassEnemyRisk` (1 − the largest risk) — where margin is the time by
//!   which the ball beats the opponent to the best point of the path (the opponent reacts, then
//!   accelerates from rest; the ball follows the two-phase model). For a pass, the path ends
//!   where the receiver (standing at the target, moved by the same model as the opponents)
//!   can first meet the ball: an interception is an opponent reaching the ball *before the
//!   receiver does* (a pass fails when "intercepted", i.e. an opponent gets the ball first:
//!   2019 SSL log-labelling rules), so a marker no closer to the ball's path than the receiver
//!   is an even race, not a certain interception. A shot has no receiver: its path runs to the
//!   goal line. σ is a logistic of width
//!   `intercept_margin_width_s` (Thunderbots `ratePass`). The margin is clamped to ± that
//!   width, so the factor stays in [σ(−w), σ(w)] = [3.4e-4, 0.99966]: the opponent model
//!   (instant reaction, straight-line full acceleration) resolves nothing beyond a logistic
//!   width, and a product of per-opponent factors without that floor fell to 1e-45 for passes
//!   that were completed;
//! - **distance**: `1 − σ(d; distance_half_m, distance_width_m)`, longer passes are harder.
//!
//! No I/O: the online executor calls the same functions.

use nalgebra::Vector2;

use super::config::LabelConfig;
use crate::events::kinematics::{ball_travel_s, robot_travel_s};
use crate::world::{BallModel, Frame, RobotKey};

/// Sampling step (m) along a path when looking for the best interception point. Fixed, not a
/// setting: a numerical resolution, well below a robot's 0.18 m width, so no opponent slips
/// between two samples.
const PATH_STEP_M: f64 = 0.05;

/// `1 / (1 + exp((8 / width)(offset − x)))`: rises from 0.018 to 0.982 over `width` around
/// `offset` (the Thunderbots convention).
fn sigmoid(x: f64, offset: f64, width: f64) -> f64 {
    1.0 / (1.0 + (8.0 / width * (offset - x)).exp())
}

/// Where the ball is, or the passer when the frame has no ball.
fn origin(world: &Frame, from: RobotKey) -> Option<Vector2<f64>> {
    world
        .ball
        .map(|b| b.pos)
        .or_else(|| world.robot(from).map(|r| r.pos))
}

/// E for a pass from `from` (the robot with the ball) to the point `to`.
pub fn evaluate_pass(world: &Frame, from: RobotKey, to: Vector2<f64>, config: &LabelConfig) -> f64 {
    let Some(start) = origin(world, from) else {
        return 0.0;
    };
    let radius = world.geometry.max_robot_radius_m;
    let Some(direction) = (to - start).try_normalize(1e-9) else {
        return 0.0;
    };
    let side = Vector2::new(-direction.y, direction.x) * radius;
    let open = open_fraction(world, from, start, to - side, to + side);
    let intercept = no_interception(
        world,
        from,
        start,
        to,
        Receiver::AtTarget,
        config.pass_speed_mps,
        config,
    );
    open * intercept * distance_factor((to - start).norm(), config)
}

/// E for a shot from `from` at the goal whose x has sign `goal_sign` (+1 or −1).
pub fn evaluate_shot(world: &Frame, from: RobotKey, goal_sign: f64, config: &LabelConfig) -> f64 {
    let Some(start) = origin(world, from) else {
        return 0.0;
    };
    let g = &world.geometry;
    let x = goal_sign * g.field_length_m / 2.0;
    let half = g.goal_width_m / 2.0 - g.ball_radius_m;
    let (a, b) = (Vector2::new(x, -half), Vector2::new(x, half));
    let open_angle = open_angle(world, from, start, a, b);
    let open = (open_angle / config.open_angle_full_rad).min(1.0);
    let centre = Vector2::new(x, 0.0);
    let intercept = no_interception(
        world,
        from,
        start,
        centre,
        Receiver::None,
        config.shot_speed_mps,
        config,
    );
    open * intercept * distance_factor((centre - start).norm(), config)
}

fn distance_factor(distance: f64, config: &LabelConfig) -> f64 {
    1.0 - sigmoid(distance, config.distance_half_m, config.distance_width_m)
}

/// The widest angle (rad) of the window `a`–`b` seen from `start` that no opponent shadows.
fn open_angle(
    world: &Frame,
    from: RobotKey,
    start: Vector2<f64>,
    a: Vector2<f64>,
    b: Vector2<f64>,
) -> f64 {
    let angle_of = |p: Vector2<f64>| (p.y - start.y).atan2(p.x - start.x);
    let mid = angle_of((a + b) / 2.0);
    // Angles relative to the window's middle, so the window never wraps around ±π.
    let rel = |angle: f64| {
        (angle - mid + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI
    };
    let (mut lo, mut hi) = (rel(angle_of(a)), rel(angle_of(b)));
    if lo > hi {
        std::mem::swap(&mut lo, &mut hi);
    }
    let window_distance = ((a + b) / 2.0 - start).norm();
    let blocker_radius = world.geometry.max_robot_radius_m + world.geometry.ball_radius_m;
    let mut shadows: Vec<(f64, f64)> = world
        .team(from.team.opponent())
        .filter_map(|r| {
            let d = (r.pos - start).norm();
            if d >= window_distance || d <= blocker_radius {
                return (d <= blocker_radius).then_some((lo, hi));
            }
            let half = (blocker_radius / d).asin();
            let centre = rel(angle_of(r.pos));
            Some((centre - half, centre + half))
        })
        .collect();
    shadows.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut widest = 0.0f64;
    let mut cursor = lo;
    for (s, e) in shadows {
        if s > cursor {
            widest = widest.max(s.min(hi) - cursor);
        }
        cursor = cursor.max(e);
        if cursor >= hi {
            break;
        }
    }
    widest.max(hi - cursor).max(0.0)
}

/// The fraction of the window `a`–`b` seen from `start` that stays open.
fn open_fraction(
    world: &Frame,
    from: RobotKey,
    start: Vector2<f64>,
    a: Vector2<f64>,
    b: Vector2<f64>,
) -> f64 {
    let full = open_angle_unblocked(start, a, b);
    if full <= 0.0 {
        return 0.0;
    }
    (open_angle(world, from, start, a, b) / full).clamp(0.0, 1.0)
}

fn open_angle_unblocked(start: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let (u, v) = (a - start, b - start);
    u.angle(&v)
}

/// Who meets the ball at the end of its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Receiver {
    /// A pass: a teammate stands at the target and goes for the ball as it comes.
    AtTarget,
    /// A shot: nobody; the path runs to the goal line.
    None,
}

/// The probability that no opponent reaches the path `start`–`to` before the ball (and, for a
/// pass, before the receiver): that the most dangerous one does not (see the module
/// documentation).
fn no_interception(
    world: &Frame,
    from: RobotKey,
    start: Vector2<f64>,
    to: Vector2<f64>,
    receiver: Receiver,
    speed: f64,
    config: &LabelConfig,
) -> f64 {
    let length = (to - start).norm();
    let Some(direction) = (to - start).try_normalize(1e-9) else {
        return 1.0;
    };
    let steps = (length / PATH_STEP_M).ceil().max(1.0) as usize;
    let mut path = Path {
        start,
        direction,
        length,
        steps,
        last: steps,
        speed,
        reach: world.geometry.max_robot_radius_m + world.geometry.ball_radius_m,
        model: &world.geometry.ball_model,
        config,
    };
    if receiver == Receiver::AtTarget {
        path = path.until_caught_at(to);
    }
    world
        .team(from.team.opponent())
        .map(|opponent| {
            let margin = path.min_margin(opponent.pos);
            let width = config.intercept_margin_width_s;
            sigmoid(margin.clamp(-width, width), 0.0, width)
        })
        .fold(1.0, f64::min)
}

/// Samples per block of the bounded search in [`Path::min_margin`]. A numerical choice, not a
/// setting: any size gives the same minimum; 8 samples (0.4 m) keep a block's bound tight.
const BLOCK_SAMPLES: usize = 8;

/// How much (m) a block's bounding distance is shortened so that rounding can never make the
/// bound exceed a sample's margin: 1 nm, far above the 1e-15 m error of the distances and far
/// below anything a robot's travel time resolves.
const BOUND_SLACK_M: f64 = 1e-9;

/// A ball path sampled every [`PATH_STEP_M`], and the opponent model that races it.
struct Path<'a> {
    start: Vector2<f64>,
    direction: Vector2<f64>,
    length: f64,
    steps: usize,
    /// The last sample searched: `steps`, or the receiver's catch.
    last: usize,
    speed: f64,
    reach: f64,
    model: &'a BallModel,
    config: &'a LabelConfig,
}

impl Path<'_> {
    fn distance_at(&self, i: usize) -> f64 {
        self.length * i as f64 / self.steps as f64
    }

    /// Time (s) an opponent `distance` (m) from a point needs to reach the ball there.
    fn robot_s(&self, distance: f64) -> f64 {
        self.config.intercept_reaction_s
            + robot_travel_s(
                distance - self.reach,
                self.config.intercept_max_speed_mps,
                self.config.intercept_max_accel_mps2,
            )
    }

    /// The path searched only up to the first sample where a robot standing at `at` (the end of the path)
    /// meets the ball no later than it arrives: the receiver's catch. Robot time falls and
    /// ball time grows along the path, so the samples where the robot is in time form a tail
    /// and a bisection finds its first one. A robot already within reach of a sample needs no
    /// reaction there (it is standing where the ball comes), so the catch is at most `reach`
    /// before the end. The samples kept are those of the full path, so the opponents' margins
    /// on them are unchanged.
    fn until_caught_at(self, at: Vector2<f64>) -> Self {
        let in_time = |i: usize| {
            let s = self.distance_at(i);
            let distance = (at - (self.start + self.direction * s)).norm();
            distance <= self.reach
                || self.robot_s(distance) <= ball_travel_s(self.model, self.speed, s)
        };
        let (mut lo, mut hi) = (0, self.last);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if in_time(mid) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        Path { last: lo, ..self }
    }

    /// Robot time minus ball time at sample `i`.
    fn margin_at(&self, opponent: Vector2<f64>, i: usize) -> f64 {
        let s = self.distance_at(i);
        let point = self.start + self.direction * s;
        self.robot_s((opponent - point).norm()) - ball_travel_s(self.model, self.speed, s)
    }

    /// The smallest margin over the samples: the time by which the ball beats the opponent to
    /// the best point of the path. Exact (the same value as a scan of every sample), but blocks
    /// that cannot hold the minimum are skipped: over a block the opponent is at least its
    /// distance to the block's segment away, and the ball is there at the latest at the
    /// block's last sample (ball time grows along the path, robot time with distance), so
    /// robot time at that distance minus ball time at the block's end bounds every margin in
    /// the block from below. The scan starts at the sample nearest the opponent, where the
    /// minimum usually is, so most blocks are skipped.
    fn min_margin(&self, opponent: Vector2<f64>) -> f64 {
        let along = (opponent - self.start).dot(&self.direction);
        let nearest = (along.clamp(0.0, self.length) / self.length * self.steps as f64).round();
        let mut best = self.margin_at(opponent, (nearest as usize).min(self.last));
        for first in (0..=self.last).step_by(BLOCK_SAMPLES) {
            let last = (first + BLOCK_SAMPLES - 1).min(self.last);
            let (s0, s1) = (self.distance_at(first), self.distance_at(last));
            let foot = along.clamp(s0, s1);
            let to_block = (opponent - (self.start + self.direction * foot)).norm();
            let bound =
                self.robot_s(to_block - BOUND_SLACK_M) - ball_travel_s(self.model, self.speed, s1);
            if bound > best {
                continue;
            }
            for i in first..=last {
                best = best.min(self.margin_at(opponent, i));
            }
        }
        best
    }
}

/// The target p_t of a possession.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Target {
    /// A teammate (its position frame by frame).
    Teammate(RobotKey),
    /// The goal at x with this sign.
    Goal(f64),
}

/// The best-evaluated target of `robot` on `frame`: a shot at the goal whose x has sign
/// `goal_sign`, or a pass to any teammate that evaluates higher (the first on a tie, in the
/// frame's order). The labeller's target for a possession without a pass or a shot, and the
/// target free play's attackers choose.
pub fn best_target(frame: &Frame, robot: RobotKey, goal_sign: f64, config: &LabelConfig) -> Target {
    let mut best = (
        Target::Goal(goal_sign),
        evaluate_shot(frame, robot, goal_sign, config),
    );
    for mate in frame.team(robot.team).filter(|r| r.key != robot) {
        let e = evaluate_pass(frame, robot, mate.pos, config);
        if e > best.1 {
            best = (Target::Teammate(mate.key), e);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{BallState, RefereeState, RobotState, Team, geometry::Division};

    fn robot(team: Team, id: u32, x: f64, y: f64) -> RobotState {
        RobotState {
            key: RobotKey { team, id },
            pos: Vector2::new(x, y),
            theta_rad: 0.0,
            vel: Vector2::zeros(),
            omega_radps: 0.0,
            visible: true,
        }
    }

    fn world(robots: Vec<RobotState>) -> Frame {
        let mut robots = robots;
        robots.sort_by_key(|r| r.key);
        Frame {
            log_time_ns: 0,
            t_s: 0.0,
            ball: Some(BallState {
                pos: Vector2::new(0.11, 0.0),
                vel: Vector2::zeros(),
                height_m: None,
                apex_m: None,
                visible: true,
            }),
            robots,
            referee: RefereeState::default(),
            geometry: Division::A.geometry(),
        }
    }

    const PASSER: RobotKey = RobotKey {
        team: Team::Yellow,
        id: 1,
    };

    #[test]
    fn an_open_short_pass_is_likely() {
        let config = LabelConfig::default();
        let w = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Blue, 5, 0.0, 4.0),
        ]);
        let e = evaluate_pass(&w, PASSER, Vector2::new(3.0, 0.0), &config);
        assert!(e > 0.9, "{e}");
    }

    #[test]
    fn an_opponent_closer_to_the_line_lowers_it() {
        let config = LabelConfig::default();
        let to = Vector2::new(3.0, 0.0);
        let at = |y: f64| {
            let w = world(vec![
                robot(Team::Yellow, 1, 0.0, 0.0),
                robot(Team::Blue, 5, 1.5, y),
            ]);
            evaluate_pass(&w, PASSER, to, &config)
        };
        let (far, mid, near, on) = (at(2.0), at(1.0), at(0.5), at(0.0));
        assert!(
            far > mid && mid > near && near > on,
            "{far} {mid} {near} {on}"
        );
        assert!(on < 0.05, "an opponent on the line blocks the pass: {on}");
    }

    #[test]
    fn a_longer_pass_lowers_it() {
        let config = LabelConfig::default();
        let w = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Blue, 5, 2.0, 2.5),
        ]);
        let short = evaluate_pass(&w, PASSER, Vector2::new(2.0, 0.0), &config);
        let long = evaluate_pass(&w, PASSER, Vector2::new(5.0, 0.0), &config);
        let longer = evaluate_pass(&w, PASSER, Vector2::new(8.0, 0.0), &config);
        assert!(short > long && long > longer, "{short} {long} {longer}");
    }

    #[test]
    fn an_open_goal_raises_a_shot() {
        let config = LabelConfig::default();
        let shooter = robot(Team::Yellow, 1, 3.0, 0.0);
        let keeper = robot(Team::Blue, 0, 5.8, 0.0);
        let with_ball_at_shooter = |mut w: Frame| {
            w.ball.as_mut().unwrap().pos = Vector2::new(3.11, 0.0);
            w
        };
        let guarded = with_ball_at_shooter(world(vec![shooter, keeper]));
        let open = with_ball_at_shooter(world(vec![shooter]));
        let e_guarded = evaluate_shot(&guarded, PASSER, 1.0, &config);
        let e_open = evaluate_shot(&open, PASSER, 1.0, &config);
        assert!(e_open > e_guarded, "{e_open} {e_guarded}");
        assert!(e_open > 0.9, "{e_open}");
    }

    #[test]
    fn the_bounded_search_finds_the_same_minimum_as_a_full_scan() {
        // Paths of every length from every side, opponents anywhere on and around the field,
        // both ball speeds of the config: the skipped blocks never hold the minimum, so the
        // result is bit-identical to scanning every sample.
        use rand::{RngExt, SeedableRng};
        let config = LabelConfig::default();
        let geometry = Division::A.geometry();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let point = |rng: &mut rand_pcg::Pcg64| {
            Vector2::new(rng.random_range(-7.0..7.0), rng.random_range(-5.0..5.0))
        };
        for case in 0..4000 {
            let (start, to, opponent) = (point(&mut rng), point(&mut rng), point(&mut rng));
            let length: f64 = (to - start).norm();
            let speed = if case % 2 == 0 {
                config.pass_speed_mps
            } else {
                config.shot_speed_mps
            };
            let steps = (length / PATH_STEP_M).ceil().max(1.0) as usize;
            let path = Path {
                start,
                direction: (to - start) / length,
                length,
                steps,
                last: steps,
                speed,
                reach: geometry.max_robot_radius_m + geometry.ball_radius_m,
                model: &geometry.ball_model,
                config: &config,
            };
            let scan = (0..=path.steps)
                .map(|i| path.margin_at(opponent, i))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(
                path.min_margin(opponent).to_bits(),
                scan.to_bits(),
                "case {case}"
            );
        }
    }

    #[test]
    fn many_close_opponents_do_not_make_it_underflow() {
        // A 7 m pass along +x with eleven opponents beside the receiver, off the lane (1 m to
        // its side, so nobody shadows it): each could reach the end of the path seconds before
        // the 4 m/s ball. A product of per-opponent factors fell to ~1e-90 here.
        let config = LabelConfig::default();
        let mut robots = vec![robot(Team::Yellow, 1, 0.0, 0.0)];
        robots.extend((0..11).map(|i| robot(Team::Blue, i, 6.0 + 0.1 * f64::from(i), -1.0)));
        let e = evaluate_pass(&world(robots), PASSER, Vector2::new(7.0, 0.0), &config);
        // Floor: σ(−1 s) = 1 / (1 + e^8) for the worst opponent, times the distance factor
        // and a fully open window.
        let floor = 1.0 / (1.0 + 8f64.exp()) * (1.0 - sigmoid(7.0, 6.0, 3.0));
        assert!(e >= floor * (1.0 - 1e-9) && e <= 1.0, "{e} vs {floor}");
    }

    #[test]
    fn the_most_dangerous_opponent_decides() {
        // One opponent near the lane; a second, far from it, changes nothing.
        let config = LabelConfig::default();
        let to = Vector2::new(3.0, 0.0);
        let one = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Blue, 5, 1.5, 0.8),
        ]);
        let two = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Blue, 5, 1.5, 0.8),
            robot(Team::Blue, 6, 1.5, 2.5),
        ]);
        let (e1, e2) = (
            evaluate_pass(&one, PASSER, to, &config),
            evaluate_pass(&two, PASSER, to, &config),
        );
        assert!(e1 > 0.5 && e1 < 0.99, "{e1}");
        assert!((e1 - e2).abs() < 1e-12, "{e1} {e2}");
    }

    /// The no-interception factor of a 4 m pass along +x from the ball at (0.11, 0) to a
    /// receiver at (4.11, 0), with one opponent at `marker`.
    fn pass_factor(marker: (f64, f64)) -> f64 {
        let config = LabelConfig::default();
        let w = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Yellow, 2, 4.11, 0.0),
            robot(Team::Blue, 5, marker.0, marker.1),
        ]);
        let (start, to) = (Vector2::new(0.11, 0.0), Vector2::new(4.11, 0.0));
        let speed = config.pass_speed_mps;
        no_interception(&w, PASSER, start, to, Receiver::AtTarget, speed, &config)
    }

    #[test]
    fn a_marker_level_with_the_receiver_is_an_even_race() {
        // An opponent where the receiver stands is, by the model, the receiver's twin: on every
        // sample before the receiver's catch the receiver is too late, so the twin is too (its
        // margin there is positive), and at the catch both are in time (margin ≤ 0). The
        // margin is within one sample of 0: 0.05 m of ball travel (< 0.02 s at the ball's
        // ≥ 2.6 m/s over this path) or of robot travel (< 0.05 s at ≥ 1 m/s after the
        // reaction), so σ = 1/(1 + e^(8·margin)) ∈ [σ(−0.05), 0.5] = [0.40, 0.5].
        let twin = pass_factor((4.11, 0.0));
        assert!((0.40..=0.5).contains(&twin), "{twin}");
        // The shot's model (no receiver) rates the same opponent as a certain interception:
        // it reaches the end of the path about 0.8 s before the ball. That was the pass
        // model before the receiver raced.
        let config = LabelConfig::default();
        let w = world(vec![
            robot(Team::Yellow, 1, 0.0, 0.0),
            robot(Team::Blue, 5, 4.11, 0.0),
        ]);
        let (start, to) = (Vector2::new(0.11, 0.0), Vector2::new(4.11, 0.0));
        let speed = config.pass_speed_mps;
        let unraced = no_interception(&w, PASSER, start, to, Receiver::None, speed, &config);
        assert!(unraced < 0.01, "{unraced}");
    }

    #[test]
    fn a_marker_behind_the_receiver_loses_the_race_and_one_in_front_wins_it() {
        // 0.5 m behind the receiver on the line: it is 0.5 m further from every point the
        // receiver can meet the ball at, so it arrives after the receiver, and after the
        // ball (margin > 0, factor > 0.5). 0.5 m in front: it meets the ball first.
        let behind = pass_factor((4.61, 0.0));
        let in_front = pass_factor((3.61, 0.0));
        let twin = pass_factor((4.11, 0.0));
        assert!(behind > 0.5, "{behind}");
        assert!(in_front < 0.5, "{in_front}");
        assert!(
            behind > twin && twin > in_front,
            "{behind} {twin} {in_front}"
        );
        // Beside the receiver at 0.3 m (a tight marker off the line): it is at least as far
        // as the receiver from every point of the path, so its margin is nowhere below the
        // twin's.
        let beside = pass_factor((4.11, 0.3));
        assert!(beside > twin - 1e-9 && beside > 0.4, "{beside} {twin}");
    }
}
