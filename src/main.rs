//! The `ssl-skills` binary: parses arguments and hands over to [`ssl_skills::cli`].

fn main() -> std::process::ExitCode {
    ssl_skills::cli::main()
}
