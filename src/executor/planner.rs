//! The ERRT path planner (Bruce & Veloso, IROS 2002, as CMDragons published it): an RRT whose
//! extension target is the goal with probability `goal_bias`, a waypoint of earlier paths (the
//! *waypoint cache*) with probability `waypoint_bias`, else a uniform random point; one
//! fixed step per extension toward the nearest tree node. Before growing a tree it tries the
//! straight line; a start inside an obstacle first escapes to the nearest free point, a goal
//! inside one is moved to the nearest free point; every new node in line of sight of the goal
//! connects to it at once; the found path is shortened greedily (shortcut smoothing from the
//! start). Obstacles are discs already inflated by both robots'
//! radii, so the path is that of the robot's centre.
//!
//! Seeded and deterministic: the random numbers are a SplitMix64 stream owned by the planner,
//! so two planners with the same seed given the same queries return the same paths. Every
//! buffer is sized once from the parameters, so a plan allocates nothing after the first.

use nalgebra::Vector2;

use super::params::PlannerParams;
use crate::world::Geometry;

/// A disc the robot's centre must stay out of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obstacle {
    pub centre: Vector2<f64>,
    pub radius_m: f64,
}

impl Obstacle {
    fn contains(&self, p: Vector2<f64>) -> bool {
        (p - self.centre).norm_squared() < self.radius_m * self.radius_m
    }

    /// Whether the segment `a`–`b` passes through the disc.
    fn hits(&self, a: Vector2<f64>, b: Vector2<f64>) -> bool {
        self.contains(closest_on_segment(self.centre, a, b))
    }
}

/// The rectangle the robot's centre may use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Vector2<f64>,
    pub max: Vector2<f64>,
}

impl Bounds {
    /// The field with its boundary strip, less the robot's radius.
    pub fn field(geometry: &Geometry, robot_radius_m: f64) -> Bounds {
        let half = Vector2::new(
            geometry.field_length_m / 2.0 + geometry.boundary_width_m - robot_radius_m,
            geometry.field_width_m / 2.0 + geometry.boundary_width_m - robot_radius_m,
        );
        Bounds {
            min: -half,
            max: half,
        }
    }

    pub fn contains(&self, p: Vector2<f64>) -> bool {
        (self.min.x..=self.max.x).contains(&p.x) && (self.min.y..=self.max.y).contains(&p.y)
    }

    fn clamp(&self, p: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            p.x.clamp(self.min.x, self.max.x),
            p.y.clamp(self.min.y, self.max.y),
        )
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): small, fast and good enough for sampling.
#[derive(Clone, Debug)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n (n > 0).
    fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }
}

#[derive(Clone, Copy, Debug)]
struct Node {
    pos: Vector2<f64>,
    parent: usize,
}

/// What a plan found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanInfo {
    /// The path ends at the (possibly moved) goal; `false`: it ends at the tree node nearest
    /// to it, the best partial path.
    pub reached: bool,
    /// The start was inside an obstacle; the path's first segment escapes from it.
    pub escaped: bool,
    /// The goal was inside an obstacle (or outside the bounds) and was moved to the nearest
    /// free point.
    pub goal_moved: bool,
}

/// The planner and its buffers (see the module documentation).
#[derive(Clone, Debug)]
pub struct Planner {
    params: PlannerParams,
    rng: Rng,
    nodes: Vec<Node>,
    cache: Vec<Vector2<f64>>,
    path: Vec<Vector2<f64>>,
    scratch: Vec<Vector2<f64>>,
    /// What the last plan found and the goal it was asked for, while its path is in `path`.
    last: Option<(PlanInfo, Vector2<f64>)>,
}

/// Directions tried, and rings searched, when looking for a free point near a blocked one.
const ESCAPE_DIRECTIONS: usize = 16;
const ESCAPE_RINGS: usize = 20;

impl Planner {
    pub fn new(params: PlannerParams) -> Planner {
        let capacity = params.max_nodes + 4;
        Planner {
            params,
            rng: Rng(params.seed),
            nodes: Vec::with_capacity(capacity),
            cache: Vec::with_capacity(params.cache_size),
            path: Vec::with_capacity(capacity),
            scratch: Vec::with_capacity(capacity),
            last: None,
        }
    }

    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    /// The capacities of every buffer: constant across plans once the planner is built (what
    /// "allocation-free per plan" means, and what the tests check).
    pub fn capacities(&self) -> [usize; 4] {
        [
            self.nodes.capacity(),
            self.cache.capacity(),
            self.path.capacity(),
            self.scratch.capacity(),
        ]
    }

    /// The waypoint cache (points of earlier paths).
    pub fn cache(&self) -> &[Vector2<f64>] {
        &self.cache
    }

    /// Plans from `start` to `goal` around `obstacles` within `bounds`; the path runs from
    /// `start` to its end (see [`PlanInfo`]) and stays valid until the next plan.
    pub fn plan(
        &mut self,
        start: Vector2<f64>,
        goal: Vector2<f64>,
        obstacles: &[Obstacle],
        bounds: Bounds,
    ) -> (&[Vector2<f64>], PlanInfo) {
        self.path.clear();
        self.path.push(start);
        let escaped = blocked(start, obstacles);
        let from = if escaped {
            let free = nearest_free(start, obstacles, &bounds, self.params.step_m);
            self.path.push(free);
            free
        } else {
            start
        };
        let goal_in_bounds = bounds.clamp(goal);
        let goal_moved = goal_in_bounds != goal || blocked(goal, obstacles);
        let to = if goal_moved {
            nearest_free(goal_in_bounds, obstacles, &bounds, self.params.step_m)
        } else {
            goal
        };
        let reached = if segment_free(from, to, obstacles) {
            if to != from {
                self.path.push(to);
            }
            true
        } else {
            let reached = self.grow(from, to, obstacles, &bounds);
            self.smooth(obstacles);
            reached
        };
        self.remember();
        let info = PlanInfo {
            reached,
            escaped,
            goal_moved,
        };
        self.last = Some((info, goal));
        (&self.path, info)
    }

    /// Like [`Self::plan`], but keeps following the last path while it still serves
    /// (RoboJackets' replanner, `planning_params.cpp`): it reached its goal, the goal asked for
    /// has moved no more than `replan_goal_moved_m` since, the robot is within
    /// `replan_off_path_m` of one of its segments, and what is left of it from the robot on
    /// is free of `obstacles`. The kept path then runs from `start` through the rest of the old
    /// one to `goal` (or, when the goal lay in an obstacle, to the free point the plan moved it
    /// to: a receiver's spot is inside the receiver's own obstacle). A random tree grown anew
    /// every frame can pass an obstacle on one side in one frame and on the other in the next,
    /// so a robot that replans every frame need not commit to either; a kept path commits it
    /// to one until it stops serving.
    pub fn follow(
        &mut self,
        start: Vector2<f64>,
        goal: Vector2<f64>,
        obstacles: &[Obstacle],
        bounds: Bounds,
    ) -> (&[Vector2<f64>], PlanInfo) {
        if let Some((info, asked)) = self.last
            && info.reached
            && (goal - asked).norm() <= self.params.replan_goal_moved_m
            && self.keep(start, (!info.goal_moved).then_some(goal), obstacles)
        {
            return (&self.path, info);
        }
        self.plan(start, goal, obstacles, bounds)
    }

    /// Rewrites the last path to run from `start` on, ending at `goal` if given (else where it
    /// ended), if it still serves (see [`Self::follow`]).
    fn keep(
        &mut self,
        start: Vector2<f64>,
        goal: Option<Vector2<f64>>,
        obstacles: &[Obstacle],
    ) -> bool {
        let n = self.path.len();
        if n < 2 {
            return false;
        }
        let goal = goal.unwrap_or(self.path[n - 1]);
        let Some((segment, off)) = (0..n - 1)
            .map(|i| {
                (
                    i,
                    distance_to_segment(start, self.path[i], self.path[i + 1]),
                )
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            return false;
        };
        if off > self.params.replan_off_path_m {
            return false;
        }
        let rest = &self.path[segment + 1..n - 1];
        let mut from = start;
        for &p in rest.iter().chain(std::iter::once(&goal)) {
            if !segment_free(from, p, obstacles) {
                return false;
            }
            from = p;
        }
        self.path[n - 1] = goal;
        self.path.drain(..=segment);
        self.path.insert(0, start);
        true
    }

    /// Grows the tree from `from` toward `to`; appends the branch to the node nearest `to`
    /// (past `from`, which is already on the path) and says whether it reached `to`.
    fn grow(
        &mut self,
        from: Vector2<f64>,
        to: Vector2<f64>,
        obstacles: &[Obstacle],
        bounds: &Bounds,
    ) -> bool {
        let p = self.params;
        self.nodes.clear();
        self.nodes.push(Node {
            pos: from,
            parent: usize::MAX,
        });
        let mut best = (0, (from - to).norm());
        let mut reached = false;
        for _ in 0..p.max_nodes {
            let r = self.rng.unit();
            let aim = if r < p.goal_bias {
                to
            } else if r < p.goal_bias + p.waypoint_bias && !self.cache.is_empty() {
                self.cache[self.rng.below(self.cache.len())]
            } else {
                let (u, v) = (self.rng.unit(), self.rng.unit());
                bounds.min + (bounds.max - bounds.min).component_mul(&Vector2::new(u, v))
            };
            let (nearest, d2) = self
                .nodes
                .iter()
                .enumerate()
                .map(|(i, n)| (i, (n.pos - aim).norm_squared()))
                .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            let d = d2.sqrt();
            if d < 1e-9 {
                continue;
            }
            let near = self.nodes[nearest].pos;
            let new = near + (aim - near) * (p.step_m.min(d) / d);
            if !bounds.contains(new) || !segment_free(near, new, obstacles) {
                continue;
            }
            self.nodes.push(Node {
                pos: new,
                parent: nearest,
            });
            let to_goal = (new - to).norm();
            if to_goal < best.1 {
                best = (self.nodes.len() - 1, to_goal);
            }
            // Any node in line of sight of the goal connects to it: the straight-line check
            // of the start, repeated for every new node (one segment test per node).
            if segment_free(new, to, obstacles) {
                self.nodes.push(Node {
                    pos: to,
                    parent: self.nodes.len() - 1,
                });
                best = (self.nodes.len() - 1, 0.0);
                reached = true;
                break;
            }
        }
        self.scratch.clear();
        let mut i = best.0;
        while i != 0 {
            self.scratch.push(self.nodes[i].pos);
            i = self.nodes[i].parent;
        }
        self.path.extend(self.scratch.iter().rev());
        reached
    }

    /// Greedy shortcut smoothing of the path after the escape step (if any): from each kept
    /// point, jump to the farthest later point in free line of sight.
    fn smooth(&mut self, obstacles: &[Obstacle]) {
        let first = usize::from(self.path.len() > 1 && blocked(self.path[0], obstacles));
        self.scratch.clear();
        self.scratch.extend_from_slice(&self.path[first..]);
        self.path.truncate(first);
        let points = &self.scratch;
        let mut i = 0;
        self.path.push(points[0]);
        while i + 1 < points.len() {
            let mut j = points.len() - 1;
            while j > i + 1 && !segment_free(points[i], points[j], obstacles) {
                j -= 1;
            }
            self.path.push(points[j]);
            i = j;
        }
    }

    /// Puts the path's points into the waypoint cache, replacing random entries once full.
    fn remember(&mut self) {
        for &point in self.path.iter().skip(1) {
            if self.cache.len() < self.params.cache_size {
                self.cache.push(point);
            } else if self.params.cache_size > 0 {
                let slot = self.rng.below(self.params.cache_size);
                self.cache[slot] = point;
            }
        }
    }
}

fn blocked(p: Vector2<f64>, obstacles: &[Obstacle]) -> bool {
    obstacles.iter().any(|o| o.contains(p))
}

/// The point of the segment `a`–`b` nearest `p`.
fn closest_on_segment(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> Vector2<f64> {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + ab * t
}

/// The distance from `p` to the segment `a`–`b`.
fn distance_to_segment(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (closest_on_segment(p, a, b) - p).norm()
}

/// Whether the segment `a`–`b` misses every obstacle.
pub fn segment_free(a: Vector2<f64>, b: Vector2<f64>, obstacles: &[Obstacle]) -> bool {
    !obstacles.iter().any(|o| o.hits(a, b))
}

/// The free point nearest `p` found by pushing it radially out of the obstacle it lies
/// deepest in, else by searching rings of `step` around it (16 directions each).
fn nearest_free(
    p: Vector2<f64>,
    obstacles: &[Obstacle],
    bounds: &Bounds,
    step: f64,
) -> Vector2<f64> {
    let free = |q: Vector2<f64>| bounds.contains(q) && !blocked(q, obstacles);
    if free(p) {
        return p;
    }
    let deepest = obstacles
        .iter()
        .filter(|o| o.contains(p))
        .map(|o| (o, o.radius_m - (p - o.centre).norm()))
        .fold(None, |best: Option<(&Obstacle, f64)>, x| match best {
            Some(b) if b.1 >= x.1 => Some(b),
            _ => Some(x),
        });
    if let Some((o, _)) = deepest {
        let out = (p - o.centre)
            .try_normalize(1e-9)
            .unwrap_or_else(|| Vector2::new(1.0, 0.0));
        let pushed = o.centre + out * (o.radius_m + 1e-3);
        if free(pushed) {
            return pushed;
        }
    }
    for ring in 1..=ESCAPE_RINGS {
        for k in 0..ESCAPE_DIRECTIONS {
            let angle = std::f64::consts::TAU * k as f64 / ESCAPE_DIRECTIONS as f64;
            let q = p + Vector2::new(angle.cos(), angle.sin()) * (step * ring as f64);
            if free(q) {
                return q;
            }
        }
    }
    bounds.clamp(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Division;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    fn disc(x: f64, y: f64) -> Obstacle {
        Obstacle {
            centre: v(x, y),
            radius_m: 0.2,
        }
    }

    fn bounds() -> Bounds {
        Bounds::field(&Division::A.geometry(), 0.09)
    }

    /// Every segment of `path` after the escape (if any) misses every obstacle.
    fn assert_free(path: &[Vector2<f64>], obstacles: &[Obstacle], from: usize) {
        for w in path[from..].windows(2) {
            assert!(segment_free(w[0], w[1], obstacles), "{w:?} hits");
        }
    }

    /// A wall of discs across the way with one gap.
    fn wall() -> Vec<Obstacle> {
        (-10..=10)
            .filter(|&k| k != 6)
            .map(|k| disc(0.0, 0.3 * k as f64))
            .collect()
    }

    #[test]
    fn a_clear_line_is_taken_straight() {
        let mut planner = Planner::new(PlannerParams::default());
        let obstacles = [disc(0.0, 2.0)];
        let (path, info) = planner.plan(v(-2.0, 0.0), v(2.0, 0.0), &obstacles, bounds());
        assert_eq!(path, &[v(-2.0, 0.0), v(2.0, 0.0)]);
        assert!(info.reached && !info.escaped && !info.goal_moved);
    }

    #[test]
    fn paths_around_a_wall_are_collision_free_and_reach_the_goal() {
        let obstacles = wall();
        let mut planner = Planner::new(PlannerParams::default());
        let mut reached = 0;
        for k in 0..50 {
            let start = v(-2.0, -1.0 + 0.04 * k as f64);
            let (path, info) = planner.plan(start, v(2.0, 0.0), &obstacles, bounds());
            assert_eq!(path[0], start);
            assert_free(path, &obstacles, 0);
            if info.reached {
                assert_eq!(*path.last().unwrap(), v(2.0, 0.0));
                reached += 1;
            }
        }
        // A 6 m wall with one 0.2 m gap is a narrow-passage case that 400 nodes do not always
        // solve (an RRT is only probabilistically complete); most plans must.
        assert!(reached >= 40, "{reached}/50 reached");
    }

    #[test]
    fn a_path_that_still_serves_is_kept_and_one_that_does_not_is_replanned() {
        // One obstacle between start and goal: the plan passes it on one side. Moving 0.05 m
        // along the path, with the goal moved 0.02 m, keeps that path (same waypoints after
        // the start, ending at the new goal); a goal moved 0.05 m, a robot 0.15 m off the
        // path, or an obstacle put on what is left of it makes a new plan.
        let obstacles = vec![disc(0.0, 0.0)];
        let (start, goal) = (v(-1.0, 0.0), v(1.0, 0.0));
        let mut planner = Planner::new(PlannerParams::default());
        let (first, info) = planner.follow(start, goal, &obstacles, bounds());
        assert!(info.reached);
        let first = first.to_vec();
        assert!(first.len() >= 3, "{first:?}");
        let along = first[0] + (first[1] - first[0]).normalize() * 0.05;
        let nudged = goal + v(0.0, 0.02);
        let (kept, _) = planner.follow(along, nudged, &obstacles, bounds());
        assert_eq!(kept[0], along);
        assert_eq!(&kept[1..kept.len() - 1], &first[1..first.len() - 1]);
        assert_eq!(*kept.last().unwrap(), nudged);
        let kept = kept.to_vec();

        // The goal moved 0.05 m (> 0.025 m): a new plan, from the planner's next random draws.
        let mut moved = planner.clone();
        let fresh = moved
            .plan(along, goal + v(0.0, 0.05), &obstacles, bounds())
            .0
            .to_vec();
        let mut followed = planner.clone();
        let (path, _) = followed.follow(along, goal + v(0.0, 0.05), &obstacles, bounds());
        assert_eq!(path, &fresh[..]);

        // 0.15 m off the path (> 0.1 m): a new plan.
        let d = (first[1] - first[0]).normalize();
        let off = along + v(-d.y, d.x) * 0.15;
        let mut moved = planner.clone();
        let fresh = moved.plan(off, nudged, &obstacles, bounds()).0.to_vec();
        let mut followed = planner.clone();
        assert_eq!(
            followed.follow(off, nudged, &obstacles, bounds()).0,
            &fresh[..]
        );

        // An obstacle on the rest of the path: a new plan, and it is free of it.
        let mid = (kept[1] + kept[2]) / 2.0;
        let blocked_now = vec![disc(0.0, 0.0), disc(mid.x, mid.y)];
        let (path, _) = planner.follow(along, nudged, &blocked_now, bounds());
        assert_ne!(path, &kept[..]);
        assert_free(path, &blocked_now, 0);
    }

    #[test]
    fn a_path_to_a_goal_inside_an_obstacle_is_kept_to_its_moved_end() {
        // The goal is a receiver's spot, inside the receiver's own disc: the plan ends at the
        // nearest free point. Asked again for the same goal from a little further along, the
        // planner keeps that path and its moved end rather than planning anew.
        let obstacles = vec![disc(0.0, 0.0), disc(1.0, 0.0)];
        let (start, goal) = (v(-1.0, 0.0), v(1.0, 0.0));
        let mut planner = Planner::new(PlannerParams::default());
        let (first, info) = planner.follow(start, goal, &obstacles, bounds());
        assert!(info.reached && info.goal_moved);
        let first = first.to_vec();
        let end = *first.last().unwrap();
        assert!((end - goal).norm() >= 0.2 - 1e-9, "{end:?}");
        let along = first[0] + (first[1] - first[0]).normalize() * 0.05;
        let (kept, _) = planner.follow(along, goal, &obstacles, bounds());
        assert_eq!(kept[0], along);
        assert_eq!(&kept[1..], &first[1..]);
    }

    #[test]
    fn the_same_seed_gives_the_same_paths() {
        let obstacles = wall();
        let mut a = Planner::new(PlannerParams::default());
        let mut b = Planner::new(PlannerParams::default());
        let mut c = Planner::new(PlannerParams {
            seed: 7,
            ..PlannerParams::default()
        });
        let mut differs = false;
        for k in 0..20 {
            let start = v(-3.0, -2.0 + 0.1 * k as f64);
            let pa = a.plan(start, v(3.0, 0.5), &obstacles, bounds()).0.to_vec();
            let pb = b.plan(start, v(3.0, 0.5), &obstacles, bounds()).0.to_vec();
            let pc = c.plan(start, v(3.0, 0.5), &obstacles, bounds()).0.to_vec();
            assert_eq!(pa, pb);
            differs |= pa != pc;
        }
        assert!(
            differs,
            "another seed should explore differently at least once"
        );
    }

    #[test]
    fn a_start_inside_an_obstacle_escapes_first() {
        let obstacles = [disc(0.0, 0.0), disc(1.0, 0.0)];
        let mut planner = Planner::new(PlannerParams::default());
        let start = v(0.05, 0.0);
        let (path, info) = planner.plan(start, v(3.0, 0.0), &obstacles, bounds());
        assert!(info.escaped && info.reached);
        assert_eq!(path[0], start);
        // Pushed radially out of the disc it was in: to x = 0.201 on the +x side.
        assert!((path[1] - v(0.201, 0.0)).norm() < 1e-9, "{path:?}");
        assert_free(path, &obstacles, 1);
    }

    #[test]
    fn a_goal_inside_an_obstacle_is_moved_to_the_nearest_free_point() {
        let obstacles = [disc(2.0, 0.0)];
        let mut planner = Planner::new(PlannerParams::default());
        let (path, info) = planner.plan(v(-2.0, 0.0), v(2.1, 0.0), &obstacles, bounds());
        assert!(info.goal_moved && info.reached);
        let end = *path.last().unwrap();
        assert!((end - v(2.201, 0.0)).norm() < 1e-9, "{end:?}");
        assert_free(path, &obstacles, 0);
        // A goal off the field is clamped into the bounds.
        let (path, info) = planner.plan(v(0.0, 0.0), v(0.0, 50.0), &[], bounds());
        assert!(info.goal_moved);
        assert_eq!(*path.last().unwrap(), v(0.0, bounds().max.y));
    }

    #[test]
    fn an_unreachable_goal_gives_the_nearest_partial_path() {
        // The goal is enclosed by a ring of discs with no gap.
        let ring: Vec<Obstacle> = (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 16.0;
                disc(3.0 + 0.8 * a.cos(), 0.8 * a.sin())
            })
            .collect();
        let mut planner = Planner::new(PlannerParams::default());
        let (path, info) = planner.plan(v(-3.0, 0.0), v(3.0, 0.0), &ring, bounds());
        assert!(!info.reached);
        assert_free(path, &ring, 0);
        // The free space nearest the goal is just outside the ring (≤ 1.0 m from the goal);
        // the tree ends within one step of it.
        let end = *path.last().unwrap();
        let step = PlannerParams::default().step_m;
        assert!((end - v(3.0, 0.0)).norm() < 1.0 + step, "{end:?}");
    }

    #[test]
    fn buffers_never_grow_after_construction() {
        let obstacles = wall();
        let mut planner = Planner::new(PlannerParams::default());
        let capacities = planner.capacities();
        for k in 0..200 {
            let start = v(-4.0 + 0.01 * k as f64, -3.0 + 0.03 * k as f64);
            planner.plan(start, v(4.0, 1.0), &obstacles, bounds());
        }
        assert_eq!(planner.capacities(), capacities);
        assert_eq!(planner.cache().len(), PlannerParams::default().cache_size);
    }
}
