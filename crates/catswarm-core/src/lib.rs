//! catswarm: multi-robot path planning after Jalil & Abdulhassan's hybrid of an improved
//! Artificial Potential Field and a modified Cat Swarm Algorithm.
//!
//! The library does no I/O (the CLI reads and writes files). Its folders follow the way the data
//! goes: a scenario is validated, its workspace prepared, each robot's path planned offline, the
//! fleet driven step by step online, the run verified and reported.
//!
//! | module | the paper | what it does |
//! | --- | --- | --- |
//! | [`scenario`] | — | scenario files, validated once into types that hold no bad value |
//! | [`mapf`] | — | MovingAI `.map` and `.scen` text formats |
//! | [`limits`] | — | how large an input may be (file sizes, names, agents) |
//! | [`geometry`] | — | points, shapes, each distance test once; the planners' tolerances |
//! | [`grid`] | — | a flat row-major grid |
//! | [`workspace`] | Alg. 1 step 1 | the prepared (spherical) workspace and planning grid, read by both phases |
//! | [`offline`] | Alg. 1 | the offline phase, per robot |
//! | ↳ [`offline::apf`] | Alg. 1 steps 2, 5; eq. 1–8 | potential field, force, gradient descent with local-minimum detection |
//! | ↳ [`offline::astar`] | Alg. 1 step 7 | A* on the planning grid; the distance field (seek-mode fitness, eq. 12) |
//! | ↳ [`offline::bspline`] | Alg. 1 step 7 | clamped uniform cubic B-spline |
//! | [`online`] | III.2, Alg. 2–4 | the online phase, step by step, safe by construction |
//! | ↳ [`online::obstacles`] | III.2.A | moving blocks that turn at walls, obstacles and each other |
//! | ↳ [`online::detect`] | Alg. 2–3, eq. 9 | distance classes through a spatial hash |
//! | ↳ [`online::csa`] | Alg. 4, eq. 10–15 | mixture ratio, seek copies, tie-break |
//! | ↳ [`online::navigate`] | eq. 12, step 6.6 | distance-to-goal fields: seek fitness and replanning |
//! | ↳ [`online::deadlock`] | beyond the paper | stall detection, back-off with priority inheritance |
//! | ↳ [`online::escape`] | beyond the paper | getting out of a block's foreseen way |
//! | ↳ [`online::joint`] | beyond the paper | a short joint replan of two robots in each other's way |
//! | [`lacam`] | beyond the paper | the fleet's joint plan on a grid map: LaCAM over PIBT (grid and geometry only) |
//! | [`run`] | — | what the online phase produced: positions and modes per step |
//! | [`verify`] | — | the independent verifier of the contract's rules |
//! | [`solution`] | — | mapf-visualizer's `solution.txt` (LaCAM3's step lines): written from a run, read for the verifier |
//! | [`report`] | Table 1 | `report.json` and `trajectories.csv` as data (the CLI writes them) |
//! | [`bench`] | — | benchmark suites on MovingAI maps: instances, deadline, results tables |
#![forbid(unsafe_code)]

// Leaves first, then the phases in the order the data goes through them.
pub mod geometry;
pub mod grid;
pub mod limits;
pub mod mapf;
pub mod scenario;
pub mod workspace;

pub mod offline;
pub mod online;

pub mod lacam;

pub mod run;
pub mod verify;

pub mod report;
pub mod solution;

pub mod bench;

pub use geometry::Point;
pub use scenario::Scenario;
pub use workspace::Workspace;
