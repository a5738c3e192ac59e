//! The arguments the `campaign` and `airspace` commands share, defined
//! once: a path, `--out DIR`, `--threads N`, `--shard K/N`, `--resume`,
//! the `merge DIR... --out DIR` subcommand, and reading its folders back.

use clap::{Arg, ArgAction, ArgMatches, Command};
use std::path::PathBuf;

/// A path argument.
pub fn path(id: &'static str, help: &'static str) -> Arg {
    Arg::new(id)
        .help(help)
        .value_parser(clap::value_parser!(PathBuf))
}

/// `--out DIR`, required.
pub fn out() -> Arg {
    path("out", "Output folder")
        .long("out")
        .value_name("DIR")
        .required(true)
}

/// `--threads N`.
pub fn threads() -> Arg {
    Arg::new("threads")
        .long("threads")
        .help("Worker threads, 1 to 1024 (default: one per core)")
        .value_name("N")
        .value_parser(clap::value_parser!(u16).range(1..=1024))
}

/// `--shard K/N`, with its help line.
pub fn shard(help: &'static str) -> Arg {
    Arg::new("shard").long("shard").help(help).value_name("K/N")
}

/// `--resume`.
pub fn resume(help: &'static str) -> Arg {
    Arg::new("resume")
        .long("resume")
        .help(help)
        .action(ArgAction::SetTrue)
}

/// `merge DIR... --out DIR`.
pub fn merge(about: &'static str) -> Command {
    Command::new("merge")
        .about(about)
        .arg(
            path("dirs", "The shards' folders")
                .value_name("DIR")
                .num_args(1..)
                .required(true),
        )
        .arg(out())
}

/// The folders of a `merge` or `status`.
pub fn dirs(m: &ArgMatches) -> Vec<PathBuf> {
    m.get_many::<PathBuf>("dirs")
        .map(|v| v.cloned().collect())
        .unwrap_or_default()
}
