//! Priority planning of the antipodal swap (`n` UAVs on a circle of radius 100 m at 50 m
//! height, each flying to the opposite point, 2 m separation, an open field) against the
//! number of UAVs, 8, 32 and 128, per UAV; the baseline in the same run is one UAV alone on the
//! same circle's diameter (the first UAV of the swap planned by itself).
//!
//! `cargo bench -p benches --bench swarm -- --warm-up-time 1 --measurement-time 3`
//!
//! Criterion times the baseline and the swaps of 8 and 32; before timing, each of them is
//! planned once (the swap of 128 once, after timing) and its outcome printed (how
//! many arrived, the exact least separation over continuous time, the delays, the UAVs
//! planned by the right-hand rule and the reorders,
//! the wall-clock time and the process's CPU time, in all and per UAV): a swap in which two
//! UAVs that arrived do not keep the separation fails the bench. On a machine shared with
//! other work the wall-clock time measures the others too; the CPU time (Linux: `/proc/self/stat`, 10 ms ticks) measures
//! the planning alone.

use std::time::Instant;

use apf_field::{Field, FieldParams};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use planner::Settings;
use planner::swarm::{Agent, SwarmSettings, plan_priority};

/// The swap of `n`: UAV `i` at angle `2 pi i / n` on the circle, its target opposite.
fn antipodal(n: usize) -> Vec<Agent> {
    (0..n)
        .map(|i| {
            #[allow(clippy::cast_precision_loss, reason = "a small count")]
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let p = Vector3::new(100.0 * a.cos(), 100.0 * a.sin(), 50.0);
            Agent {
                start: p,
                target: Vector3::new(-p.x, -p.y, 50.0),
                settings: Settings::default(),
                mass: 1.0,
            }
        })
        .collect()
}

fn open_field() -> Field {
    Field::new(
        FieldParams::default(),
        Vector3::new(0.0, 0.0, 50.0),
        Vec::new(),
        None,
    )
    .expect("an open field")
}

/// The CPU time of this process so far (user and system), s; `None` where
/// `/proc/self/stat` cannot be read.
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command's closing parenthesis; utime and stime are the 12th and
    // 13th of them, in clock ticks of 1/100 s.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<f64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    (f.len() == 2).then(|| (f[0] + f[1]) / 100.0)
}

/// Plans the swap of `n` (or, `alone`, its first UAV by itself) once and prints its line;
/// panics if the separation is not kept.
fn outcome(field: &Field, n: usize, alone: bool, settings: &SwarmSettings) {
    let mut agents = antipodal(n);
    if alone {
        agents.truncate(1);
    }
    let (clock, cpu0) = (Instant::now(), cpu_s());
    let plan = plan_priority(field, &agents, settings).expect("plans");
    let ms = clock.elapsed().as_secs_f64() * 1e3;
    let cpu_ms = cpu_s().zip(cpu0).map(|(b, a)| (b - a) * 1e3);
    let uavs = agents.len();
    // The least separation between two UAVs that both arrived (a UAV that did not arrive is
    // reported so and may sit where another passes).
    let least = plan.least_between_arrived();
    let shown = plan.closest.map_or_else(
        || "none (one UAV)".to_owned(),
        |c| format!("{:.3} m", c.approach.distance),
    );
    let delayed = plan.outcomes.iter().filter(|o| o.delay_s > 0.0).count();
    let right = plan
        .outcomes
        .iter()
        .filter(|o| o.plan.reason.starts_with("by the right"))
        .count();
    #[allow(clippy::cast_precision_loss, reason = "a small count")]
    let per_uav = |x: f64| x / uavs as f64;
    let cpu = cpu_ms.map_or_else(
        || "CPU not measured".to_owned(),
        |c| format!("CPU {c:.0} ms ({:.1} per UAV)", per_uav(c)),
    );
    let what = if alone {
        "one UAV alone on the diameter".to_owned()
    } else {
        format!("swap of {n}")
    };
    println!(
        "{what}: {} of {uavs} arrived, least separation {shown} (required {} m), {delayed} \
         delayed, {right} by the right-hand rule, {} reorders; wall {ms:.0} ms ({:.1} per \
         UAV), {cpu}; least between arrived UAVs {least:.3} m",
        plan.arrived(),
        settings.separation,
        plan.reorders.len(),
        per_uav(ms),
    );
    assert!(least >= settings.separation, "{what}: {least}");
}

fn swarm(c: &mut Criterion) {
    let field = open_field();
    let settings = SwarmSettings::new(2.0);
    let alone = antipodal(8).remove(0);
    outcome(&field, 8, true, &settings);
    for n in [8, 32] {
        outcome(&field, n, false, &settings);
    }
    let mut group = c.benchmark_group("swarm/antipodal");
    group.sample_size(10);
    group.bench_function("one UAV alone on the diameter (baseline)", |b| {
        b.iter(|| plan_priority(&field, std::slice::from_ref(&alone), &settings).expect("plans"));
    });
    // The swap of 128 is planned once, below: ten samples of it would take too long.
    for n in [8, 32] {
        let agents = antipodal(n);
        group.bench_function(format!("priority, {n} UAVs"), |b| {
            b.iter(|| plan_priority(&field, &agents, &settings).expect("plans"));
        });
    }
    group.finish();
    // Last, since it takes a minute or more: the swap of 128, once.
    outcome(&field, 128, false, &settings);
}

criterion_group!(benches, swarm);
criterion_main!(benches);
