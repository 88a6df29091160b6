//! `ssl-skills live` against the in-process fake simulator: a short recorded session whose
//! robot gets the ball and kicks it, a recording that `info`, `events` and `report` open, and a
//! Ctrl-C that stops cleanly with a valid recording. The binary runs as a child process; the
//! fake listens on loopback ports only; every wait is bounded.

use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use nalgebra::Vector2;
use ssl_skills::link::fake::{FakeConfig, FakeParams, FakeSimulator, FakeWorld};
use ssl_skills::world::{RobotKey, Team};

use crate::common::{code, run};

/// The longest a child may take: the session is bounded by `--duration` (a few seconds); this
/// only catches a hang.
const CHILD_LIMIT: Duration = Duration::from_secs(60);

const BLUE_0: RobotKey = RobotKey {
    team: Team::Blue,
    id: 0,
};

/// A blue robot behind the ball, facing the yellow goal (+x), and a yellow robot far away.
fn scene() -> FakeWorld {
    let mut world = FakeWorld::new(FakeParams::default());
    world.place_robot(BLUE_0, Vector2::new(-0.6, 0.0), 0.0);
    world.place_robot(
        RobotKey {
            team: Team::Yellow,
            id: 1,
        },
        Vector2::new(3.0, 2.0),
        std::f64::consts::PI,
    );
    world.ball.pos = Vector2::new(0.0, 0.0);
    world
}

/// Starts the binary with `args` and returns it with its stderr lines and the first of them
/// (the banner that says where it listens).
fn spawn(args: &[&str]) -> (Child, mpsc::Receiver<String>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        // Keeps draining even when nobody listens any more, so the child never blocks on a
        // full pipe.
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let banner = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("the binary prints where it listens");
    (child, rx, banner)
}

/// The address after `key` in the banner.
fn addr_after(banner: &str, key: &str) -> std::net::SocketAddr {
    let rest = &banner[banner
        .find(key)
        .unwrap_or_else(|| panic!("{key} in {banner}"))
        + key.len()..];
    rest.split([',', ' '])
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|e| panic!("{e}: {banner}"))
}

/// Starts `live` against `fake`, aims the fake at the ports the child reports, and returns the
/// child with its stderr lines.
fn start_live(fake: &FakeSimulator, extra: &[&str]) -> (Child, mpsc::Receiver<String>) {
    let simulator = format!("udp://{}", fake.control_addr());
    let mut args = vec!["live", "--team", "blue", "--robot", "0", "--target", "goal"];
    args.extend([
        "--vision",
        "127.0.0.1:0",
        "--tracker",
        "off",
        "--referee",
        "127.0.0.1:0",
        "--simulator",
        &simulator,
    ]);
    args.extend(extra);
    let (child, rx, banner) = spawn(&args);
    fake.aim(
        addr_after(&banner, "vision "),
        Some(addr_after(&banner, "referee ")),
    )
    .unwrap();
    (child, rx)
}

/// Waits for the child (killing it past the limit) and returns its exit code and stdout.
fn finish(mut child: Child) -> (i32, String) {
    let deadline = Instant::now() + CHILD_LIMIT;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut out = String::new();
            std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut out).unwrap();
            return (status.code().unwrap_or(-1), out);
        }
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("live did not stop within {CHILD_LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `(jobs done, jobs failed)` from the summary line.
fn jobs(stdout: &str) -> (u64, u64) {
    let number_before = |key: &str| -> u64 {
        let end = stdout
            .find(key)
            .unwrap_or_else(|| panic!("{key} in {stdout}"));
        stdout[..end]
            .trim_end()
            .rsplit(' ')
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("a count before {key} in {stdout}"))
    };
    (number_before(" jobs done"), number_before(" failed"))
}

#[test]
fn recorded_session_kicks_and_opens_with_info_events_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let fake = FakeSimulator::start(FakeConfig {
        world: scene(),
        ..FakeConfig::default()
    })
    .unwrap();
    // No --once: a live run is wall-clock bound, and on a loaded machine a late command can
    // push the ball off the dribbler; the executor then starts the job again, as it would on a
    // field, and the session has time for several attempts.
    let (child, _stderr) = start_live(&fake, &["--duration", "8", "--record", path(dir.path())]);
    let (status, stdout) = finish(child);
    assert_eq!(status, 0, "{stdout}");
    assert!(stdout.contains("wall-clock"), "{stdout}");
    // The robot got to the ball and kicked it toward +x (the yellow goal).
    let world = fake.world();
    assert!(world.kicks >= 1, "no kick: {stdout}");
    assert!(jobs(&stdout).0 >= 1, "{stdout}");
    assert!(fake.stats().robot_controls > 10);

    let log = dir.path().join("live.log");
    let mcap = dir.path().join("live.mcap");
    let info = run(&["info", path(&log)]);
    assert_eq!(code(&info), 0, "{}", text(&info.stderr));
    let info_text = text(&info.stdout);
    assert!(info_text.contains("vision_2014"), "{info_text}");
    assert!(info_text.contains("referee"), "{info_text}");

    let events = run(&["events", path(&log)]);
    assert_eq!(code(&events), 0, "{}", text(&events.stderr));
    let table = text(&events.stdout);
    let kicks_by_blue_0 = table
        .lines()
        .filter(|l| l.contains("kick") && l.contains("blue") && l.contains(",0,"))
        .count();
    assert!(kicks_by_blue_0 >= 1, "{table}");

    let report = run(&["report", path(&log)]);
    assert_eq!(code(&report), 0, "{}", text(&report.stderr));
    assert!(text(&report.stdout).contains("Fake Blue") || text(&report.stdout).contains("blue"));

    let info = run(&["info", path(&mcap)]);
    assert_eq!(code(&info), 0, "{}", text(&info.stderr));
    let channels = text(&info.stdout);
    for topic in [
        "/vision",
        "/referee",
        "/link/robot_control_blue",
        "/link/robot_control_response_blue",
        "/executor/decisions",
    ] {
        assert!(channels.contains(topic), "{topic} missing: {channels}");
    }
}

#[test]
fn once_stops_when_the_first_job_ends() {
    let fake = FakeSimulator::start(FakeConfig {
        world: scene(),
        ..FakeConfig::default()
    })
    .unwrap();
    let started = Instant::now();
    let (child, _stderr) = start_live(&fake, &["--duration", "30", "--once"]);
    let (status, stdout) = finish(child);
    assert_eq!(status, 0, "{stdout}");
    // The job (get the ball, kick it at the goal) ends, done or failed, long before 30 s.
    let (done, failed) = jobs(&stdout);
    assert_eq!(done + failed, 1, "{stdout}");
    assert!(started.elapsed() < Duration::from_secs(25), "{stdout}");
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_cleanly_and_keeps_the_recording_valid() {
    let dir = tempfile::tempdir().unwrap();
    let fake = FakeSimulator::start(FakeConfig {
        world: scene(),
        ..FakeConfig::default()
    })
    .unwrap();
    // No --duration: only the signal ends it (CHILD_LIMIT kills it if that fails).
    let (child, _stderr) = start_live(&fake, &["--record", path(dir.path())]);
    let deadline = Instant::now() + Duration::from_secs(30);
    while fake.stats().robot_controls < 20 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let (status, stdout) = finish(child);
    assert_eq!(status, 0, "{stdout}");
    // The robot was told to stop before the link closed.
    std::thread::sleep(Duration::from_millis(500));
    let robot = *fake.world().robot(BLUE_0).unwrap();
    assert_eq!(robot.vel, Vector2::zeros(), "{robot:?}");
    // An indexed log (the index is written last, so it proves a clean finish) and a complete MCAP.
    let info = run(&[
        "info",
        "--format",
        "json",
        path(&dir.path().join("live.log")),
    ]);
    assert_eq!(code(&info), 0, "{}", text(&info.stderr));
    assert!(
        text(&info.stdout).contains("\"indexed\": true")
            || text(&info.stdout).contains("\"indexed\":true"),
        "{}",
        text(&info.stdout)
    );
    let info = run(&["info", path(&dir.path().join("live.mcap"))]);
    assert_eq!(code(&info), 0, "{}", text(&info.stderr));
}

#[test]
fn simulate_runs_an_experiment_in_an_external_simulator() {
    // One Table 4 episode on the SDA against the fake: the scene is teleported over the
    // simulation protocol, both teams are commanded, and the episode is judged from vision.
    // A robot the scene does not use stands on the field, as grSim's full teams do.
    let spare = RobotKey {
        team: Team::Yellow,
        id: 5,
    };
    let mut world = FakeWorld::new(FakeParams::default());
    world.place_robot(spare, Vector2::new(1.0, 1.0), 0.0);
    let fake = FakeSimulator::start(FakeConfig {
        world,
        ..FakeConfig::default()
    })
    .unwrap();
    let simulator = format!("udp://{}", fake.control_addr());
    let (child, rx, banner) = spawn(&[
        "simulate",
        "table4",
        "--episodes",
        "1",
        "--approach",
        "SDA",
        "--format",
        "json",
        "--simulator",
        &simulator,
        "--vision",
        "127.0.0.1:0",
    ]);
    fake.aim(addr_after(&banner, "vision "), None).unwrap();
    let (code, out) = finish(child);
    let stderr: Vec<String> = rx.try_iter().collect();
    assert_eq!(code, 0, "{out}\n{stderr:?}");
    let rows: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 1, "{out}");
    let row = &rows[0];
    assert_eq!(row["experiment"], "TABLE4");
    assert_eq!(row["opponent"], "clear-ball");
    assert_eq!(row["d_t_mm"], 355);
    assert_eq!(row["approach"], "SDA");
    assert_eq!(row["episodes"], 1);
    let decided = row["successes"].as_u64().unwrap() + row["steals"].as_u64().unwrap();
    assert!(decided <= 1, "{row}");
    assert!(
        stderr.iter().any(|l| l.contains("not deterministic")),
        "the run says it was in wall-clock time: {stderr:?}"
    );
    let stats = fake.stats();
    assert!(stats.simulator_commands >= 1, "the scene was teleported");
    assert!(stats.robot_controls > 0, "{stats:?}");
    // The three robots of the scene are on the fake's field: ρ, ρ₂ and the taker.
    for key in [
        BLUE_0,
        RobotKey {
            team: Team::Blue,
            id: 1,
        },
        RobotKey {
            team: Team::Yellow,
            id: 0,
        },
    ] {
        assert!(fake.world().robot(key).is_some(), "{key:?} teleported");
    }
    assert!(
        fake.world().robot(spare).is_none(),
        "robots the scene does not use are taken off the field"
    );
}
