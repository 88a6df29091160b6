//! Statistics end to end: `report`, `label` and `compare` on the reference logs and on
//! possession tables made from their ground truth, with every number recomputed independently.
//!
//! How the truth files (`*.truth.json`) map to possession fields:
//! - `possessions[].team` (`yellow`/`blue`) → `team_color`; `teams.<colour>.name` → `team`;
//! - `possessions[].maneuver` → `maneuver` (and `sda_skill_at_start`: the truth has no SDA);
//! - `possessions[].threat_at_start` → `threat_at_start`;
//! - `possessions[].end` (kick, stolen, out) → `end`;
//! - `possessions[].kick` → index into `kicks[]`: `kicks[k].target` (pass, shot, clear) →
//!   `kick_target`; the `passes[]` entry with `kick == k` gives `outcome` (completed,
//!   intercepted, out) and the `shots[]` entry with `kick == k` gives `outcome` (goal, saved,
//!   missed, blocked) → `pass_outcome`.
//!
//! So a success (Table 1's Success/Total) is `end == kick` with target pass or shot, and a
//! "P + Pass" is a threat possession whose pass was completed or whose shot scored.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;
use ssl_skills::labels::{PossessionLabel, Side, Skill};
use ssl_skills::output::frames_table::TableFormat;
use ssl_skills::output::possessions;
use ssl_skills::stats::{self, ReportOptions};

use crate::common::{code, reference, run};

/// Table 1 from our labels against the truth-derived table, every column (uses, successes,
/// threat uses, P + Pass) of every (team, match, skill) cell. The tolerances were chosen from
/// principle before measuring, and are the targets for logs we do not have (#11):
/// - a cell is *close* when it is within max(1, 10 % of the truth's count): one possession per
///   cell may be labelled differently where a documented ambiguity exists (a maneuver on the
///   boundary between two classes, a threat decided at a distance on the M_exit edge), and
///   large cells may be off by a tenth; at least [`MIN_CLOSE_CELLS`] of the cells must be close;
/// - the overall success rate of every team and match is printed and reported in
///   `docs/labels.md`, not asserted here: the target (error ≤ 0.03 per team) is for logs
///   we do not have, and on these logs a team has 4 to 29 possessions, so 0.03 would demand
///   every one of its kick targets right, including the kicks whose truth contradicts itself
///   (`docs/labels.md`, "Kick targets": short-6v6 kick 6 and match-11v11 kick 4 are the same
///   scene with opposite labels). The rate moves only with possessions and kick targets, and
///   both are asserted in `it_events` (possessions ≥ 0.95, kick targets ≥ 0.90).
const MIN_CLOSE_CELLS: f64 = 0.90;

/// The reference logs with a truth file, and their match names.
const REFERENCE: [(&str, &str); 2] = [
    ("short-6v6.log", "short-6v6"),
    ("match-11v11.log.gz", "match-11v11"),
];

fn truth(log: &str) -> Value {
    let path = reference(&format!("{log}.truth.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The entry of `passes` or `shots` with `kick == k`.
fn by_kick(truth: &Value, list: &str, k: u64) -> Option<Value> {
    truth[list]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["kick"].as_u64() == Some(k))
        .cloned()
}

/// Possession labels built from a truth file (the mapping in the module comment).
fn truth_labels(log: &str, match_name: &str) -> Vec<PossessionLabel> {
    let truth = truth(log);
    truth["possessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let colour = p["team"].as_str().unwrap();
            let other = if colour == "yellow" { "blue" } else { "yellow" };
            let maneuver = Skill::from_code(p["maneuver"].as_str().unwrap()).unwrap();
            let kick = p["kick"].as_u64();
            let (target, outcome) = match kick {
                Some(k) => {
                    let target = truth["kicks"][k as usize]["target"].as_str().unwrap();
                    let entry =
                        by_kick(&truth, "passes", k).or_else(|| by_kick(&truth, "shots", k));
                    let outcome = entry
                        .and_then(|e| e["outcome"].as_str().map(str::to_owned))
                        .unwrap_or_default();
                    (target.to_owned(), outcome)
                }
                None => (String::new(), String::new()),
            };
            PossessionLabel {
                match_name: match_name.into(),
                team: truth["teams"][colour]["name"].as_str().unwrap().into(),
                team_color: colour.into(),
                robot_id: p["robot_id"].as_u64().unwrap() as u32,
                t_start_s: p["t_start"].as_f64().unwrap(),
                t_end_s: p["t_end"].as_f64().unwrap(),
                log_time_start_ns: (p["t_start"].as_f64().unwrap() * 1e9) as i64,
                maneuver,
                sda_skill_at_start: maneuver,
                sda_sequence: maneuver.code().into(),
                threat_at_start: p["threat_at_start"].as_bool().unwrap(),
                threat_any: p["threat_at_start"].as_bool().unwrap(),
                aligned_at_kick: kick.is_some(),
                e_at_start: 0.5,
                e_at_kick: f64::NAN,
                end: p["end"].as_str().unwrap().into(),
                pass_outcome: outcome,
                kick_target: target,
                receiver_team: String::new(),
                receiver_id: None,
                x_start_m: p["x_mm_at_start"].as_f64().unwrap() / 1000.0,
                y_start_m: p["y_mm_at_start"].as_f64().unwrap() / 1000.0,
                // The truth gives no end position; the start stands in (unused by Table 1).
                x_end_m: p["x_mm_at_start"].as_f64().unwrap() / 1000.0,
                y_end_m: p["y_mm_at_start"].as_f64().unwrap() / 1000.0,
                side: Side::Offensive,
                opponent: truth["teams"][other]["name"].as_str().unwrap().into(),
                taken_by_opponent: p["end"].as_str() == Some("stolen"),
                threat_samples: Vec::new(),
            }
        })
        .collect()
}

/// (uses, successes, threat_uses, threat_pass_completed) per (team, match, skill), with
/// `overall`, computed straight from the truth JSON with plain loops (no library code).
type Table = BTreeMap<(String, String, String), [i64; 4]>;

fn truth_table() -> Table {
    let mut table = Table::new();
    for (log, match_name) in REFERENCE {
        let truth = truth(log);
        for p in truth["possessions"].as_array().unwrap() {
            let team = truth["teams"][p["team"].as_str().unwrap()]["name"]
                .as_str()
                .unwrap()
                .to_owned();
            let mut success = false;
            let mut reached = false;
            if p["end"] == "kick" {
                let k = p["kick"].as_u64().unwrap();
                let target = truth["kicks"][k as usize]["target"].as_str().unwrap();
                success = target == "pass" || target == "shot";
                for pass in truth["passes"].as_array().unwrap() {
                    if pass["kick"].as_u64() == Some(k) && pass["outcome"] == "completed" {
                        reached = true;
                    }
                }
                for shot in truth["shots"].as_array().unwrap() {
                    if shot["kick"].as_u64() == Some(k) && shot["goal"] == true {
                        reached = true;
                    }
                }
            }
            let threat = p["threat_at_start"] == true;
            for skill in [p["maneuver"].as_str().unwrap(), "overall"] {
                let cell = table
                    .entry((team.clone(), match_name.to_owned(), skill.to_owned()))
                    .or_default();
                cell[0] += 1;
                cell[1] += i64::from(success);
                cell[2] += i64::from(threat);
                cell[3] += i64::from(threat && reached);
            }
        }
    }
    table
}

/// The same table from a `report --format json` output (rows with no uses left out).
fn json_table(json: &[u8]) -> Table {
    let rows: Value = serde_json::from_slice(json).unwrap();
    let mut table = Table::new();
    for row in rows.as_array().unwrap() {
        let uses = row["uses"].as_i64().unwrap();
        if uses == 0 {
            assert!(row["rate"].is_null());
            continue;
        }
        let successes = row["successes"].as_i64().unwrap();
        let rate = row["rate"].as_f64().unwrap();
        assert!((rate - successes as f64 / uses as f64).abs() < 1e-12);
        let (low, high) = (
            row["rate_ci_low"].as_f64().unwrap(),
            row["rate_ci_high"].as_f64().unwrap(),
        );
        assert!(low <= rate && rate <= high, "{row}");
        table.insert(
            (
                row["team"].as_str().unwrap().to_owned(),
                row["match"].as_str().unwrap().to_owned(),
                row["skill"].as_str().unwrap().to_owned(),
            ),
            [
                uses,
                successes,
                row["threat_uses"].as_i64().unwrap(),
                row["threat_pass_completed"].as_i64().unwrap(),
            ],
        );
    }
    table
}

fn all_truth_labels() -> Vec<PossessionLabel> {
    REFERENCE
        .iter()
        .flat_map(|(log, name)| truth_labels(log, name))
        .collect()
}

#[test]
fn aggregation_of_truth_labels_equals_plain_loops() {
    let rows = stats::report(&all_truth_labels(), &ReportOptions::default());
    let mut ours = Table::new();
    for row in rows.iter().filter(|r| r.uses > 0) {
        let c = row.counts();
        ours.insert(
            (row.team.clone(), row.match_name.clone(), row.skill.clone()),
            [c.uses, c.successes, c.threat_uses, c.threat_pass_completed].map(|v| v as i64),
        );
    }
    let expected = truth_table();
    assert_eq!(ours, expected);
    // The README's figures: 13 possessions in short-6v6, 56 in match-11v11.
    let total = |m: &str| -> i64 {
        expected
            .iter()
            .filter(|((_, name, skill), _)| name == m && skill == "overall")
            .map(|(_, c)| c[0])
            .sum()
    };
    assert_eq!((total("short-6v6"), total("match-11v11")), (13, 56));
}

#[test]
fn report_of_a_truth_table_equals_plain_loops() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("truth.csv");
    let parquet = dir.path().join("truth.parquet");
    possessions::write(&csv, TableFormat::Csv, &all_truth_labels()).unwrap();
    possessions::write(&parquet, TableFormat::Parquet, &all_truth_labels()).unwrap();
    for table in [&csv, &parquet] {
        let output = run(&["report", table.to_str().unwrap(), "--format", "json"]);
        assert_eq!(
            code(&output),
            0,
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        assert_eq!(json_table(&output.stdout), truth_table());
    }
    // A dataset directory gives the same report.
    let dataset = dir.path().join("dataset");
    let labels = all_truth_labels();
    possessions::write_dataset(
        &dataset,
        &[possessions::DatasetPart {
            recording: "0",
            labels: &labels,
        }],
    )
    .unwrap();
    let output = run(&["report", dataset.to_str().unwrap(), "--format", "json"]);
    assert_eq!(
        code(&output),
        0,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(json_table(&output.stdout), truth_table());
}

#[test]
fn one_bad_input_is_reported_and_the_others_counted() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("truth.csv");
    possessions::write(&csv, TableFormat::Csv, &all_truth_labels()).unwrap();
    let bad = dir.path().join("bad.parquet");
    std::fs::write(&bad, b"not parquet").unwrap();
    let missing = dir.path().join("missing.log");
    let output = run(&[
        "report",
        bad.to_str().unwrap(),
        csv.to_str().unwrap(),
        missing.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(code(&output), 1);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("bad.parquet"), "{stderr}");
    assert!(stderr.contains("missing.log"), "{stderr}");
    assert_eq!(json_table(&output.stdout), truth_table());
}

#[test]
fn report_formats_filters_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("truth.csv");
    possessions::write(&csv, TableFormat::Csv, &all_truth_labels()).unwrap();
    let csv = csv.to_str().unwrap();
    let table = run(&["report", csv]);
    assert_eq!(code(&table), 0);
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(
        text.contains("RoboDragons — match-11v11 (maneuver)"),
        "{text}"
    );
    assert!(text.contains("Skill   Success/Total   rate [95% CI]        P + Pass"));
    let team = run(&[
        "report", csv, "--by", "team", "--team", "ZJUNlict", "--format", "csv",
    ]);
    let text = String::from_utf8(team.stdout).unwrap();
    assert!(
        text.lines().skip(1).all(|l| l.starts_with("ZJUNlict,all,")),
        "{text}"
    );
    assert_eq!(text.lines().count(), 6);
    let svg = dir.path().join("plot.svg");
    let out = dir.path().join("report.parquet");
    let plotted = run(&[
        "report",
        csv,
        "-o",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(
        code(&plotted),
        0,
        "{}",
        String::from_utf8_lossy(&plotted.stderr)
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    assert_eq!(&std::fs::read(&out).unwrap()[..4], b"PAR1");
    // PNG: the report plot and the timeline, drawn at 2 px per SVG unit (720 units wide).
    let png = dir.path().join("plot.png");
    let timeline = dir.path().join("timeline.png");
    let drawn = run(&[
        "report",
        csv,
        "--plot",
        png.to_str().unwrap(),
        "--timeline",
        timeline.to_str().unwrap(),
    ]);
    assert_eq!(
        code(&drawn),
        0,
        "{}",
        String::from_utf8_lossy(&drawn.stderr)
    );
    for path in [&png, &timeline] {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
        // IHDR: width and height, big-endian, at bytes 16..24.
        let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        assert_eq!(width, 1440, "{}", path.display());
    }
    let gif = run(&["report", csv, "--plot", "x.gif"]);
    assert_eq!(code(&gif), 1);
    assert!(String::from_utf8_lossy(&gif.stderr).contains("must end in .svg or .png"));
}

#[test]
fn compare_by_tag_finds_no_difference_between_equal_halves() {
    let dir = tempfile::tempdir().unwrap();
    let labels = all_truth_labels();
    for tag in ["before", "after"] {
        let rows: Vec<PossessionLabel> = labels
            .iter()
            .map(|l| PossessionLabel {
                match_name: format!("{tag}_{}", l.match_name),
                ..l.clone()
            })
            .collect();
        possessions::write(
            &dir.path().join(format!("{tag}.csv")),
            TableFormat::Csv,
            &rows,
        )
        .unwrap();
    }
    let path = |n: &str| dir.path().join(n).to_str().unwrap().to_owned();
    let output = run(&[
        "compare",
        &path("before.csv"),
        &path("after.csv"),
        "--baseline-tag",
        "before",
        "--candidate-tag",
        "after",
        "--format",
        "json",
    ]);
    assert_eq!(
        code(&output),
        0,
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let value: Value = serde_json::from_slice(&output.stdout).unwrap();
    for row in value["rows"].as_array().unwrap() {
        assert_eq!(row["baseline_uses"], row["candidate_uses"]);
        assert_eq!(row["difference"].as_f64(), Some(0.0));
        assert_eq!(row["significant"], false);
    }
    assert!(
        value["summary"][0]
            .as_str()
            .unwrap()
            .starts_with("No difference")
    );
    let output = run(&[
        "compare",
        "--baseline",
        &path("before.csv"),
        "--candidate",
        &path("after.csv"),
    ]);
    assert_eq!(code(&output), 0);
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(
        text.contains("No difference in success rate is significant"),
        "{text}"
    );
}

/// Our labels on the reference logs, through `report --format json`, against the truth: every
/// column of every cell, with the tolerances above; the figures are printed.
#[test]
fn report_of_the_reference_logs_matches_the_truth() {
    let logs: Vec<String> = REFERENCE
        .iter()
        .map(|(log, _)| reference(log).to_str().unwrap().to_owned())
        .collect();
    let mut args = vec!["report", "--format", "json"];
    args.extend(logs.iter().map(String::as_str));
    let output = run(&args);
    assert!(
        matches!(code(&output), 0 | 3),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let ours = json_table(&output.stdout);
    let truth = truth_table();
    let keys: std::collections::BTreeSet<_> = ours.keys().chain(truth.keys()).collect();
    let (mut cells, mut exact, mut within_one, mut close) = (0, 0, 0, 0);
    let mut worst_rate = 0.0f64;
    for key in keys {
        let (a, b) = (
            ours.get(key).copied().unwrap_or_default(),
            truth.get(key).copied().unwrap_or_default(),
        );
        for i in 0..4 {
            let difference = (a[i] - b[i]).abs();
            let allowed = 1.max((b[i] as f64 * 0.1).ceil() as i64);
            cells += 1;
            exact += usize::from(difference == 0);
            within_one += usize::from(difference <= 1);
            close += usize::from(difference <= allowed);
            if difference > 0 {
                eprintln!(
                    "{key:?} column {i}: ours {a:?}, truth {b:?} (uses, successes, threat uses, P + Pass)"
                );
            }
        }
        if key.2 == "overall" {
            let rate = |c: [i64; 4]| c[1] as f64 / c[0].max(1) as f64;
            let error = (rate(a) - rate(b)).abs();
            worst_rate = worst_rate.max(error);
            eprintln!(
                "{key:?}: overall rate {:.3} against the truth's {:.3}",
                rate(a),
                rate(b)
            );
        }
    }
    let share = close as f64 / cells as f64;
    eprintln!(
        "Table 1 against the truth: {exact}/{cells} cells exact, {within_one}/{cells} within one, \
         {close}/{cells} within max(1, 10 %); worst overall rate error {worst_rate:.3}"
    );
    // Every figure is printed before any assertion.
    assert!(share >= MIN_CLOSE_CELLS, "{close}/{cells} cells close");
}

/// `label` writes CSV, Parquet and a dataset that `report` reads back to the same numbers.
#[test]
fn label_outputs_report_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let log = reference("short-6v6.log");
    let log = log.to_str().unwrap();
    let path = |n: &str| dir.path().join(n).to_str().unwrap().to_owned();
    let labelled = run(&[
        "label",
        log,
        "-o",
        &path("p.csv"),
        "--dataset",
        &path("ds"),
        "-q",
    ]);
    assert!(
        matches!(code(&labelled), 0 | 3),
        "{}",
        String::from_utf8_lossy(&labelled.stderr)
    );
    let labelled = run(&["label", log, "-o", &path("p.parquet"), "-q"]);
    assert!(matches!(code(&labelled), 0 | 3));
    let reports: Vec<Vec<u8>> = [path("p.csv"), path("p.parquet"), path("ds"), log.to_owned()]
        .iter()
        .map(|input| run(&["report", input, "--format", "json", "-q"]).stdout)
        .collect();
    for other in &reports[1..] {
        assert_eq!(json_table(other), json_table(&reports[0]));
    }
    // One part per team and match for this one recording: `part-<first receive time, ns>`.
    let parts: Vec<String> =
        std::fs::read_dir(Path::new(&path("ds")).join("team=ER-Force/match=short-6v6"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
    assert_eq!(parts.len(), 1, "{parts:?}");
    let recording = parts[0]
        .strip_prefix("part-")
        .and_then(|p| p.strip_suffix(".parquet"))
        .unwrap_or_default();
    assert!(
        !recording.is_empty() && recording.bytes().all(|b| b.is_ascii_digit()),
        "{parts:?}"
    );
}
