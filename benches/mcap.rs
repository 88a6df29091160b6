//! MCAP read throughput beside the SSL-log reader on the same content: the records of the
//! reference game `match-11v11.log.gz` (315 435 messages: vision, legacy vision, referee,
//! tracker) written at run time with our own writers as a plain `.log`, a `.log.gz`, an MCAP with
//! zstd chunks (what `convert` writes) and one with lz4 chunks. Each benchmark opens the file
//! through `open()` (MCAP files are read into memory) and reads every record, then also decodes every
//! payload. Throughput is counted in payload bytes, identical for every format.
//!
//! The two ROS 2 sample recordings (`fixtures/ros2/`) are read the same way, counted in
//! messages per second: CDR decoding and the mapping to protobuf records are what they add.
//!
//! Run with `cargo bench --bench mcap`; figures go to `docs/benchmarks/mcap.md`.

use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ssl_skills::input::mcap_writer::{McapWriteOptions, McapWriter};
use ssl_skills::input::{LogWriter, MessageStream, OpenOptions, WriteOptions, open};

fn reference() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/reference-logs/match-11v11.log.gz")
}

/// The reference game's records, without an index.
fn records() -> Vec<(i64, i32, Vec<u8>)> {
    let mut stream = open(&reference(), OpenOptions::default()).expect("reference log");
    std::iter::from_fn(|| stream.next_record())
        .filter(|r| r.type_id != 6)
        .map(|r| (r.receive_ns, r.type_id, r.payload))
        .collect()
}

fn write_log(path: &Path, records: &[(i64, i32, Vec<u8>)], gzip: bool) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let options = WriteOptions { gzip, index: false };
    let mut writer = LogWriter::new(file, options).unwrap();
    for (t, type_id, payload) in records {
        writer.write_record(*t, *type_id, payload).unwrap();
    }
    writer.finish().unwrap();
}

fn write_mcap(path: &Path, records: &[(i64, i32, Vec<u8>)], compression: mcap::Compression) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let options = McapWriteOptions {
        compression: Some(compression),
        ..McapWriteOptions::default()
    };
    let mut writer = McapWriter::new(file, &options).unwrap();
    for (t, type_id, payload) in records {
        writer.write_record(*t, *type_id, payload).unwrap();
    }
    writer.finish().unwrap();
}

fn count_records(path: &Path) -> u64 {
    let mut stream = open(path, OpenOptions::default()).unwrap();
    let mut n = 0;
    while let Some(record) = stream.next_record() {
        std::hint::black_box(&record);
        n += 1;
    }
    n
}

fn count_messages(path: &Path) -> usize {
    MessageStream::new(open(path, OpenOptions::default()).unwrap()).count()
}

fn bench(c: &mut Criterion) {
    let records = records();
    let payload_bytes: u64 = records.iter().map(|r| r.2.len() as u64).sum();
    let dir = tempfile::tempdir().unwrap();
    let inputs = [
        ("log", dir.path().join("game.log")),
        ("log.gz", dir.path().join("game.log.gz")),
        ("mcap-zstd", dir.path().join("game-zstd.mcap")),
        ("mcap-lz4", dir.path().join("game-lz4.mcap")),
    ];
    write_log(&inputs[0].1, &records, false);
    write_log(&inputs[1].1, &records, true);
    write_mcap(&inputs[2].1, &records, mcap::Compression::Zstd);
    write_mcap(&inputs[3].1, &records, mcap::Compression::Lz4);
    for (name, path) in &inputs {
        let size = std::fs::metadata(path).unwrap().len();
        eprintln!(
            "{name}: {size} bytes on disk, {} messages, {payload_bytes} payload bytes",
            records.len()
        );
    }

    let mut group = c.benchmark_group("records");
    group
        .sample_size(10)
        .throughput(Throughput::Bytes(payload_bytes));
    for (name, path) in &inputs {
        group.bench_function(*name, |b| b.iter(|| count_records(path)));
    }
    group.finish();

    let mut group = c.benchmark_group("decoded");
    group
        .sample_size(10)
        .throughput(Throughput::Bytes(payload_bytes));
    for (name, path) in [&inputs[0], &inputs[2]] {
        group.bench_function(*name, |b| b.iter(|| count_messages(path)));
    }
    group.finish();

    // ROS 2 recordings: CDR decoding and the mapping to protobuf records, then the same
    // protobuf decoding as above. Throughput in messages.
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/ros2");
    for (name, file) in [
        ("ros2-ateam", "ateam-match-11v11-60s.mcap"),
        ("ros2-consai", "consai-short-6v6.mcap"),
    ] {
        let path = fixtures.join(file);
        let messages = count_records(&path);
        eprintln!("{name}: {messages} messages");
        let mut group = c.benchmark_group(name);
        group
            .sample_size(10)
            .throughput(Throughput::Elements(messages));
        group.bench_function("records", |b| b.iter(|| count_records(&path)));
        group.bench_function("decoded", |b| b.iter(|| count_messages(&path)));
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
