//! `catswarm`: the command line (CONTRACT.md). It parses arguments, reads and writes files and
//! wires the core's phases together; every algorithm lives in `catswarm-core`.

mod args;
mod bench;
mod commands;
mod figures;
mod input;
mod interrupt;
mod output;
mod progress;
mod table;

use std::process::ExitCode;

use clap::Parser;

/// An input that cannot be used: the message (`FILE[:LINE]: field: problem; fix`), exit 2.
#[derive(Debug)]
pub struct Fatal(pub String);

/// How a finished command went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Exit 0: every robot reached its goal and no violation was found.
    Success,
    /// Exit 1: finished, but some robot did not arrive or a violation was found.
    Incomplete,
    /// Exit 130: Ctrl-C stopped it; what was done is written, marked as interrupted.
    Interrupted,
}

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
