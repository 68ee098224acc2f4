use super::*;

#[test]
fn the_built_in_paper_scenario_is_valid() {
    let sc = Scenario::paper();
    assert_eq!(
        (sc.name.as_str(), sc.robots.len(), sc.moving.len()),
        ("paper-12", 12, 2)
    );
}
