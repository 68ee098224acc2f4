//! The commands: each reads its input, runs the core's phases, and writes its outputs only
//! once everything that can fail on bad input has passed.

use std::path::Path;

use catswarm_core::report::PlanReport;
use catswarm_core::run::End;
use catswarm_core::{solution, verify};

use crate::args::{Command, OutOpts, RunOpts};
use crate::input::{self, Loaded};
use crate::interrupt::{self, Phase};
use crate::progress::Progress;
use crate::{output, pipeline, table, Fatal, Outcome};

/// Runs one command.
pub fn dispatch(cmd: Command) -> Result<Outcome, Fatal> {
    match cmd {
        Command::Demo(opts) => run(input::paper(), &opts),
        Command::Run { scenario, opts } => run(input::load(&scenario)?, &opts),
        Command::Plan { scenario, out } => plan(input::load(&scenario)?, &out),
        Command::Verify { scenario, dir } => check(input::load(&scenario)?, &dir),
        Command::Bench(opts) => crate::bench::bench(&opts),
    }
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
    let max_steps = u64::from(loaded.scenario.sim.max_steps);
    let mut bar = Progress::new("online phase", max_steps);
    // Ctrl-C from here to the end of the online phase stops it at the end of a step.
    interrupt::enter(Phase::Stoppable);
    let done = pipeline::execute(loaded, None, &mut |step| {
        bar.set(step as u64);
        !interrupt::requested()
    });
    interrupt::enter(Phase::Other);
    let done = done?;
    bar.finish();
    let interrupted = done.run.end == End::Interrupted;

    let rep = done.report(opts.out.reproducible);
    // An interrupted run is written without figures: drawing takes long, and it was asked to
    // stop (an earlier run's figures are removed, so the folder holds one run).
    let figures = (!opts.no_figures && !interrupted).then_some(field_robot);
    let files = done.save(&opts.out.out, &rep, figures)?;

    output::print(&table::run(&rep, &done.timings, &files));
    Ok(if interrupted {
        Outcome::Interrupted
    } else if rep.success() {
        Outcome::Success
    } else {
        Outcome::Incomplete
    })
}

fn plan(loaded: Loaded, out: &OutOpts) -> Result<Outcome, Fatal> {
    let (_, paths, seconds) = pipeline::offline(&loaded)?;
    let written = if out.reproducible { 0.0 } else { seconds };
    let rep = PlanReport::new(&loaded.scenario, &paths, written);
    interrupt::enter(Phase::Writing);
    let files = output::write(&out.out, &[("report.json", rep.to_json().into_bytes())]);
    interrupt::enter(Phase::Other);
    let files = files?;
    output::print(&table::plan(&rep, seconds, &files));
    Ok(Outcome::Success)
}

/// `catswarm verify SCENARIO DIR|FILE`: a folder's `trajectories.csv`, or a file: a
/// `trajectories.csv` or a solution file in mapf-visualizer's format (LaCAM3's `result.txt`).
fn check(loaded: Loaded, given: &Path) -> Result<Outcome, Fatal> {
    if !given.exists() {
        return Err(Fatal(format!(
            "{}: no such folder or file; give the folder a run wrote (it holds trajectories.csv), \
             or a solution file",
            given.display()
        )));
    }
    let path = if given.is_dir() {
        given.join("trajectories.csv")
    } else {
        given.to_path_buf()
    };
    let shown = path.display();
    let text = input::read_text(&path, &input::csv_kind(&loaded.scenario)).map_err(|e| {
        Fatal(format!(
            "{shown}: cannot read: {e}; give the folder a run wrote, or a solution file"
        ))
    })?;
    let (parsed, fix) = if solution::is_solution(&text) {
        (
            solution::parse_solution(&loaded.scenario, &text),
            "give a solution (`t:(x,y),...,` lines, one tuple per robot) for this scenario's robots",
        )
    } else {
        (
            verify::parse_csv(&loaded.scenario, &text),
            "give the trajectories.csv a run of this scenario wrote",
        )
    };
    let traj = parsed.map_err(|e| {
        let at = e.line.map(|l| format!(":{l}")).unwrap_or_default();
        Fatal(format!("{shown}{at}: {}; {fix}", e.message))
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
