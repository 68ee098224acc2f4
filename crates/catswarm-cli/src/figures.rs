//! The figures a run writes beside report.json (catswarm-viz draws them; this only names the
//! files and reports progress).

use catswarm_viz::{Field, Scene};

use crate::progress::Progress;

/// The figures' file names, in the order [`render`] returns them.
pub const NAMES: [&str; 4] = ["paths.svg", "field.svg", "replay.gif", "replay.html"];

/// `paths.svg`, `field.svg`, `replay.gif` and `replay.html`, the field for robot `field_robot`.
pub fn render(scene: &Scene<'_>, field_robot: usize) -> Vec<(&'static str, Vec<u8>)> {
    let frames = catswarm_viz::frame_steps(scene.run.steps).len() as u64;
    let mut bar = Progress::new("figures", frames + 3);
    bar.message("paths.svg");
    let paths = catswarm_viz::paths_svg(scene);
    bar.set(1);
    bar.message("field.svg");
    let field = Field::new(scene.scenario, scene.workspace, field_robot);
    let field_svg = catswarm_viz::field_svg(scene, &field);
    bar.set(2);
    bar.message("replay.gif");
    let gif = catswarm_viz::replay_gif_with(scene, &mut |done, _| bar.set(2 + done as u64));
    bar.message("replay.html");
    let html = catswarm_viz::replay_html(scene, &field);
    bar.set(frames + 3);
    bar.finish();
    vec![
        ("paths.svg", paths.into_bytes()),
        ("field.svg", field_svg.into_bytes()),
        ("replay.gif", gif),
        ("replay.html", html.into_bytes()),
    ]
}
