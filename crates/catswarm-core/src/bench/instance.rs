//! One benchmark instance as a scenario: the map and `.scen` texts, the first N agents, moving
//! blocks placed from the seed; and the instance's lower bound on the sum of costs.

use std::collections::VecDeque;
use std::fmt::Write;

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::Instance;
use crate::geometry::Point;
use crate::mapf::GridMap;
use crate::online::{doomed_at_start, never_all_home};
use crate::scenario::{Format, InputError, MovingBlock, Robot, Scenario, Source};
use crate::workspace::{Node, Workspace, DIRS};

/// How far (Chebyshev, in cells) a block starts from every robot start, at least: 2, so that no
/// block can reach a robot that stays during the first step, whichever way the block moves
/// (a 1×1 block one cell from a robot's side is exactly `obstacle_clearance` = 0.5 away, which
/// is allowed); getting out of its way afterwards is the planner's job. (It was 3, which left no
/// cell for blocks on a 32 × 32 map from 200 robots on.)
pub const BLOCK_START_DISTANCE: i64 = 2;

/// The map and `.scen` files of an instance, as read by the caller: the path to show in
/// messages and the text.
#[derive(Debug, Clone, Copy)]
pub struct Files<'a> {
    pub map_path: &'a str,
    pub map_text: &'a str,
    pub scen_path: &'a str,
    pub scen_text: &'a str,
}

/// The scenario file of an instance, written in memory (the suite's instances are scenarios like
/// any other, validated by [`Scenario::load`]).
pub fn scenario_toml(inst: &Instance, blocks: &[MovingBlock]) -> String {
    scenario_toml_at(inst, blocks, &inst.map_file(), &inst.scen_file())
}

/// [`scenario_toml`] naming the map and `.scen` files by the paths given (a scenario file to
/// run alone: `catswarm bench --scenarios`).
pub fn scenario_toml_at(inst: &Instance, blocks: &[MovingBlock], map: &str, scen: &str) -> String {
    // A TOML string, quoted and escaped (map names are file names, but any may be given).
    let quote = |v: &str| toml::Value::String(v.to_string()).to_string();
    let mut s = String::new();
    let _ = writeln!(s, "name = {}", quote(&inst.name()));
    let _ = writeln!(s, "seed = {}", inst.seed);
    let _ = writeln!(s, "[workspace]\nmap = {}", quote(map));
    let _ = writeln!(
        s,
        "[robots_from_scen]\nfile = {}\ncount = {}",
        quote(scen),
        inst.robots
    );
    let _ = writeln!(
        s,
        "[sim]\nmoves = {}\nmethod = \"{}\"\nrobot_separation = {:?}",
        inst.moves,
        inst.method.as_str(),
        inst.separation.get()
    );
    if let Some(m) = inst.max_steps {
        let _ = writeln!(s, "max_steps = {m}");
    }
    for b in blocks {
        let _ = writeln!(
            s,
            "[[moving_obstacles]]\nname = \"{}\"\ncenter = [{:?}, {:?}]\nsize = [{:?}, {:?}]\nvelocity = [{:?}, {:?}]",
            b.name, b.center.x, b.center.y, b.size.x, b.size.y, b.velocity.x, b.velocity.y
        );
    }
    s
}

/// Builds and validates an instance's scenario: the map, the first `robots` agents of the
/// `.scen`, `[sim] moves`, and `blocks` moving blocks placed by [`place_finishable_blocks`].
pub fn build_scenario(inst: &Instance, files: Files<'_>) -> Result<Scenario, InputError> {
    let (map_file, scen_file) = (inst.map_file(), inst.scen_file());
    let label = format!("bench instance {}", inst.name());
    let load = |text: &str| {
        let mut resolve = |name: &str| -> Result<(String, String), String> {
            if name == map_file {
                Ok((files.map_path.to_string(), files.map_text.to_string()))
            } else if name == scen_file {
                Ok((files.scen_path.to_string(), files.scen_text.to_string()))
            } else {
                Err(format!("the bench instance names no file `{name}`"))
            }
        };
        let src = Source {
            path: &label,
            stem: &label,
            text,
            format: Format::Toml,
        };
        Scenario::load(src, &mut resolve)
    };
    let sc = load(&scenario_toml(inst, &[]))?;
    if inst.blocks == 0 {
        return Ok(sc);
    }
    let blocks =
        place_finishable_blocks(&sc, inst.blocks, inst.seed).map_err(|problem| InputError {
            file: label.clone(),
            line: None,
            field: "blocks".into(),
            problem,
            fix: "ask for fewer blocks or fewer robots".into(),
        })?;
    load(&scenario_toml(inst, &blocks))
}

/// The blocks `catswarm bench` places for `sc` (a scenario on a map, its blocks ignored):
/// [`place_blocks`]'s draw, drawn again from the same stream, up to [`BLOCK_DRAWS`] draws, while
/// no plan could finish within `sc.sim.max_steps` under it ([`never_all_home`]: at every step
/// some goal is covered by a block) or some robot must be hit whatever it does
/// ([`doomed_at_start`]: every path from its start is cut over the blocks' first steps). Either
/// instance measures no planner (issue 9's rooms and mazes). When no draw avoids both, the
/// first that can be finished is kept, else the last. Fails as [`place_blocks`] does.
pub fn place_finishable_blocks(
    sc: &Scenario,
    count: usize,
    seed: u64,
) -> Result<Vec<MovingBlock>, String> {
    let map = sc
        .map()
        .ok_or("moving blocks are placed on a map's cells")?;
    let starts: Vec<Point> = sc.robots.iter().map(|r| r.start).collect();
    let cells = block_cells(map, &starts);
    if cells.len() < count {
        return Err(too_few_cells(count, cells.len()));
    }
    let ws = Workspace::for_scenario(sc);
    let steps = sc.sim.max_steps as usize;
    // A run lasts at least until the farthest robot could be home: a hit forced by then is
    // certain.
    let farthest = farthest_goal(&ws, &sc.robots);
    let mut rng = blocks_rng(seed);
    let mut drawn = sc.clone();
    // The first draw that can be finished, kept when no draw is also free of doomed robots.
    let mut finishable = None;
    for _ in 0..BLOCK_DRAWS {
        drawn.moving = draw_blocks(cells.clone(), count, &mut rng);
        let doomed = !doomed_at_start(&drawn, &ws, farthest).is_empty();
        if (finishable.is_none() || !doomed) && never_all_home(&drawn, &ws, steps).is_none() {
            if !doomed {
                return Ok(drawn.moving);
            }
            finishable = Some(drawn.moving.clone());
        }
    }
    Ok(finishable.unwrap_or(drawn.moving))
}

/// Placements drawn for one instance, at most: the first that is neither provably impossible
/// nor dooms a robot is kept (almost always the first draw; room-32-32-4 and maze-32-32-2 with
/// many blocks need more, and some find none: see [`place_finishable_blocks`]; `results.csv`
/// then says `impossible` or `unavoidable`).
pub const BLOCK_DRAWS: usize = 20;

/// The stream the placements are drawn from: stream 1 of ChaCha8 from the seed, so the draws
/// do not repeat the simulation's.
fn blocks_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    rng
}

fn too_few_cells(count: usize, cells: usize) -> String {
    format!(
        "{count} moving blocks asked for, but only {cells} free cells lie at least {BLOCK_START_DISTANCE} cells from every robot start"
    )
}

/// Places `count` moving 1×1 blocks on free cells of `map`, from `seed` (stream 1 of ChaCha8, so
/// the draws do not repeat the simulation's): each on its own cell, at least
/// [`BLOCK_START_DISTANCE`] cells (Chebyshev) from every robot start, with a velocity of one cell
/// per step in one of the eight directions. Blocks are named `M1`, `M2`, ... Fails when fewer
/// cells than `count` qualify.
///
/// # Example
/// ```
/// use catswarm_core::{bench::place_blocks, mapf::GridMap, Point};
/// let map = GridMap::parse("type octile\nheight 8\nwidth 8\nmap\n........\n........\n........\n........\n........\n........\n........\n........\n").unwrap();
/// let starts = [Point::new(0.0, 0.0)];
/// let a = place_blocks(&map, &starts, 3, 7).unwrap();
/// assert_eq!(a, place_blocks(&map, &starts, 3, 7).unwrap());
/// assert!(a.iter().all(|b| (b.center.x - 0.0).abs().max((b.center.y - 0.0).abs()) >= 2.0));
/// ```
pub fn place_blocks(
    map: &GridMap,
    starts: &[Point],
    count: usize,
    seed: u64,
) -> Result<Vec<MovingBlock>, String> {
    let cells = block_cells(map, starts);
    if cells.len() < count {
        return Err(too_few_cells(count, cells.len()));
    }
    Ok(draw_blocks(cells, count, &mut blocks_rng(seed)))
}

/// The free cells of `map` at least [`BLOCK_START_DISTANCE`] cells from every start.
fn block_cells(map: &GridMap, starts: &[Point]) -> Vec<(i64, i64)> {
    let (w, h) = (map.width(), map.height());
    // Cells within BLOCK_START_DISTANCE - 1 of a start are out.
    let mut near = vec![false; w * h];
    let r = BLOCK_START_DISTANCE - 1;
    for s in starts {
        let (sx, sy) = (s.x.round() as i64, s.y.round() as i64);
        for y in (sy - r).max(0)..=(sy + r).min(h as i64 - 1) {
            for x in (sx - r).max(0)..=(sx + r).min(w as i64 - 1) {
                near[y as usize * w + x as usize] = true;
            }
        }
    }
    (0..h as i64)
        .flat_map(|y| (0..w as i64).map(move |x| (x, y)))
        .filter(|&(x, y)| !map.is_blocked(x, y) && !near[y as usize * w + x as usize])
        .collect()
}

/// `count` blocks on distinct cells of `cells` (at least `count` of them), each with a
/// direction, drawn from `rng`.
fn draw_blocks(mut cells: Vec<(i64, i64)>, count: usize, rng: &mut ChaCha8Rng) -> Vec<MovingBlock> {
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let j = rng.gen_range(k..cells.len());
        cells.swap(k, j);
        let (x, y) = cells[k];
        let (dx, dy) = DIRS[rng.gen_range(0..DIRS.len())];
        out.push(MovingBlock {
            name: format!("M{}", k + 1),
            center: Point::new(x as f64, y as f64),
            size: Point::new(1.0, 1.0),
            velocity: Point::new(dx as f64, dy as f64),
        });
    }
    out
}

/// Breadth-first search state, reused between robots.
#[derive(Debug, Default)]
pub struct Bfs {
    seen: Vec<u32>,
    depth: Vec<u32>,
    generation: u32,
    queue: VecDeque<Node>,
}

impl Bfs {
    /// The fewest moves over the workspace's edges (8- or 4-connected, as it was built) from
    /// node `from` to node `to`, each move one step; `None` when `to` cannot be reached.
    pub fn steps(&mut self, ws: &Workspace, from: Node, to: Node) -> Option<u32> {
        if self.seen.len() != ws.len() || self.generation == u32::MAX {
            self.seen = vec![0; ws.len()];
            self.depth = vec![0; ws.len()];
            self.generation = 0;
        }
        self.generation += 1;
        let g = self.generation;
        if !ws.free.data[from] || !ws.free.data[to] {
            return None;
        }
        self.queue.clear();
        self.seen[from] = g;
        self.depth[from] = 0;
        self.queue.push_back(from);
        while let Some(n) = self.queue.pop_front() {
            if n == to {
                return Some(self.depth[n]);
            }
            let d = self.depth[n] + 1;
            for (m, _) in ws.neighbors(n) {
                if self.seen[m] != g {
                    self.seen[m] = g;
                    self.depth[m] = d;
                    self.queue.push_back(m);
                }
            }
        }
        None
    }
}

/// The most grid steps any robot needs to its goal (the makespan's lower bound; `usize::MAX`
/// when some goal cannot be reached): no run of the fleet ends sooner.
pub fn farthest_goal(ws: &Workspace, robots: &[Robot]) -> usize {
    goal_steps(ws, robots)
        .into_iter()
        .map(|s| s.map_or(usize::MAX, |s| s as usize))
        .max()
        .unwrap_or(0)
}

/// The lower bound on the sum of costs: each robot's own fewest steps from start to goal under
/// the workspace's move rule, one move per step (8 moves: a diagonal is one step, never cutting a
/// blocked corner; 4 moves: axis moves only), added up. `None` when some robot's goal cannot be
/// reached. Robots are on nodes (a MovingAI map's cells).
pub fn lower_bound(ws: &Workspace, robots: &[Robot]) -> Option<u64> {
    goal_steps(ws, robots)
        .into_iter()
        .map(|s| s.map(u64::from))
        .sum()
}

/// Each robot's fewest grid steps from start to goal under the workspace's move rule (`None`:
/// unreachable), in robot order.
fn goal_steps(ws: &Workspace, robots: &[Robot]) -> Vec<Option<u32>> {
    use rayon::prelude::*;
    robots
        .par_iter()
        .map_init(Bfs::default, |bfs, r| {
            bfs.steps(ws, ws.nearest_node(r.start), ws.nearest_node(r.goal))
        })
        .collect()
}
