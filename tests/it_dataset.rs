//! `label --dataset` for a league archive: writers on different machines add to one dataset
//! without coordination (unique part names per recording, nothing shared but the directory),
//! and the dataset's report is exactly the sum of what each writer labelled.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::common::{code, reference, run};

/// (team, skill) → (uses, successes, threat uses, threat passes completed) of a JSON report.
type Counts = BTreeMap<(String, String), [u64; 4]>;

fn counts(json: &[u8]) -> Counts {
    let rows: Value = serde_json::from_slice(json).unwrap();
    let mut out = Counts::new();
    for row in rows.as_array().unwrap() {
        let key = (
            row["team"].as_str().unwrap().to_owned(),
            row["skill"].as_str().unwrap().to_owned(),
        );
        let entry = out.entry(key).or_default();
        for (i, column) in ["uses", "successes", "threat_uses", "threat_pass_completed"]
            .iter()
            .enumerate()
        {
            entry[i] += row[column].as_u64().unwrap();
        }
    }
    out.retain(|_, c| c[0] > 0);
    out
}

fn report(args: &[&str]) -> Counts {
    let mut all = vec!["report", "--quiet", "--by", "team", "--format", "json"];
    all.extend_from_slice(args);
    let output = run(&all);
    assert!(
        matches!(code(&output), 0 | 3),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    counts(&output.stdout)
}

/// Every file below `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push(path.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn parallel_writers_fill_one_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let dataset = dir.path().join("dataset");
    let log = reference("short-6v6.log");
    let replay = dir.path().join("rc2026_replay.log");
    std::fs::copy(&log, &replay).unwrap();
    let (log, replay, dataset_str) = (
        log.to_str().unwrap(),
        replay.to_str().unwrap(),
        dataset.to_str().unwrap(),
    );
    // Three writers at once: a match, another match, and a second recording of the first
    // match (the same game from its 20th second: another first message, so its own parts).
    let writers: Vec<Vec<&str>> = vec![vec![log], vec![replay], vec![log, "--from", "20"]];
    let children: Vec<_> = writers
        .iter()
        .map(|args| {
            Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
                .args(["--quiet", "label", "--dataset", dataset_str])
                .args(args)
                .spawn()
                .unwrap()
        })
        .collect();
    for mut child in children {
        let status = child.wait().unwrap();
        assert!(matches!(status.code(), Some(0 | 3)), "{status}");
    }
    let written = files(&dataset);
    // Two teams × (two recordings of short-6v6 + one of the replay), no temporary files.
    assert_eq!(written.len(), 6, "{written:?}");
    assert!(written.iter().all(|f| {
        let name = Path::new(f).file_name().unwrap().to_str().unwrap();
        name.starts_with("part-") && name.ends_with(".parquet")
    }));
    let per_match = |m: &str| {
        written
            .iter()
            .filter(|f| f.contains(&format!("/match={m}/")))
            .count()
    };
    assert_eq!(per_match("short-6v6"), 4);
    assert_eq!(per_match("rc2026_replay"), 2);

    // The dataset's report is the sum of the writers' inputs, labelled one by one.
    let mut expected = Counts::new();
    for args in &writers {
        for (key, c) in report(args) {
            let entry = expected.entry(key).or_default();
            for (sum, value) in entry.iter_mut().zip(c) {
                *sum += value;
            }
        }
    }
    let from_dataset = report(&[dataset_str]);
    assert!(!from_dataset.is_empty());
    assert_eq!(from_dataset, expected);

    // Labelling a recording again replaces its own parts and nothing else.
    let again = run(&["--quiet", "label", "--dataset", dataset_str, log]);
    assert!(matches!(code(&again), 0 | 3));
    assert_eq!(files(&dataset), written);
    assert_eq!(report(&[dataset_str]), expected);
}

#[test]
fn part_names_are_the_first_receive_time() {
    let dir = tempfile::tempdir().unwrap();
    let dataset: PathBuf = dir.path().join("d");
    let log = reference("short-6v6.log");
    let output = run(&[
        "--quiet",
        "label",
        "--dataset",
        dataset.to_str().unwrap(),
        log.to_str().unwrap(),
    ]);
    assert!(matches!(code(&output), 0 | 3));
    // The log's first record, read independently of the labeller.
    let mut input = ssl_skills::input::open(&log, Default::default()).unwrap();
    let first = input.next_record().unwrap().receive_ns;
    let names: Vec<String> = files(&dataset)
        .iter()
        .map(|f| {
            Path::new(f)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert!(!names.is_empty());
    assert!(
        names.iter().all(|n| *n == format!("part-{first}.parquet")),
        "{names:?}"
    );
}
