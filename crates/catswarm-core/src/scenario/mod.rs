//! Scenarios: the file as written ([`file`]), its validation ([`Scenario::load`]), and the
//! validated types that the planner takes. A `Scenario` only comes out of validation, so the
//! planner never meets a NaN, a negative radius or a robot inside a wall.

mod error;
pub mod file;
mod validate;
mod world;

use std::sync::Arc;

pub use error::InputError;
pub use world::{Boundary, World};

use crate::geometry::Point;
use crate::mapf::GridMap;

/// The paper's 12-robot scenario (Table 1), built into the library and the binary.
pub const PAPER_TOML: &str = include_str!("../../../../scenarios/paper.toml");

/// How a scenario file is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Toml,
    Json,
}

impl Format {
    /// `.json` files are JSON, everything else TOML.
    pub fn from_path(path: &str) -> Format {
        if path.to_ascii_lowercase().ends_with(".json") {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

/// A scenario's text and how to name it in messages.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// The path as the user gave it (used in every message).
    pub path: &'a str,
    /// The default scenario name: the file's stem.
    pub stem: &'a str,
    pub text: &'a str,
    pub format: Format,
}

/// Reads a file named relative to the scenario (a map or a `.scen`): returns the path to show in
/// messages and the text, or why it could not be read. The library does no I/O of its own.
pub type Resolver<'r> = dyn FnMut(&str) -> Result<(String, String), String> + 'r;

/// A point robot with its task.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub name: String,
    pub start: Point,
    pub goal: Point,
    /// The benchmark's optimal 8-connected length, for robots read from a `.scen`.
    pub optimal_length: Option<f64>,
}

/// An axis-aligned block that moves on its own (Section III.2.A).
#[derive(Debug, Clone, PartialEq)]
pub struct MovingBlock {
    pub name: String,
    /// The reference point: the block's centre.
    pub center: Point,
    /// Width and height.
    pub size: Point,
    /// Displacement per step.
    pub velocity: Point,
}

/// APF parameters (eq. 1–8); defaults are the paper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfParams {
    /// ζ, the attractive scale (eq. 1, 5).
    pub zeta: f64,
    /// d*goal, where the attractive potential turns from quadratic to conic (eq. 1, 5).
    pub d_goal: f64,
    /// η, the repulsive scale (eq. 2, 6).
    pub eta: f64,
    /// Q*, the obstacles' range of influence (eq. 2, 6).
    pub q_star: f64,
}

impl Default for ApfParams {
    fn default() -> Self {
        ApfParams {
            zeta: 0.5,
            d_goal: 15.0,
            eta: 1.0,
            q_star: 1.0,
        }
    }
}

/// Cat swarm parameters (Algorithm 4, eq. 10–17); defaults are the paper's (section IV: SMP 8,
/// SRD 1, MR 0.4; CDC 2 for its eight directions), except SPC, which the paper never sets: `true`
/// by default for the catswarm and reactive methods, `false` for `method = "paper"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsaParams {
    /// MR: the share of robots in seek mode (eq. 10), in [0, 1].
    pub mixture_ratio: f64,
    /// SMP: copies made in seek mode.
    pub smp: u32,
    /// SRD: how far a copy lies from the robot, in planning-grid cells.
    pub srd: f64,
    /// CDC: how many dimensions a copy changes (1 or 2).
    pub cdc: u32,
    /// SPC: the present position is one of the candidates.
    pub spc: bool,
    /// Eq. 10–11's `n`: every robot (the paper) or the robots not yet home.
    pub count: SeekCount,
    /// Eq. 12's fitness of a seek copy: its path's number of points (the paper) or its length.
    pub fitness: Fitness,
}

impl Default for CsaParams {
    /// catswarm's: the paper's values, SPC on, `n` the robots not yet home, fitness by length.
    fn default() -> Self {
        CsaParams {
            mixture_ratio: 0.4,
            smp: 8,
            srd: 1.0,
            cdc: 2,
            spc: true,
            count: SeekCount::Moving,
            fitness: Fitness::Length,
        }
    }
}

impl CsaParams {
    /// The defaults for a method: `Method::Paper` follows the paper on SPC (off: never set by
    /// it), eq. 10's `n` (every robot) and eq. 12 (points); the others are [`Default`].
    pub fn for_method(method: Method) -> CsaParams {
        match method {
            Method::Paper => CsaParams {
                spc: false,
                count: SeekCount::All,
                fitness: Fitness::Points,
                ..CsaParams::default()
            },
            Method::Catswarm | Method::Reactive => CsaParams::default(),
        }
    }
}

/// Which robots eq. 10–11 count (`[csa] count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SeekCount {
    /// `"all"`: every robot, as the paper writes it (robots home take track slots).
    All,
    /// `"moving"`: the robots not yet home, so the last robots moving keep a seek share.
    Moving,
}

impl SeekCount {
    /// The name in a scenario file, or `None`.
    pub fn parse(name: &str) -> Option<SeekCount> {
        match name {
            "all" => Some(SeekCount::All),
            "moving" => Some(SeekCount::Moving),
            _ => None,
        }
    }
}

/// How eq. 12 scores a seek copy's path to the goal (`[csa] fitness`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fitness {
    /// `"points"`: its number of points, as the paper writes it (a diagonal move counts 1).
    Points,
    /// `"length"`: its length (a diagonal move counts √2).
    Length,
}

impl Fitness {
    /// The name in a scenario file, or `None`.
    pub fn parse(name: &str) -> Option<Fitness> {
        match name {
            "points" => Some(Fitness::Points),
            "length" => Some(Fitness::Length),
            _ => None,
        }
    }
}

/// Simulation limits and safety distances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    pub max_steps: u32,
    pub robot_separation: f64,
    pub obstacle_clearance: f64,
    /// 8 (default: the paper's eight directions) or 4 (the MAPF benchmark's moves).
    pub moves: u8,
    /// `Method::Catswarm` (default): the paper's online phase with what catswarm adds beyond it;
    /// `Method::Reactive`: the same without the fleet's joint plan; `Method::Paper`: the paper's
    /// alone.
    pub method: Method,
}

/// Which online phase runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// [`Method::Reactive`], and on a grid map first a joint plan of the whole fleet
    /// ([`crate::lacam`]), followed while the blocks leave it clear (docs/method.md).
    Catswarm,
    /// The paper's Algorithms 2–4 with the safety-by-construction order of decisions, plus the
    /// blocks' foresight and escape, pushes, back-off and joint replans of two robots.
    Reactive,
    /// The paper's Algorithms 2–4 only (robots see the blocks' next positions, no deadlock
    /// handling), still checked move by move: to compare with, as the paper describes it.
    Paper,
}

impl Method {
    /// Every method, as a message lists them.
    pub const NAMES: &'static str = "catswarm, reactive or paper";

    /// The scenario file's spelling (`sim.method`).
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Catswarm => "catswarm",
            Method::Reactive => "reactive",
            Method::Paper => "paper",
        }
    }

    /// Reads the scenario file's spelling.
    pub fn parse(s: &str) -> Option<Method> {
        match s {
            "catswarm" => Some(Method::Catswarm),
            "reactive" => Some(Method::Reactive),
            "paper" => Some(Method::Paper),
            _ => None,
        }
    }
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            max_steps: 2000,
            robot_separation: 1.0,
            obstacle_clearance: 0.5,
            moves: 8,
            method: Method::Catswarm,
        }
    }
}

/// A validated scenario. Build it with [`Scenario::load`].
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub world: World,
    pub moving: Vec<MovingBlock>,
    pub robots: Vec<Robot>,
    pub apf: ApfParams,
    pub csa: CsaParams,
    pub sim: SimParams,
    /// What validation noticed but accepted (a `.scen` naming another map file of the same
    /// size): the CLI prints each on stderr.
    pub warnings: Vec<String>,
}

impl Scenario {
    /// Parses and validates a scenario; `resolve` reads the map and `.scen` files it names.
    ///
    /// # Example
    /// ```
    /// use catswarm_core::scenario::{Format, Scenario, Source};
    /// let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n[[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n";
    /// let src = Source { path: "s.toml", stem: "s", text, format: Format::Toml };
    /// let sc = Scenario::load(src, &mut |_| Err("no files".into())).unwrap();
    /// assert_eq!(sc.robots[0].name, "R1");
    /// assert_eq!(sc.apf.zeta, 0.5);
    /// ```
    pub fn load(source: Source<'_>, resolve: &mut Resolver<'_>) -> Result<Scenario, InputError> {
        validate::load(source, resolve)
    }

    /// The paper's built-in scenario.
    pub fn paper() -> Scenario {
        let src = Source {
            path: "scenarios/paper.toml",
            stem: "paper",
            text: PAPER_TOML,
            format: Format::Toml,
        };
        Scenario::load(
            src,
            &mut |_| Err("the paper scenario names no files".into()),
        )
        .expect("the built-in paper scenario is valid")
    }

    /// The map, if the scenario is on one.
    pub fn map(&self) -> Option<&Arc<GridMap>> {
        self.world.map.as_ref()
    }
}
