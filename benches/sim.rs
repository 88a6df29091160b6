//! Simulator benchmarks: one simulated second of 12 robots (6 v 6) driving, turning and
//! dribbling on the Division B field (the budget: under 5 ms), and whole episodes of
//! the paper's experiments with the robots seeing through the world model. The full EXP1 +
//! EXP2 run (100 episodes per cell and approach) is timed with the release binary; see
//! `docs/benchmarks/sim.md`.
//!
//! Run with `cargo bench --bench sim` (only for performance work).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use ssl_skills::executor::{ExecutorParams, Motion, RobotCommand};
use ssl_skills::sim::episode::VisionPerception;
use ssl_skills::sim::policy::ExperimentPolicy;
use ssl_skills::sim::scenario::{self, RobotPlacement, Teleport};
use ssl_skills::sim::{Approach, Experiment, SimParams, Simulator, episode_specs, run_episode};
use ssl_skills::world::{Division, RobotKey, Team};

fn twelve_robots() -> (Simulator, Vec<RobotCommand>) {
    let mut sim = Simulator::new(SimParams::default(), Division::B.geometry(), 1);
    let mut robots = Vec::new();
    let mut commands = Vec::new();
    for team in [Team::Blue, Team::Yellow] {
        for id in 0..6u32 {
            let key = RobotKey { team, id };
            let side = if team == Team::Blue { -1.0 } else { 1.0 };
            let y = -2.5 + f64::from(id);
            robots.push(RobotPlacement {
                key,
                pos: Vector2::new(side * 1.5, y),
                theta_rad: 0.0,
                vel: Vector2::zeros(),
                present: true,
            });
            // Every robot drives across toward the other side while turning, dribbler on, so
            // robots meet in the middle and contacts happen.
            commands.push(RobotCommand {
                robot: key,
                motion: Motion::Global {
                    vx_mps: -side * 1.5,
                    vy_mps: 0.3 * (f64::from(id) - 2.5),
                    angular_radps: 2.0,
                },
                kick_speed_mps: 0.0,
                kick_angle_deg: 0.0,
                dribbler_speed_rpm: 1000.0,
            });
        }
    }
    sim.apply(&Teleport { ball: None, robots });
    (sim, commands)
}

fn bench(c: &mut Criterion) {
    c.bench_function("one simulated second, 12 robots", |b| {
        b.iter_batched(
            twelve_robots,
            |(mut sim, commands)| {
                for _ in 0..60 {
                    sim.step_frame(&commands);
                }
                black_box(sim.time_s())
            },
            criterion::BatchSize::SmallInput,
        )
    });
    let params = SimParams::default();
    let executor = ExecutorParams::default();
    let cells = scenario::cells(Experiment::Exp1);
    let specs = episode_specs(&cells[..1], &[Approach::DribblingMove], 1, 1);
    c.bench_function(
        "one EXP1 episode (D-M, drive to ball, 260 mm), vision",
        |b| {
            b.iter(|| {
                let mut policy = ExperimentPolicy::new(&specs[0], &executor);
                let mut perception = VisionPerception::new(VisionPerception::online_config());
                black_box(run_episode(&params, &specs[0], &mut policy, &mut perception, false).0)
            })
        },
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
