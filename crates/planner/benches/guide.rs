//! Criterion benches of the global guide and of guided planning.
//!
//! * `guide/example1-5m`: the guide of paper example 1 (600 x 600 x 100 m, start B) on a 5 m
//!   lattice; baseline `classify-all/example1-5m`, the clearance of every point of the same
//!   lattice (what an eager occupancy grid costs before any search).
//! * `guide/example2-terrain`: the guide of paper example 2 (5 km terrain, automatic spacing:
//!   40 m); baseline `classify-all/example2-terrain` likewise.
//! * `plan/guided-example1`: the whole guided plan (improved legs) of paper example 1, start
//!   B, on the default (automatic, 5 m) lattice; baselines `plan/improved-example1` (the
//!   unguided improved method, which does not arrive there) and
//!   `plan/guided-traditional-example1`.
//!
//! `cargo bench -p planner --bench guide -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use apf_field::Field;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use planner::guide::{self, GuideSettings, Search};
use planner::{Settings, guided, improved};

#[allow(
    dead_code,
    unused_imports,
    reason = "shared with the tests, which use more of it"
)]
#[path = "../tests/it/traps.rs"]
mod traps;

#[path = "../tests/it/paper_scenes.rs"]
mod paper_scenes;

/// The clearance of every point of the lattice the guide would use: the eager baseline.
/// `h` and `margin` are the guide's lattice spacing and margin.
fn classify_all(field: &Field, start: Vector3<f64>, h: f64, margin: f64) -> usize {
    // The same lattice box as the guide's default: the scene's bounds grown by margin + 3 h.
    let target = field.target();
    let mut lo = start.inf(&target);
    let mut hi = start.sup(&target);
    for o in field.obstacles() {
        let b = o.bounds();
        lo = lo.inf(&b.min);
        hi = hi.sup(&b.max);
    }
    if let Some(b) = field.ground().and_then(apf_field::Ground::bounds) {
        lo = b.min;
        hi = hi.sup(&b.max);
    }
    let pad = margin + 3.0 * h;
    let (lo, hi) = (lo - Vector3::repeat(pad), hi + Vector3::repeat(pad));
    let mut free = 0;
    let mut z = lo.z.max(0.0);
    while z <= hi.z {
        let mut y = lo.y;
        while y <= hi.y {
            let mut x = lo.x;
            while x <= hi.x {
                let c = field.clearance(&Vector3::new(x, y, z));
                if c.is_none_or(|c| c.distance >= margin) {
                    free += 1;
                }
                x += h;
            }
            y += h;
        }
        z += h;
    }
    free
}

fn benches(c: &mut Criterion) {
    let (ex1, start1) = paper_scenes::paper_example1_b();
    let (ex2, start2) = paper_scenes::paper_example2();
    let at_5m = GuideSettings {
        resolution: Some(5.0),
        ..GuideSettings::default()
    };
    let auto = GuideSettings::default();
    let mut lattices = Vec::new();
    for (name, field, start, gs) in [
        ("example1-5m", &ex1, start1, &at_5m),
        ("example2-terrain", &ex2, start2, &auto),
    ] {
        match guide::build(field, start, gs) {
            Ok(Search::Found(g)) => {
                eprintln!(
                    "{name}: lattice {} m, {} points, {} evaluated, guide {} points, {:.1} m",
                    g.resolution,
                    g.cells,
                    g.evaluated,
                    g.points.len(),
                    g.length_m
                );
                lattices.push((g.resolution, g.margin));
            }
            other => panic!("{name}: no guide: {other:?}"),
        }
    }
    let [(h1, m1), (h2, m2)] = lattices[..] else {
        panic!("two lattices");
    };
    let settings = Settings::default();

    let mut g = c.benchmark_group("guide");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("example1-5m", |b| {
        b.iter(|| guide::build(black_box(&ex1), start1, &at_5m));
    });
    g.bench_function("example2-terrain", |b| {
        b.iter(|| guide::build(black_box(&ex2), start2, &auto));
    });
    g.finish();

    let mut g = c.benchmark_group("classify-all");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("example1-5m", |b| {
        b.iter(|| classify_all(black_box(&ex1), start1, h1, m1));
    });
    g.bench_function("example2-terrain", |b| {
        b.iter(|| classify_all(black_box(&ex2), start2, h2, m2));
    });
    g.finish();

    let mut g = c.benchmark_group("plan");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("guided-example1", |b| {
        b.iter(|| guided::plan(black_box(&ex1), start1, &settings, &auto));
    });
    g.bench_function("guided-traditional-example1", |b| {
        b.iter(|| guided::traditional(black_box(&ex1), start1, &settings, &auto));
    });
    g.bench_function("improved-example1", |b| {
        b.iter(|| improved::plan(black_box(&ex1), start1, &settings));
    });
    g.finish();
}

criterion_group!(guide_benches, benches);
criterion_main!(guide_benches);
