//! Criterion benches of online replanning in a world that moves.
//!
//! * `replan/improved-{10,100,1000}-movers`: one replan of the improved method over a
//!   100-step window (`dt` = 0.1 s, 10 s) from a UAV cruising through seeded traffic of
//!   balls (radius 3-8 m, speeds up to 4 m/s, `d0` 15 m) in open space, on the world it
//!   knows ([`planner::online::known_world`]: every mover sensed, predicted at constant
//!   velocity, its broad phase swept over the window), warm-started from the plan of 0.5 s
//!   before; `replan/traditional-100-movers` the reactive APF over the same window;
//!   `sense/{10,100,1000}-movers` the cost of building that known world.
//! * Baseline `receding-step/paper-example1`: one step of the static receding-horizon
//!   controller over a 100-step window in paper example 1 (linearise + LQ + projection), the
//!   figure the issue of moving obstacles starts from.
//!
//! `cargo bench -p planner --bench online -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use apf_field::{Field, FieldParams, Motion, Obstacle, Repulsion};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use planner::online::{Replanner, known_world};
use planner::receding::Controller;
use planner::{Method, Settings};

#[allow(
    dead_code,
    unused_imports,
    reason = "shared with the tests, which use more of it"
)]
#[path = "../tests/it/traps.rs"]
mod traps;

#[allow(dead_code, reason = "the bench uses one of its scenes")]
#[path = "../tests/it/paper_scenes.rs"]
mod paper_scenes;

/// A deterministic pseudo-random sequence in [0, 1).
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
}

const START: Vector3<f64> = Vector3::new(0.0, 0.0, 30.0);
const CRUISE: Vector3<f64> = Vector3::new(5.0, 0.0, 0.0);

/// `count` balls moving at constant velocity through `[0, 400] x [-200, 200] x [5, 60]`, none
/// within 25 m of the start; target 500 m ahead.
fn traffic(count: usize) -> Field {
    let mut rng = Lcg(42);
    let mut obstacles = Vec::with_capacity(count);
    let mut motions = Vec::with_capacity(count);
    let repulsion = Repulsion::new(10.0, 0.2, 15.0).expect("valid repulsion");
    while obstacles.len() < count {
        let c = Vector3::new(
            rng.range(0.0, 400.0),
            rng.range(-200.0, 200.0),
            rng.range(5.0, 60.0),
        );
        let r = rng.range(3.0, 8.0);
        let w = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * 4.0 / 2f64.sqrt();
        if (c - START).norm() < 25.0 + r {
            continue;
        }
        obstacles.push(
            Obstacle::ball(c, r)
                .expect("valid ball")
                .with_repulsion(repulsion),
        );
        motions.push(Motion::constant_velocity(w).expect("finite velocity"));
    }
    Field::new(
        FieldParams::default(),
        Vector3::new(500.0, 0.0, 30.0),
        obstacles,
        None,
    )
    .expect("valid field")
    .with_motions(motions)
    .expect("one motion per obstacle")
}

fn settings() -> Settings {
    Settings {
        dt: 0.1,
        parallel: false,
        ..Settings::default()
    }
}

fn replan(c: &mut Criterion) {
    let mut group = c.benchmark_group("online");
    let window = 100;
    let span = window as f64 * settings().dt;
    for count in [10, 100, 1000] {
        let world = traffic(count);
        group.bench_function(format!("sense/{count}-movers"), |b| {
            b.iter(|| known_world(black_box(&world), 0.5, &START, None, span).expect("valid"));
        });
        let methods: &[Method] = if count == 100 {
            &[Method::Improved, Method::Traditional]
        } else {
            &[Method::Improved]
        };
        for &method in methods {
            // The replanner after a plan from 0.5 s before; each timed replan starts from a
            // copy of it, so every one is the same replan.
            let mut warm = Replanner::new(settings(), window)
                .expect("valid settings")
                .with_method(method)
                .expect("an online method");
            let before = known_world(&world, 0.0, &START, None, span).expect("valid");
            let first = warm.replan(&before, 0.0, START, CRUISE).expect("valid");
            let (p, v, _) = first.reference(0.5);
            let known = known_world(&world, 0.5, &p, None, span).expect("valid");
            group.bench_function(format!("replan/{method}-{count}-movers"), |b| {
                b.iter_batched(
                    || warm.clone(),
                    |mut r| r.replan(&known, 0.5, p, v).expect("valid"),
                    BatchSize::SmallInput,
                );
            });
        }
    }
    let (field, _) = paper_scenes::paper_example1_b();
    let mut ctl = Controller::new(&field, &Settings::default()).expect("valid");
    // Where the traditional APF stalls in paper example 1 (start B): the field is active.
    let p = Vector3::new(340.0, 445.0, 40.0);
    let v = Vector3::new(1.0, 0.5, 0.0);
    group.bench_function("receding-step/paper-example1", |b| {
        b.iter(|| ctl.control(p, v, 100, true).expect("solvable"));
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    targets = replan
}
criterion_main!(benches);
