//! Ctrl-C. While a run's online phase (or a bench's instances) runs, the first Ctrl-C asks it to
//! stop at the end of the step (of the running instances) so that what was done is written as one
//! consistent, partial run; at any other time, or on a second Ctrl-C, the process leaves at once
//! with exit 130 and writes nothing. While the outputs are being written (a moment), Ctrl-C waits
//! for them: `--out` never holds half of one run and half of another.

use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};

/// What the process is doing, for the handler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// Reading, planning, verifying, drawing: nothing written yet, so quitting loses nothing.
    Other = 0,
    /// The online phase, or bench's instances: stop at the end of the step.
    Stoppable = 1,
    /// Renaming the outputs into place: finish first.
    Writing = 2,
}

static PHASE: AtomicU8 = AtomicU8::new(Phase::Other as u8);
/// Set by the first Ctrl-C during [`Phase::Stoppable`].
pub static STOP: AtomicBool = AtomicBool::new(false);

/// The exit status after an interruption (128 + SIGINT, as shells report it).
pub const EXIT: u8 = 130;

/// Installs the handler (once, at start).
pub fn install() {
    // Without a handler (an odd platform), Ctrl-C keeps its default: the process ends.
    let _ = ctrlc::set_handler(|| {
        let phase = PHASE.load(Ordering::SeqCst);
        if phase == Phase::Writing as u8 {
            eprintln!("\ncatswarm: interrupt: finishing the files being written");
        } else if phase == Phase::Stoppable as u8 && !STOP.swap(true, Ordering::SeqCst) {
            eprintln!(
                "\ncatswarm: interrupt: stopping at the end of this step, then writing what was \
                 done (Ctrl-C again to quit without writing)"
            );
        } else {
            eprintln!("\ncatswarm: interrupted: nothing written");
            std::process::exit(i32::from(EXIT));
        }
    });
}

/// Sets what the process is doing.
pub fn enter(phase: Phase) {
    PHASE.store(phase as u8, Ordering::SeqCst);
}

/// Whether a Ctrl-C asked the run to stop.
pub fn requested() -> bool {
    STOP.load(Ordering::SeqCst)
}
