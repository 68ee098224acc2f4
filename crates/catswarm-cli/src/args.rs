//! The command line as clap sees it (CONTRACT.md, "Command line").

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Multi-robot path planning: an improved artificial potential field with A* and B-splines
/// offline, a modified cat swarm algorithm online, and an independent verifier.
///
/// Exit status: 0 every robot reached its goal and the verifier found no violation; 1 the run
/// finished but not so (the outputs say why); 2 the input cannot be used (nothing is written).
#[derive(Debug, Parser)]
#[command(name = "catswarm", version)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the paper's 12-robot scenario (built in; also scenarios/paper.toml)
    Demo(RunOpts),
    /// Run a scenario file (.toml, or .json with the same fields): offline phase, online phase,
    /// verification, report.json and trajectories.csv
    Run {
        /// The scenario file
        scenario: PathBuf,
        #[command(flatten)]
        opts: RunOpts,
    },
    /// The offline phase only (APF, A* completion, B-spline): writes report.json with the paths
    Plan {
        /// The scenario file
        scenario: PathBuf,
        #[command(flatten)]
        out: OutOpts,
    },
    /// Re-check DIR/trajectories.csv against the scenario; print each violation
    Verify {
        /// The scenario file the run was made from
        scenario: PathBuf,
        /// The folder holding trajectories.csv
        dir: PathBuf,
    },
}

#[derive(Debug, Args)]
pub struct RunOpts {
    #[command(flatten)]
    pub out: OutOpts,
    /// Override the scenario's seed
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Do not write the figures (paths.svg, field.svg, replay.gif, replay.html)
    #[arg(long)]
    pub no_figures: bool,
    /// The robot whose goal field.svg and replay.html show the potential field for
    /// (default: the first robot)
    #[arg(long, value_name = "NAME")]
    pub field_robot: Option<String>,
}

#[derive(Debug, Args)]
pub struct OutOpts {
    /// Where to write the outputs (created when the input is valid)
    #[arg(long, value_name = "DIR", default_value = "catswarm-out")]
    pub out: PathBuf,
    /// Write 0.0 for every *_seconds field of report.json, so that two runs with the same seed
    /// write byte-identical files (the timings still print on stdout)
    #[arg(long)]
    pub reproducible: bool,
}
