//! catswarm's figures, after the paper's Figures 1–7. Pure: every function takes the run's data
//! and returns the file's contents (`String` for SVG and HTML, bytes for the GIF); the CLI writes
//! them.
//!
//! | function | file | the paper |
//! | --- | --- | --- |
//! | [`paths_svg`] | `paths.svg` | Fig. 1, 3, 4: workspace, spherical workspace, offline paths (APF / A* + B-spline), SS, paths driven |
//! | [`field_svg`] | `field.svg` | Fig. 2: total potential (eq. 4) and the force (eq. 8) for one robot's goal |
//! | [`replay_gif`] | `replay.gif` | Fig. 7: the online phase, robots coloured by mode, moving blocks |
//! | [`replay_html`] | `replay.html` | all of it, interactive, in one self-contained file |
//! | [`scaling_svg`] | `scaling.svg` (`catswarm bench`) | — : runtime and success against the number of robots |
//! | [`blocks_svg`] | `blocks.svg` (`catswarm bench`, when the suite varies the blocks) | — : success, violations and SoC / LB against the number of moving blocks |
//!
//! Every figure draws a MovingAI map with row 0 at the top (y down), as the map's text does;
//! every other workspace with y up.
#![forbid(unsafe_code)]

mod blocks;
mod encode;
pub mod field;
mod font;
mod html;
mod labels;
mod layers;
mod paths;
mod raster;
mod replay_gif;
mod scaling;
pub mod style;
mod svg;
pub mod transform;

use catswarm_core::offline::OfflinePath;
use catswarm_core::run::Run;
use catswarm_core::verify::Verdict;
use catswarm_core::{Scenario, Workspace};

pub use blocks::blocks_svg;
pub use field::Field;
pub use html::replay_html;
pub use paths::paths_svg;
pub use replay_gif::{frame_steps, replay_gif, replay_gif_with, MAX_FRAMES};
pub use scaling::scaling_svg;

/// Everything a figure may show: the scenario, its prepared workspace, the offline paths, the
/// online run and the verifier's findings (one path and one track per scenario robot).
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    pub scenario: &'a Scenario,
    pub workspace: &'a Workspace,
    pub paths: &'a [OfflinePath],
    pub run: &'a Run,
    pub verdict: &'a Verdict,
}

/// The index of the robot named `name`, if there is one.
pub fn robot_index(sc: &Scenario, name: &str) -> Option<usize> {
    sc.robots.iter().position(|r| r.name == name)
}

/// `field.svg`: the total potential for the goal of the robot the field was made for.
pub fn field_svg(scene: &Scene<'_>, field: &Field) -> String {
    field::svg(scene, field)
}
