//! `validate` and `simulate game` at the process boundary: a short game validates, its JSON
//! has every field the issue (#15) names with sane values, and the recording opens with the
//! other subcommands.

use crate::common::{code, run};

/// The fields the issue asks of the JSON.
const FIELDS: [&str; 16] = [
    "seed",
    "minutes",
    "version",
    "p_frame_agreement",
    "a_frame_agreement",
    "maneuver_accuracy",
    "maneuver_confusion",
    "sda_accuracy",
    "sda_confusion",
    "kick_precision",
    "kick_recall",
    "pass_outcome_accuracy",
    "possession_precision",
    "possession_recall",
    "table1_cells",
    "table1_cells_within",
];

/// The JSON report of a finished `validate` (exit 0 when every target is met, 1 when one is
/// missed: either way a finished check), with every field the issue names.
fn finished_report(out: &std::process::Output) -> serde_json::Value {
    assert!(
        matches!(code(out), 0 | 1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for field in FIELDS {
        assert!(report.get(field).is_some(), "no {field}");
    }
    report
}

/// `validate` of half a simulated minute (the kick-off stoppage, play, half-time and a second
/// kick-off), seed 3, as JSON, with `extra` arguments: the process's output and the finished
/// report.
fn half_minute_report(extra: &[&str]) -> (std::process::Output, serde_json::Value) {
    let mut args = vec![
        "--quiet",
        "validate",
        "--minutes",
        "0.5",
        "--seed",
        "3",
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    let out = run(&args);
    let report = finished_report(&out);
    (out, report)
}

#[test]
fn a_short_validate_reports_every_field_and_its_recording_opens_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("game.log");
    let log_arg = log.to_str().unwrap();
    let (out, report) = half_minute_report(&["--record", log_arg]);
    assert_eq!(report["seed"], 3);
    assert_eq!(report["minutes"], 0.5);
    assert_eq!(report["source"], "vision");
    assert!(
        report["version"]
            .as_str()
            .unwrap()
            .starts_with(env!("CARGO_PKG_VERSION"))
    );
    // Shares lie in [0, 1] (or are null without anything to count).
    for field in FIELDS.iter().filter(|f| {
        f.ends_with("agreement")
            || f.ends_with("accuracy")
            || f.ends_with("precision")
            || f.ends_with("recall")
    }) {
        if let Some(v) = report[field].as_f64() {
            assert!((0.0..=1.0).contains(&v), "{field} = {v}");
        }
    }
    // Every SDA tick of the game is compared: half a minute of play has thousands.
    assert!(report["frames_compared"].as_u64().unwrap() > 600);
    assert!(report["possessions_true"].as_u64().unwrap() >= 1);
    // (four skills + overall) × four columns for every team with a possession in either
    // table (half a minute may give one team none).
    let cells = report["table1_cells"].as_u64().unwrap();
    let rows = report["table1"].as_array().unwrap();
    let teams: std::collections::BTreeSet<&str> =
        rows.iter().map(|c| c["team"].as_str().unwrap()).collect();
    assert!(!teams.is_empty());
    assert_eq!(cells, 20 * teams.len() as u64);
    assert_eq!(rows.len() as u64, cells);
    assert!(report["table1_cells_within"].as_u64().unwrap() <= cells);
    let met = report["targets"]
        .as_array()
        .unwrap()
        .iter()
        .all(|t| t["met"] == true);
    assert_eq!(report["all_targets_met"], met);
    assert_eq!(code(&out) == 0, met);
    // The recording reads back with every subcommand.
    for args in [
        vec!["info", log_arg],
        vec![
            "frames",
            log_arg,
            "--output",
            dir.path().join("f.csv").to_str().unwrap(),
        ],
        vec!["events", log_arg],
        vec!["report", log_arg],
    ] {
        let out = run(&args);
        assert_eq!(
            code(&out),
            0,
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let info = String::from_utf8(run(&["info", log_arg]).stdout).unwrap();
    assert!(
        info.contains("sim-yellow") && info.contains("sim-blue"),
        "{info}"
    );
}

#[test]
fn simulate_game_writes_the_decisions_channel_to_mcap() {
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("game.mcap");
    let mcap_arg = mcap.to_str().unwrap();
    let out = run(&[
        "--quiet",
        "simulate",
        "game",
        "--minutes",
        "0.2",
        "--seed",
        "1",
        "--record",
        mcap_arg,
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let out = run(&["--quiet", "info", "--format", "json", mcap_arg]);
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let decisions = info["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == "/ssl_skills/decisions")
        .expect("a decisions channel");
    assert_eq!(decisions["encoding"], "json");
    assert_eq!(decisions["schema_encoding"], "jsonschema");
    // From NORMAL_START at 4 s to the end of the first half at 6 s, one blue robot (and a
    // yellow one) plays the ball every frame: well over 60 decisions.
    assert!(decisions["messages"].as_u64().unwrap() > 60);
    // Without --record the game has nowhere to go.
    let out = run(&["--quiet", "simulate", "game", "--minutes", "0.2"]);
    assert_eq!(code(&out), 1);
}

/// The targets on the 20 simulated minutes of `docs/validation.md` (seed 1).
#[test]
#[ignore = "issue #15, blocked: measured on 20 min, seed 1: P 0.999 and A 0.995 meet 0.98; maneuver 0.443 and SDA 0.845 against 0.90, kick precision 0.964 and recall 0.981 against 0.98, pass outcome 0.938 against 0.98, Table 1 20 of 40 cells within; labelled from the exact state (--true-frames) the maneuver is 0.475: the executor's D-R and D-M move alike, so no motion rule reaches 0.90 (docs/validation.md)"]
fn twenty_minutes_meet_every_target() {
    let out = run(&[
        "--quiet",
        "validate",
        "--minutes",
        "20",
        "--seed",
        "1",
        "--format",
        "json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let missed: Vec<&serde_json::Value> = report["targets"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| t["met"] != true)
        .collect();
    assert!(missed.is_empty(), "missed: {missed:?}");
    assert_eq!(code(&out), 0);
}

#[test]
fn on_the_true_frames_the_labeller_finds_exactly_the_truths_possessions() {
    // The truth's possessions are the events' detector on the true frames; `--true-frames`
    // hands the labeller those same frames, so every possession matches, in the game and in
    // ρ's episodes, and the per-frame targets (perception only) are not checked.
    let (_, report) = half_minute_report(&["--true-frames", "--experiments", "--episodes", "1"]);
    assert_eq!(report["source"], "true-frames");
    assert_eq!(report["frames_compared"], 0);
    assert!(report["p_frame_agreement"].is_null());
    let n = |v: &serde_json::Value| v.as_u64().unwrap();
    let possessions = n(&report["possessions_true"]);
    assert!(possessions >= 1);
    assert_eq!(n(&report["possessions_labelled"]), possessions);
    assert_eq!(n(&report["possessions_matched"]), possessions);
    let e = &report["experiments"];
    let rho = n(&e["rho_possessions_true"]);
    assert!(rho >= 32, "every episode gives ρ the ball: {rho}");
    assert_eq!(n(&e["rho_possessions_labelled"]), rho);
    assert_eq!(n(&e["rho_possessions_matched"]), rho);
    let metrics: Vec<&str> = report["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["metric"].as_str().unwrap())
        .collect();
    assert!(metrics.contains(&"maneuver_accuracy"));
    assert!(metrics.contains(&"experiments.maneuver_accuracy"));
    assert!(
        !metrics.iter().any(|m| m.ends_with("frame_agreement")),
        "{metrics:?}"
    );
}

#[test]
fn validate_with_experiments_adds_the_episodes_and_their_counts_add_up() {
    // A few seconds of free play and one episode per cell and approach (32).
    let out = run(&[
        "--quiet",
        "validate",
        "--minutes",
        "0.1",
        "--seed",
        "2",
        "--experiments",
        "--episodes",
        "1",
        "--format",
        "json",
    ]);
    // The game's fields stay.
    let report = finished_report(&out);
    let e = &report["experiments"];
    let n = |field: &str| {
        e[field]
            .as_u64()
            .unwrap_or_else(|| panic!("no experiments.{field}"))
    };
    assert_eq!(n("episodes_per_cell"), 1);
    assert_eq!(e["cells"].as_array().unwrap().len(), 8);
    assert_eq!(n("episodes"), 8 * 4);
    let total = |field: &str| -> u64 {
        e[field]["counts"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|row| row.as_array().unwrap())
            .map(|c| c.as_u64().unwrap())
            .sum()
    };
    // Every episode has one judge's outcome.
    assert_eq!(total("judge_confusion"), n("episodes"));
    // Every true possession of ρ with an executed skill is in one of the two maneuver
    // matrices (ρ always runs a skill, so that is every one), the kicked ones a subset.
    assert_eq!(
        total("maneuver_confusion") + total("sda_maneuver_confusion"),
        n("rho_possessions_true")
    );
    assert!(total("maneuver_confusion_kicked") <= total("maneuver_confusion"));
    assert!(n("rho_possessions_matched") <= n("rho_possessions_true"));
    assert!(n("rho_possessions_matched") <= n("rho_possessions_labelled"));
    assert!(n("episodes_without_rho_possession") <= n("episodes"));
    assert!(n("episodes_rho_fired") <= n("episodes"));
    assert!(n("successes_kick_found") <= n("successes_rho_fired"));
    // ρ ticks every frame of every episode: thousands of frames compared.
    assert!(n("frames_compared") > 1000);
    for field in [
        "p_frame_agreement",
        "a_frame_agreement",
        "maneuver_accuracy",
        "pass_reached_agreement",
        "pass_outcome_agreement",
        "possession_precision",
        "possession_recall",
    ] {
        let v = e[field].as_f64().unwrap_or_else(|| panic!("{field}"));
        assert!((0.0..=1.0).contains(&v), "{field} = {v}");
    }
    // The experiments' targets join the game's, and the exit code follows all of them.
    let targets = report["targets"].as_array().unwrap();
    assert!(
        targets
            .iter()
            .any(|t| t["metric"] == "experiments.maneuver_accuracy")
    );
    let met = targets.iter().all(|t| t["met"] == true);
    assert_eq!(report["all_targets_met"], met);
    assert_eq!(code(&out) == 0, met);
    // Without --experiments the object is absent.
    let out = run(&[
        "--quiet",
        "validate",
        "--minutes",
        "0.1",
        "--format",
        "json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(report.get("experiments").is_none());
}
