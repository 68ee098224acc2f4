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
mod cycle;
mod decide;
mod end;
mod fleet;
mod forced;
mod state;
mod step;
mod view;

use std::sync::atomic::{AtomicBool, Ordering};

use crate::offline::OfflinePath;
use crate::run::End;
use crate::run::Run;
use crate::scenario::Scenario;
use crate::workspace::Workspace;
pub use cycle::{never_all_home, NeverAllHome};
pub use end::SETTLE_STEPS;
pub use forced::doomed_at_start;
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
    online(sc, ws, paths, None, &mut |t| {
        progress(t);
        true
    })
    .0
}

/// [`simulate_with`] that stops at the end of the step during which `stop` became true (Ctrl-C
/// in the CLI): the `Run` then holds every step done, and its `end` is `Interrupted`.
pub fn simulate_stoppable(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    stop: &AtomicBool,
    progress: &mut dyn FnMut(usize),
) -> Run {
    online(sc, ws, paths, None, &mut |t| {
        progress(t);
        !stop.load(Ordering::Relaxed)
    })
    .0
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
    online(sc, ws, paths, deadline, &mut |_| true)
}

/// [`simulate_until`] that also asks `keep_going(t)` after each step `t`; when it answers
/// `false` the run stops there, as at a deadline (the flag is `true`). The caller's way to
/// cancel (the Python module checks for Ctrl-C here); a hook that always answers `true` changes
/// nothing.
pub fn simulate_controlled(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
    keep_going: &mut dyn FnMut(usize) -> bool,
) -> (Run, bool) {
    online(sc, ws, paths, deadline, keep_going)
}

/// [`simulate_with`], [`simulate_until`] and [`simulate_controlled`] in one: the run, and whether
/// the deadline or the caller stopped it. Each step runs the stages of [`Online`] in turn.
fn online(
    sc: &Scenario,
    ws: &Workspace,
    paths: &[OfflinePath],
    deadline: Option<std::time::Instant>,
    keep_going: &mut dyn FnMut(usize) -> bool,
) -> (Run, bool) {
    let past = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    let mut s = Online::start(sc, ws, paths);
    let mut end = End::MaxSteps;
    // Memory stays bounded whatever max_steps says: the run keeps at most this many steps.
    let agents = sc.robots.len() + sc.moving.len();
    let kept = crate::limits::max_kept_steps(agents).saturating_sub(1);
    for t in 1..=sc.sim.max_steps as usize {
        if t as u64 > kept {
            end = End::MemoryLimit;
            break;
        }
        if t > 1 && s.all_home() {
            end = End::Arrived;
            break;
        }
        if past() {
            end = End::TimeLimit;
            break;
        }
        s.extend_routes();
        s.index();
        let modes = match s.step_among(t, deadline) {
            Some(modes) => modes,
            None => {
                s.plan_fleet(t, deadline);
                if past() {
                    end = End::TimeLimit;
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
        let go = keep_going(t);
        if s.settled(t) {
            end = End::Settled;
            break;
        }
        if !go {
            end = End::Interrupted;
            break;
        }
    }
    let run = s.finish(end);
    // The caller's stop counts as a deadline for `simulate_controlled`'s flag.
    let timed_out = matches!(end, End::TimeLimit | End::Interrupted);
    (run, timed_out)
}
