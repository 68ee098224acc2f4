//! catswarm: multi-robot path planning after Jalil & Abdulhassan's hybrid of an improved
//! Artificial Potential Field and a modified Cat Swarm Algorithm.
//!
//! One module per phase of the method; the library does no I/O (the CLI reads and writes files).
//!
//! | module | the paper | what it does |
//! | --- | --- | --- |
//! | [`scenario`] | — | scenario files, validated once into types that hold no bad value |
//! | [`mapf`] | — | MovingAI `.map` and `.scen` text formats |
//! | [`geometry`] | — | points, shapes, each distance test once |
//! | [`workspace`] | Alg. 1 step 1 | the prepared (spherical) workspace and planning grid |
//! | [`report`] | Table 1 | `report.json` and `trajectories.csv` as data (the CLI writes them) |
#![forbid(unsafe_code)]

pub mod geometry;
pub mod grid;
pub mod mapf;
pub mod scenario;
pub mod workspace;

pub use geometry::Point;
pub use scenario::Scenario;
pub use workspace::Workspace;
pub mod csa;
pub mod deadlock;
pub mod detect;
pub mod navigate;
pub mod obstacles;
pub mod offline;
pub mod report;
pub mod run;
pub mod sim;
pub mod verify;
