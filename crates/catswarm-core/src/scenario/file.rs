//! The permissive, serde-shaped scenario file: what a user wrote, before validation.

use serde::{Deserialize, Deserializer};

/// A point `[x, y]` as written: exactly two numbers. (`[f64; 2]` would let serde drop a third
/// coordinate without a word.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Xy(pub [f64; 2]);

impl<'de> Deserialize<'de> for Xy {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Xy, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        match v[..] {
            [x, y] => Ok(Xy([x, y])),
            _ => Err(serde::de::Error::custom(format!(
                "a point is [x, y], two numbers; this one has {}",
                v.len()
            ))),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: Option<String>,
    pub seed: Option<u64>,
    pub workspace: WorkspaceFile,
    #[serde(default)]
    pub obstacles: Vec<ObstacleFile>,
    #[serde(default)]
    pub moving_obstacles: Vec<MovingFile>,
    #[serde(default)]
    pub robots: Vec<RobotFile>,
    pub robots_from_scen: Option<ScenRefFile>,
    #[serde(default)]
    pub apf: ApfFile,
    #[serde(default)]
    pub csa: CsaFile,
    #[serde(default)]
    pub sim: SimFile,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceFile {
    pub width: Option<f64>,
    pub height: Option<f64>,
    pub resolution: Option<f64>,
    pub boundary: Option<String>,
    pub map: Option<String>,
    pub spherical: Option<bool>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    pub circle: Option<CircleFile>,
    pub rect: Option<RectFile>,
    pub polygon: Option<Vec<Xy>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleFile {
    pub center: Xy,
    pub radius: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectFile {
    pub min: Xy,
    pub max: Xy,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingFile {
    pub name: String,
    pub center: Xy,
    pub size: Option<Xy>,
    pub velocity: Xy,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    pub name: String,
    pub start: Xy,
    pub goal: Xy,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenRefFile {
    pub file: String,
    pub count: i64,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApfFile {
    pub zeta: Option<f64>,
    pub d_goal: Option<f64>,
    pub eta: Option<f64>,
    pub q_star: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsaFile {
    pub mixture_ratio: Option<f64>,
    pub smp: Option<i64>,
    pub srd: Option<f64>,
    pub cdc: Option<i64>,
    pub spc: Option<bool>,
    pub count: Option<String>,
    pub fitness: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimFile {
    pub max_steps: Option<i64>,
    pub robot_separation: Option<f64>,
    pub obstacle_clearance: Option<f64>,
    pub moves: Option<i64>,
    pub method: Option<String>,
}
