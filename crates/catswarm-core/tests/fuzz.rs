//! Every reader against hostile text: arbitrary bytes and mutated valid files go into the scenario
//! (TOML and JSON, with its map and `.scen`), `.map`, `.scen`, `trajectories.csv` and suite
//! readers. None may panic, and each answers within a time bound (the inputs are bounded, so
//! memory is too). The inputs that once broke something live in `tests/data/regressions/`: those
//! under `refuse/` must be refused, those under `accept/` accepted.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use catswarm_core::bench::{parse_list, Suite};
use catswarm_core::mapf::{parse_scen, GridMap};
use catswarm_core::scenario::{Format, Scenario, Source, PAPER_TOML};
use catswarm_core::verify::{parse_csv, verify};
use catswarm_core::{online, report, Workspace};
use proptest::prelude::*;

/// The longest any reader may take on one fuzz input (debug build, a shared machine).
const BOUND: Duration = Duration::from_secs(3);

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn read(name: &str) -> String {
    std::fs::read_to_string(data().join(name)).expect("test data")
}

/// Runs `f` and fails when it takes longer than [`BOUND`].
fn bounded<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    assert!(t.elapsed() < BOUND, "{what} took {:?}", t.elapsed());
    out
}

const MAP: &str = "empty-8-8.map";
const SCEN: &str = "empty-8-8-random-1.scen";

/// A scenario on a map with its `.scen`, both texts given (so either can be the mutated one).
fn load_on_map(toml: &str, map: &str, scen: &str) -> Result<Scenario, String> {
    let src = Source {
        path: "fuzz.toml",
        stem: "fuzz",
        text: toml,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |name| match name {
        MAP => Ok((name.into(), map.into())),
        SCEN => Ok((name.into(), scen.into())),
        _ => Err(format!("no file {name}")),
    })
    .map_err(|e| e.to_string())
}

fn load_text(text: &str, format: Format) -> Result<Scenario, String> {
    let src = Source {
        path: "fuzz",
        stem: "fuzz",
        text,
        format,
    };
    Scenario::load(src, &mut |name| Err(format!("no file {name}"))).map_err(|e| e.to_string())
}

fn map_scenario() -> String {
    format!("[workspace]\nmap = \"{MAP}\"\n[robots_from_scen]\nfile = \"{SCEN}\"\ncount = 3\n")
}

const JSON: &str = r#"{"name": "j", "seed": 2, "workspace": {"width": 12.0, "height": 9.0},
 "obstacles": [{"circle": {"center": [6.0, 4.0], "radius": 1.0}},
               {"polygon": [[1.0, 6.0], [3.0, 6.0], [2.0, 8.0]]}],
 "moving_obstacles": [{"name": "M", "center": [9.0, 2.0], "velocity": [1.0, 0.0]}],
 "robots": [{"name": "A", "start": [1.0, 1.0], "goal": [10.0, 7.0]}],
 "sim": {"max_steps": 60}}"#;

const SUITE: &str = "name = \"s\"\ntime_limit = 2.0\nseeds = \"1-2\"\nmoves = [8, 4]\n\
    [[maps]]\nname = \"empty-8-8\"\nrobots = \"2,4\"\nblocks = [0, 1]\nmax_steps = 100\n";

/// The paper's scenario and the trajectories.csv of a short run of it, made once.
fn paper_run() -> &'static (Scenario, String) {
    static RUN: OnceLock<(Scenario, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let mut sc = Scenario::paper();
        sc.sim.max_steps = 12;
        let ws = Workspace::for_scenario(&sc);
        let paths = catswarm_core::offline::plan_all(&ws, &sc.robots, &sc.apf).unwrap();
        let run = online::simulate(&sc, &ws, &paths);
        let csv = report::trajectories_csv(&sc, &run);
        (sc, csv)
    })
}

/// Every reader on one text; none may panic or run long.
fn every_reader(text: &str) {
    bounded("toml", || load_text(text, Format::Toml).ok());
    bounded("json", || load_text(text, Format::Json).ok());
    bounded("map", || GridMap::parse(text).ok());
    bounded("scen", || parse_scen(text).ok());
    bounded("suite", || Suite::parse(text, "fuzz").ok());
    bounded("list", || parse_list(text).ok());
    let (sc, _) = paper_run();
    if let Ok(t) = bounded("csv", || parse_csv(sc, text)) {
        bounded("verify", || verify(sc, &t));
    }
}

/// Tokens a careless or hostile user types: extreme numbers, brackets, quotes, control bytes.
const TOKENS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "-1",
    "-0.0",
    "0",
    "4294967296",
    "18446744073709551616",
    "99999999",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "'",
    ",",
    "=",
    "\n",
    "\r\n",
    "\t",
    "\u{feff}",
    "\u{0}",
    "é",
    "[1.0, 2.0, 3.0]",
    "[]",
    "@",
    ".",
    "version 2",
    "#",
    "[[",
    "]]",
    "\\",
    "true",
];

#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, usize),
    RepeatLine(usize, usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(i, k)| Edit::Insert(i, k)),
        (any::<usize>(), 1usize..50).prop_map(|(i, n)| Edit::RepeatLine(i, n)),
    ];
    proptest::collection::vec(edit, 1..6)
}

/// `text` with the edits applied (positions taken modulo its length), as lossy UTF-8.
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let at = |i: usize, len: usize| if len == 0 { 0 } else { i % len };
        match *e {
            Edit::Flip(i, x) if !b.is_empty() => {
                let k = at(i, b.len());
                b[k] = x;
            }
            Edit::Flip(..) => {}
            Edit::Delete(i, n) => {
                let k = at(i, b.len());
                let end = (k + n).min(b.len());
                b.drain(k..end);
            }
            Edit::Insert(i, t) => {
                let k = at(i, b.len() + 1);
                b.splice(k..k, TOKENS[t].bytes());
            }
            Edit::RepeatLine(i, n) => {
                let s = String::from_utf8_lossy(&b).into_owned();
                let lines: Vec<&str> = s.split_inclusive('\n').collect();
                if lines.is_empty() {
                    continue;
                }
                let k = at(i, lines.len());
                let mut out: Vec<&str> = lines[..=k].to_vec();
                out.extend(std::iter::repeat_n(lines[k], n));
                out.extend(&lines[k + 1..]);
                b = out.concat().into_bytes();
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// 256 cases per test in CI (well under a minute); `PROPTEST_CASES=100000` for a long hunt.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        // Shrinking a failure is worth its time; a passing run stays well under a minute.
        max_shrink_iters: 2000,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_never_panic_any_reader(bytes in proptest::collection::vec(any::<u8>(), 0..1500)) {
        every_reader(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn a_mutated_scenario_never_panics(e in edits(), json in any::<bool>()) {
        let (text, format) = if json { (JSON, Format::Json) } else { (PAPER_TOML, Format::Toml) };
        let text = mutate(text, &e);
        bounded("scenario", || load_text(&text, format).ok());
    }

    #[test]
    fn a_scenario_with_a_mutated_map_or_scen_never_panics(e in edits(), which in 0..3u8) {
        let (mut toml, mut map, mut scen) = (map_scenario(), read(MAP), read(SCEN));
        match which {
            0 => toml = mutate(&toml, &e),
            1 => map = mutate(&map, &e),
            _ => scen = mutate(&scen, &e),
        }
        bounded("map scenario", || load_on_map(&toml, &map, &scen).ok());
    }

    #[test]
    fn a_mutated_trajectories_csv_never_panics_parse_or_verify(e in edits()) {
        let (sc, csv) = paper_run();
        let text = mutate(csv, &e);
        if let Ok(t) = bounded("csv", || parse_csv(sc, &text)) {
            bounded("verify", || verify(sc, &t));
        }
    }

    #[test]
    fn a_mutated_suite_never_panics(e in edits()) {
        let text = mutate(SUITE, &e);
        if let Ok(s) = bounded("suite", || Suite::parse(&text, "fuzz")) {
            // Building the instance list is bounded by the suite's own caps.
            bounded("instances", || s.instances().len());
        }
    }
}

/// The regression files: `(path, text)` under `tests/data/regressions/{dir}`.
fn regressions(dir: &str) -> Vec<(PathBuf, String)> {
    let root = data().join("regressions").join(dir);
    let mut out: Vec<(PathBuf, String)> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .map(|e| e.expect("a directory entry").path())
        .map(|p| {
            let bytes = std::fs::read(&p).expect("a regression file");
            (p, String::from_utf8_lossy(&bytes).into_owned())
        })
        .collect();
    out.sort();
    out
}

/// One regression file through its reader, chosen by its name: `*.json` and `*.toml` are
/// scenarios (naming files from `regressions/files/`), `*.suite.toml` suites, `*.map`, `*.scen`,
/// and `*.csv` the paper's trajectories.
fn read_regression(path: &Path, text: &str) -> Result<(), String> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let files = data().join("regressions/files");
    let mut resolve = |f: &str| {
        std::fs::read_to_string(files.join(f))
            .map(|t| (f.to_string(), t))
            .map_err(|e| e.to_string())
    };
    let mut scenario = |format| {
        let src = Source {
            path: &name,
            stem: "regression",
            text,
            format,
        };
        Scenario::load(src, &mut resolve)
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    if name.ends_with(".suite.toml") {
        Suite::parse(text, "regression").map(|_| ())
    } else if name.ends_with(".toml") {
        scenario(Format::Toml)
    } else if name.ends_with(".json") {
        scenario(Format::Json)
    } else if name.ends_with(".map") {
        GridMap::parse(text).map(|_| ()).map_err(|e| e.to_string())
    } else if name.ends_with(".scen") {
        parse_scen(text).map(|_| ()).map_err(|e| e.to_string())
    } else if name.ends_with(".csv") {
        parse_csv(&paper_run().0, text)
            .map(|_| ())
            .map_err(|e| e.to_string())
    } else {
        panic!("{name}: no reader for this kind of file")
    }
}

#[test]
fn inputs_that_once_were_accepted_or_panicked_are_refused() {
    let cases = regressions("refuse");
    assert!(cases.len() >= 10);
    for (path, text) in cases {
        let got = bounded("regression", || read_regression(&path, &text));
        assert!(got.is_err(), "{} was accepted", path.display());
        println!("{}: {}", path.display(), got.unwrap_err());
    }
}

#[test]
fn inputs_that_once_were_refused_wrongly_are_accepted() {
    for (path, text) in regressions("accept") {
        let got = bounded("regression", || read_regression(&path, &text));
        assert!(got.is_ok(), "{}: {}", path.display(), got.unwrap_err());
    }
}
