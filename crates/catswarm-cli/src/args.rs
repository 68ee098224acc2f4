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
    /// Run a benchmark suite of MovingAI instances (maps x robots x moving blocks x move rules x
    /// .scen files x seeds) in parallel; write results.csv, summary.md, scaling.svg (and
    /// blocks.svg when the suite varies the blocks)
    Bench(Box<BenchOpts>),
    /// Re-check DIR/trajectories.csv (or a trajectories.csv, or a MAPF solution file such as
    /// LaCAM3's result.txt) against the scenario; print each violation
    Verify {
        /// The scenario file the run (or the MAPF solver) was given
        scenario: PathBuf,
        /// The folder holding trajectories.csv, or a file: trajectories.csv or a solution with
        /// `t:(x,y),(x,y),...,` lines (mapf-visualizer's format; `key=value` header lines skipped)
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

/// `catswarm bench SUITE.toml` or `catswarm bench --map NAME --robots 25,50 ...`.
#[derive(Debug, Args)]
pub struct BenchOpts {
    /// The suite file (TOML: [[maps]] entries with name and robots, axes blocks, moves, scen,
    /// scen_kind, seeds, max_steps, time_limit); or leave it out and give --map and the axes
    #[arg(value_name = "SUITE.toml", required_unless_present = "map")]
    pub suite: Option<PathBuf>,
    /// The MovingAI folder holding {map}.map and {map}-{kind}-{k}.scen [default: $CATSWARM_DATA, else ../shared/data/mapf when it exists]
    #[arg(long, value_name = "DIR")]
    pub data: Option<PathBuf>,
    /// Where to write results.csv, summary.md, scaling.svg and blocks.svg
    #[arg(long, value_name = "DIR", default_value = "catswarm-bench")]
    pub out: PathBuf,
    /// Seconds per instance before it is stopped and recorded as `timeout` [default: the suite's
    /// time_limit, else 10]
    #[arg(long, value_name = "SECONDS")]
    pub time_limit: Option<f64>,
    /// Instances run at a time [default: the number of cores]
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Map names, without .map (comma-separated or repeated), instead of a suite file
    #[arg(
        long,
        value_name = "NAME",
        value_delimiter = ',',
        conflicts_with = "suite"
    )]
    pub map: Vec<String>,
    /// Robot counts, e.g. 25,50 or 25-30 (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub robots: Option<String>,
    /// Numbers of moving blocks [default: 0] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub blocks: Option<String>,
    /// Move rules, 8 and/or 4 [default: 8] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub moves: Option<String>,
    /// Online phases: catswarm, reactive and/or paper [default: catswarm] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub method: Option<String>,
    /// Robot separations in cells, e.g. 0.7,1.0 [default: 0.7, MAPF's rules] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub separation: Option<String>,
    /// .scen file numbers, e.g. 1-5 [default: 1] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub scen: Option<String>,
    /// .scen kind: random or even [default: random] (with --map)
    #[arg(long, value_name = "KIND", requires = "map")]
    pub scen_kind: Option<String>,
    /// Seeds [default: 1] (with --map)
    #[arg(long, value_name = "LIST", requires = "map")]
    pub seeds: Option<String>,
    /// Steps per run [default: the scenario default] (with --map)
    #[arg(long, value_name = "N", requires = "map")]
    pub max_steps: Option<u32>,
    /// Also write each instance's scenario file into DIR (its name with `/` as `_`, the map and
    /// .scen by absolute path), so that any row can be run again alone with `catswarm run`
    #[arg(long, value_name = "DIR")]
    pub scenarios: Option<PathBuf>,
}
