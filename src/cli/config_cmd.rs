//! `ssl-skills config`: prints the configuration as TOML — with `--default` the built-in
//! defaults, otherwise what `--config FILE` gives (defaults filled in) — each setting under a
//! comment with its meaning, unit, default and source, so a user can start a file of their own
//! from it.

use std::io::Write as _;

use clap::Args;

use super::{Context, Outcome};
use crate::config::Config;

#[derive(Debug, Args)]
pub(super) struct ConfigArgs {
    /// Print the built-in defaults, ignoring `--config`.
    #[arg(long)]
    default: bool,
}

pub(super) fn run(context: &Context, args: &ConfigArgs) -> anyhow::Result<Outcome> {
    let config = if args.default {
        Config::default()
    } else {
        context.config.clone()
    };
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(config.to_documented_toml()?.as_bytes())?;
    Ok(Outcome::Success)
}
