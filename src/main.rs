//! The `ssl-skills` binary: parses arguments and hands over to [`ssl_skills::cli`].
//!
//! Decoding a log allocates a few small buffers per message (the packet, its robot lists);
//! mimalloc serves those faster than the system allocator (`docs/benchmarks/reader.md`).

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    ssl_skills::cli::main()
}
