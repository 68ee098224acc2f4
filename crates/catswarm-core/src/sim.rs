//! PLACEHOLDER until the online phase lands (branch `sim` replaces this file at merge).
//!
//! Holds every robot at its offline path's points, one per step, then at its last point; the
//! moving blocks stand still. No collision avoidance at all.

// PLACEHOLDER until the online phase lands
use crate::offline::OfflinePath;
use crate::run::{Mode, RobotTrack, Run};
use crate::scenario::Scenario;
use crate::workspace::Workspace;

/// PLACEHOLDER until the online phase lands: follows each offline path blindly.
pub fn simulate(sc: &Scenario, ws: &Workspace, paths: &[OfflinePath]) -> Run {
    let _ = ws;
    let steps = paths
        .iter()
        .map(|p| p.points.len().saturating_sub(1))
        .max()
        .unwrap_or(0);
    let robots = paths
        .iter()
        .map(|p| {
            let last = *p.points.last().expect("an offline path has a point");
            let positions: Vec<_> = (0..=steps)
                .map(|t| p.points.get(t).copied().unwrap_or(last))
                .collect();
            let modes = (0..=steps)
                .map(|t| match t {
                    0 => Mode::Start,
                    t if t < p.points.len() => Mode::Path,
                    _ => Mode::Arrived,
                })
                .collect();
            RobotTrack {
                positions,
                modes,
                ..Default::default()
            }
        })
        .collect();
    Run {
        steps,
        robots,
        blocks: sc
            .moving
            .iter()
            .map(|m| vec![m.center; steps + 1])
            .collect(),
        deadlocks_resolved: 0,
        seek_decisions: 0,
    }
}
