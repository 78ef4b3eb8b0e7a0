//! One field evaluation against the obstacle count M (random balls and cuboids in a 1 km
//! cube, d0 = 30 m): the grid and BVH broad phases against the linear scan, in the same run
//! (plus the Jacobian and the nearest-obstacle clearance); and one
//! evaluation over a 2000 x 2000 terrain grid against parry's own height-field projection.

use std::hint::black_box;
use std::time::Duration;

use apf_field::{BroadPhase, Field, FieldParams, Ground, HeightGrid, Obstacle, Repulsion};
use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::HeightField;
use parry3d_f64::utils::Array2;

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
        Vector3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

const QUERIES: usize = 4096;

/// The CPU time of the benchmarking thread (Linux `/proc/thread-self/schedstat`, ns): on a
/// machine shared with other jobs it leaves out the time the thread waits for a core, which
/// wall time includes.
struct ThreadCpuTime;

fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse().ok()))
        .unwrap_or(0)
}

struct NanosFormatter;

impl ValueFormatter for NanosFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        if typical < 1e3 {
            "ns"
        } else {
            for v in values {
                *v *= 1e-3;
            }
            "µs"
        }
    }
    fn scale_throughputs(&self, _: f64, _: &Throughput, _: &mut [f64]) -> &'static str {
        "ns"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NanosFormatter
    }
}

fn scene(m: usize) -> (Field, Vec<Vector3<f64>>) {
    let mut rng = Lcg(0x5eed + m as u64);
    let rep = Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion");
    let obstacles = (0..m)
        .map(|i| {
            let c = rng.vec(0.0, 1000.0);
            let o = if i % 2 == 0 {
                Obstacle::ball(c, rng.range(2.0, 20.0))
            } else {
                let q = UnitQuaternion::from_euler_angles(
                    rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                    rng.range(-3.1, 3.1),
                );
                Obstacle::cuboid(c, rng.vec(2.0, 20.0), q)
            };
            o.expect("valid obstacle").with_repulsion(rep)
        })
        .collect();
    let field = Field::new(
        FieldParams::default(),
        Vector3::new(1000.0, 1000.0, 500.0),
        obstacles,
        None,
    )
    .expect("valid field");
    let points = (0..QUERIES).map(|_| rng.vec(0.0, 1000.0)).collect();
    (field, points)
}

fn obstacle_count<T: Measurement>(c: &mut Criterion<T>, name: &str) {
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    let v = Vector3::new(1.0, -2.0, 0.5);
    for m in [1usize, 10, 100, 1000, 10_000] {
        let (grid, points) = scene(m);
        let bvh = grid.clone().with_broad_phase(BroadPhase::Bvh);
        let linear = grid.clone().with_broad_phase(BroadPhase::LinearScan);
        for (name, field) in [("grid", &grid), ("bvh", &bvh), ("linear_scan", &linear)] {
            group.bench_with_input(BenchmarkId::new(name, m), &m, |b, _| {
                let mut k = 0;
                b.iter(|| {
                    k = (k + 1) % QUERIES;
                    black_box(field.acceleration(black_box(&points[k]), &v))
                });
            });
        }
        group.bench_with_input(BenchmarkId::new("grid_jacobian", m), &m, |b, _| {
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % QUERIES;
                black_box(grid.field_and_jacobian(black_box(&points[k])))
            });
        });
        group.bench_with_input(BenchmarkId::new("clearance_bvh", m), &m, |b, _| {
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % QUERIES;
                black_box(grid.clearance(black_box(&points[k])))
            });
        });
    }
    group.finish();
}

fn terrain_height(x: f64, y: f64) -> f64 {
    let peak = |cx: f64, cy: f64, h: f64, s: f64| {
        h * (-((x - cx).powi(2) + (y - cy).powi(2)) / (s * s)).exp()
    };
    peak(1500.0, 3000.0, 600.0, 600.0)
        + peak(3500.0, 1500.0, 400.0, 400.0)
        + 20.0 * (x / 150.0).sin() * (y / 210.0).cos()
}

fn terrain<T: Measurement>(c: &mut Criterion<T>, name: &str) {
    const N: usize = 2000;
    const CELL: f64 = 2.5;
    let mut heights = Vec::with_capacity(N * N);
    for r in 0..N {
        for col in 0..N {
            heights.push(terrain_height(col as f64 * CELL, r as f64 * CELL));
        }
    }
    let grid = HeightGrid {
        rows: N,
        cols: N,
        origin: Vector2::zeros(),
        cell_size: CELL,
        heights,
    };
    let d0 = 30.0;
    let ground = Ground::height_field(&grid)
        .expect("valid grid")
        .with_repulsion(Repulsion::new(30.0, 0.1, d0).expect("valid repulsion"));
    let field = Field::new(
        FieldParams::default(),
        Vector3::new(4000.0, 4000.0, 300.0),
        vec![],
        Some(ground),
    )
    .expect("valid field");
    // Random points 0..60 m above the surface (half of them within d0), over the grid: each
    // query lands on cold memory, the worst case.
    let mut rng = Lcg(99);
    let points: Vec<Vector3<f64>> = (0..QUERIES)
        .map(|_| {
            let (x, y) = (rng.range(10.0, 4980.0), rng.range(10.0, 4980.0));
            let h = field.ground_height(x, y).expect("over the grid");
            Vector3::new(x, y, h + rng.range(0.0, 60.0))
        })
        .collect();
    // Baseline: parry's own HeightField projection of the same surface (local Y-up frame,
    // centred), unbounded and bounded by d0.
    let half = (N - 1) as f64 * CELL / 2.0;
    let parry_field = HeightField::new(
        Array2::from_fn(N, N, |i, j| grid.heights[(N - 1 - i) * N + j]),
        parry3d_f64::math::Vector::new(2.0 * half, 1.0, 2.0 * half),
    );
    let local: Vec<_> = points
        .iter()
        .map(|p| parry3d_f64::math::Vector::new(p.x - half, p.z, half - p.y))
        .collect();
    // A coherent sequence, as a planner queries: a path 5 m per step at 0..60 m above ground.
    let path: Vec<Vector3<f64>> = (0..QUERIES)
        .map(|k| {
            let s = k as f64 * 5.0 / 2f64.sqrt() / 4.0;
            let (x, y) = (100.0 + s, 200.0 + s);
            let h = field.ground_height(x, y).expect("over the grid");
            Vector3::new(x, y, h + 30.0 + 30.0 * (k as f64 / 40.0).sin())
        })
        .collect();
    let v = Vector3::zeros();
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    group.bench_function("field_acceleration_pyramid", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(field.acceleration(black_box(&points[k]), &v))
        });
    });
    group.bench_function("field_acceleration_pyramid_path", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(field.acceleration(black_box(&path[k]), &v))
        });
    });
    group.bench_function("field_jacobian_pyramid", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(field.field_and_jacobian(black_box(&points[k])))
        });
    });
    group.bench_function("parry_project_point", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(parry_field.project_local_point(black_box(local[k]), false))
        });
    });
    group.bench_function("parry_project_point_max_d0", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % QUERIES;
            black_box(parry_field.project_local_point_with_max_dist(black_box(local[k]), false, d0))
        });
    });
    group.finish();
}

fn wall(c: &mut Criterion) {
    obstacle_count(c, "field_eval");
    terrain(c, "terrain_2000x2000");
}

fn cpu(c: &mut Criterion<ThreadCpuTime>) {
    obstacle_count(c, "field_eval_cpu");
    terrain(c, "terrain_2000x2000_cpu");
}

criterion_group!(wall_time, wall);
criterion_group! {
    name = cpu_time;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = cpu
}
criterion_main!(wall_time, cpu_time);
