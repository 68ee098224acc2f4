//! replay.gif, decoded.

use catswarm_viz::{frame_steps, replay_gif, style, MAX_FRAMES};

use crate::common::paper;

#[test]
fn the_paper_demo_gif_has_a_frame_per_step_and_stays_under_2_mb() {
    let p = paper();
    let bytes = replay_gif(&p.scene());
    assert!(bytes.len() < 2 << 20, "{} bytes", bytes.len());
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(bytes.as_slice()).expect("a GIF");
    assert_eq!(dec.width(), 600);
    let mut frames = 0;
    let mut first = None;
    while let Some(f) = dec.read_next_frame().expect("a frame") {
        if first.is_none() {
            first = Some(f.buffer.to_vec());
        }
        frames += 1;
    }
    assert_eq!(frames, p.run.steps + 1, "every step is a frame");
    // At step 0 the start colour covers more than 20 pixels per robot: a count over the whole
    // frame (robots are drawn in it), not a check that each robot is.
    let first = first.unwrap();
    let c = style::mode_color(catswarm_core::run::Mode::Start);
    let hits = first
        .chunks_exact(4)
        .filter(|px| px[0] == c.0 && px[1] == c.1 && px[2] == c.2)
        .count();
    assert!(
        hits > 12 * 20,
        "{hits} pixels of the start colour at step 0"
    );
}

#[test]
fn long_runs_are_subsampled_to_at_most_max_frames_ending_on_the_last_step() {
    for steps in [0, 1, 299, 300, 301, 1000, 5000, 12345] {
        let f = frame_steps(steps);
        assert!(f.len() <= MAX_FRAMES, "{steps}: {} frames", f.len());
        assert_eq!(f.first(), Some(&0));
        assert_eq!(f.last(), Some(&steps));
        assert!(f.windows(2).all(|w| w[0] < w[1]));
    }
    assert_eq!(frame_steps(38).len(), 39);
}
