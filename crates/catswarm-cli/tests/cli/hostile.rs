//! Hostile and careless input (issue 11): files that are not regular or never end, oversize
//! files, names and numbers that broke the tables or the clock, and block rows that the verifier
//! once trusted. Each test is named after the defect it guards.

use std::os::unix::fs::symlink;
use std::process::Command;
use std::time::{Duration, Instant};

use super::*;

/// Runs `catswarm ARGS` in `cwd`, killed after `secs` seconds: a read that blocks or never ends
/// fails the test instead of hanging it.
fn catswarm_within(cwd: &Path, args: &[&str], secs: u64) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("catswarm {args:?} ran longer than {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn refused_within(case: &Case, args: &[&str], needles: &[&str]) {
    let out = catswarm_within(case.path(), args, 20);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!case.out().exists(), "{args:?}: the out folder was created");
    for n in needles {
        assert!(err.contains(n), "stderr lacks `{n}`:\n{err}");
    }
}

#[test]
fn dev_zero_as_the_scenario_is_refused_at_once() {
    let case = Case::new();
    refused_within(
        &case,
        &["run", "/dev/zero", "--out", "out"],
        &["/dev/zero", "not a regular file"],
    );
}

#[test]
fn a_fifo_as_the_scenario_does_not_block() {
    let case = Case::new();
    let ok = Command::new("mkfifo")
        .arg(case.path().join("s.toml"))
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        println!("skipped: mkfifo is not available");
        return;
    }
    refused_within(
        &case,
        &["run", "s.toml", "--out", "out"],
        &["s.toml", "not a regular file"],
    );
}

#[test]
fn a_folder_as_the_scenario_is_refused() {
    let case = Case::new();
    std::fs::create_dir(case.path().join("d.toml")).unwrap();
    refused_within(&case, &["run", "d.toml", "--out", "out"], &["is a folder"]);
}

#[test]
fn a_map_linked_to_dev_zero_is_refused_at_once() {
    let case = Case::new();
    symlink("/dev/zero", case.path().join("m.map")).unwrap();
    case.file(
        "s.toml",
        "[workspace]\nmap = \"m.map\"\n[[robots]]\nname = \"A\"\nstart = [0.0, 0.0]\ngoal = [1.0, 0.0]\n",
    );
    refused_within(
        &case,
        &["run", "s.toml", "--out", "out"],
        &["m.map", "not a regular file"],
    );
}

#[test]
fn a_symlink_to_a_regular_scenario_is_read() {
    let case = Case::new();
    case.file("real.toml", &format!("{WS}{R1}"));
    symlink(case.path().join("real.toml"), case.path().join("link.toml")).unwrap();
    let out = catswarm_within(
        case.path(),
        &["run", "link.toml", "--out", "out", "--no-figures"],
        60,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn a_scenario_larger_than_its_limit_is_refused_without_reading_it() {
    let case = Case::new();
    // A sparse 17 MiB file: reading it would take a while, its size says enough.
    let f = std::fs::File::create(case.path().join("big.toml")).unwrap();
    f.set_len(17 << 20).unwrap();
    refused_within(
        &case,
        &["run", "big.toml", "--out", "out"],
        &["big.toml", "17 MiB", "more than the 16 MiB"],
    );
}

#[test]
fn a_trajectories_csv_linked_to_dev_zero_is_refused() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}"));
    std::fs::create_dir(case.path().join("run")).unwrap();
    symlink("/dev/zero", case.path().join("run/trajectories.csv")).unwrap();
    let out = catswarm_within(case.path(), &["verify", "s.toml", "run"], 20);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("not a regular file"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_robot_name_of_65536_characters_is_refused_before_anything_is_written() {
    let case = Case::new();
    let name = "R".repeat(65_536);
    case.file(
        "s.toml",
        &format!("{WS}[[robots]]\nname = \"{name}\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n"),
    );
    case.refuses("s.toml", &["s.toml:4", "robots[0].name", "65536 bytes"]);
}

#[test]
fn a_robot_name_of_256_characters_fits_the_table() {
    let case = Case::new();
    let name = "R".repeat(256);
    case.file(
        "s.toml",
        &format!("{WS}[[robots]]\nname = \"{name}\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n"),
    );
    let out = catswarm(
        case.path(),
        &["run", "s.toml", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stdout(&out).contains(&name));
}

#[test]
fn a_newline_in_a_robot_name_is_refused_with_its_line() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("{WS}[[robots]]\nname = \"R\\n1\"\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n"),
    );
    case.refuses(
        "s.toml",
        &["s.toml:4", "robots[0].name", "control character"],
    );
}

#[test]
fn a_name_with_a_comma_and_quote_reads_back_in_verify() {
    let case = Case::new();
    case.file(
        "s.toml",
        &format!("{WS}[[robots]]\nname = 'R,\"1'\nstart = [1.0, 1.0]\ngoal = [8.0, 8.0]\n"),
    );
    let out = catswarm(
        case.path(),
        &["run", "s.toml", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = catswarm(case.path(), &["verify", "s.toml", "out"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn a_time_limit_of_1e20_is_refused_as_flag_and_in_a_suite() {
    let case = Case::new();
    let out = bench(
        &case,
        &[
            "--map",
            "empty-8-8",
            "--robots",
            "2",
            "--time-limit",
            "1e20",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--time-limit"), "{}", stderr(&out));
    assert!(stderr(&out).contains("is 1e20"), "{}", stderr(&out));
    case.file(
        "suite.toml",
        "time_limit = 1e20\n[[maps]]\nname = \"empty-8-8\"\nrobots = [2]\n",
    );
    let out = bench(&case, &["suite.toml"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("time_limit"), "{}", stderr(&out));
}

#[test]
fn bench_finds_an_unwritable_out_before_running() {
    let case = Case::new();
    case.file("out-is-a-file", "");
    let t = Instant::now();
    let out = bench(
        &case,
        &[
            "--map",
            "empty-8-8",
            "--robots",
            "2",
            "--out",
            "out-is-a-file/sub",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("cannot write"), "{}", stderr(&out));
    assert!(!stderr(&out).contains("[1/"), "an instance ran first");
    assert!(t.elapsed() < Duration::from_secs(30));
}

#[test]
fn no_figures_removes_an_earlier_runs_figures() {
    let case = Case::new();
    catswarm(case.path(), &["demo", "--out", "out"]);
    assert!(case.out().join("replay.gif").exists());
    catswarm(case.path(), &["demo", "--out", "out", "--no-figures"]);
    assert_eq!(case.out_names(), ["report.json", "trajectories.csv"]);
}

#[test]
fn a_json_scenario_with_a_byte_order_mark_is_read() {
    let case = Case::new();
    case.file(
        "s.json",
        "\u{feff}{\"workspace\": {\"width\": 10.0, \"height\": 10.0}, \"robots\": [{\"name\": \"A\", \"start\": [1.0, 1.0], \"goal\": [8.0, 8.0]}]}",
    );
    let out = catswarm(
        case.path(),
        &["run", "s.json", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}

#[test]
fn a_huge_number_is_shown_short_in_the_message() {
    let case = Case::new();
    case.file("s.toml", &format!("{WS}{R1}[apf]\nzeta = -1e308\n"));
    case.refuses("s.toml", &["apf.zeta", "is -1e308"]);
}

#[test]
fn malformed_files_once_accepted_are_refused() {
    let case = Case::new();
    let map = |rows: &str| format!("type octile\nheight 2\nwidth 3\nmap\n{rows}");
    case.file("long.map", &map("....\n...\n"))
        .file("extra.map", &map("...\n...\n...\n"))
        .file("open.map", OPEN_MAP)
        .file(
            "v2.scen",
            "version 2\n0\topen.map\t4\t4\t0\t0\t3\t3\t4.24\n",
        )
        .file(
            "size.scen",
            "version 1\n0\topen.map\t8\t8\t0\t0\t3\t3\t4.24\n",
        );
    let on = |m: &str| {
        format!(
            "[workspace]\nmap = \"{m}\"\n{}",
            "[[robots]]\nname = \"A\"\nstart = [0.0, 0.0]\ngoal = [2.0, 1.0]\n"
        )
    };
    let scen = |s: &str| {
        format!("[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"{s}\"\ncount = 1\n")
    };
    case.file("long.toml", &on("long.map"))
        .file("extra.toml", &on("extra.map"))
        .file("v2.toml", &scen("v2.scen"))
        .file("size.toml", &scen("size.scen"))
        .file("z.toml", &format!("{WS}[[robots]]\nname = \"A\"\nstart = [5.0, 5.0, 1.0]\ngoal = [8.0, 8.0]\n"))
        .file("bow.toml", &format!("{WS}[[obstacles]]\npolygon = [[1.0, 1.0], [4.0, 4.0], [4.0, 1.0], [1.0, 3.0]]\n[[robots]]\nname = \"A\"\nstart = [5.0, 8.0]\ngoal = [8.0, 8.0]\n"));
    case.refuses("long.toml", &["long.map:5", "row 0 has 4 cells"]);
    case.refuses("extra.toml", &["extra.map:7", "goes on after them"]);
    case.refuses("v2.toml", &["v2.scen:1", "version 2"]);
    case.refuses("size.toml", &["size.scen:2", "8 x 8 map"]);
    case.refuses("z.toml", &["z.toml:6", "two numbers"]);
    case.refuses("bow.toml", &["bow.toml:4", "obstacles[0].polygon", "cross"]);
}

#[test]
fn a_scen_naming_another_map_of_the_same_size_warns() {
    let case = Case::new();
    case.file("open.map", OPEN_MAP)
        .file(
            "a.scen",
            "version 1\n0\tother.map\t4\t4\t0\t0\t3\t3\t4.24264069\n",
        )
        .file(
            "s.toml",
            "[workspace]\nmap = \"open.map\"\n[robots_from_scen]\nfile = \"a.scen\"\ncount = 1\n",
        );
    let out = catswarm(
        case.path(),
        &["run", "s.toml", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning: ") && stderr(&out).contains("other.map"),
        "{}",
        stderr(&out)
    );
}

/// The case: M1 at (20, 3) moving (0, 1) and R1 on (20, 10). A trajectories.csv edited
/// to keep M1 at its start passed `verify` with 0 violations.
#[test]
fn verify_finds_a_block_kept_off_its_rule() {
    let case = Case::new();
    case.file(
        "s.toml",
        "[workspace]\nwidth = 30.0\nheight = 30.0\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [20.0, 3.0]\nvelocity = [0.0, 1.0]\n\
         [[robots]]\nname = \"R1\"\nstart = [20.0, 10.0]\ngoal = [20.0, 10.0]\n[sim]\nmax_steps = 30\n",
    );
    let out = catswarm(
        case.path(),
        &["run", "s.toml", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let out = catswarm(case.path(), &["verify", "s.toml", "out"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "the run's own rows: {}",
        stdout(&out)
    );
    let csv = case.out().join("trajectories.csv");
    let edited: String = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            if f[1] == "M1" {
                format!("{},M1,obstacle,20,3,moving\n", f[0])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&csv, edited).unwrap();
    let out = catswarm(case.path(), &["verify", "s.toml", "out"]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("step 1 moving-obstacle-rule M1"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn a_deadlocked_corridor_says_per_robot_why_on_stdout_and_in_the_report() {
    let case = Case::new();
    case.file(
        "c.toml",
        "[workspace]\nwidth = 12.0\nheight = 5.0\nspherical = false\n\
         [[obstacles]]\nrect = { min = [0.0, 0.0], max = [12.0, 2.0] }\n\
         [[obstacles]]\nrect = { min = [0.0, 3.0], max = [12.0, 5.0] }\n\
         [[robots]]\nname = \"A\"\nstart = [2.0, 2.5]\ngoal = [9.0, 2.5]\n\
         [[robots]]\nname = \"B\"\nstart = [9.0, 2.5]\ngoal = [2.0, 2.5]\n\
         [sim]\nmethod = \"reactive\"\n",
    );
    let out = catswarm(
        case.path(),
        &["run", "c.toml", "--out", "out", "--no-figures"],
    );
    assert_eq!(out.status.code(), Some(1));
    let text = stdout(&out);
    assert!(text.contains("nothing could change any more"), "{text}");
    assert!(
        text.contains("\nA: cannot pass B in a one-cell corridor at ["),
        "{text}"
    );
    let rep = read_report(&case.out());
    assert_eq!(rep["summary"]["end"], "settled");
    assert!(rep["summary"]["steps"].as_u64().unwrap() < 2000);
    let why = rep["robots"][0]["why"].as_str().unwrap();
    assert!(
        why.starts_with("cannot pass B in a one-cell corridor"),
        "{why}"
    );
    assert_eq!(rep["interrupted"], false);
}

/// A run that does not end by itself: a block keeps moving beside two robots that cannot swap
/// in a corridor, and `max_steps` is the largest allowed.
const ENDLESS: &str = "[workspace]\nwidth = 12.0\nheight = 9.0\nspherical = false\n\
     [[obstacles]]\nrect = { min = [0.0, 0.0], max = [12.0, 2.0] }\n\
     [[obstacles]]\nrect = { min = [0.0, 3.0], max = [12.0, 5.0] }\n\
     [[moving_obstacles]]\nname = \"M\"\ncenter = [6.0, 7.0]\nvelocity = [1.0, 0.0]\n\
     [[robots]]\nname = \"A\"\nstart = [2.0, 2.5]\ngoal = [9.0, 2.5]\n\
     [[robots]]\nname = \"B\"\nstart = [9.0, 2.5]\ngoal = [2.0, 2.5]\n\
     [sim]\nmethod = \"reactive\"\nmax_steps = 10000000\n";

#[test]
fn ctrl_c_stops_a_run_at_the_end_of_a_step_and_writes_one_consistent_partial_run() {
    let case = Case::new();
    case.file("e.toml", ENDLESS);
    // An earlier run's files, which must not survive beside the partial one.
    catswarm(case.path(), &["demo", "--out", "out"]);
    let child = Command::new(BIN)
        .args(["run", "e.toml", "--out", "out"])
        .current_dir(case.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(sent, "kill -INT works here");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("stopping at the end of this step"));
    assert_eq!(case.out_names(), ["report.json", "trajectories.csv"]);
    let rep = read_report(&case.out());
    assert_eq!(rep["interrupted"], true);
    assert_eq!(rep["summary"]["end"], "interrupted");
    let steps = rep["summary"]["steps"].as_u64().unwrap();
    assert!(steps > 0);
    // The csv is the report's run: verify reads it whole and finds what the report says.
    let v = catswarm(case.path(), &["verify", "e.toml", "out"]);
    assert_eq!(v.status.code(), Some(1), "{}", stderr(&v));
    let last = std::fs::read_to_string(case.out().join("trajectories.csv")).unwrap();
    assert!(last
        .lines()
        .last()
        .unwrap()
        .starts_with(&format!("{steps},M,")));
}

#[test]
fn a_max_steps_beyond_what_memory_holds_warns_with_the_steps_kept() {
    let case = Case::new();
    let robots: String = (0..10)
        .map(|k| {
            format!(
                "[[robots]]\nname = \"R{k}\"\nstart = [{}.0, 1.0]\ngoal = [{}.0, 8.0]\n",
                k % 5 * 2,
                k % 5 * 2
            )
        })
        .enumerate()
        .map(|(k, r)| {
            if k >= 5 {
                r.replace(", 1.0]", ", 3.0]").replace(", 8.0]", ", 6.0]")
            } else {
                r
            }
        })
        .collect();
    case.file(
        "s.toml",
        &format!("{WS}{robots}[sim]\nmax_steps = 10000000\n"),
    );
    let out = catswarm(
        case.path(),
        &["run", "s.toml", "--out", "out", "--no-figures"],
    );
    assert_ne!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning: s.toml:")
            && stderr(&out).contains("keeps at most 3999999 steps in memory"),
        "{}",
        stderr(&out)
    );
}
