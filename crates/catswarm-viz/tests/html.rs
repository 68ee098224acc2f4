//! replay.html: self-contained, its data readable.

use catswarm_core::{report, verify, Point};
use catswarm_viz::{replay_gif, replay_html, style, Field, Scene};
use serde_json::Value;

use crate::common::{paper, scenario, Owned};

fn data(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"catswarm-data\">";
    let start = html.find(open).expect("the data element") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("the data is JSON")
}

#[test]
fn replay_html_needs_no_network() {
    let p = paper();
    let html = replay_html(&p.scene(), &Field::new(&p.sc, &p.ws, 0));
    for bad in [
        "http://", "https://", "<link", "src=", "cdn.", "@import", "url(",
    ] {
        assert!(!html.contains(bad), "replay.html contains {bad}");
    }
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<canvas"));
    assert!(html.contains("window.catswarmReplay"), "the test hook");
}

#[test]
fn replay_html_carries_the_run() {
    let p = paper();
    let html = replay_html(&p.scene(), &Field::new(&p.sc, &p.ws, 0));
    let d = data(&html);
    assert_eq!(d["steps"], p.run.steps);
    assert_eq!(d["robots"]["names"].as_array().unwrap().len(), 12);
    assert_eq!(
        d["robots"]["positions"]["format"], "d8",
        "every move fits an i8 step"
    );
    assert_eq!(d["blocks"]["names"].as_array().unwrap().len(), 2);
    assert_eq!(d["field"]["robot"], "R1");
    let nx = d["field"]["nx"].as_u64().unwrap();
    let ny = d["field"]["ny"].as_u64().unwrap();
    assert!(nx * ny > 100 && nx <= 256 && ny <= 256);
    assert_eq!(d["yDown"], false);
    assert_eq!(d["violationCount"], p.verdict.violations.len());
}

#[test]
fn a_name_cannot_end_the_script() {
    let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
        [[robots]]\nname = \"</script><script>alert(1)</script>\"\nstart = [2.0, 1.0]\ngoal = [3.0, 1.0]\n";
    let o = Owned::of(scenario(text, &[]));
    let html = replay_html(&o.scene(), &Field::new(&o.sc, &o.ws, 0));
    assert_eq!(
        html.matches("</script>").count(),
        2,
        "only the page's own two"
    );
    assert_eq!(
        data(&html)["robots"]["names"][0],
        "</script><script>alert(1)</script>"
    );
}

#[test]
fn violations_are_listed_and_located_in_the_replay_and_ringed_in_the_gif() {
    let p = paper();
    // R2 jumps onto R1 for two steps: robot-robot (and speed) violations.
    let mut run = p.run.clone();
    for t in 5..7 {
        run.robots[1].positions[t] = run.robots[0].positions[t] + Point::new(0.3, 0.0);
    }
    let verdict = verify::verify(&p.sc, &report::trajectories(&p.sc, &run));
    assert!(!verdict.violations.is_empty());
    let scene = Scene {
        run: &run,
        verdict: &verdict,
        ..p.scene()
    };
    let d = data(&replay_html(&scene, &Field::new(&p.sc, &p.ws, 0)));
    assert_eq!(d["violationCount"], verdict.violations.len());
    let rr = d["violations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["kind"] == "robot-robot")
        .expect("a robot-robot violation");
    assert_eq!(rr["agents"], serde_json::json!(["R1", "R2"]));
    let at = rr["at"].as_array().expect("where it happened");
    let r1 = run.robots[0].positions[rr["step"].as_u64().unwrap() as usize];
    assert!((at[0].as_f64().unwrap() - r1.x).abs() < 0.5);

    let bytes = replay_gif(&scene);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(bytes.as_slice()).unwrap();
    let red = style::VIOLATION;
    let mut ringed = 0;
    while let Some(f) = dec.read_next_frame().unwrap() {
        if f.buffer
            .chunks_exact(4)
            .any(|px| px[3] > 0 && (px[0], px[1], px[2]) == (red.0, red.1, red.2))
        {
            ringed += 1;
        }
    }
    assert!(ringed >= 2, "{ringed} frames show a violation ring");
}
