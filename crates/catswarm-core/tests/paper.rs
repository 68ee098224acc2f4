//! `method = "paper"` runs Algorithm 4 as the paper writes it; each of catswarm's departures is a
//! `[csa]` setting of its own, so what each buys can be measured (docs/paper.md).

use catswarm_core::scenario::{Fitness, Format, Method, Scenario, SeekCount, Source};

use crate::common::run;

/// The paper's 12 robots with `lines` added under `[sim]` and `[csa]`.
fn paper_with(sim: &str, csa: &str) -> Result<Scenario, String> {
    let text = catswarm_core::scenario::PAPER_TOML
        .replace("[sim]\n", &format!("[sim]\n{sim}\n"))
        .replace("[csa]\n", &format!("[csa]\n{csa}\n"));
    let src = Source {
        path: "paper.toml",
        stem: "paper",
        text: &text,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |_| Err("no files in this test".into())).map_err(|e| e.to_string())
}

#[test]
fn paper_method_defaults_follow_the_paper_on_spc_count_and_fitness() {
    let paper = paper_with("method = \"paper\"", "").unwrap();
    assert_eq!(paper.sim.method, Method::Paper);
    assert!(!paper.csa.spc, "the paper never sets SPC");
    assert_eq!(paper.csa.count, SeekCount::All);
    assert_eq!(paper.csa.fitness, Fitness::Points);
    let ours = paper_with("", "").unwrap();
    assert!(ours.csa.spc);
    assert_eq!(ours.csa.count, SeekCount::Moving);
    assert_eq!(ours.csa.fitness, Fitness::Length);
    // A setting written in the file wins over the method's default.
    let mixed = paper_with(
        "method = \"paper\"",
        "spc = true\ncount = \"moving\"\nfitness = \"length\"",
    )
    .unwrap();
    assert!(mixed.csa.spc);
    assert_eq!(mixed.csa.count, SeekCount::Moving);
    assert_eq!(mixed.csa.fitness, Fitness::Length);
}

#[test]
fn unknown_count_or_fitness_is_refused_naming_the_field_and_line() {
    let e = paper_with("", "count = \"some\"").unwrap_err();
    assert!(e.contains("csa.count") && e.contains("`some`"), "{e}");
    assert!(e.contains("\"all\"") && e.contains("\"moving\""), "{e}");
    let e = paper_with("", "fitness = \"steps\"").unwrap_err();
    assert!(e.contains("csa.fitness") && e.contains("`steps`"), "{e}");
}

#[test]
fn paper_method_as_written_leaves_robots_circling_their_goals() {
    // Eq. 10 over every robot keeps the last robots moving in seek mode; seek copies lie a whole
    // cell away and, without SPC, staying is no candidate: a robot whose goal is less than a cell
    // off flips between two copies for good.
    let sc = paper_with("method = \"paper\"", "").unwrap();
    let (run, v) = run(&sc);
    assert!(v.violations.is_empty(), "{:?}", v.violations);
    assert_eq!(
        run.steps, sc.sim.max_steps as usize,
        "the run uses all its steps"
    );
    let stuck: Vec<usize> = (0..sc.robots.len()).filter(|&i| !v.reached[i]).collect();
    assert!(!stuck.is_empty(), "some robot does not arrive");
    for &i in &stuck {
        let p = &run.robots[i].positions;
        let goal = sc.robots[i].goal;
        let last = p[p.len() - 1];
        assert!(
            last.distance(goal) <= 2f64.sqrt(),
            "{}: near its goal",
            sc.robots[i].name
        );
        assert_ne!(last, p[p.len() - 2], "{}: still moving", sc.robots[i].name);
        assert_eq!(
            last,
            p[p.len() - 3],
            "{}: back and forth",
            sc.robots[i].name
        );
    }
}

#[test]
fn paper_method_with_the_moving_robots_count_brings_every_robot_home() {
    for seed in 1..=3 {
        let mut sc = paper_with("method = \"paper\"", "count = \"moving\"").unwrap();
        sc.seed = seed;
        let (_, v) = run(&sc);
        assert!(v.violations.is_empty(), "seed {seed}: {:?}", v.violations);
        assert!(v.reached.iter().all(|&r| r), "seed {seed}: {:?}", v.reached);
    }
}
