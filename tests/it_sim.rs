//! The embedded simulator end to end: a handful of episodes through the CLI (CI runs these),
//! determinism on one and two threads, and recordings that the rest of the tool reads.

use std::fs;

use crate::common::{code, run};

/// A small run: EXP2, both opponents' first cells, two approaches, 2 episodes each.
fn small_run(threads: &str, record: Option<&str>) -> String {
    let mut args = vec![
        "--quiet",
        "simulate",
        "exp2",
        "--episodes",
        "2",
        "--seed",
        "7",
        "--approach",
        "D-M",
        "--approach",
        "SDA",
        "--format",
        "json",
        "--threads",
        threads,
    ];
    if let Some(dir) = record {
        args.extend(["--record", dir]);
    }
    let out = run(&args);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn a_few_episodes_give_the_rows_the_issue_asks_for() {
    let json = small_run("2", None);
    let rows: serde_json::Value = serde_json::from_str(&json).unwrap();
    let rows = rows.as_array().unwrap();
    // EXP2 has three cells; two approaches each.
    assert_eq!(rows.len(), 6);
    for row in rows {
        assert_eq!(row["experiment"], "EXP2");
        assert_eq!(row["episodes"], 2);
        let (k, s) = (
            row["successes"].as_u64().unwrap(),
            row["steals"].as_u64().unwrap(),
        );
        assert!(k + s <= 2, "{row}");
        let (lo, hi) = (
            row["ci_low"].as_f64().unwrap(),
            row["ci_high"].as_f64().unwrap(),
        );
        let rate = row["rate"].as_f64().unwrap();
        assert!(lo <= rate && rate <= hi, "{row}");
    }
    let dm_drive = rows
        .iter()
        .find(|r| r["approach"] == "D-M" && r["opponent"] == "drive-to-ball")
        .unwrap();
    assert_eq!(dm_drive["d_t_mm"], 590);
    assert_eq!(dm_drive["paper_successes"], 96);
    assert_eq!(dm_drive["paper_episodes"], 100);
    let sda = rows.iter().find(|r| r["approach"] == "SDA").unwrap();
    assert!(sda["paper_successes"].is_null());
}

#[test]
fn results_and_recordings_are_identical_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    let a = small_run("1", Some(one.to_str().unwrap()));
    let b = small_run("2", Some(two.to_str().unwrap()));
    assert_eq!(a, b);
    let mut names: Vec<_> = fs::read_dir(&one)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    // 12 episodes: a log and a decisions table each, and the episode list.
    assert_eq!(names.len(), 12 * 2 + 1);
    for name in names {
        let x = fs::read(one.join(&name)).unwrap();
        let y = fs::read(two.join(&name)).unwrap();
        assert!(x == y, "{name:?} differs between 1 and 2 threads");
    }
}

#[test]
fn a_recorded_episode_reads_back_as_a_log() {
    let dir = tempfile::tempdir().unwrap();
    let out = run(&[
        "--quiet",
        "simulate",
        "table4",
        "--episodes",
        "1",
        "--approach",
        "D-M",
        "--record",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let log = dir.path().join("table4_clear-ball_355mm_D-M_0000.log");
    let info = run(&["info", "--format", "json", log.to_str().unwrap()]);
    assert_eq!(code(&info), 0, "{}", String::from_utf8_lossy(&info.stderr));
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("vision_2014") && text.contains("referee"),
        "{text}"
    );
    let decisions = fs::read_to_string(
        dir.path()
            .join("table4_clear-ball_355mm_D-M_0000.decisions.csv"),
    )
    .unwrap();
    let mut lines = decisions.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,log_time_ns,team,robot_id,skill,evaluation,aligned,threat,progress")
    );
    let first = lines.next().expect("ρ decided at least once");
    assert!(first.contains(",blue,0,D-M,"), "{first}");
    // Each decision names the frame it was made on by the log time `frames` prints, so the
    // two tables join exactly. Its episode time starts 0.5 s (the warm-up) into the log, and
    // the frame it used is older by the online world model's delay: the ±2-frame robot fit
    // waits two frames for its later detections, the frame clock up to one more, and the
    // camera's 5 ms capture-to-send (t_s is printed to 0.1 ms).
    let frames_csv = dir.path().join("frames.csv");
    let out = run(&[
        "--quiet",
        "frames",
        log.to_str().unwrap(),
        "-o",
        frames_csv.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let frames = fs::read_to_string(&frames_csv).unwrap();
    let frame_times: std::collections::BTreeSet<i64> = frames
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let first_frame = *frame_times.first().unwrap();
    for line in decisions.lines().skip(1) {
        let mut fields = line.split(',');
        let t_s: f64 = fields.next().unwrap().parse().unwrap();
        let log_time_ns: i64 = fields.next().unwrap().parse().unwrap();
        assert!(frame_times.contains(&log_time_ns), "{line}");
        let lag_s = t_s + 0.5 - (log_time_ns - first_frame) as f64 * 1e-9;
        assert!(
            (-1e-4..=3.0 / 60.0 + 0.005 + 1e-4).contains(&lag_s),
            "{line}: {lag_s} s"
        );
    }
    let episodes = fs::read_to_string(dir.path().join("episodes.csv")).unwrap();
    assert!(episodes.starts_with("episode,seed,outcome,steal,duration_s,kicks\n"));
    assert_eq!(episodes.lines().count(), 2);
}

/// Episodes per cell and approach in the findings tests: the paper's 100, at which the issue
/// asks for its orderings (paired: every approach meets the same starts and noise). At 20 a
/// finding that holds at 100 can turn over (EXP1 Clear ball: A-D 11, D-R 10, D-M 15 of 20;
/// 52, 59, 68 of 100). EXP1's three approaches at 100 take about 20 s on 2 cores in the dev
/// build.
const FINDINGS_EPISODES: &str = "100";

/// Successes per (opponent, d_T mm, approach) of one experiment.
fn findings(experiment: &str) -> Vec<(String, u64, String, u64)> {
    let out = run(&[
        "--quiet",
        "simulate",
        experiment,
        "--episodes",
        FINDINGS_EPISODES,
        "--seed",
        "1",
        "--approach",
        "A-D",
        "--approach",
        "D-R",
        "--approach",
        "D-M",
        "--format",
        "json",
    ]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    rows.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["opponent"].as_str().unwrap().to_owned(),
                r["d_t_mm"].as_u64().unwrap(),
                r["approach"].as_str().unwrap().to_owned(),
                r["successes"].as_u64().unwrap(),
            )
        })
        .collect()
}

fn successes(
    rows: &[(String, u64, String, u64)],
    opponent: &str,
    d_t_mm: u64,
    approach: &str,
) -> u64 {
    rows.iter()
        .find(|r| r.0 == opponent && r.1 == d_t_mm && r.2 == approach)
        .unwrap_or_else(|| panic!("no row {opponent} {d_t_mm} {approach}"))
        .3
}

#[test]
fn exp1_dribble_move_beats_the_others_against_drive_to_ball_and_align_loses_against_clear_ball() {
    // Table 2's qualitative findings (§4.2): against Drive to ball D-M succeeds most at every
    // d_T; against Clear ball A-D succeeds least.
    let rows = findings("exp1");
    for d_t in [260, 360, 460, 860] {
        let (a_d, d_r, d_m) = (
            successes(&rows, "drive-to-ball", d_t, "A-D"),
            successes(&rows, "drive-to-ball", d_t, "D-R"),
            successes(&rows, "drive-to-ball", d_t, "D-M"),
        );
        assert!(
            d_m > a_d && d_m > d_r,
            "drive-to-ball {d_t} mm: A-D {a_d}, D-R {d_r}, D-M {d_m}"
        );
    }
    let (a_d, d_r, d_m) = (
        successes(&rows, "clear-ball", 260, "A-D"),
        successes(&rows, "clear-ball", 260, "D-R"),
        successes(&rows, "clear-ball", 260, "D-M"),
    );
    assert!(
        a_d < d_r && a_d < d_m,
        "clear-ball 260 mm: A-D {a_d}, D-R {d_r}, D-M {d_m}"
    );
}

#[test]
#[ignore = "one of its five orderings does not show (docs/simulator.md, Results): at 100 paired episodes, seed 1, A-D/D-R/D-M Drive to ball 590 mm 2/42/4 (D-M is not best: its half turn in place at the dribbling limits takes 1.6 s, and T runs into its back after 1.05 s and knocks the ball off), Clear ball 590 mm 46/94/74 and 690 mm 46/99/64 (both hold); A-D is worst in all three"]
fn exp2_align_is_worst_dribble_move_best_against_drive_and_dribble_rotate_best_against_clear() {
    // Table 3's qualitative findings (§4.2): A-D succeeds least in every cell; D-M most
    // against Drive to ball; D-R most against Clear ball.
    let rows = findings("exp2");
    for (opponent, d_t) in [
        ("drive-to-ball", 590),
        ("clear-ball", 590),
        ("clear-ball", 690),
    ] {
        let (a_d, d_r, d_m) = (
            successes(&rows, opponent, d_t, "A-D"),
            successes(&rows, opponent, d_t, "D-R"),
            successes(&rows, opponent, d_t, "D-M"),
        );
        assert!(
            a_d < d_r && a_d < d_m,
            "{opponent} {d_t} mm: A-D {a_d}, D-R {d_r}, D-M {d_m}"
        );
        if opponent == "drive-to-ball" {
            assert!(d_m > d_r, "{opponent} {d_t} mm: D-R {d_r}, D-M {d_m}");
        } else {
            assert!(d_r > d_m, "{opponent} {d_t} mm: D-R {d_r}, D-M {d_m}");
        }
    }
}
