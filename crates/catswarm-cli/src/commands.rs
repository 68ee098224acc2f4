//! The commands: each reads its input, runs the core's phases, and writes its outputs only
//! once everything that can fail on bad input has passed.

use std::path::Path;
use std::time::Instant;

use catswarm_core::offline::{plan_all, OfflinePath};
use catswarm_core::report::{self, PlanReport, RunReport, Timings};
use catswarm_core::{online, verify, Workspace};
use catswarm_viz::Scene;

use crate::args::{Command, OutOpts, RunOpts};
use crate::input::{self, Loaded};
use crate::progress::Progress;
use crate::{figures, output, table, Fatal, Outcome};

pub fn dispatch(cmd: Command) -> Result<Outcome, Fatal> {
    match cmd {
        Command::Demo(opts) => run(input::paper(), &opts),
        Command::Run { scenario, opts } => run(input::load(&scenario)?, &opts),
        Command::Plan { scenario, out } => plan(input::load(&scenario)?, &out),
        Command::Verify { scenario, dir } => check(input::load(&scenario)?, &dir),
        Command::Bench(opts) => crate::bench::bench(&opts),
    }
}

/// The offline phase (timed): the prepared workspace (for the scenario's move rule) and every
/// robot's path.
fn offline(loaded: &Loaded) -> Result<(Workspace, Vec<OfflinePath>, f64), Fatal> {
    let sc = &loaded.scenario;
    let t = Instant::now();
    let ws = Workspace::for_scenario(sc);
    let paths = plan_all(&ws, &sc.robots, &sc.apf).map_err(|e| loaded.plan_error(&e))?;
    Ok((ws, paths, t.elapsed().as_secs_f64()))
}

/// The robot `--field-robot` names (the first robot by default), checked before any work.
fn field_robot(loaded: &Loaded, opts: &RunOpts) -> Result<usize, Fatal> {
    let Some(name) = &opts.field_robot else {
        return Ok(0);
    };
    catswarm_viz::robot_index(&loaded.scenario, name).ok_or_else(|| {
        let robots = &loaded.scenario.robots;
        let mut names: Vec<&str> = robots.iter().take(8).map(|r| r.name.as_str()).collect();
        if robots.len() > names.len() {
            names.push("...");
        }
        Fatal(format!(
            "{}: --field-robot: the scenario has no robot named `{name}`; name one of {}",
            loaded.path,
            names.join(", ")
        ))
    })
}

fn run(mut loaded: Loaded, opts: &RunOpts) -> Result<Outcome, Fatal> {
    if let Some(seed) = opts.seed {
        loaded.scenario.seed = seed;
    }
    let field_robot = field_robot(&loaded, opts)?;
    let (ws, paths, offline_seconds) = offline(&loaded)?;
    let sc = &loaded.scenario;

    let t = Instant::now();
    let mut bar = Progress::new("online phase", u64::from(sc.sim.max_steps));
    let run = online::simulate_with(sc, &ws, &paths, &mut |step| bar.set(step as u64));
    bar.finish();
    let online_seconds = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let verdict = verify::verify(sc, &report::trajectories(sc, &run));
    let verify_seconds = t.elapsed().as_secs_f64();

    let measured = Timings {
        offline: offline_seconds,
        online: online_seconds,
        verify: verify_seconds,
        seek: run.seek_seconds,
    };
    let written = if opts.out.reproducible {
        Timings::default()
    } else {
        measured
    };
    let rep = RunReport::new(sc, &paths, &run, &verdict, written);
    let csv = report::trajectories_csv(sc, &run);
    let mut outputs = vec![
        ("report.json", rep.to_json().into_bytes()),
        ("trajectories.csv", csv.into_bytes()),
    ];
    if !opts.no_figures {
        let scene = Scene {
            scenario: sc,
            workspace: &ws,
            paths: &paths,
            run: &run,
            verdict: &verdict,
        };
        outputs.extend(figures::render(&scene, field_robot));
    }
    let files = output::write(&opts.out.out, &outputs)?;
    if opts.no_figures {
        output::remove_stale(&opts.out.out, &figures::NAMES)?;
    }

    output::print(&table::run(&rep, &measured, &files));
    Ok(if rep.success() {
        Outcome::Success
    } else {
        Outcome::Incomplete
    })
}

fn plan(loaded: Loaded, out: &OutOpts) -> Result<Outcome, Fatal> {
    let (_, paths, seconds) = offline(&loaded)?;
    let written = if out.reproducible { 0.0 } else { seconds };
    let rep = PlanReport::new(&loaded.scenario, &paths, written);
    let files = output::write(&out.out, &[("report.json", rep.to_json().into_bytes())])?;
    output::print(&table::plan(&rep, seconds, &files));
    Ok(Outcome::Success)
}

fn check(loaded: Loaded, dir: &Path) -> Result<Outcome, Fatal> {
    let path = dir.join("trajectories.csv");
    let shown = path.display();
    let text = input::read_text(&path, &input::csv_kind(&loaded.scenario)).map_err(|e| {
        Fatal(format!(
            "{shown}: cannot read: {e}; give the folder a run of this scenario wrote"
        ))
    })?;
    let traj = verify::parse_csv(&loaded.scenario, &text).map_err(|e| {
        let at = e.line.map(|l| format!(":{l}")).unwrap_or_default();
        Fatal(format!(
            "{shown}{at}: {}; give the trajectories.csv a run of this scenario wrote",
            e.message
        ))
    })?;
    let verdict = verify::verify(&loaded.scenario, &traj);
    output::print(&table::verdict(&verdict));
    let ok = verdict.violations.is_empty() && verdict.reached.iter().all(|&r| r);
    Ok(if ok {
        Outcome::Success
    } else {
        Outcome::Incomplete
    })
}
