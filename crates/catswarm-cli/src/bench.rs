//! `catswarm bench`: reads the suite and the MovingAI files, hands the scenarios to the core's
//! bench runner, shows progress, writes results.csv, summary.md, scaling.svg and blocks.svg.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use catswarm_core::bench::{self, Files, Group, Instance, Row, RunInfo, Status, Suite};
use catswarm_core::Scenario;
use indicatif::{ProgressBar, ProgressStyle};

use crate::args::BenchOpts;
use crate::{output, Fatal, Outcome};

/// Where `--data` points when it is not given, relative to the current folder.
const DEFAULT_DATA: &str = "../shared/data/mapf";
/// The most instances run at a time (each is a thread).
const MAX_JOBS: usize = 1024;
/// Seconds per instance when neither the flag nor the suite sets it.
const DEFAULT_TIME_LIMIT: f64 = 10.0;

/// A suite that has run: its rows in the suite's order, and how it ran.
pub struct Ran {
    pub suite: Suite,
    pub rows: Vec<Row>,
    /// Seconds per instance.
    pub time_limit: f64,
    pub jobs: usize,
    /// `Some(total)`: Ctrl-C stopped the suite after `rows.len()` of its `total` instances.
    pub interrupted_of: Option<usize>,
}

/// `catswarm bench`: runs the suite, writes its files into `--out`, prints the tally.
pub fn bench(opts: &BenchOpts) -> Result<Outcome, Fatal> {
    let ran = run(opts, std::io::stderr().is_terminal(), Some(&opts.out))?;
    let files = write(&ran, &opts.out)?;
    let rows = &ran.rows;
    let count = |s: Status| rows.iter().filter(|r| r.status == s).count();
    if let Some(total) = ran.interrupted_of {
        output::print(&format!(
            "bench {}: interrupted (Ctrl-C): {} of {total} instances finished and written\n",
            ran.suite.name,
            rows.len()
        ));
    }
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    output::print(&format!(
        "bench {}: {} instances, {} solved, {} incomplete, {} timeout, {} error{}\nwrote {}\n",
        ran.suite.name,
        rows.len(),
        count(Status::Solved),
        count(Status::Incomplete),
        count(Status::Timeout),
        count(Status::Error),
        impossible_note(rows),
        names.join(", ")
    ));
    Ok(if ran.interrupted_of.is_some() {
        Outcome::Interrupted
    } else if count(Status::Solved) == rows.len() {
        Outcome::Success
    } else {
        Outcome::Incomplete
    })
}

/// Reads the suite and its MovingAI files and runs every instance (`jobs` at a time). Progress
/// goes to stderr: a bar when `bar` (a terminal), else one line per finished instance. `out`,
/// where the results will be written, is checked once the inputs are good, before the first
/// instance runs.
pub fn run(opts: &BenchOpts, bar: bool, out: Option<&Path>) -> Result<Ran, Fatal> {
    let suite = suite(opts)?;
    let limit = opts
        .time_limit
        .or(suite.time_limit)
        .unwrap_or(DEFAULT_TIME_LIMIT);
    let field = if opts.time_limit.is_some() {
        "--time-limit"
    } else {
        "time_limit"
    };
    let limit_d = bench::check_time_limit(limit).map_err(|e| Fatal(format!("{field}: {e}")))?;
    let jobs = match opts.jobs {
        Some(0) => return Err(Fatal("--jobs: must be at least 1".into())),
        // One thread each: more than this is a typo, not a machine.
        Some(n) if n > MAX_JOBS => {
            return Err(Fatal(format!(
                "--jobs: {n} is more than {MAX_JOBS}; give the number of cores or fewer"
            )))
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let instances = suite.instances();
    // The MovingAI folder is needed only when some instance is read from its files.
    let data = if instances.iter().all(|i| bench::is_generated(&i.map)) {
        PathBuf::new()
    } else {
        data_dir(opts.data.as_deref())?
    };
    let cases = scenarios(&instances, &data)?;
    if let Some(dir) = &opts.scenarios {
        write_scenarios(&cases, &data, dir)?;
    }
    // Every input is good: find out now, not after the last instance, if --out is not writable.
    if let Some(out) = out {
        output::check_writable(out)?;
    }

    let bar = if bar {
        let b = ProgressBar::new(cases.len() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} instances, eta {eta} {msg}",
            )
            .expect("a valid progress template")
            .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let total = cases.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // Ctrl-C: the running instances finish, no other starts (see `interrupt`).
    crate::interrupt::enter(crate::interrupt::Phase::Stoppable);
    let stop = &crate::interrupt::STOP;
    let rows = bench::run_suite_until(&cases, jobs, Some(limit_d), stop, |row: &mut Row| {
        row.peak_rss_mb = peak_rss_mb();
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        match &bar {
            Some(b) => {
                b.set_message(row.instance.name());
                b.inc(1);
            }
            // Not a terminal: one line per finished instance, for logs of long runs.
            None => eprintln!("{}", progress_line(k, total, row)),
        }
    });
    crate::interrupt::enter(crate::interrupt::Phase::Other);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let interrupted_of = (rows.len() < total).then_some(total);
    Ok(Ran {
        suite,
        rows,
        time_limit: limit,
        jobs,
        interrupted_of,
    })
}

/// Writes `results.csv`, `summary.md`, `scaling.svg` and (when the suite varies the number of
/// blocks) `blocks.svg` into `out`; returns their paths.
pub fn write(ran: &Ran, out: &Path) -> Result<Vec<PathBuf>, Fatal> {
    let rows = &ran.rows;
    let info = RunInfo {
        suite: &ran.suite.name,
        time_limit: ran.time_limit,
        jobs: ran.jobs,
        interrupted_of: ran.interrupted_of,
    };
    let mut files = vec![
        ("results.csv", bench::results_csv(rows).into_bytes()),
        ("summary.md", bench::summary_md(rows, info).into_bytes()),
        ("scaling.svg", catswarm_viz::scaling_svg(rows).into_bytes()),
    ];
    // The blocks' figure only when the suite varies their number (bench/blocks.toml).
    if let Some(svg) = catswarm_viz::blocks_svg(rows) {
        files.push(("blocks.svg", svg.into_bytes()));
    }
    crate::interrupt::enter(crate::interrupt::Phase::Writing);
    let written = output::write(out, &files);
    crate::interrupt::enter(crate::interrupt::Phase::Other);
    written
}

/// `; N proven impossible` when some unsolved instance could not have been solved by any plan
/// on the grid within its steps (a block covered some goal at every step).
fn impossible_note(rows: &[Row]) -> String {
    let n = rows.iter().filter(|r| r.impossible).count();
    if n == 0 {
        String::new()
    } else {
        format!(" ({n} of them proven impossible: some goal under a block at every step)")
    }
}

fn progress_line(k: usize, total: usize, r: &Row) -> String {
    let ratio = r
        .soc_ratio()
        .map_or_else(|| "-".into(), |x| format!("{x:.3}"));
    format!(
        "[{k}/{total}] {}: {}{} {}/{} reached, {} violations, SoC/LB {ratio}, {} steps, offline {:.3} s, online {:.3} s",
        r.instance.name(),
        r.status.as_str(),
        if r.impossible { " (impossible)" } else { "" },
        r.reached,
        r.instance.robots,
        r.violations,
        r.steps,
        r.offline_seconds,
        r.online_seconds
    )
}

/// `--data`, else `$CATSWARM_DATA` (as the kernel benches read it), else
/// `../shared/data/mapf` when it exists: a clone elsewhere, or a bench started outside the
/// repository's folder, names the MovingAI folder once in the environment.
fn data_dir(given: Option<&Path>) -> Result<PathBuf, Fatal> {
    let from_env = std::env::var_os("CATSWARM_DATA").map(PathBuf::from);
    let (dir, what) = match (given, from_env) {
        (Some(d), _) => (d.to_path_buf(), "--data"),
        (None, Some(d)) => (d, "CATSWARM_DATA"),
        (None, None) if Path::new(DEFAULT_DATA).is_dir() => return Ok(PathBuf::from(DEFAULT_DATA)),
        (None, None) => {
            return Err(Fatal(format!(
                "--data: no MovingAI data folder: {DEFAULT_DATA} does not exist here; pass --data \
                 DIR (or set CATSWARM_DATA) with the .map and .scen files"
            )))
        }
    };
    if dir.is_dir() {
        Ok(dir)
    } else {
        Err(Fatal(format!(
            "{}: {what}: not a folder; pass --data DIR with the MovingAI .map and .scen files",
            dir.display()
        )))
    }
}

fn suite(opts: &BenchOpts) -> Result<Suite, Fatal> {
    if let Some(path) = &opts.suite {
        let shown = path.display();
        let text = crate::input::read_text(path, &crate::input::SUITE).map_err(|e| {
            Fatal(format!(
                "{shown}: cannot read the suite: {e}; check the path"
            ))
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        return Suite::parse(&text, &stem)
            .map_err(|e| Fatal(format!("{shown}: {e}; see `catswarm bench --help`")));
    }
    let list = |flag: &str, v: &Option<String>, default: &str| {
        bench::parse_list(v.as_deref().unwrap_or(default))
            .map_err(|e| Fatal(format!("--{flag}: {e}; give numbers like 25,50 or 1-5")))
    };
    let robots = match &opts.robots {
        Some(r) => list("robots", &Some(r.clone()), "")?,
        None => {
            return Err(Fatal(
                "--robots: missing; give the robot counts with --map, e.g. --robots 25,50".into(),
            ))
        }
    };
    let blocks = list("blocks", &opts.blocks, "0")?;
    let moves = list("moves", &opts.moves, "8")?;
    let scen = list("scen", &opts.scen, "1")?;
    let seeds = list("seeds", &opts.seeds, "1")?;
    if let Some(m) = moves.iter().find(|&&m| m != 4 && m != 8) {
        return Err(Fatal(format!("--moves: {m} is neither 4 nor 8")));
    }
    let methods = opts
        .method
        .as_deref()
        .unwrap_or("catswarm")
        .split(',')
        .map(|m| {
            catswarm_core::scenario::Method::parse(m.trim()).ok_or_else(|| {
                Fatal(format!(
                    "--method: `{}` is not a method; use {}",
                    m.trim(),
                    catswarm_core::scenario::Method::NAMES
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let separations = match opts.separation.as_deref() {
        None => vec![bench::Separation::default()],
        Some(list) => list
            .split(',')
            .map(|v| {
                let v = v.trim();
                v.parse::<f64>()
                    .map_err(|_| format!("`{v}` is not a number"))
                    .and_then(bench::Separation::checked)
                    .map_err(|e| Fatal(format!("--separation: {e}, e.g. 0.7,1.0")))
            })
            .collect::<Result<Vec<_>, _>>()?,
    };
    let mut groups = Vec::new();
    for map in &opts.map {
        let g = Group {
            map: map.trim().trim_end_matches(".map").to_string(),
            robots: robots.iter().map(|&x| x as usize).collect(),
            blocks: blocks.iter().map(|&x| x as usize).collect(),
            moves: moves.iter().map(|&x| x as u8).collect(),
            methods: methods.clone(),
            separations: separations.clone(),
            scen_kind: opts.scen_kind.clone().unwrap_or_else(|| "random".into()),
            scen: scen
                .iter()
                .map(|&x| x.min(u32::MAX as u64) as u32)
                .collect(),
            seeds: seeds.clone(),
            max_steps: opts.max_steps,
        };
        g.validate().map_err(|e| Fatal(format!("--map: {e}")))?;
        groups.push(g);
    }
    Ok(Suite {
        name: opts.map.join("+"),
        time_limit: None,
        groups,
    })
}

/// Reads each map and `.scen` file once and builds every instance's scenario (a generated
/// continuous world, `@ring` or `@disc`, reads no file).
fn scenarios(instances: &[Instance], data: &Path) -> Result<Vec<(Instance, Scenario)>, Fatal> {
    let mut texts: HashMap<String, (String, String)> = HashMap::new();
    let mut read = |name: String| -> Result<(String, String), Fatal> {
        if let Some(t) = texts.get(&name) {
            return Ok(t.clone());
        }
        let p = data.join(&name);
        let shown = p.display().to_string();
        let kind = if name.ends_with(".scen") {
            &crate::input::SCEN
        } else {
            &crate::input::MAP
        };
        let text = crate::input::read_text(&p, kind).map_err(|e| {
            Fatal(format!(
                "{shown}: cannot read: {e}; check the map name and scen numbers, or pass --data DIR"
            ))
        })?;
        texts.insert(name, (shown.clone(), text.clone()));
        Ok((shown, text))
    };
    let mut out = Vec::with_capacity(instances.len());
    for inst in instances {
        if bench::is_generated(&inst.map) {
            let sc = bench::continuous_scenario(inst).map_err(|e| Fatal(e.to_string()))?;
            out.push((inst.clone(), sc));
            continue;
        }
        let (map_path, map_text) = read(inst.map_file())?;
        let (scen_path, scen_text) = read(inst.scen_file())?;
        let files = Files {
            map_path: &map_path,
            map_text: &map_text,
            scen_path: &scen_path,
            scen_text: &scen_text,
        };
        let sc = bench::build_scenario(inst, files).map_err(|e| Fatal(e.to_string()))?;
        out.push((inst.clone(), sc));
    }
    Ok(out)
}

/// Writes each instance's scenario file into `dir` (see `--scenarios`): the same scenario the
/// bench runs, the map and `.scen` named by absolute path so the file runs from anywhere.
fn write_scenarios(cases: &[(Instance, Scenario)], data: &Path, dir: &Path) -> Result<(), Fatal> {
    let fail = |p: &Path, e: std::io::Error| Fatal(format!("--scenarios: {}: {e}", p.display()));
    std::fs::create_dir_all(dir).map_err(|e| fail(dir, e))?;
    for (inst, sc) in cases {
        let text = if bench::is_generated(&inst.map) {
            bench::continuous_toml(inst)
        } else {
            let abs = |name: String| {
                let p = data.join(name);
                std::fs::canonicalize(&p).unwrap_or(p).display().to_string()
            };
            bench::scenario_toml_at(
                inst,
                &sc.moving,
                &abs(inst.map_file()),
                &abs(inst.scen_file()),
            )
        };
        let path = dir.join(format!("{}.toml", inst.name().replace('/', "_")));
        std::fs::write(&path, text).map_err(|e| fail(&path, e))?;
    }
    Ok(())
}

/// The process's peak resident memory so far (`VmHWM` of /proc/self/status), in MiB: a
/// process-wide peak, over every instance run before and beside the one just finished. `None`
/// where /proc is not there.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
