//! `fit-threat` on the reference logs (issue #18): the possession table keeps each
//! possession's threat samples, the fit reads them back without the logs, cross-validates by
//! match, and the `--config` fragment it writes changes P for `label`. Prints the table that
//! `docs/threat.md` quotes (`cargo test --test integration it_threat -- --nocapture`).

use std::collections::BTreeMap;

use serde_json::Value;

use crate::common::{code, reference, run};

fn ok(output: &std::process::Output) -> String {
    assert!(
        matches!(code(output), 0 | 3),
        "exit {}: {}",
        code(output),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout.clone()).unwrap()
}

#[test]
fn fit_threat_on_the_reference_logs() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("possessions.parquet");
    let short = reference("short-6v6.log");
    let long = reference("match-11v11.log.gz");
    let (short, long, table_s) = (
        short.to_str().unwrap(),
        long.to_str().unwrap(),
        table.to_str().unwrap(),
    );
    ok(&run(&["label", "--quiet", short, long, "-o", table_s]));
    // The table's own count of possessions the opponent ended, per opponent.
    let csv = dir.path().join("possessions.csv");
    ok(&run(&[
        "label",
        "--quiet",
        short,
        long,
        "-o",
        csv.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (opponent, taken, samples) = (
        column("opponent"),
        column("taken_by_opponent"),
        column("threat_samples"),
    );
    let mut expected: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    for line in lines {
        // No quoted commas in these team names or sample cells.
        let cells: Vec<&str> = line.split(',').collect();
        assert!(!cells[samples].is_empty(), "{line}");
        let entry = expected.entry(cells[opponent].to_owned()).or_default();
        entry.0 += 1;
        entry.1 += u64::from(cells[taken] == "true");
    }
    assert_eq!(
        expected.keys().collect::<Vec<_>>(),
        ["ER-Force", "RoboDragons", "RoboTeam Twente", "ZJUNlict"]
    );

    let toml = dir.path().join("threat.toml");
    let fit = |format: &str| {
        ok(&run(&[
            "fit-threat",
            "--quiet",
            table_s,
            "--bootstrap",
            "40",
            "--format",
            format,
            "-o",
            toml.to_str().unwrap(),
        ]))
    };
    let printed = fit("table");
    println!("{printed}");
    let json = fit("json");
    // Deterministic: the same bootstrap, the same numbers.
    assert_eq!(json, fit("json"));
    let rows: Value = serde_json::from_str(&json).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows[0]["opponent"], "(all)");
    let mut seen: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    for row in &rows[1..] {
        seen.insert(
            row["opponent"].as_str().unwrap().to_owned(),
            (
                row["possessions"].as_u64().unwrap(),
                row["steals"].as_u64().unwrap(),
            ),
        );
        // Two matches: two folds, and every opponent played in only one of them, so its
        // held-out model is the pooled fit of the other match.
        assert_eq!(row["score_fitted"], row["score_pooled"], "{row}");
        let ci = row["m_enter_ci"].as_array().unwrap();
        assert!(ci[0].as_f64().unwrap() <= ci[1].as_f64().unwrap());
    }
    // A possession without a sample against an opponent would be left out; there is none.
    assert_eq!(seen, expected);
    let total: u64 = expected.values().map(|v| v.0).sum();
    assert_eq!(rows[0]["possessions"].as_u64(), Some(total));
    assert!(rows[0]["score_default"].as_f64().unwrap().is_finite());

    // The fragment is a configuration: `config` prints it back, `label` applies it.
    let toml_s = toml.to_str().unwrap();
    let fragment = std::fs::read_to_string(&toml).unwrap();
    println!("{fragment}");
    // Bare keys where TOML allows them, quoted otherwise.
    assert!(
        fragment.contains("[labels.threat.RoboDragons]"),
        "{fragment}"
    );
    assert!(
        fragment.contains("[labels.threat.\"RoboTeam Twente\"]"),
        "{fragment}"
    );
    let config = ok(&run(&["config", "--config", toml_s]));
    assert!(
        config.contains("[labels.threat.\"RoboTeam Twente\"]"),
        "{config}"
    );
    let relabelled = dir.path().join("relabelled.csv");
    ok(&run(&[
        "label",
        "--quiet",
        "--config",
        toml_s,
        short,
        long,
        "-o",
        relabelled.to_str().unwrap(),
    ]));
    let report = ok(&run(&[
        "report", "--quiet", "--config", toml_s, "--format", "json", short,
    ]));
    assert!(report.contains("\"threat_uses\""), "{report}");
}

#[test]
fn fit_threat_explains_bad_inputs() {
    let dir = tempfile::tempdir().unwrap();
    // A possession table without the threat samples (written before fit-threat).
    let old = dir.path().join("old.csv");
    std::fs::write(
        &old,
        "match,team,team_color,robot_id,t_start_s,t_end_s,log_time_start_ns,maneuver,\
         sda_skill_at_start,sda_sequence,threat_at_start,threat_any,aligned_at_kick,e_at_start,\
         e_at_kick,end,pass_outcome,kick_target,receiver_team,receiver_id,x_start_m,y_start_m,\
         x_end_m,y_end_m,side\n\
         m,A,yellow,1,0.0,1.0,0,K,K,K,false,false,true,0.5,0.5,kick,completed,pass,yellow,2,\
         0.0,0.0,1.0,0.0,offensive\n",
    )
    .unwrap();
    let output = run(&["fit-threat", old.to_str().unwrap()]);
    assert_eq!(code(&output), 1);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains("old.csv") && error.contains("threat_samples"),
        "{error}"
    );
    let short = reference("short-6v6.log");
    let output = run(&[
        "fit-threat",
        "--quiet",
        "--bootstrap",
        "0",
        "--opponent",
        "TIGERs",
        short.to_str().unwrap(),
    ]);
    assert_eq!(code(&output), 1);
    let error = String::from_utf8_lossy(&output.stderr);
    assert!(
        error.contains("\"TIGERs\"") && error.contains("ER-Force"),
        "{error}"
    );
    let output = run(&["fit-threat", "--horizon", "0", short.to_str().unwrap()]);
    assert_eq!(code(&output), 1);
    assert!(String::from_utf8_lossy(&output.stderr).contains("--horizon"));
}
