//! The online phase, step by step: the blocks advance, every robot decides (collision detection,
//! then the cat swarm algorithm), everything moves.
//!
//! Robots decide one after another, and each robot's move is checked against the moves already
//! committed this step and against the *current* positions of the robots still to decide. So a
//! robot that has not decided can always stay where it is, and every pair of robots is checked
//! exactly once: robot–robot safety holds by construction, whatever the cat swarm chooses.

pub mod csa;
pub mod deadlock;
pub mod detect;
pub mod escape;
pub mod joint;
pub mod navigate;
pub mod obstacles;

mod bot;
mod decide;
mod fleet;
mod state;
mod step;
mod view;

use crate::offline::OfflinePath;
use crate::run::Run;
use crate::scenario::Scenario;
use crate::workspace::Workspace;
use state::Online;

/// Steps a robot foresees a block keeping its velocity.
pub(crate) const LOOKAHEAD: usize = 8;

/// Runs the online phase on the offline paths (one per robot, scenario order).
pub fn simulate(sc: &Scenario, ws: &Workspace, paths: &[OfflinePath]) -> Run {
    simulate_with(sc, ws, paths, &mut |_| {})
}

/// [`simulate`], calling `progress(t)` after each step `t` (for a progress bar).
pub fn simulate_with(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    progress: &mut dyn FnMut(usize),
) -> Run {
    online(sc, ws, paths, None, progress).0
}

/// [`simulate`] with a cooperative deadline, checked once before each step: when the clock has
/// passed `deadline`, the run stops there and the flag is `true` (the `Run` holds the steps done
/// so far). A step in progress is not interrupted. `None`: no deadline.
pub fn simulate_until(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
) -> (Run, bool) {
    online(sc, ws, paths, deadline, &mut |_| {})
}

/// [`simulate_with`] and [`simulate_until`] in one: the run, and whether the deadline stopped it.
/// Each step runs the stages of [`Online`] in turn.
fn online(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
    progress: &mut dyn FnMut(usize),
) -> (Run, bool) {
    let past = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    let mut s = Online::start(sc, ws, paths);
    let mut timed_out = false;
    for t in 1..=sc.sim.max_steps as usize {
        if t > 1 && s.all_home() {
            break;
        }
        if past() {
            timed_out = true;
            break;
        }
        s.extend_routes();
        s.index();
        let modes = match s.step_among(t, deadline) {
            Some(modes) => modes,
            None => {
                s.plan_fleet(t, deadline);
                if past() {
                    timed_out = true;
                    break;
                }
                s.check_fleet();
                match s.follow_fleet() {
                    Some(modes) => modes,
                    None => s.settle_all(t),
                }
            }
        };
        s.record(&modes);
        s.advance_blocks(t);
        progress(t);
    }
    (s.finish(), timed_out)
}
