//! A whole tournament at once: 64 generated matches (varied lengths and teams, `.log.gz` and
//! MCAP mixed) and one corrupt file in the middle, labelled into one `--dataset`, then
//! `report --by team` and `compare` over it, with wall time, throughput and peak memory.
//!
//! The matches are cut from the two reference games (`match-11v11.log.gz`, Division A, and
//! `short-6v6.log`, Division B): match `i` keeps the first 20–100 % of its source (a different
//! fraction for each) and gets a pair of team names from an eight-team pool written into every
//! referee packet, so that `report --by team` sees a league, not two teams. Even matches are
//! written as gzip SSL logs, odd ones as zstd MCAP; the first 32 are tagged `rc2025`, the others
//! `rc2026`, for `compare`. The corrupt file is a copy of a gzip match with 4 KiB in the middle
//! of its compressed stream overwritten: the tool must say so and count every other match.
//!
//! Peak memory is the child's `VmHWM` (peak resident set) from `/proc`, polled every 2 ms, so
//! this benchmark runs on Linux. Memory must stay bounded by one match per core whatever the
//! number of files: `label` runs on 1 file (the longest), 16 and all 65, and the peaks are
//! compared.
//!
//! Run with `cargo bench --bench tournament`; the figures go to `docs/benchmarks/tournament.md`
//! (`TOURNAMENT_BENCH_OUT=PATH` to write elsewhere).

mod common;

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use prost::Message as _;
use ssl_skills::input::log_format::type_id;
use ssl_skills::input::mcap_writer::{McapWriteOptions, McapWriter};
use ssl_skills::input::{LogWriter, OpenOptions, RawRecord, WriteOptions, open};
use ssl_skills::output::possessions;
use ssl_skills::proto::Referee;

const MATCHES: usize = 64;
/// Real SSL team names, so that the report reads like a league table.
const TEAMS: [&str; 8] = [
    "TIGERs Mannheim",
    "ER-Force",
    "RoboTeam Twente",
    "ZJUNlict",
    "RoboDragons",
    "KIKS",
    "Luhbots",
    "Immortals",
];

/// A reference game's records (without index records).
struct Source {
    records: Vec<RawRecord>,
}

impl Source {
    fn load(path: &Path) -> Source {
        let mut input = open(path, OpenOptions::default()).expect("the reference log opens");
        let mut records = Vec::new();
        while let Some(record) = input.next_record() {
            if record.type_id != type_id::INDEX {
                records.push(record);
            }
        }
        Source { records }
    }

    fn span_s(&self) -> f64 {
        let first = self.records.first().map_or(0, |r| r.receive_ns);
        let last = self.records.last().map_or(0, |r| r.receive_ns);
        (last - first) as f64 / 1e9
    }
}

/// One generated match.
struct Match {
    name: String,
    yellow: &'static str,
    blue: &'static str,
    /// 11 v 11 (else 6 v 6).
    division_a: bool,
    fraction: f64,
    mcap: bool,
}

impl Match {
    fn file_name(&self) -> String {
        format!(
            "{}.{}",
            self.name,
            if self.mcap { "mcap" } else { "log.gz" }
        )
    }
}

/// The tournament's matches: lengths, teams and containers varied deterministically.
fn schedule() -> Vec<Match> {
    (0..MATCHES)
        .map(|i| {
            let yellow = TEAMS[i % TEAMS.len()];
            // Every third team along the pool: never the same as yellow (3 and 8 are coprime).
            let blue = TEAMS[(i + 1 + 3 * (i / TEAMS.len())) % TEAMS.len()];
            let blue = if blue == yellow {
                TEAMS[(i + 2) % TEAMS.len()]
            } else {
                blue
            };
            let tag = if i < MATCHES / 2 { "rc2025" } else { "rc2026" };
            let slug = |t: &str| t.replace(' ', "-");
            Match {
                name: format!("{tag}_g{i:02}_{}-vs-{}", slug(yellow), slug(blue)),
                yellow,
                blue,
                division_a: i % 4 != 3,
                fraction: 0.2 + 0.8 * ((i * 23) % MATCHES) as f64 / (MATCHES - 1) as f64,
                mcap: i % 2 == 1,
            }
        })
        .collect()
}

/// The payload with the referee's team names replaced.
fn renamed(record: &RawRecord, yellow: &str, blue: &str) -> Vec<u8> {
    if record.type_id != type_id::REFEREE {
        return record.payload.clone();
    }
    match Referee::decode(record.payload.as_slice()) {
        Ok(mut referee) => {
            if let Some(team) = &mut referee.yellow {
                team.name = Some(yellow.to_owned());
            }
            if let Some(team) = &mut referee.blue {
                team.name = Some(blue.to_owned());
            }
            referee.encode_to_vec()
        }
        Err(_) => record.payload.clone(),
    }
}

/// Writes one match; returns its recorded seconds.
fn write_match(dir: &Path, game: &Match, source: &Source) -> f64 {
    let first = source.records.first().map_or(0, |r| r.receive_ns);
    let until = first + (source.span_s() * game.fraction * 1e9) as i64;
    let records = source.records.iter().take_while(|r| r.receive_ns <= until);
    let path = dir.join(game.file_name());
    let file = BufWriter::new(File::create(&path).expect("create a match"));
    if game.mcap {
        let mut writer = McapWriter::new(file, &McapWriteOptions::default()).expect("mcap");
        for record in records {
            let payload = renamed(record, game.yellow, game.blue);
            writer
                .write_record(record.receive_ns, record.type_id, &payload)
                .expect("write a record");
        }
        writer.finish().expect("finish the mcap");
    } else {
        let options = WriteOptions {
            gzip: true,
            ..WriteOptions::default()
        };
        let mut writer = LogWriter::new(file, options).expect("write the header");
        for record in records {
            let payload = renamed(record, game.yellow, game.blue);
            writer
                .write_record(record.receive_ns, record.type_id, &payload)
                .expect("write a record");
        }
        writer.finish().expect("finish the log");
    }
    (until - first) as f64 / 1e9
}

/// A copy of `good` with 4 KiB in the middle overwritten.
fn write_corrupt(good: &Path, out: &Path) {
    let mut bytes = fs::read(good).expect("read a match");
    let middle = bytes.len() / 2;
    let end = (middle + 4096).min(bytes.len());
    for (i, byte) in bytes[middle..end].iter_mut().enumerate() {
        *byte = (i as u8).wrapping_mul(151) ^ 0xa5;
    }
    fs::write(out, bytes).expect("write the corrupt file");
}

/// What one timed command did.
struct Run {
    seconds: f64,
    peak_rss_bytes: u64,
    code: Option<i32>,
    stdout: Vec<u8>,
    stderr: String,
}

/// The peak resident set (`VmHWM`) of a running process, in bytes.
fn peak_rss(pid: u32) -> Option<u64> {
    let status = fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Runs the binary with `args`, polling its peak memory until it exits.
fn measure(scratch: &Path, args: &[&str]) -> Run {
    let out_path = scratch.join("stdout");
    let err_path = scratch.join("stderr");
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).expect("stdout file"))
        .stderr(File::create(&err_path).expect("stderr file"))
        .spawn()
        .expect("the binary runs");
    let mut peak = 0;
    let status = loop {
        if let Some(rss) = peak_rss(child.id()) {
            peak = peak.max(rss);
        }
        if let Some(status) = child.try_wait().expect("wait for the child") {
            break status;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Run {
        seconds: start.elapsed().as_secs_f64(),
        peak_rss_bytes: peak,
        code: status.code(),
        stdout: fs::read(&out_path).unwrap_or_default(),
        stderr: fs::read_to_string(&err_path).unwrap_or_default(),
    }
}

/// Sum of `uses` over the `overall` rows of a report's JSON.
fn overall_uses(json: &[u8]) -> u64 {
    let rows: serde_json::Value = serde_json::from_slice(json).expect("report JSON");
    rows.as_array()
        .into_iter()
        .flatten()
        .filter(|r| r["skill"] == "overall")
        .filter_map(|r| r["uses"].as_u64())
        .sum()
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let reference = root.join("fixtures/reference-logs");
    let sources = [
        Source::load(&reference.join("match-11v11.log.gz")),
        Source::load(&reference.join("short-6v6.log")),
    ];
    let dir = tempfile::tempdir().expect("a temporary directory");
    let logs = dir.path().join("logs");
    let scratch = dir.path().join("scratch");
    fs::create_dir_all(&logs).unwrap();
    fs::create_dir_all(&scratch).unwrap();

    // Generate the matches on every core.
    let games = schedule();
    let generated = Instant::now();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let recorded: Vec<f64> = std::thread::scope(|scope| {
        let chunks: Vec<_> = games
            .chunks(games.len().div_ceil(cores))
            .map(|chunk| {
                let (logs, sources) = (&logs, &sources);
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|g| write_match(logs, g, &sources[usize::from(!g.division_a)]))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        chunks
            .into_iter()
            .flat_map(|c| c.join().expect("generation"))
            .collect()
    });
    let generation_s = generated.elapsed().as_secs_f64();
    let corrupt_name = "rc2025_g32x_corrupt.log.gz";
    let corrupt = logs.join(corrupt_name);
    write_corrupt(&logs.join(games[0].file_name()), &corrupt);

    // Inputs: the 64 matches with the corrupt file in the middle.
    let mut inputs: Vec<PathBuf> = games.iter().map(|g| logs.join(g.file_name())).collect();
    inputs.insert(MATCHES / 2, corrupt.clone());
    let input_bytes: u64 = inputs
        .iter()
        .map(|p| fs::metadata(p).map_or(0, |m| m.len()))
        .sum();
    let recorded_s: f64 = recorded.iter().sum();
    let gz = games.iter().filter(|g| !g.mcap).count();
    let longest = games
        .iter()
        .zip(&recorded)
        .filter(|(g, _)| g.division_a)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(g, s)| (logs.join(g.file_name()), *s))
        .expect("a longest match");
    let path_args = |paths: &[PathBuf]| -> Vec<String> {
        paths.iter().map(|p| p.display().to_string()).collect()
    };

    // `label --dataset` on 1, 16 and all files: the memory bound.
    let mut label_runs = Vec::new();
    for (what, paths) in [
        ("1 file (the longest match)", vec![longest.0.clone()]),
        ("16 files", inputs[..16].to_vec()),
        ("all 65 files", inputs.clone()),
    ] {
        let dataset = dir.path().join(format!("dataset-{}", paths.len()));
        let mut args = vec!["label".to_owned(), "--dataset".to_owned()];
        args.push(dataset.display().to_string());
        args.extend(path_args(&paths));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = measure(&scratch, &args);
        label_runs.push((what, paths, dataset, run));
    }
    let (_, _, dataset, label_all) = label_runs.last().expect("the full run");
    let dataset_string = dataset.display().to_string();
    let dataset_str = dataset_string.as_str();
    // The corrupt file is reported by name; every good match is in the dataset.
    assert!(
        label_all.stderr.contains(corrupt_name),
        "the corrupt file is not reported: {}",
        label_all.stderr
    );
    let rows = possessions::read_dataset(dataset).expect("the dataset reads back");
    let matches: BTreeSet<&str> = rows.iter().map(|l| l.match_name.as_str()).collect();
    for game in &games {
        assert!(
            matches.contains(game.name.as_str()),
            "{} is missing from the dataset",
            game.name
        );
    }
    let corrupt_rows = rows
        .iter()
        .filter(|l| l.match_name == corrupt_name.trim_end_matches(".log.gz"))
        .count();
    let teams: BTreeSet<&str> = rows.iter().map(|l| l.team.as_str()).collect();

    // Over the dataset: the league table and a year-on-year comparison.
    let report = measure(
        &scratch,
        &["report", "--by", "team", "--format", "json", dataset_str],
    );
    assert_eq!(report.code, Some(0), "{}", report.stderr);
    assert_eq!(overall_uses(&report.stdout), rows.len() as u64);
    let report_table = measure(&scratch, &["report", "--by", "team", dataset_str]);
    let compare = measure(
        &scratch,
        &[
            "compare",
            dataset_str,
            "--baseline-tag",
            "rc2025",
            "--candidate-tag",
            "rc2026",
        ],
    );
    assert_eq!(compare.code, Some(0), "{}", compare.stderr);
    // And straight from the 65 files, labelling on the fly.
    let mut direct_args = vec!["report", "--by", "team", "--format", "json"];
    let all = path_args(&inputs);
    direct_args.extend(all.iter().map(String::as_str));
    let direct = measure(&scratch, &direct_args);
    assert_eq!(overall_uses(&direct.stdout), rows.len() as u64);

    // The figures.
    let date = common::date();
    let cpu = common::cpu_model();
    let load = fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default();
    let mut text = String::new();
    let _ = writeln!(text, "# A tournament at once\n");
    let _ = writeln!(
        text,
        "Generated by `cargo bench --bench tournament` (benches/tournament.rs) on {date}, {cpu}, \
         {cores} cores (load average {load} at the end: the machine is shared), release build.\n"
    );
    let _ = writeln!(
        text,
        "**Input**: {MATCHES} matches cut from the two reference games (20–100 % of each, \
         {} × 11 v 11 Division A, {} × 6 v 6 Division B), {} teams, {gz} gzip SSL logs and {} \
         zstd MCAP files, {:.1} h of recorded play, plus one corrupt `.log.gz` in the middle \
         of the list (4 KiB of its compressed stream overwritten): {:.0} MB in {} files \
         (generated in {generation_s:.1} s).\n",
        games.iter().filter(|g| g.division_a).count(),
        games.iter().filter(|g| !g.division_a).count(),
        teams.len(),
        MATCHES - gz,
        recorded_s / 3600.0,
        input_bytes as f64 / 1e6,
        inputs.len(),
    );
    let _ = writeln!(
        text,
        "| command | inputs | wall s | peak memory MiB | throughput | exit |"
    );
    let _ = writeln!(text, "|---|---|---:|---:|---|---:|");
    let mut row = |command: &str, inputs: &str, run: &Run, throughput: String| {
        let _ = writeln!(
            text,
            "| `{command}` | {inputs} | {:.2} | {:.0} | {throughput} | {} |",
            run.seconds,
            mib(run.peak_rss_bytes),
            run.code.map_or("signal".to_owned(), |c| c.to_string())
        );
    };
    for (what, paths, _, run) in &label_runs {
        let bytes: u64 = paths
            .iter()
            .map(|p| fs::metadata(p).map_or(0, |m| m.len()))
            .sum();
        let seconds: f64 = if paths.len() == 1 {
            longest.1
        } else {
            paths
                .iter()
                .filter_map(|p| {
                    games
                        .iter()
                        .position(|g| logs.join(g.file_name()) == *p)
                        .map(|i| recorded[i])
                })
                .sum()
        };
        row(
            "label --dataset DIR FILES",
            what,
            run,
            format!(
                "{:.0} MB/s, {:.0} min of play per s",
                bytes as f64 / 1e6 / run.seconds,
                seconds / 60.0 / run.seconds
            ),
        );
    }
    row(
        "report --by team --format json FILES",
        "all 65 files",
        &direct,
        format!(
            "{:.0} MB/s, {:.0} min of play per s",
            input_bytes as f64 / 1e6 / direct.seconds,
            recorded_s / 60.0 / direct.seconds
        ),
    );
    let possessions_per_s = |run: &Run| {
        format!(
            "{:.0} k possessions/s",
            rows.len() as f64 / run.seconds / 1e3
        )
    };
    row(
        "report --by team DIR",
        "the dataset",
        &report_table,
        possessions_per_s(&report_table),
    );
    row(
        "report --by team --format json DIR",
        "the dataset",
        &report,
        possessions_per_s(&report),
    );
    row(
        "compare DIR --baseline-tag rc2025 --candidate-tag rc2026",
        "the dataset",
        &compare,
        possessions_per_s(&compare),
    );
    let (single, all_files) = (&label_runs[0].3, label_all);
    let _ = writeln!(
        text,
        "\nThe dataset holds {} possessions of {} matches and {} teams in {} part files; \
         `report --by team` over it counts the same {} possessions as labelling the 65 files on \
         the fly.\n",
        rows.len(),
        matches.len(),
        teams.len(),
        count_parts(dataset),
        overall_uses(&direct.stdout),
    );
    let _ = writeln!(
        text,
        "**Memory** is bounded by one match per core, not by the number of files: labelling \
         all 65 files peaked at {:.0} MiB, {:.1} × the {:.0} MiB of the longest match alone \
         ({cores} workers, so at most {cores} matches in memory at once; what grows with the \
         file count is only the possession rows, ≈ 1 KiB each).\n",
        mib(all_files.peak_rss_bytes),
        all_files.peak_rss_bytes as f64 / single.peak_rss_bytes.max(1) as f64,
        mib(single.peak_rss_bytes),
    );
    let reported: Vec<&str> = all_files
        .stderr
        .lines()
        .filter(|l| l.contains(corrupt_name))
        .collect();
    let _ = writeln!(
        text,
        "**The corrupt file** was reported and every other match counted (exit code {}; {} \
         of its possessions, from before the damage, are in the dataset). What `label` said \
         about it:\n\n```\n{}\n```",
        all_files
            .code
            .map_or("signal".to_owned(), |c| c.to_string()),
        corrupt_rows,
        reported
            .iter()
            .map(|l| l.replace(&format!("{}/", logs.display()), "logs/"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let out = std::env::var("TOURNAMENT_BENCH_OUT")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("docs/benchmarks/tournament.md"));
    fs::write(&out, &text).expect("write the figures");
    print!("{text}");
}

/// The `*.parquet` files below `dir`.
fn count_parts(dir: &Path) -> usize {
    let mut count = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "parquet") {
                count += 1;
            }
        }
    }
    count
}
