//! World model against the ground truth of the reference logs: vision-path accuracy (ball and
//! robots), settling after kicks, and agreement of the tracker and vision paths.
//!
//! "The ball rolls freely" at a frame means, in the truth: the ball is present, is not held
//! (not sitting 111.5 mm ± 3 mm in front of a robot along its heading, where the simulator
//! puts a held ball), and its velocity did not jump (kick, reception, bounce, wall, pick-up)
//! within the previous [`SETTLE_S`]. A jump is a change between consecutive truth rows larger
//! than free deceleration allows (3 m/s² × Δt + 0.05 m/s). Truth (60 Hz on a 1 ms grid) is
//! interpolated linearly to each frame time.

use std::collections::BTreeMap;
use std::io::{BufRead as _, BufReader};
use std::path::{Path, PathBuf};

use flate2::read::GzDecoder;
use ssl_skills::input::{MessageStream, OpenOptions, TimeWindow, open};
use ssl_skills::world::{Frame, RobotKey, SourceChoice, Team, WorldConfig, frames};

/// Frames within this long after a velocity jump are not "rolling freely" (the issue's
/// "settled within 100 ms after a kick").
const SETTLE_S: f64 = 0.1;
/// Ball position RMSE limit (m) while rolling freely.
const BALL_POS_RMSE_M: f64 = 0.005;
/// Ball velocity RMSE limit (m/s) while rolling freely.
const BALL_VEL_RMSE_MPS: f64 = 0.10;
/// Robot position RMSE limit (m).
const ROBOT_POS_RMSE_M: f64 = 0.004;
/// Robot orientation RMSE limit (rad).
const ROBOT_THETA_RMSE_RAD: f64 = 0.02;
/// The largest ball velocity error (m/s) 100 ms after any kick ("settled within 100 ms").
const SETTLED_VEL_ERROR_MPS: f64 = 0.2;
/// Held-ball distance from the robot centre along its heading (fixtures README).
const DRIBBLER_M: f64 = 0.1115;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/reference-logs")
        .join(name)
}

#[derive(Clone, Copy, Debug, Default)]
struct Obj {
    x: f64,
    y: f64,
    theta: f64,
    vx: f64,
    vy: f64,
}

#[derive(Debug, Default)]
struct TruthRow {
    ball: Option<Obj>,
    /// Height of the ball's lowest point (m), where the truth has it (realism log).
    ball_z: Option<f64>,
    robots: BTreeMap<RobotKey, Obj>,
    free: bool,
}

/// Truth rows by time in ms (Unix).
fn read_truth(path: &Path) -> BTreeMap<i64, TruthRow> {
    let file = std::fs::File::open(path).unwrap();
    let reader = BufReader::new(GzDecoder::new(file));
    let mut rows: BTreeMap<i64, TruthRow> = BTreeMap::new();
    for line in reader.lines().skip(1) {
        let line = line.unwrap();
        let f: Vec<&str> = line.split(',').collect();
        let t_ms = (f[0].parse::<f64>().unwrap() * 1000.0).round() as i64;
        let num = |s: &str| s.parse::<f64>().unwrap_or(0.0);
        let obj = Obj {
            x: num(f[4]) / 1000.0,
            y: num(f[5]) / 1000.0,
            theta: num(f[6]),
            vx: num(f[7]),
            vy: num(f[8]),
        };
        let row = rows.entry(t_ms).or_default();
        if f[1] == "ball" {
            row.ball = Some(obj);
            row.ball_z = f
                .get(9)
                .and_then(|z| z.parse::<f64>().ok())
                .map(|z| z / 1000.0);
        } else {
            let team = if f[2] == "yellow" {
                Team::Yellow
            } else {
                Team::Blue
            };
            let id = f[3].parse().unwrap();
            row.robots.insert(RobotKey { team, id }, obj);
        }
    }
    mark_free(&mut rows);
    rows
}

fn mark_free(rows: &mut BTreeMap<i64, TruthRow>) {
    let mut last_jump_ms = i64::MIN / 2;
    let mut prev: Option<(i64, Obj)> = None;
    for (&t, row) in rows.iter_mut() {
        let Some(ball) = row.ball else {
            last_jump_ms = t;
            prev = None;
            continue;
        };
        let held = row.robots.values().any(|r| {
            let fx = r.x + DRIBBLER_M * r.theta.cos();
            let fy = r.y + DRIBBLER_M * r.theta.sin();
            ((ball.x - fx).powi(2) + (ball.y - fy).powi(2)).sqrt() < 0.003
        });
        if let Some((t0, b0)) = prev {
            let dt = (t - t0) as f64 / 1000.0;
            let dv = ((ball.vx - b0.vx).powi(2) + (ball.vy - b0.vy).powi(2)).sqrt();
            if dt > 0.05 || dv > 3.0 * dt + 0.05 {
                last_jump_ms = t0;
            }
        } else {
            last_jump_ms = t;
        }
        if held {
            last_jump_ms = t;
        }
        row.free = !held && (t - last_jump_ms) as f64 / 1000.0 > SETTLE_S;
        prev = Some((t, ball));
    }
}

fn kick_times(path: &Path) -> Vec<f64> {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    json["kicks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k["t"].as_f64().unwrap())
        .collect()
}

fn run_frames(log: &Path, config: &WorldConfig, window: TimeWindow) -> Vec<Frame> {
    let records = open(
        log,
        OpenOptions {
            window,
            ..Default::default()
        },
    )
    .unwrap();
    frames(MessageStream::new(records), config).collect()
}

fn lerp(a: Obj, b: Obj, w: f64) -> Obj {
    let dtheta = (b.theta - a.theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    Obj {
        x: a.x + (b.x - a.x) * w,
        y: a.y + (b.y - a.y) * w,
        theta: a.theta + dtheta * w,
        vx: a.vx + (b.vx - a.vx) * w,
        vy: a.vy + (b.vy - a.vy) * w,
    }
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

#[derive(Debug, Default)]
struct Rms {
    sum: f64,
    n: u64,
}
impl Rms {
    fn add(&mut self, squared: f64) {
        self.sum += squared;
        self.n += 1;
    }
    fn value(&self) -> f64 {
        (self.sum / self.n.max(1) as f64).sqrt()
    }
}

#[derive(Debug, Default)]
struct Accuracy {
    ball_pos: Rms,
    ball_vel: Rms,
    ball_pos_all: Rms,
    /// Over frames with the ball on the ground (height 0 in the truth, where it has heights).
    ball_pos_ground: Rms,
    /// Velocity error at kick + 100 ms, per kick (m/s).
    settle: Vec<f64>,
    robot_pos: Rms,
    robot_theta: Rms,
    robot_missing: u64,
}

fn accuracy(frames: &[Frame], truth: &BTreeMap<i64, TruthRow>, kicks: &[f64]) -> Accuracy {
    let mut acc = Accuracy::default();
    let mut kick_iter = kicks.iter().peekable();
    for frame in frames {
        let t_ms_f = frame.log_time_ns as f64 / 1e6;
        let Some((&t0, r0)) = truth.range(..=t_ms_f.floor() as i64).next_back() else {
            continue;
        };
        let Some((&t1, r1)) = truth.range(t0 + 1..).next() else {
            continue;
        };
        if t1 - t0 > 20 {
            continue;
        }
        let w = (t_ms_f - t0 as f64) / (t1 - t0) as f64;
        if let (Some(b0), Some(b1)) = (r0.ball, r1.ball) {
            let b = lerp(b0, b1, w);
            if let Some(ball) = &frame.ball {
                let pos_err = (ball.pos.x - b.x).powi(2) + (ball.pos.y - b.y).powi(2);
                let vel_err = (ball.vel.x - b.vx).powi(2) + (ball.vel.y - b.vy).powi(2);
                acc.ball_pos_all.add(pos_err);
                if r0.ball_z.unwrap_or(0.0) <= 0.0 && r1.ball_z.unwrap_or(0.0) <= 0.0 {
                    acc.ball_pos_ground.add(pos_err);
                }
                if r0.free && r1.free {
                    acc.ball_pos.add(pos_err);
                    acc.ball_vel.add(vel_err);
                }
                let t = frame.log_time_ns as f64 / 1e9;
                while let Some(&&k) = kick_iter.peek() {
                    if k + SETTLE_S > t + 0.5 / 60.0 {
                        break;
                    }
                    kick_iter.next();
                    if (t - (k + SETTLE_S)).abs() <= 0.5 / 60.0 + 1e-9 {
                        acc.settle.push(vel_err.sqrt());
                    }
                }
            }
        }
        for (key, a) in &r0.robots {
            let Some(b) = r1.robots.get(key) else {
                continue;
            };
            let o = lerp(*a, *b, w);
            match frame.robot(*key) {
                Some(robot) => {
                    acc.robot_pos
                        .add((robot.pos.x - o.x).powi(2) + (robot.pos.y - o.y).powi(2));
                    acc.robot_theta.add(wrap(robot.theta_rad - o.theta).powi(2));
                }
                None => acc.robot_missing += 1,
            }
        }
    }
    acc
}

fn report(name: &str, acc: &Accuracy) {
    let settle_max = acc.settle.iter().copied().fold(0.0, f64::max);
    let settle_mean = acc.settle.iter().sum::<f64>() / acc.settle.len().max(1) as f64;
    eprintln!(
        "{name}: ball pos RMSE {:.2} mm (free, n={}; all {:.2} mm; on the ground {:.2} mm, \
         n={}), vel RMSE {:.3} m/s; vel error at kick+100 ms mean {:.3} max {:.3} m/s over {} \
         kicks; robot pos RMSE {:.2} mm, theta RMSE {:.4} rad (n={}, missing {})",
        acc.ball_pos.value() * 1000.0,
        acc.ball_pos.n,
        acc.ball_pos_all.value() * 1000.0,
        acc.ball_pos_ground.value() * 1000.0,
        acc.ball_pos_ground.n,
        acc.ball_vel.value(),
        settle_mean,
        settle_max,
        acc.settle.len(),
        acc.robot_pos.value() * 1000.0,
        acc.robot_theta.value(),
        acc.robot_pos.n,
        acc.robot_missing,
    );
}

fn vision_config() -> WorldConfig {
    WorldConfig {
        source: SourceChoice::Vision,
        ..Default::default()
    }
}

fn check(acc: &Accuracy) {
    assert!(
        acc.ball_pos.n > 500,
        "too few free-ball frames: {}",
        acc.ball_pos.n
    );
    assert!(acc.ball_pos.value() <= BALL_POS_RMSE_M);
    assert!(acc.ball_vel.value() <= BALL_VEL_RMSE_MPS);
    assert!(acc.robot_pos.value() <= ROBOT_POS_RMSE_M);
    assert!(acc.robot_theta.value() <= ROBOT_THETA_RMSE_RAD);
    assert!(
        acc.settle.iter().all(|e| *e <= SETTLED_VEL_ERROR_MPS),
        "{:?}",
        acc.settle
    );
}

#[test]
fn vision_accuracy_short_6v6() {
    let log = fixture("short-6v6.log");
    let frames = run_frames(&log, &vision_config(), TimeWindow::default());
    let truth = read_truth(&fixture("short-6v6.log.truth.csv.gz"));
    let kicks = kick_times(&fixture("short-6v6.log.truth.json"));
    let acc = accuracy(&frames, &truth, &kicks);
    report("short-6v6", &acc);
    check(&acc);
    assert_eq!(acc.settle.len(), kicks.len());
}

#[test]
fn vision_accuracy_match_11v11() {
    let log = fixture("match-11v11.log.gz");
    let started = std::time::Instant::now();
    let frames = run_frames(&log, &vision_config(), TimeWindow::default());
    let elapsed = started.elapsed();
    let truth = read_truth(&fixture("match-11v11.log.gz.truth.csv.gz"));
    let kicks = kick_times(&fixture("match-11v11.log.gz.truth.json"));
    let acc = accuracy(&frames, &truth, &kicks);
    report("match-11v11", &acc);
    eprintln!("match-11v11: {} frames in {elapsed:.2?}", frames.len());
    check(&acc);
    assert_eq!(acc.settle.len(), kicks.len());
    // Nothing inside the unrecorded half-time break.
    let gap = frames
        .windows(2)
        .map(|w| w[1].log_time_ns - w[0].log_time_ns)
        .max()
        .unwrap();
    assert!(gap > 200_000_000_000, "the 300 s break is skipped");
    assert!(frames.iter().all(|f| f.geometry.field_length_m == 12.0));
}

/// Ball position RMSE limit (m) over frames with the ball on the ground on the realism log
/// (issue #12's target; its robot target is [`ROBOT_POS_RMSE_M`]).
const REALISM_BALL_RMSE_M: f64 = 0.010;

fn realism_accuracy(source: SourceChoice) -> (Accuracy, &'static [Frame]) {
    let frames = &crate::it_realism::run(source).frames;
    let truth = read_truth(&fixture("realism-11v11.log.gz.truth.csv.gz"));
    let kicks = kick_times(&fixture("realism-11v11.log.gz.truth.json"));
    (accuracy(frames, &truth, &kicks), frames)
}

fn check_realism_ball(name: &str, acc: &Accuracy) {
    report(name, acc);
    assert!(acc.ball_pos_ground.n > 10_000, "{}", acc.ball_pos_ground.n);
    assert!(
        acc.ball_pos_ground.value() <= REALISM_BALL_RMSE_M,
        "{name}: ball RMSE {:.2} mm",
        acc.ball_pos_ground.value() * 1000.0
    );
}

fn check_realism_robots(name: &str, acc: &Accuracy) {
    report(name, acc);
    assert!(
        acc.robot_pos.value() <= ROBOT_POS_RMSE_M,
        "{name}: robot RMSE {:.2} mm",
        acc.robot_pos.value() * 1000.0
    );
    assert!(acc.robot_theta.value() <= ROBOT_THETA_RMSE_RAD);
}

#[test]
fn tracker_accuracy_realism_11v11() {
    // Two tracker sources, one of which stops sending for 20 s: frames continue.
    let (acc, frames) = realism_accuracy(SourceChoice::Tracker);
    check_realism_ball("realism-11v11 (tracker)", &acc);
    check_realism_robots("realism-11v11 (tracker)", &acc);
    let missing = frames.iter().filter(|f| f.robots.is_empty()).count();
    assert!(missing < 10, "{missing} frames without robots");
}

/// The ball from the raw cameras, whose calibrations are off by up to 2 cm: the camera
/// corrections and the per-camera ball offsets (docs/world.md, "Camera seams").
#[test]
fn vision_ball_accuracy_realism_11v11() {
    let (acc, _) = realism_accuracy(SourceChoice::Vision);
    check_realism_ball("realism-11v11 (vision)", &acc);
}

#[test]
#[ignore = "issue #12, blocked: measured robot RMSE 7.31 mm against 4 mm. The overlaps fix the camera corrections only up to a common shift and turn of the whole field (held at zero mean), and this log's calibration errors have a common shift of (3.9, -3.2) mm, 5.0 mm, which no vision detection shows (field lines are not in them); the best common rigid motion fitted to the truth takes the robots to 5.11 mm, and 3.31 mm after the first 60 s (docs/world.md)"]
fn vision_robot_accuracy_realism_11v11() {
    let (acc, _) = realism_accuracy(SourceChoice::Vision);
    check_realism_robots("realism-11v11 (vision)", &acc);
}

/// Agreement statistics of two frame sequences on the same grid.
#[derive(Debug, Default)]
struct Agreement {
    ball_pos: Vec<f64>,
    robot_pos: Rms,
    robot_theta: Rms,
    frames: u64,
}

fn agreement(a: &[Frame], b: &[Frame]) -> Agreement {
    let mut out = Agreement::default();
    let by_time: BTreeMap<i64, &Frame> = b.iter().map(|f| (f.log_time_ns, f)).collect();
    for fa in a {
        let Some(fb) = by_time.get(&fa.log_time_ns) else {
            continue;
        };
        out.frames += 1;
        if let (Some(ba), Some(bb)) = (&fa.ball, &fb.ball) {
            out.ball_pos.push((ba.pos - bb.pos).norm());
        }
        for ra in &fa.robots {
            if let Some(rb) = fb.robot(ra.key) {
                out.robot_pos.add((ra.pos - rb.pos).norm_squared());
                out.robot_theta
                    .add(wrap(ra.theta_rad - rb.theta_rad).powi(2));
            }
        }
    }
    out.ball_pos.sort_by(f64::total_cmp);
    out
}

#[test]
fn tracker_and_vision_agree_on_match_11v11() {
    let log = fixture("match-11v11.log.gz");
    let window = TimeWindow {
        from_s: Some(0.0),
        to_s: Some(120.0),
    };
    let tracker = run_frames(
        &log,
        &WorldConfig {
            source: SourceChoice::Tracker,
            ..Default::default()
        },
        window,
    );
    let vision = run_frames(&log, &vision_config(), window);
    let auto = run_frames(&log, &WorldConfig::default(), window);
    assert_eq!(auto.len(), tracker.len(), "auto takes the tracker");
    let agree = agreement(&tracker, &vision);
    let median = agree.ball_pos[agree.ball_pos.len() / 2];
    let p95 = agree.ball_pos[agree.ball_pos.len() * 95 / 100];
    eprintln!(
        "tracker vs vision (match-11v11, 0–120 s, {} frames): ball position difference median \
         {:.2} mm, 95th percentile {:.2} mm; robot position RMS difference {:.2} mm, \
         orientation {:.4} rad",
        agree.frames,
        median * 1000.0,
        p95 * 1000.0,
        agree.robot_pos.value() * 1000.0,
        agree.robot_theta.value()
    );
    assert!(agree.frames > 7000);
    // Tracker error σ 0.8 mm / 0.004 rad, vision estimates 2 mm / 0.01 rad.
    assert!(median < 0.005);
    assert!(agree.robot_pos.value() < 0.005);
    assert!(agree.robot_theta.value() < 0.02);
}

#[test]
fn frames_are_regular_and_carry_referee_and_geometry() {
    let frames = run_frames(
        &fixture("short-6v6.log"),
        &vision_config(),
        TimeWindow::default(),
    );
    let period = frames[1].log_time_ns - frames[0].log_time_ns;
    assert_eq!(period, 16_666_667);
    assert!(
        frames
            .windows(2)
            .all(|w| w[1].log_time_ns - w[0].log_time_ns == period)
    );
    assert_eq!(frames[0].t_s, 0.0);
    let last = frames.last().unwrap();
    assert_eq!(last.referee.yellow_name, "ER-Force");
    assert_eq!(last.referee.blue_name, "ZJUNlict");
    assert_eq!(last.referee.blue_score, 1);
    assert!(frames.iter().any(|f| f.referee.running));
    assert!(frames.iter().all(|f| f.geometry.field_length_m == 9.0));
    assert!(
        frames
            .iter()
            .all(|f| f.robots.windows(2).all(|w| w[0].key < w[1].key))
    );
}

#[test]
fn frames_command_writes_csv_and_parquet() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("frames.csv");
    let log = fixture("short-6v6.log");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args(["frames", log.to_str().unwrap(), "-o", csv.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("from vision"), "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,log_time_ns,object,team,robot_id,x_m,y_m,theta_rad,vx_mps,vy_mps,visible")
    );
    let all = text.lines().count();
    let running_csv = dir.path().join("running.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args([
            "frames",
            log.to_str().unwrap(),
            "-o",
            running_csv.to_str().unwrap(),
            "--running",
            "--rate",
            "30",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let running = std::fs::read_to_string(&running_csv)
        .unwrap()
        .lines()
        .count();
    assert!(running > 1 && running < all / 2, "{running} of {all}");

    let parquet = dir.path().join("frames.parquet");
    let gz = fixture("match-11v11.log.gz");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args([
            "frames",
            gz.to_str().unwrap(),
            "-o",
            parquet.to_str().unwrap(),
            "--to",
            "10",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("using tracker source TIGERs AutoRef"),
        "{stderr}"
    );
    let bytes = std::fs::read(&parquet).unwrap();
    assert_eq!(&bytes[..4], b"PAR1");

    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args(["frames", log.to_str().unwrap(), "-o", "frames.txt"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
}
