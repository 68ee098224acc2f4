//! replay.html: self-contained, its data readable.

use catswarm_viz::{replay_html, Field};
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
