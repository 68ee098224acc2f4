//! Continuous-world instances, generated from the seed instead of read from MovingAI files: the
//! ring that crowd simulators are measured on (RVO2's Circle example) and random pairs in the
//! paper's circular workspace scaled up. A suite names them as maps: `@ring` and `@disc`.

use std::f64::consts::TAU;
use std::fmt::Write;

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::Instance;
use crate::geometry::Point;
use crate::scenario::{Format, InputError, Scenario, Source};
use crate::workspace::DIRS;

/// `N` robots evenly on a circle, each bound for the antipodal point.
pub const RING: &str = "@ring";
/// `N` robots with random starts and goals in a circular workspace as dense as the paper's.
pub const DISC: &str = "@disc";
/// `N` robots with random starts and goals in a square workspace, 60 × 60 for 100 robots (the
/// issue's world among blocks), its side growing with `√N`.
pub const SQUARE: &str = "@square";
/// The square's side for 100 robots.
const SQUARE_SIDE: f64 = 60.0;
/// Arc length between neighbours on the ring (RVO2's Circle example resized: radius 0.5).
const RING_SPACING: f64 = 1.2;
/// Free margin between the ring and the workspace's boundary.
const RING_MARGIN: f64 = 3.0;
/// The paper's workspace: 12 robots in a circle of radius 15.
const PAPER_ROBOTS: f64 = 12.0;
const PAPER_RADIUS: f64 = 15.0;
/// Starts (and goals) at least this far apart; blocks start this far from every start.
const MIN_GAP: f64 = 1.5;
const BLOCK_GAP: f64 = 3.0;

/// Whether a suite's map name is a generated continuous world.
pub fn is_generated(map: &str) -> bool {
    map == RING || map == DISC || map == SQUARE
}

/// The instance's scenario: the world, robots and blocks drawn from the instance's seed (the
/// `.scen` number is drawn into it too, so `scen = "1-5"` gives five different discs).
pub fn continuous_scenario(inst: &Instance) -> Result<Scenario, InputError> {
    let s = continuous_toml(inst);
    let label = format!("bench instance {}", inst.name());
    let src = Source {
        path: &label,
        stem: &label,
        text: &s,
        format: Format::Toml,
    };
    Scenario::load(src, &mut |name| {
        Err(format!("a generated world names no file `{name}`"))
    })
}

/// The scenario file of a generated instance, as [`continuous_scenario`] reads it (write it out
/// to run the instance with `catswarm run`).
pub fn continuous_toml(inst: &Instance) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(inst.seed);
    rng.set_stream(u64::from(inst.scen));
    let n = inst.robots;
    if inst.map == SQUARE {
        return square_toml(inst, &mut rng);
    }
    let (radius, pairs) = if inst.map == RING {
        let r = (n as f64 * RING_SPACING / TAU).max(2.0);
        let pairs: Vec<(Point, Point)> = (0..n)
            .map(|i| {
                let a = TAU * i as f64 / n as f64;
                let d = Point::new(a.cos(), a.sin()) * r;
                (d, -d)
            })
            .collect();
        (r + RING_MARGIN, pairs)
    } else {
        let r = PAPER_RADIUS * (n as f64 / PAPER_ROBOTS).max(1.0).sqrt();
        let starts = scatter(&mut rng, n, r - 1.0, MIN_GAP, &[]);
        let goals = scatter(&mut rng, n, r - 1.0, MIN_GAP, &[]);
        (r, starts.into_iter().zip(goals).collect())
    };
    let starts: Vec<Point> = pairs.iter().map(|p| p.0).collect();
    let blocks = scatter(&mut rng, inst.blocks, radius * 0.6, BLOCK_GAP, &starts);
    write_toml(inst, &mut rng, 2.0 * radius, "circle", &pairs, &blocks)
}

/// The square world's scenario file: pairs drawn in the square less a margin of one, blocks in
/// its middle 60%.
fn square_toml(inst: &Instance, rng: &mut ChaCha8Rng) -> String {
    let half = SQUARE_SIDE / 2.0 * (inst.robots as f64 / 100.0).max(1.0).sqrt();
    let in_square = |r: f64| {
        move |rng: &mut ChaCha8Rng| Some(Point::new(rng.gen_range(-r..=r), rng.gen_range(-r..=r)))
    };
    let starts = scatter_by(rng, inst.robots, MIN_GAP, &[], in_square(half - 1.0));
    let goals = scatter_by(rng, inst.robots, MIN_GAP, &[], in_square(half - 1.0));
    let blocks = scatter_by(rng, inst.blocks, BLOCK_GAP, &starts, in_square(half * 0.6));
    let pairs: Vec<(Point, Point)> = starts.into_iter().zip(goals).collect();
    write_toml(inst, rng, 2.0 * half, "rect", &pairs, &blocks)
}

/// The scenario file of a world of side `w` about its centre: robots' pairs and blocks given
/// about the centre, each block's direction drawn from `rng`.
fn write_toml(
    inst: &Instance,
    rng: &mut ChaCha8Rng,
    w: f64,
    boundary: &str,
    pairs: &[(Point, Point)],
    blocks: &[Point],
) -> String {
    let c = Point::splat(w / 2.0);
    let mut s = String::new();
    let _ = writeln!(s, "name = \"{}\"\nseed = {}", inst.name(), inst.seed);
    let _ = writeln!(
        s,
        "[workspace]\nwidth = {w:?}\nheight = {w:?}\nboundary = \"{boundary}\""
    );
    let _ = writeln!(
        s,
        "[sim]\nmoves = {}\nmethod = \"{}\"\nrobot_separation = {:?}",
        inst.moves,
        inst.method.as_str(),
        inst.separation.get()
    );
    let _ = writeln!(s, "max_steps = {}", inst.max_steps.unwrap_or(3000));
    for (k, b) in blocks.iter().enumerate() {
        // The paper's eight directions, one step a step.
        let (vx, vy) = DIRS[rng.gen_range(0..DIRS.len())];
        let p = c + *b;
        let _ = writeln!(
            s,
            "[[moving_obstacles]]\nname = \"M{k}\"\ncenter = [{:?}, {:?}]\nsize = [1.0, 1.0]\nvelocity = [{:?}, {:?}]",
            p.x, p.y, vx as f64, vy as f64
        );
    }
    for (i, (a, b)) in pairs.iter().enumerate() {
        let (a, b) = (c + *a, c + *b);
        let _ = writeln!(
            s,
            "[[robots]]\nname = \"r{i}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]",
            a.x, a.y, b.x, b.y
        );
    }
    s
}

/// `count` points in the disc of radius `r` about the origin, each at least `gap` from the
/// others and from `avoid`, by rejection from the seed (fewer when the disc is full).
fn scatter(rng: &mut ChaCha8Rng, count: usize, r: f64, gap: f64, avoid: &[Point]) -> Vec<Point> {
    scatter_by(rng, count, gap, avoid, |rng| {
        let p = Point::new(rng.gen_range(-r..=r), rng.gen_range(-r..=r));
        (p.length() <= r).then_some(p)
    })
}

/// [`scatter`] with the points drawn by `draw` (`None`: a draw outside, one try spent).
fn scatter_by(
    rng: &mut ChaCha8Rng,
    count: usize,
    gap: f64,
    avoid: &[Point],
    draw: impl Fn(&mut ChaCha8Rng) -> Option<Point>,
) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::with_capacity(count);
    let mut tries = 0usize;
    while out.len() < count && tries < 200 * count.max(1) {
        tries += 1;
        let Some(p) = draw(rng) else { continue };
        if out.iter().all(|q| q.distance(p) >= gap) && avoid.iter().all(|q| q.distance(p) >= gap) {
            out.push(p);
        }
    }
    out
}
