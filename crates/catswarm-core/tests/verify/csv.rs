//! `parse_csv`: a round trip, and errors that name the line and what is wrong.

use catswarm_core::scenario::Scenario;
use catswarm_core::verify::{parse_csv, CsvError, Trajectories};

use super::{case_through_block, case_valid};

/// The contract's `trajectories.csv` for `t` (the CLI has its own writer; this one is for tests).
pub fn write_csv(sc: &Scenario, t: &Trajectories) -> String {
    let mut s = String::from("step,agent,kind,x,y,mode\n");
    let steps = t
        .robots
        .iter()
        .chain(&t.blocks)
        .map(Vec::len)
        .min()
        .unwrap_or(0);
    for k in 0..steps {
        for (r, track) in sc.robots.iter().zip(&t.robots) {
            let mode = if k == 0 { "start" } else { "path" };
            s.push_str(&format!(
                "{k},{},robot,{},{},{mode}\n",
                r.name, track[k].x, track[k].y
            ));
        }
        for (m, track) in sc.moving.iter().zip(&t.blocks) {
            s.push_str(&format!(
                "{k},{},obstacle,{},{},moving\n",
                m.name, track[k].x, track[k].y
            ));
        }
    }
    s
}

fn err(sc: &Scenario, text: &str) -> CsvError {
    parse_csv(sc, text).expect_err("the file should be refused")
}

#[test]
fn csv_round_trip_is_exact() {
    for c in [case_valid(), case_through_block()] {
        let sc = c.scenario();
        let text = write_csv(&sc, &c.traj);
        assert_eq!(parse_csv(&sc, &text).unwrap(), c.traj);
    }
}

#[test]
fn csv_columns_may_come_in_any_order_with_extras_and_quotes() {
    let c = case_through_block();
    let sc = c.scenario();
    let mut text = String::from("mode,x,y,agent,step,kind,note\n");
    for k in 0..4 {
        for (name, kind, mode, p) in [
            ("K", "robot", "path", c.traj.robots[0][k]),
            ("L", "robot", "wait", c.traj.robots[1][k]),
            ("M", "obstacle", "moving", c.traj.blocks[0][k]),
        ] {
            text.push_str(&format!(
                "{mode},{},{},\"{name}\",{k},{kind},\"a, b \"\"c\"\"\"\r\n",
                p.x, p.y
            ));
        }
    }
    text.push('\n');
    assert_eq!(parse_csv(&sc, &text).unwrap(), c.traj);
}

#[test]
fn csv_errors_name_the_line() {
    let c = case_through_block();
    let sc = c.scenario();
    let good = write_csv(&sc, &c.traj);
    let lines: Vec<&str> = good.lines().collect();
    // Line n (1-based) replaced by `with`.
    let edit = |n: usize, with: &str| {
        let mut l = lines.clone();
        l[n - 1] = with;
        l.join("\n")
    };

    let e = err(&sc, "");
    assert_eq!(e.line, Some(1));
    assert!(e.message.contains("empty"), "{e}");

    let e = err(&sc, "step,agent,kind,x,mode\n0,K,robot,1,start\n");
    assert_eq!(e.line, Some(1));
    assert!(e.message.contains("`y`"), "{e}");

    let e = err(&sc, &edit(3, "0,L,robot,12,oops,start"));
    assert_eq!(
        e.to_string(),
        "line 3: y `oops` of `L` at step 0 is not a finite number"
    );

    let e = err(&sc, &edit(5, "1,K,robot,inf,3,path"));
    assert_eq!(e.line, Some(5));
    assert!(e.message.contains("finite"), "{e}");

    let e = err(&sc, &edit(4, "0,Z,robot,1,1,start"));
    assert_eq!(e.line, Some(4));
    assert!(e.message.contains("`Z`"), "{e}");

    let e = err(&sc, &edit(4, "0,M,robot,10,3,start"));
    assert_eq!(e.line, Some(4));
    assert!(e.message.contains("obstacle"), "{e}");

    let e = err(&sc, &edit(2, "x,K,robot,11.05,3,start"));
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("step `x`"), "{e}");

    let e = err(&sc, &edit(2, "0,K,robot,11.05,3,flying"));
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("mode `flying`"), "{e}");

    let e = err(&sc, &edit(2, "0,K,robot,11.05"));
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("fields"), "{e}");

    let e = err(&sc, &edit(2, "0,\"K,robot,11.05,3,start"));
    assert_eq!(e.line, Some(2));

    // Line 7 is M at step 1; make it a second row for K at step 0.
    let e = err(&sc, &edit(7, "0,K,robot,11.05,3,start"));
    assert_eq!(e.line, Some(7));
    assert!(
        e.message.contains("second row for `K` at step 0") && e.message.contains("line 2"),
        "{e}"
    );
}

#[test]
fn csv_missing_rows_and_agents_are_refused() {
    let c = case_through_block();
    let sc = c.scenario();
    let good = write_csv(&sc, &c.traj);

    // L has no row for step 2.
    let text: String = good
        .lines()
        .filter(|l| !l.starts_with("2,L,"))
        .map(|l| format!("{l}\n"))
        .collect();
    let e = err(&sc, &text);
    assert_eq!(e.line, None);
    assert_eq!(
        e.message,
        "robot `L` has no row for step 2 (the file has steps 0 to 3)"
    );

    // The last step lacks M.
    let text: String = good
        .lines()
        .filter(|l| !l.starts_with("3,M,"))
        .map(|l| format!("{l}\n"))
        .collect();
    let e = err(&sc, &text);
    assert!(
        e.message
            .contains("moving obstacle `M` has no row for step 3"),
        "{e}"
    );

    // The block is missing altogether.
    let text: String = good
        .lines()
        .filter(|l| !l.contains(",M,"))
        .map(|l| format!("{l}\n"))
        .collect();
    let e = err(&sc, &text);
    assert_eq!(
        e.to_string(),
        "moving obstacle `M` of the scenario has no rows"
    );

    let e = err(&sc, "step,agent,kind,x,y,mode\n");
    assert!(e.message.contains("no rows"), "{e}");
}
