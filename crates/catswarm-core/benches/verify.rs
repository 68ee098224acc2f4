//! The verifier on 1,000 robots x 1,000 steps: a 40 x 25 lattice, two units apart, circling in
//! lockstep (every move 0.6 long, every robot a constant 2.0 from its neighbours), beside one
//! static obstacle of each shape and a moving block sweeping past. The bench asserts that it finds
//! no violation and that every robot arrives, as it measures.

use catswarm_core::scenario::{Format, Scenario, Source};
use catswarm_core::verify::{verify, Trajectories};
use catswarm_core::Point;
use criterion::{criterion_group, criterion_main, Criterion};

const COLS: usize = 40;
const ROWS: usize = 25;
const STEPS: usize = 1000;

fn lattice(i: usize) -> Point {
    Point::new(2.0 + 2.0 * (i % COLS) as f64, 2.0 + 2.0 * (i / COLS) as f64)
}

/// The shared offset of every robot at step `t`: round a circle of radius 0.5, 205 times over the
/// run (a chord of 0.6 per step), back to zero at the end.
fn offset(t: usize) -> Point {
    let a = std::f64::consts::TAU * (205 * t) as f64 / STEPS as f64;
    Point::new(0.5 * (a.cos() - 1.0), 0.5 * a.sin())
}

fn setup() -> (Scenario, Trajectories) {
    let mut toml = String::from(
        "name = \"lattice-1000\"\n[workspace]\nwidth = 100.0\nheight = 100.0\nspherical = false\n\
         [[obstacles]]\ncircle = { center = [20.0, 80.0], radius = 5.0 }\n\
         [[obstacles]]\nrect = { min = [40.0, 70.0], max = [50.0, 90.0] }\n\
         [[obstacles]]\npolygon = [[60.0, 70.0], [80.0, 70.0], [70.0, 90.0]]\n\
         [[moving_obstacles]]\nname = \"M1\"\ncenter = [5.0, 60.0]\nsize = [2.0, 2.0]\nvelocity = [0.08, 0.0]\n",
    );
    for i in 0..COLS * ROWS {
        let p = lattice(i);
        toml.push_str(&format!(
            "[[robots]]\nname = \"r{i}\"\nstart = [{:?}, {:?}]\ngoal = [{:?}, {:?}]\n",
            p.x, p.y, p.x, p.y
        ));
    }
    let src = Source {
        path: "lattice.toml",
        stem: "lattice",
        text: &toml,
        format: Format::Toml,
    };
    let sc = Scenario::load(src, &mut |_| Err("no files".into())).expect("valid bench scenario");
    let robots = (0..COLS * ROWS)
        .map(|i| (0..=STEPS).map(|t| lattice(i) + offset(t)).collect())
        .collect();
    let blocks = vec![(0..=STEPS)
        .map(|t| Point::new(5.0 + 0.08 * t as f64, 60.0))
        .collect()];
    (sc, Trajectories { robots, blocks })
}

fn bench(c: &mut Criterion) {
    let (sc, traj) = setup();
    let mut g = c.benchmark_group("verify");
    g.sample_size(20);
    g.bench_function("lattice 1000 robots x 1000 steps", |b| {
        b.iter(|| {
            let v = verify(&sc, &traj);
            assert!(
                v.violations.is_empty(),
                "{:?}",
                &v.violations[..v.violations.len().min(5)]
            );
            assert!(v.reached.iter().all(|r| *r));
            v.steps
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
