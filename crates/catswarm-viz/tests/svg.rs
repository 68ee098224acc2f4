//! paths.svg and field.svg, parsed.

use catswarm_viz::{field_svg, paths_svg, Field};
use roxmltree::{Document, Node};

use crate::common::{paper, scenario, small_map, Owned};

fn with_class<'a>(doc: &'a Document<'a>, tag: &str, class: &str) -> Vec<Node<'a, 'a>> {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag) && n.attribute("class") == Some(class))
        .collect()
}

fn by_id<'a>(doc: &'a Document<'a>, id: &str) -> Option<Node<'a, 'a>> {
    doc.descendants().find(|n| n.attribute("id") == Some(id))
}

#[test]
fn paths_svg_has_the_boundary_obstacles_one_group_per_robot_markers_and_a_legend() {
    let p = paper();
    let text = paths_svg(&p.scene());
    let doc = Document::parse(&text).expect("paths.svg is XML");
    let boundary = by_id(&doc, "boundary").expect("a boundary");
    assert!(
        boundary.has_tag_name("circle"),
        "the paper's workspace is a circle"
    );
    let obstacles = by_id(&doc, "obstacles").expect("obstacles");
    assert_eq!(
        obstacles.children().filter(|n| n.is_element()).count(),
        p.sc.world.obstacles.len()
    );
    // The one rect of the paper scenario is planned around as a circle.
    let planning = by_id(&doc, "planning").expect("planning circles");
    assert_eq!(planning.children().filter(|n| n.is_element()).count(), 1);

    let groups = with_class(&doc, "g", "robot");
    assert_eq!(groups.len(), 12, "one group per robot");
    for (g, r) in groups.iter().zip(&p.sc.robots) {
        assert_eq!(g.attribute("data-name"), Some(r.name.as_str()));
        let paths: Vec<&str> = g
            .children()
            .filter(|n| n.has_tag_name("path"))
            .filter_map(|n| n.attribute("class"))
            .collect();
        assert!(
            paths.contains(&"apf") && paths.contains(&"driven"),
            "{paths:?}"
        );
    }
    let minima = p.paths.iter().filter(|q| q.local_minimum).count();
    assert!(minima > 0, "the paper scenario has local minima");
    assert_eq!(with_class(&doc, "path", "completion").len(), minima);
    assert_eq!(with_class(&doc, "path", "ss").len(), minima);
    assert_eq!(with_class(&doc, "circle", "start").len(), 12);
    assert_eq!(with_class(&doc, "rect", "goal").len(), 12);
    let labels: Vec<&str> = with_class(&doc, "text", "label")
        .iter()
        .filter_map(|n| n.text())
        .collect();
    assert!(
        labels.contains(&"S1") && labels.contains(&"G12"),
        "{labels:?}"
    );
    let legend = by_id(&doc, "legend").expect("a legend");
    let items: Vec<String> = legend
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::to_string))
        .collect();
    for want in ["APF", "A* + B-spline", "driven", "SS", "planning circle"] {
        assert!(
            items.iter().any(|t| t.contains(want)),
            "legend lacks {want}: {items:?}"
        );
    }
    assert_eq!(with_class(&doc, "rect", "block").len(), 2);
}

#[test]
fn field_svg_has_a_heat_map_a_colour_scale_and_force_arrows() {
    let p = paper();
    let field = Field::new(&p.sc, &p.ws, 2);
    let text = field_svg(&p.scene(), &field);
    let doc = Document::parse(&text).expect("field.svg is XML");
    let img = by_id(&doc, "heatmap").expect("a heat map");
    assert!(img
        .attribute("href")
        .is_some_and(|h| h.starts_with("data:image/png;base64,")));
    assert!(by_id(&doc, "colorbar").is_some());
    let arrows = with_class(&doc, "path", "force");
    assert!(arrows.iter().any(|a| a
        .attribute("d")
        .is_some_and(|d| d.matches('M').count() > 100)));
    let title = doc.descendants().find(|n| n.has_tag_name("title")).unwrap();
    assert!(title.text().unwrap().contains("R3"), "the field is R3's");
    // The colour scale clips: the attraction spans it, repulsion saturates.
    assert!(field.lo >= 0.0 && field.hi > field.lo);
    assert!(
        field.values.iter().any(|u| u.is_infinite()),
        "obstacles are infinite"
    );
    assert!(
        field.values.iter().any(|u| u.is_nan()),
        "outside the circle"
    );
}

/// The `y` of a robot's start marker in paths.svg.
fn start_y(doc: &Document<'_>, name: &str) -> f64 {
    doc.descendants()
        .find(|n| n.attribute("class") == Some("start") && n.attribute("data-name") == Some(name))
        .and_then(|n| n.attribute("cy"))
        .and_then(|v| v.parse().ok())
        .expect("a start marker")
}

#[test]
fn a_map_is_drawn_row_0_at_the_top() {
    let m = small_map();
    let text = paths_svg(&m.scene());
    let doc = Document::parse(&text).unwrap();
    assert!(
        start_y(&doc, "top") < start_y(&doc, "bottom"),
        "row 0 is at the top"
    );
    // The one blocked cell (column 0, row 0) is drawn in the plot's top-left corner.
    let cells = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("map-cells"))
        .expect("the map's cells");
    let d = cells.attribute("d").unwrap();
    let boundary = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("boundary"))
        .unwrap();
    let (bx, by) = (
        boundary.attribute("x").unwrap(),
        boundary.attribute("y").unwrap(),
    );
    assert!(
        d.starts_with(&format!("M{bx} {by}h")),
        "{d} starts at the corner {bx},{by}"
    );
}

#[test]
fn elsewhere_y_is_up() {
    let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
        [[robots]]\nname = \"low\"\nstart = [2.0, 1.0]\ngoal = [3.0, 1.0]\n\
        [[robots]]\nname = \"high\"\nstart = [2.0, 8.0]\ngoal = [3.0, 8.0]\n";
    let o = Owned::of(scenario(text, &[]));
    let svg = paths_svg(&o.scene());
    let doc = Document::parse(&svg).unwrap();
    assert!(
        start_y(&doc, "high") < start_y(&doc, "low"),
        "larger y is higher up"
    );
}

#[test]
fn names_are_escaped_in_svg() {
    let text = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
        [[robots]]\nname = \"<b>&\\\"x\"\nstart = [2.0, 1.0]\ngoal = [3.0, 1.0]\n";
    let o = Owned::of(scenario(text, &[]));
    let svg = paths_svg(&o.scene());
    let doc = Document::parse(&svg).expect("still XML");
    assert!(start_y(&doc, "<b>&\"x") > 0.0);
}

/// A bench row as `catswarm bench` makes it, with made-up measurements.
fn bench_row(robots: usize, blocks: usize, moves: u8, seconds: f64) -> catswarm_core::bench::Row {
    use catswarm_core::bench::{Instance, Row, Separation, Status};
    Row {
        instance: Instance {
            map: "empty-8-8".into(),
            scen_kind: "random".into(),
            scen: 1,
            robots,
            blocks,
            seed: 1,
            moves,
            method: catswarm_core::scenario::Method::Catswarm,
            separation: Separation::default(),
            max_steps: None,
        },
        status: Status::Solved,
        reached: robots,
        violations: 0,
        deadlocks_resolved: 0,
        sum_of_costs: 10 * robots,
        makespan: Some(10),
        lower_bound: Some(8 * robots as u64),
        steps: 10,
        offline_seconds: 0.0,
        online_seconds: seconds,
        peak_rss_mb: None,
        first_sum_of_costs: None,
        first_seconds: None,
        surrounded: 0,
        crowded: 0,
        unavoidable: 0,
        impossible: false,
    }
}

#[test]
fn scaling_svg_draws_one_line_per_variant_in_each_of_its_two_panels() {
    let mut rows = Vec::new();
    for moves in [8, 4] {
        for blocks in [0, 2] {
            for robots in [3, 6] {
                rows.push(bench_row(robots, blocks, moves, robots as f64 * 0.01));
            }
        }
    }
    let text = catswarm_viz::scaling_svg(&rows);
    let doc = Document::parse(&text).expect("scaling.svg is XML");
    let lines = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .count();
    assert_eq!(lines, 2 * 4, "4 variants (moves x blocks), 2 panels");
    // One variant alone: one line a panel.
    let one: Vec<_> = rows
        .iter()
        .filter(|r| r.instance.moves == 8 && r.instance.blocks == 0)
        .cloned()
        .collect();
    let text = catswarm_viz::scaling_svg(&one);
    assert_eq!(text.matches("<polyline").count(), 2);
}

#[test]
fn blocks_svg_draws_success_violations_and_cost_against_the_blocks_only_when_they_vary() {
    use catswarm_core::bench::Status;
    let mut rows = Vec::new();
    for blocks in [0, 5, 10] {
        for scen in 1..=2 {
            let mut r = bench_row(4, blocks, 8, 0.1);
            r.instance.scen = scen;
            r.violations = blocks * scen as usize;
            if scen == 2 && blocks == 10 {
                r.status = Status::Incomplete;
                r.makespan = None;
            }
            rows.push(r);
        }
    }
    let text = catswarm_viz::blocks_svg(&rows).expect("the suite varies the blocks");
    let doc = Document::parse(&text).expect("blocks.svg is XML");
    assert_eq!(
        text.matches("<polyline").count(),
        3,
        "one line, three panels"
    );
    assert!(text.contains("moving blocks") && text.contains("SoC / LB"));
    // 10 blocks: one of two instances solved, 15 violations on average.
    let texts: Vec<&str> = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(texts.iter().any(|t| t.contains("empty-8-8, 4 robots")));
    let one: Vec<_> = rows
        .iter()
        .filter(|r| r.instance.blocks == 5)
        .cloned()
        .collect();
    assert!(catswarm_viz::blocks_svg(&one).is_none());
}
