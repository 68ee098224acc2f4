//! catswarm: multi-robot path planning after Jalil & Abdulhassan's hybrid of an improved
//! Artificial Potential Field and a modified Cat Swarm Algorithm.
//!
//! One module per phase of the method; the library does no I/O (the CLI reads and writes files).
//!
//! | module | the paper | what it does |
//! | --- | --- | --- |
//! | [`scenario`] | — | scenario files, validated once into types that hold no bad value |
//! | [`mapf`] | — | MovingAI `.map` and `.scen` text formats |
//! | [`limits`] | — | how large an input may be (file sizes, names, agents) |
//! | [`geometry`] | — | points, shapes, each distance test once |
//! | [`workspace`] | Alg. 1 step 1 | the prepared (spherical) workspace and planning grid |
//! | [`apf`] | Alg. 1 steps 2, 5; eq. 1–8 | potential field, force, gradient descent with local-minimum detection |
//! | [`astar`] | Alg. 1 step 7 | A* on the planning grid; the distance field (seek-mode fitness, eq. 12) |
//! | [`bspline`] | Alg. 1 step 7 | clamped uniform cubic B-spline |
//! | [`offline`] | Alg. 1 | the offline phase: APF, A* completion from SS, smoothing, resampling |
//! | [`obstacles`] | III.2.A | moving blocks that turn at walls, obstacles and each other |
//! | [`detect`] | Alg. 2–3, eq. 9 | distance classes through a spatial hash |
//! | [`csa`] | Alg. 4, eq. 10–15 | mixture ratio, seek copies, tie-break |
//! | [`navigate`] | eq. 12, step 6.6 | distance-to-goal fields: seek fitness and replanning |
//! | [`sim`] | Alg. 4, eq. 16–17 | the step-by-step online phase, safe by construction |
//! | [`deadlock`] | beyond the paper | stall detection, back-off with priority inheritance |
//! | [`escape`] | beyond the paper | getting out of a block's foreseen way |
//! | [`joint`] | beyond the paper | a short joint replan of two robots in each other's way |
//! | [`lacam`] | beyond the paper | the fleet's joint plan on a grid map: LaCAM over PIBT, complete |
//! | [`verify`] | — | the independent verifier of the contract's rules |
//! | [`report`] | Table 1 | `report.json` and `trajectories.csv` as data (the CLI writes them) |
//! | [`bench`] | — | benchmark suites on MovingAI maps: instances, deadline, results tables, figure |
#![forbid(unsafe_code)]

pub mod apf;
pub mod astar;
pub mod bench;
pub mod bspline;
pub mod geometry;
pub mod grid;
pub mod limits;
pub mod mapf;
pub mod scenario;
pub mod workspace;

pub use geometry::Point;
pub use scenario::Scenario;
pub use workspace::Workspace;
pub mod csa;
pub mod deadlock;
pub mod detect;
pub mod escape;
pub mod joint;
pub mod lacam;
pub mod navigate;
pub mod obstacles;
pub mod offline;
pub mod report;
pub mod run;
pub mod sim;
pub mod verify;
