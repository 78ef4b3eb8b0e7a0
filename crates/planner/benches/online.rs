//! Criterion benches of online replanning in a world that moves.
//!
//! * `replan/improved-{10,100,1000}-movers`: one replan of the improved method over a
//!   100-step window (`dt` = 0.1 s, 10 s) from a UAV cruising through seeded traffic of
//!   balls (radius 3-8 m, speeds up to 4 m/s, `d0` 15 m) in open space, on the world it
//!   knows ([`planner::online::known_world`]: every mover sensed, predicted at constant
//!   velocity, its broad phase swept over the window), warm-started from the plan of 0.5 s
//!   before (`replan/improved-projected-*`: the LQ solved without the bound, every applied
//!   control projected); `replan/traditional-100-movers` the reactive APF over the same window;
//!   `sense/{10,100,1000}-movers` the cost of building that known world.
//! * Baseline `receding-step/paper-example1`: one step of the static receding-horizon
//!   controller over a 100-step window in paper example 1 (linearise + LQ + projection) in a
//!   world that stands still.
//!
//! `cargo bench -p planner --bench online -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use planner::online::{BoundSolve, Replanner, known_world};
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

#[path = "support/traffic.rs"]
mod traffic;

use traffic::{CRUISE, START, settings, traffic};

fn replan(c: &mut Criterion) {
    let mut group = c.benchmark_group("online");
    let window = 100;
    let span = window as f64 * settings().dt;
    for count in [10, 100, 1000] {
        let world = traffic(count);
        group.bench_function(format!("sense/{count}-movers"), |b| {
            b.iter(|| known_world(black_box(&world), 0.5, &START, None, span).expect("valid"));
        });
        let methods: &[(Method, BoundSolve)] = if count == 100 {
            &[
                (Method::Improved, BoundSolve::Exact),
                (Method::Improved, BoundSolve::Projected),
                (Method::Traditional, BoundSolve::Exact),
            ]
        } else {
            &[
                (Method::Improved, BoundSolve::Exact),
                (Method::Improved, BoundSolve::Projected),
            ]
        };
        for &(method, bound) in methods {
            // The replanner after a plan from 0.5 s before; each timed replan starts from a
            // copy of it, so every one is the same replan.
            let mut warm = Replanner::new(settings(), window)
                .expect("valid settings")
                .with_method(method)
                .expect("an online method")
                .with_bound(bound);
            let before = known_world(&world, 0.0, &START, None, span).expect("valid");
            let first = warm.replan(&before, 0.0, START, CRUISE).expect("valid");
            let (p, v, _) = first.reference(0.5);
            let known = known_world(&world, 0.5, &p, None, span).expect("valid");
            let name = match (method, bound) {
                (Method::Traditional, _) => format!("replan/traditional-{count}-movers"),
                (_, BoundSolve::Exact) => format!("replan/improved-{count}-movers"),
                (_, BoundSolve::Projected) => format!("replan/improved-projected-{count}-movers"),
            };
            group.bench_function(name, |b| {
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
