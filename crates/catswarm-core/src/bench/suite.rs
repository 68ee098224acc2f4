//! Suite files: which instances a benchmark runs, as a small TOML file.
//!
//! ```toml
//! name = "quick"          # optional
//! time_limit = 10.0       # seconds per instance, optional (the command line's --time-limit wins)
//! # Axes for every [[maps]] entry; an entry may set its own.
//! blocks = [0, 10]        # moving 1x1 blocks placed from the seed
//! moves = [8, 4]          # 8: the paper's eight directions; 4: the MAPF benchmark's moves
//! method = ["catswarm", "paper"]   # the online phase: catswarm's (default), "reactive", the paper's alone
//! separation = [0.7, 1.0] # robot separation in cells; default 0.7, MAPF's rules (see MAPF_SEPARATION)
//! scen = "1-5"            # .scen files {map}-{scen_kind}-{k}.scen: a list [1, 2] or "1-3,5"
//! scen_kind = "random"    # or "even"
//! seeds = [1]
//! max_steps = 2000        # optional, the scenario default otherwise
//!
//! [[maps]]
//! name = "random-32-32-10"   # the map file {name}.map in the data folder
//! robots = [25, 50, 100]     # the first N agents of each .scen
//! ```
//!
//! Every list may also be written as one number or a string of numbers and ranges (`"25,50"`,
//! `"1-5"`). Instances come in suite order: each `[[maps]]` entry in turn, then robots, blocks,
//! moves, methods, separations, scen files and seeds, each in the order written.

use serde::Deserialize;

use super::Instance;

/// A list as a suite file may write it: `3`, `[1, 2]` or `"1-3,5"`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum ListFile {
    One(i64),
    Many(Vec<i64>),
    Spec(String),
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SuiteFile {
    name: Option<String>,
    time_limit: Option<f64>,
    robots: Option<ListFile>,
    blocks: Option<ListFile>,
    moves: Option<ListFile>,
    method: Option<Names>,
    separation: Option<Numbers>,
    scen: Option<ListFile>,
    scen_kind: Option<String>,
    seeds: Option<ListFile>,
    max_steps: Option<i64>,
    #[serde(default)]
    maps: Vec<MapFile>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    name: String,
    robots: Option<ListFile>,
    blocks: Option<ListFile>,
    moves: Option<ListFile>,
    method: Option<Names>,
    separation: Option<Numbers>,
    scen: Option<ListFile>,
    scen_kind: Option<String>,
    seeds: Option<ListFile>,
    max_steps: Option<i64>,
}

/// Decimal numbers as a suite file may write them: `0.7` or `[0.7, 1.0]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Numbers {
    One(f64),
    Many(Vec<f64>),
}

/// Names as a suite file may write them: `"paper"` or `["catswarm", "paper"]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum Names {
    One(String),
    Many(Vec<String>),
}

/// One map and the axes to run on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The map's name, without `.map`.
    pub map: String,
    pub robots: Vec<usize>,
    pub blocks: Vec<usize>,
    /// Each 4 or 8.
    pub moves: Vec<u8>,
    /// The online phases to run.
    pub methods: Vec<crate::scenario::Method>,
    /// The robot separations to run (`sim.robot_separation`).
    pub separations: Vec<super::Separation>,
    /// `random` or `even`.
    pub scen_kind: String,
    pub scen: Vec<u32>,
    pub seeds: Vec<u64>,
    pub max_steps: Option<u32>,
}

/// A validated suite.
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    pub name: String,
    /// Seconds per instance, if the file sets it.
    pub time_limit: Option<f64>,
    pub groups: Vec<Group>,
}

/// Parses a list of whole numbers written as `"25,50"`, `"1-5"` or `"1-3,7"` (ranges inclusive).
///
/// # Example
/// ```
/// use catswarm_core::bench::parse_list;
/// assert_eq!(parse_list("1-3,7").unwrap(), [1, 2, 3, 7]);
/// assert_eq!(parse_list("25, 50").unwrap(), [25, 50]);
/// assert!(parse_list("5-1").is_err());
/// ```
pub fn parse_list(spec: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for item in spec.split(',').map(str::trim) {
        if item.starts_with('-') {
            return Err(format!("`{item}` is negative"));
        }
        let num = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| format!("`{}` is not a whole number of 0 or more", s.escape_debug()))
        };
        match item.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (num(a)?, num(b)?);
                if a > b {
                    return Err(format!("the range `{item}` runs backwards"));
                }
                if b - a >= 100_000 {
                    return Err(format!("the range `{item}` is too long"));
                }
                out.extend(a..=b);
            }
            None => out.push(num(item)?),
        }
        if out.len() > MAX_INSTANCES {
            return Err(format!("the list has more than {MAX_INSTANCES} values"));
        }
    }
    Ok(out)
}

fn list(v: &ListFile) -> Result<Vec<u64>, String> {
    match v {
        ListFile::One(n) => Ok(vec![nonneg(*n)?]),
        ListFile::Many(ns) => ns.iter().map(|&n| nonneg(n)).collect(),
        ListFile::Spec(s) => parse_list(s),
    }
}

fn nonneg(n: i64) -> Result<u64, String> {
    u64::try_from(n).map_err(|_| format!("{n} is negative"))
}

/// The most instances a group, or values a list, may hold.
pub const MAX_INSTANCES: usize = 1_000_000;

/// Checks one axis: not empty, every value within `lo..=hi`.
fn axis(field: &str, v: Vec<u64>, lo: u64, hi: u64) -> Result<Vec<u64>, String> {
    if v.is_empty() {
        return Err(format!("{field}: is empty; give at least one value"));
    }
    if let Some(bad) = v.iter().find(|&&x| x < lo || x > hi) {
        return Err(format!("{field}: {bad} is out of range ({lo} to {hi})"));
    }
    Ok(v)
}

impl Group {
    /// Checks a group's axes (the same rules as a suite file's).
    pub fn validate(&self) -> Result<(), String> {
        let at = |what: &str| format!("maps `{}`: {what}", self.map);
        if self.map.trim().is_empty() {
            return Err(
                "maps: a map's name is empty; give the map file's name without .map".into(),
            );
        }
        let check = |field: &str, v: Vec<u64>, lo, hi| axis(&at(field), v, lo, hi).map(|_| ());
        check(
            "robots",
            self.robots.iter().map(|&x| x as u64).collect(),
            1,
            1 << 20,
        )?;
        check(
            "blocks",
            self.blocks.iter().map(|&x| x as u64).collect(),
            0,
            1 << 20,
        )?;
        check(
            "scen",
            self.scen.iter().map(|&x| x as u64).collect(),
            1,
            1 << 20,
        )?;
        check("seeds", self.seeds.clone(), 0, u64::MAX)?;
        check(
            "moves",
            self.moves.iter().map(|&x| x as u64).collect(),
            0,
            255,
        )?;
        if let Some(m) = self.moves.iter().find(|&&m| m != 4 && m != 8) {
            return Err(at(&format!("moves: {m} is neither 4 nor 8")));
        }
        if self.methods.is_empty() {
            return Err(at(
                "method: is empty; give one or more of catswarm, reactive, paper",
            ));
        }
        if self.separations.is_empty() {
            return Err(at(
                "separation: is empty; give at least one value, e.g. 0.7",
            ));
        }
        if self.scen_kind != "random" && self.scen_kind != "even" {
            return Err(at(&format!(
                "scen_kind: `{}` is neither `random` nor `even`",
                self.scen_kind
            )));
        }
        if self.max_steps == Some(0) {
            return Err(at("max_steps: must be at least 1"));
        }
        let axes = [
            self.robots.len(),
            self.blocks.len(),
            self.moves.len(),
            self.methods.len(),
            self.separations.len(),
            self.scen.len(),
            self.seeds.len(),
        ];
        let count = axes.iter().try_fold(1usize, |n, &k| n.checked_mul(k));
        if count.is_none_or(|n| n > MAX_INSTANCES) {
            return Err(at(&format!(
                "the axes make more than {MAX_INSTANCES} instances; give shorter lists"
            )));
        }
        Ok(())
    }

    /// The group's instances in suite order: robots, blocks, moves, methods, separations, scen
    /// files, seeds.
    pub fn instances(&self) -> Vec<Instance> {
        let mut out = Vec::new();
        for &robots in &self.robots {
            for &blocks in &self.blocks {
                for &moves in &self.moves {
                    for &method in &self.methods {
                        for &separation in &self.separations {
                            for &scen in &self.scen {
                                for &seed in &self.seeds {
                                    out.push(Instance {
                                        map: self.map.clone(),
                                        scen_kind: self.scen_kind.clone(),
                                        scen,
                                        robots,
                                        blocks,
                                        seed,
                                        moves,
                                        method,
                                        separation,
                                        max_steps: self.max_steps,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

impl Suite {
    /// Parses and validates a suite file's text; the error names the field and what is wrong.
    ///
    /// # Example
    /// ```
    /// use catswarm_core::bench::Suite;
    /// let s = Suite::parse("moves = [8, 4]\n[[maps]]\nname = \"empty-8-8\"\nrobots = \"2,4\"\n", "s").unwrap();
    /// assert_eq!(s.instances().len(), 4);
    /// assert_eq!(s.instances()[1].moves, 4);
    /// ```
    pub fn parse(text: &str, default_name: &str) -> Result<Suite, String> {
        if text.len() as u64 > crate::limits::SUITE_BYTES {
            return Err(format!(
                "the suite is {}, more than the {} a suite file may hold",
                crate::limits::human_bytes(text.len() as u64),
                crate::limits::human_bytes(crate::limits::SUITE_BYTES)
            ));
        }
        let raw: SuiteFile = toml::from_str(text).map_err(|e| {
            let msg = e.message().to_string();
            match e.span() {
                Some(span) => {
                    let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                    format!("line {line}: {msg}")
                }
                None => msg,
            }
        })?;
        if raw.maps.is_empty() {
            return Err(
                "maps: the suite has no [[maps]] entry; add one with a name and robots".into(),
            );
        }
        if let Some(t) = raw.time_limit {
            super::check_time_limit(t).map_err(|e| format!("time_limit: {e}"))?;
        }
        let mut groups = Vec::new();
        for (i, m) in raw.maps.iter().enumerate() {
            let field = |f: &str| format!("maps[{i}] ({}).{f}", m.name);
            let pick = |own: &Option<ListFile>,
                        top: &Option<ListFile>,
                        f: &str,
                        default: &[u64]| {
                match own.as_ref().or(top.as_ref()) {
                    Some(v) => list(v).map_err(|e| format!("{}: {e}", field(f))),
                    None => Ok(default.to_vec()),
                }
            };
            let robots = pick(&m.robots, &raw.robots, "robots", &[])?;
            if robots.is_empty() {
                return Err(format!(
                    "{}: is missing or empty; give the robot counts",
                    field("robots")
                ));
            }
            let max_steps = match m.max_steps.or(raw.max_steps) {
                None => None,
                Some(v) if (1..=u32::MAX as i64).contains(&v) => Some(v as u32),
                Some(v) => {
                    return Err(format!(
                        "{}: must be at least 1, is {v}",
                        field("max_steps")
                    ))
                }
            };
            let name = m.name.trim().trim_end_matches(".map").to_string();
            let g = Group {
                map: name,
                robots: robots.into_iter().map(|x| x as usize).collect(),
                blocks: pick(&m.blocks, &raw.blocks, "blocks", &[0])?
                    .into_iter()
                    .map(|x| x as usize)
                    .collect(),
                moves: pick(&m.moves, &raw.moves, "moves", &[8])?
                    .into_iter()
                    .map(|x| match x {
                        4 | 8 => Ok(x as u8),
                        _ => Err(format!("{}: {x} is neither 4 nor 8", field("moves"))),
                    })
                    .collect::<Result<_, _>>()?,
                methods: match m.method.as_ref().or(raw.method.as_ref()) {
                    None => vec!["catswarm"],
                    Some(Names::One(n)) => vec![n.as_str()],
                    Some(Names::Many(ns)) => ns.iter().map(String::as_str).collect(),
                }
                .into_iter()
                .map(|n| {
                    crate::scenario::Method::parse(n).ok_or_else(|| {
                        format!(
                            "{}: `{n}` is not a method; use {}",
                            field("method"),
                            crate::scenario::Method::NAMES
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
                separations: match m.separation.as_ref().or(raw.separation.as_ref()) {
                    None => vec![super::MAPF_SEPARATION],
                    Some(Numbers::One(v)) => vec![*v],
                    Some(Numbers::Many(vs)) => vs.clone(),
                }
                .into_iter()
                .map(|v| {
                    super::Separation::checked(v)
                        .map_err(|e| format!("{}: {e}", field("separation")))
                })
                .collect::<Result<Vec<_>, _>>()?,
                scen_kind: m
                    .scen_kind
                    .clone()
                    .or(raw.scen_kind.clone())
                    .unwrap_or_else(|| "random".into()),
                scen: pick(&m.scen, &raw.scen, "scen", &[1])?
                    .into_iter()
                    .map(|x| x.min(u32::MAX as u64) as u32)
                    .collect(),
                seeds: pick(&m.seeds, &raw.seeds, "seeds", &[1])?,
                max_steps,
            };
            g.validate().map_err(|e| format!("maps[{i}]: {e}"))?;
            groups.push(g);
        }
        Ok(Suite {
            name: raw.name.unwrap_or_else(|| default_name.to_string()),
            time_limit: raw.time_limit,
            groups,
        })
    }

    /// Every instance in suite order.
    pub fn instances(&self) -> Vec<Instance> {
        self.groups.iter().flat_map(Group::instances).collect()
    }
}
