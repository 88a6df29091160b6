//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// A file in `fixtures/`.
pub fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
}

/// A reference log or its truth file.
pub fn reference(name: &str) -> PathBuf {
    fixture("reference-logs").join(name)
}

/// Runs the `ssl-skills` binary.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ssl-skills"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The exit code of a finished process.
pub fn code(output: &Output) -> i32 {
    output.status.code().expect("exited normally")
}
