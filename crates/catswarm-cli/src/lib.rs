//! The library behind the `catswarm` command line (CONTRACT.md): reading scenario files, running
//! the core's phases and writing the output files. The binary (`main.rs`) and the Python module
//! (`crates/catswarm-py`) both call it, so `Run.save` in Python writes what `catswarm run` writes.
//! Every algorithm lives in `catswarm-core`.

pub mod args;
pub mod bench;
pub mod commands;
pub mod figures;
pub mod input;
pub mod interrupt;
pub mod output;
pub mod pipeline;
pub mod progress;
pub mod table;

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
