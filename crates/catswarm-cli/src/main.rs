//! `catswarm`: the command line (CONTRACT.md). It parses arguments and hands the command to the
//! library (`lib.rs`), which reads and writes files and wires the core's phases together; every
//! algorithm lives in `catswarm-core`.

use std::process::ExitCode;

use catswarm_cli::{args, commands, interrupt, Fatal, Outcome};
use clap::Parser;

fn main() -> ExitCode {
    // Clap prints its own usage errors and exits 2 (0 for --help and --version).
    let cli = args::Cli::parse();
    interrupt::install();
    match commands::dispatch(cli.command) {
        Ok(Outcome::Success) => ExitCode::SUCCESS,
        Ok(Outcome::Incomplete) => ExitCode::from(1),
        Ok(Outcome::Interrupted) => ExitCode::from(interrupt::EXIT),
        Err(Fatal(msg)) => {
            eprintln!("catswarm: error: {msg}");
            ExitCode::from(2)
        }
    }
}
