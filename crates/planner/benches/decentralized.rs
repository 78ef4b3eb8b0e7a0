//! Criterion benches of decentralized coordination (docs/method.md section 14.4).
//!
//! Scene: the antipodal swap of 32 UAVs on a circle of radius 100 m at 50 m height over a
//! ground plane (`eps` 10, `l` 0.2, `d0` 15 m), the defaults (`dt` 1 s, `u_m` 0.1), windows of
//! 100 steps, separation 2 m. Every UAV's committed intent is its first window plan alone
//! (straight through the centre), built outside the timed loop; each UAV has received every
//! other's broadcast (committed intent and that same plan as its proposal).
//!
//! * `decentralized-replan/32-uavs`: one UAV's replan of one period at `t = 1 s`: the field
//!   with the other UAVs' received intents as balls (`replan_field`, the neighbourhood filter
//!   included) and `Replanner::replan` from a copy of its replanner warm from its plan at 0;
//!   the mean over the 32 UAVs (each sample replans every UAV once, divided by 32 in the
//!   report).
//! * `decentralized-commit/32-uavs`: the check before commit of one UAV against the 31 others.
//! * Baseline `single-replan/1-uav`: the same replan of UAV 0 with no other UAV (the field of
//!   the ground alone).
//!
//! `cargo bench -p planner --bench decentralized`

use std::hint::black_box;
use std::time::Duration;

use apf_field::{Field, FieldParams, Ground, Repulsion};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use planner::Settings;
use planner::online::Replanner;
use planner::swarm::Agent;
use planner::swarm::decentralized::{
    Broadcast, DecentralizedSettings, Intent, commit, replan_field,
};

const N: usize = 32;
const WINDOW: usize = 100;

/// The scene: the ground plane and the UAVs' agents.
fn scene() -> (Field, Vec<Agent>) {
    let ground = Ground::plane(0.0)
        .expect("a plane")
        .with_repulsion(Repulsion::new(10.0, 0.2, 15.0).expect("valid repulsion"));
    let agents: Vec<Agent> = (0..N)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / N as f64;
            let start = Vector3::new(100.0 * a.cos(), 100.0 * a.sin(), 50.0);
            Agent {
                start,
                target: Vector3::new(-start.x, -start.y, 50.0),
                settings: Settings::default(),
                mass: 1.0,
            }
        })
        .collect();
    let field = Field::new(
        FieldParams::default(),
        agents[0].target,
        Vec::new(),
        Some(ground),
    )
    .expect("a field");
    (field, agents)
}

fn bench(c: &mut Criterion) {
    let (field, agents) = scene();
    let ds = DecentralizedSettings::new(2.0);
    // Every UAV's plan alone at t = 0, its replanner warm from it.
    let mut replanners = Vec::with_capacity(N);
    let mut broadcasts = Vec::with_capacity(N);
    for (i, a) in agents.iter().enumerate() {
        let own = field.clone().with_target(a.target).expect("a target");
        let mut r = Replanner::new(a.settings.clone(), WINDOW)
            .expect("a replanner")
            .with_margin(2.5)
            .expect("a margin");
        let w = r
            .replan(&own, 0.0, a.start, Vector3::zeros())
            .expect("a plan");
        let intent =
            Intent::of_window(&w, ds.horizon, ds.brake, Some((a.target, 5.0))).expect("an intent");
        replanners.push(r);
        broadcasts.push(Broadcast {
            sender: i,
            period: 0,
            committed: intent.clone(),
            proposal: Some(intent),
        });
    }
    let received: Vec<Option<&Broadcast>> = broadcasts.iter().map(Some).collect();
    let floors = vec![f64::INFINITY; N];
    // The state each replans from at t = 1 s: its own plan's.
    let states: Vec<(Vector3<f64>, Vector3<f64>)> = broadcasts
        .iter()
        .map(|b| {
            let w = &b.committed;
            let s = &w.samples[1.min(w.samples.len() - 1)];
            (s.p, s.v)
        })
        .collect();

    let mut g = c.benchmark_group("decentralized");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    g.bench_function("decentralized-replan/32-uavs-all", |b| {
        b.iter_batched(
            || replanners.clone(),
            |mut rs| {
                for (i, r) in rs.iter_mut().enumerate() {
                    let a = &agents[i];
                    let (p, v) = states[i];
                    let f = replan_field(
                        &field,
                        a,
                        i,
                        &broadcasts[i].committed,
                        (1.0, p),
                        &received,
                        &floors,
                        2.5,
                        &ds,
                    )
                    .and_then(|f| f.with_time_window(1.0, 1.0 + WINDOW as f64))
                    .expect("a field");
                    black_box(r.replan(&f, 1.0, p, v).expect("a replan"));
                }
            },
            BatchSize::LargeInput,
        );
    });
    g.bench_function("decentralized-commit/32-uavs-all", |b| {
        b.iter(|| {
            for (i, b) in broadcasts.iter().enumerate() {
                let p = b.proposal.as_ref().expect("a proposal");
                black_box(commit(i, p, 1.0, &received, &floors, &ds));
            }
        });
    });
    g.bench_function("single-replan/1-uav", |b| {
        let own = field
            .clone()
            .with_target(agents[0].target)
            .expect("a target")
            .with_time_window(1.0, 1.0 + WINDOW as f64)
            .expect("a window");
        b.iter_batched(
            || replanners[0].clone(),
            |mut r| {
                let (p, v) = states[0];
                black_box(r.replan(&own, 1.0, p, v).expect("a replan"))
            },
            BatchSize::LargeInput,
        );
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
