//! Compiles our own `.proto` files in `proto/` with the pure-Rust `protox` compiler (so a fresh
//! machine needs no system `protoc`), generates prost types from them, and keeps the encoded
//! `FileDescriptorSet`: the MCAP writer embeds it as channel schema data and `dump` uses it to
//! print messages with their protobuf field names. Also names the git commit the binary is built
//! from (`SSL_SKILLS_GIT_COMMIT`, shown by `--version`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::{env, fs};

/// Runs git in the manifest directory; its trimmed output when it succeeds.
fn git(args: &[&str]) -> Option<String> {
    let output = Command::new("git").args(args).output().ok()?;
    output
        .status
        .success()
        .then(|| String::from_utf8_lossy(&output.stdout).trim().to_owned())
}

/// The commit being built (`git rev-parse --short=12 HEAD`), or `unknown commit` outside a git
/// checkout (a source tarball, `cargo install` from a registry) or without git. Asks cargo to
/// rerun this script when HEAD moves: HEAD itself (a checkout), the branch it points at (a
/// commit) and `packed-refs`, each only if it exists (a missing path would rerun every build).
fn git_commit() -> String {
    let watch = |path: &Path| {
        if path.exists() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    };
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        watch(&Path::new(&git_dir).join("HEAD"));
    }
    if let Some(common) = git(&["rev-parse", "--path-format=absolute", "--git-common-dir"]) {
        let common = Path::new(&common);
        watch(&common.join("packed-refs"));
        if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch(&common.join(branch));
        }
    }
    git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown commit".to_owned())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut files: Vec<PathBuf> = fs::read_dir("proto")?
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "proto"))
        .collect();
    files.sort();
    println!("cargo:rustc-env=SSL_SKILLS_GIT_COMMIT={}", git_commit());
    println!("cargo:rerun-if-changed=proto");
    for file in &files {
        println!("cargo:rerun-if-changed={}", file.display());
    }

    let descriptors = protox::compile(&files, ["proto"])?;
    let out_dir = PathBuf::from(env::var("OUT_DIR")?);
    fs::write(
        out_dir.join("ssl_descriptor_set.bin"),
        prost::Message::encode_to_vec(&descriptors),
    )?;

    prost_build::Config::new()
        .out_dir(&out_dir)
        .compile_fds(descriptors)?;
    Ok(())
}
