//! Executor benchmarks: one SDA + skill tick on a full Division A frame (11 v 11), and ERRT
//! planning across a field of 21 other robots. Besides criterion's means, the planning
//! benchmark prints the distribution of single-plan times (p50/p90/p99/max) over many
//! seeded scenes, since the target is a percentile (p99 ≤ 0.5 ms per plan).
//!
//! Run with `cargo bench --bench executor` (only for performance work).

use std::hint::black_box;
use std::time::Instant;

use criterion::{Criterion, criterion_group};
use nalgebra::Vector2;
use ssl_skills::executor::motion::LastCommands;
use ssl_skills::executor::planner::Bounds;
use ssl_skills::executor::{Executor, ExecutorParams, Obstacle, Planner, Target};
use ssl_skills::world::{BallState, Division, Frame, RefereeState, RobotKey, RobotState, Team};

/// A deterministic uniform source (a 64-bit LCG, top bits).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn within(&mut self, half_x: f64, half_y: f64) -> Vector2<f64> {
        Vector2::new(
            (self.unit() * 2.0 - 1.0) * half_x,
            (self.unit() * 2.0 - 1.0) * half_y,
        )
    }
}

const ATTACKER: RobotKey = RobotKey {
    team: Team::Yellow,
    id: 0,
};

fn robot(team: Team, id: u32, pos: Vector2<f64>, theta: f64) -> RobotState {
    RobotState {
        key: RobotKey { team, id },
        pos,
        theta_rad: theta,
        vel: Vector2::zeros(),
        omega_radps: 0.0,
        visible: true,
    }
}

/// A Division A frame: the attacker just behind the ball at (−1, 0), ten teammates and
/// eleven opponents spread over the field (seeded), `marker` opponents within 0.5 m of the
/// ball.
fn frame(seed: u64, marker: bool) -> Frame {
    let mut lcg = Lcg(seed);
    let ball = Vector2::new(-1.0, 0.0);
    let mut robots = vec![robot(Team::Yellow, 0, Vector2::new(-1.12, 0.05), 0.0)];
    for id in 1..11 {
        robots.push(robot(Team::Yellow, id, lcg.within(5.5, 4.0), 0.0));
    }
    for id in 0..11 {
        let pos = if marker && id == 0 {
            Vector2::new(-0.7, 0.25)
        } else {
            lcg.within(5.5, 4.0)
        };
        robots.push(robot(Team::Blue, id, pos, std::f64::consts::PI));
    }
    robots.sort_by_key(|r| r.key);
    Frame {
        log_time_ns: 0,
        t_s: 0.0,
        ball: Some(BallState {
            pos: ball,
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

fn tick(c: &mut Criterion) {
    let mut group = c.benchmark_group("executor/tick/11v11");
    // A pass to a far teammate: A-D (no threat) or D-R (a marker near the ball).
    for (name, marker) in [("A-D", false), ("D-R", true)] {
        let f = frame(3, marker);
        let target = Target::Point(
            f.robot(RobotKey {
                team: Team::Yellow,
                id: 5,
            })
            .unwrap()
            .pos,
        );
        let mut ex = Executor::new(ExecutorParams::default());
        let last = LastCommands::default();
        let mut t = 0.0;
        group.bench_function(name, |b| {
            b.iter(|| {
                t += 1.0 / 60.0;
                black_box(ex.tick(black_box(&f), ATTACKER, target, t, &last))
            })
        });
    }
    // A shot at the goal behind a wall of three opponents: E ≤ δ, D-M plans every tick.
    let mut f = frame(3, true);
    for (k, y) in [-0.3, 0.0, 0.3].into_iter().enumerate() {
        f.robots[12 + k].pos = Vector2::new(0.5, y);
    }
    let mut ex = Executor::new(ExecutorParams::default());
    let last = LastCommands::default();
    let mut t = 0.0;
    group.bench_function("D-M", |b| {
        b.iter(|| {
            t += 1.0 / 60.0;
            black_box(ex.tick(black_box(&f), ATTACKER, Target::Goal(1.0), t, &last))
        })
    });
    group.finish();
}

/// A planning scene: 21 robots (inflated by both radii and the clearance) over the field,
/// five of them on the straight line, and a start and goal at least 6 m apart.
struct Scene {
    start: Vector2<f64>,
    goal: Vector2<f64>,
    obstacles: Vec<Obstacle>,
}

fn scene(seed: u64) -> Scene {
    let mut lcg = Lcg(seed);
    let params = ExecutorParams::default();
    let radius = 2.0 * params.robot.radius_m + params.planner.clearance_m;
    let (start, goal) = loop {
        let (a, b) = (lcg.within(5.8, 4.3), lcg.within(5.8, 4.3));
        if (a - b).norm() >= 6.0 {
            break (a, b);
        }
    };
    let mut obstacles = Vec::with_capacity(21);
    while obstacles.len() < 21 {
        let centre = if obstacles.len() < 5 {
            let s = 0.2 + 0.6 * lcg.unit();
            start + (goal - start) * s + lcg.within(0.3, 0.3)
        } else {
            lcg.within(6.0, 4.5)
        };
        let clear_of_ends =
            (centre - start).norm() > radius + 0.05 && (centre - goal).norm() > radius + 0.05;
        if clear_of_ends {
            obstacles.push(Obstacle {
                centre,
                radius_m: radius,
            });
        }
    }
    Scene {
        start,
        goal,
        obstacles,
    }
}

fn planning(c: &mut Criterion) {
    let bounds = Bounds::field(&Division::A.geometry(), 0.09);
    let scenes: Vec<Scene> = (0..64).map(scene).collect();
    let mut planner = Planner::new(ExecutorParams::default().planner);
    let mut k = 0;
    c.bench_function("executor/plan/21-robots", |b| {
        b.iter(|| {
            let s = &scenes[k % scenes.len()];
            k += 1;
            black_box(planner.plan(s.start, s.goal, &s.obstacles, bounds).1)
        })
    });
}

/// Single-plan times over 2 000 scenes, each replanned 10 times as the robots drift (as a
/// robot replans every tick), with one planner (its waypoint cache) per scene.
fn plan_percentiles() {
    let bounds = Bounds::field(&Division::A.geometry(), 0.09);
    let params = ExecutorParams::default().planner;
    let mut times = Vec::new();
    let (mut plans, mut reached) = (0usize, 0usize);
    for seed in 0..2000 {
        let mut s = scene(seed);
        let mut planner = Planner::new(params);
        let mut drift = Lcg(seed ^ 0xabcdef);
        for _ in 0..10 {
            let t0 = Instant::now();
            let (path, info) = planner.plan(s.start, s.goal, &s.obstacles, bounds);
            black_box(path);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            plans += 1;
            reached += usize::from(info.reached);
            for o in &mut s.obstacles {
                o.centre += drift.within(0.02, 0.02);
            }
            s.start += (s.goal - s.start) * 0.01;
        }
    }
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
    println!(
        "executor/plan/percentiles: {plans} plans, reached {:.2} %, p50 {:.1} µs, p90 {:.1} µs, p99 {:.1} µs, max {:.1} µs",
        100.0 * reached as f64 / plans as f64,
        at(0.5),
        at(0.9),
        at(0.99),
        at(1.0),
    );
}

criterion_group!(benches, tick, planning);

fn main() {
    plan_percentiles();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
