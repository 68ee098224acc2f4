use super::*;

#[test]
fn the_built_in_paper_scenario_is_valid() {
    let sc = Scenario::paper();
    assert_eq!(
        (sc.name.as_str(), sc.robots.len(), sc.moving.len()),
        ("paper-12", 12, 2)
    );
}

fn load_toml(text: &str) -> Result<Scenario, InputError> {
    let src = Source {
        path: "s.toml",
        stem: "s",
        text,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |_| Err("no files".into()))
}

const ONE_ROBOT: &str = "[workspace]\nwidth = 10.0\nheight = 10.0\n\
    [[robots]]\nname = \"R1\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n";

#[test]
fn a_moving_obstacle_named_like_a_robot_is_reported_at_its_own_line() {
    let text = format!("{ONE_ROBOT}[[moving_obstacles]]\nname = \"R1\"\ncenter = [5.0, 5.0]\nvelocity = [1.0, 0.0]\n");
    let e = load_toml(&text).unwrap_err();
    assert_eq!(e.line, Some(8), "{e}");
    assert!(e.field.contains("moving_obstacles[0]"), "{e}");
}

#[test]
fn a_block_faster_than_the_workspace_is_refused() {
    let text = format!("{ONE_ROBOT}[[moving_obstacles]]\nname = \"M1\"\ncenter = [5.0, 5.0]\nvelocity = [1e308, 0.0]\n");
    let e = load_toml(&text).unwrap_err();
    assert_eq!(e.line, Some(8), "{e}");
    assert!(e.field.ends_with("velocity"), "{e}");
}
