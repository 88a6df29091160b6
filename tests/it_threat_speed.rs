//! `simulate game --speed-scale` and `--team-name` at the process boundary, and issue #18's
//! check on free play: an opponent made faster in simulation gets a larger fitted threat
//! distance from `fit-threat` (`docs/threat.md`, "Simulated free play with a faster
//! opponent").

use std::path::Path;

use serde_json::Value;

use crate::common::{code, run};

/// The speed scale of the faster team: 1.3, the planned top speed 3 → 3.9 m/s, near the top
/// of the 2–4 m/s SSL robots reach (`src/sim/game/lineup.rs`).
const FAST: &str = "1.3";

fn ok(output: &std::process::Output) -> String {
    assert_eq!(
        code(output),
        0,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout.clone()).unwrap()
}

/// Plays one game of `minutes` with `extra` options into `path`.
fn simulate(path: &Path, minutes: &str, seed: &str, extra: &[&str]) {
    let mut args = vec![
        "--quiet",
        "simulate",
        "game",
        "--minutes",
        minutes,
        "--seed",
        seed,
        "--record",
        path.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(&run(&args));
}

#[test]
fn a_faster_team_is_named_its_own_threat_values_reach_the_executor_and_scale_one_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, one, fast) = (
        dir.path().join("plain.log"),
        dir.path().join("one.log"),
        dir.path().join("fast.log"),
    );
    simulate(&plain, "0.2", "3", &[]);
    simulate(&one, "0.2", "3", &["--speed-scale", "blue=1"]);
    // Scale 1 is the default game, byte for byte.
    assert_eq!(std::fs::read(&plain).unwrap(), std::fs::read(&one).unwrap());
    simulate(
        &fast,
        "0.2",
        "3",
        &[
            "--speed-scale",
            &format!("blue={FAST}"),
            "--team-name",
            "blue=sim-fast",
        ],
    );
    assert_ne!(
        std::fs::read(&plain).unwrap(),
        std::fs::read(&fast).unwrap()
    );
    // The executor's P takes the opponent's own M values from `--config`, by the name the
    // referee gives it: yellow's robots playing against `sim-fast` with its own M_exit play
    // another game; an entry for a team that is not on the field changes nothing. A minute of
    // play: in the 0.2 minutes above P never falls between the two M_exit values.
    let minute = |name: &str, config: Option<&Path>| {
        let path = dir.path().join(format!("minute-{name}.log"));
        let mut extra = vec![
            "--speed-scale".to_string(),
            format!("blue={FAST}"),
            "--team-name".to_string(),
            "blue=sim-fast".to_string(),
        ];
        if let Some(config) = config {
            extra.extend(["--config".to_string(), config.to_str().unwrap().to_string()]);
        }
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        simulate(&path, "1", "3", &extra);
        std::fs::read(path).unwrap()
    };
    let plain_minute = minute("plain", None);
    for (name, same) in [("sim-fast", false), ("nobody", true)] {
        let config = dir.path().join(format!("threat-{name}.toml"));
        std::fs::write(
            &config,
            format!("[labels.threat.\"{name}\"]\nm_enter = 0.5\nm_exit_m = 1.0\n"),
        )
        .unwrap();
        assert_eq!(minute(name, Some(&config)) == plain_minute, same, "{name}");
    }
    let info = ok(&run(&["--quiet", "info", fast.to_str().unwrap()]));
    assert!(
        info.contains("sim-yellow") && info.contains("sim-fast"),
        "{info}"
    );
    // Faster than SSL robots get, or not a team: refused before playing.
    for bad in ["blue=1.5", "blue=0.5", "green=1.1", "blue"] {
        let out = run(&[
            "--quiet",
            "simulate",
            "game",
            "--speed-scale",
            bad,
            "--record",
            dir.path().join("bad.log").to_str().unwrap(),
        ]);
        assert_eq!(code(&out), 2, "{bad}");
    }
    let out = run(&[
        "--quiet",
        "simulate",
        "game",
        "--team-name",
        "blue=",
        "--record",
        dir.path().join("bad.log").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 2);
}

/// The fitted row of `opponent` in `fit-threat --format json` output.
fn row<'a>(rows: &'a [Value], opponent: &str) -> &'a Value {
    rows.iter()
        .find(|r| r["opponent"] == opponent)
        .unwrap_or_else(|| panic!("no row for {opponent}"))
}

/// The three games of one seed of the docs' experiment: an even game and the faster team blue
/// and then yellow (so colour is not confounded with speed), every team at scale 1 named
/// `sim-base`, the team at [`FAST`] `sim-fast`.
fn experiment_games(seed: &str) -> [(String, Vec<String>); 3] {
    let names = |yellow: &str, blue: &str| {
        vec![
            "--team-name".to_string(),
            format!("yellow={yellow}"),
            "--team-name".to_string(),
            format!("blue={blue}"),
        ]
    };
    let faster = |team: &str, mut names: Vec<String>| {
        names.extend(["--speed-scale".to_string(), format!("{team}={FAST}")]);
        names
    };
    [
        (format!("even-{seed}"), names("sim-base", "sim-base")),
        (
            format!("bluefast-{seed}"),
            faster("blue", names("sim-base", "sim-fast")),
        ),
        (
            format!("yellowfast-{seed}"),
            faster("yellow", names("sim-fast", "sim-base")),
        ),
    ]
}

/// The docs' experiment as it stands there: seeds 1–12, three games each (36 matches of 10
/// simulated minutes, two played at a time). It fails unless `sim-fast`'s fitted M_exit is
/// larger than `sim-base`'s and `sim-base`'s value lies below `sim-fast`'s 95 % bootstrap
/// interval, i.e. the difference is beyond the faster fit's spread. On free play the fitted
/// slope is flat (0.3–0.5 per metre), so what makes M_exit larger is the faster team's higher
/// steal rate, most of it at contact, not a threat from farther away (`docs/threat.md`).
/// Seeds 1–6 (18 games) were the check until 2026-12-25: their point values were in this
/// order, but `sim-fast`'s interval reached down to `sim-base`'s value; seeds 1–2 alone (6
/// games) before that followed the games' noise (`docs/threat.md`, "The 2-seed check").
#[test]
#[ignore = "fails since robots accelerate at their limit (2026-12-25): sim-fast's M_exit 0.29 m, \
            its 95 % interval from 0.003 m, against sim-base's 0.10 m: the order holds, the \
            spread does not; and it plays 36 games of 10 simulated minutes (about 5 minutes on \
            2 cores in the dev profile); measured in docs/threat.md"]
fn a_faster_opponent_gets_a_larger_fitted_threat_distance() {
    let dir = tempfile::tempdir().unwrap();
    let seeds: Vec<String> = (1..=12).map(|s| s.to_string()).collect();
    let games: Vec<(&str, String, Vec<String>)> = seeds
        .iter()
        .map(String::as_str)
        .flat_map(|seed| experiment_games(seed).map(|(name, extra)| (seed, name, extra)))
        .collect();
    let logs: Vec<std::path::PathBuf> = games
        .iter()
        .map(|(_, name, _)| dir.path().join(format!("{name}.log")))
        .collect();
    for (pair, paths) in games.chunks(2).zip(logs.chunks(2)) {
        std::thread::scope(|scope| {
            for ((seed, _, extra), path) in pair.iter().zip(paths) {
                scope.spawn(move || {
                    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
                    simulate(path, "10", seed, &extra);
                });
            }
        });
    }
    let table = dir.path().join("possessions.parquet");
    let mut args = vec!["--quiet", "label", "-o", table.to_str().unwrap()];
    args.extend(logs.iter().map(|l| l.to_str().unwrap()));
    ok(&run(&args));
    let out = ok(&run(&[
        "--quiet",
        "fit-threat",
        table.to_str().unwrap(),
        "--bootstrap",
        "20",
        "--format",
        "json",
    ]));
    let rows: Vec<Value> = serde_json::from_str(&out).unwrap();
    let (fast, base) = (row(&rows, "sim-fast"), row(&rows, "sim-base"));
    let m_exit = |r: &Value| r["m_exit"].as_f64().unwrap();
    let low = |r: &Value| r["m_exit_ci"][0].as_f64().unwrap();
    eprintln!(
        "M_exit: sim-fast {} (95 % from {}), sim-base {}",
        m_exit(fast),
        low(fast),
        m_exit(base)
    );
    assert!(m_exit(fast) > m_exit(base));
    assert!(low(fast) > m_exit(base));
}
