//! An 800 s flight at a 500 Hz physics rate (400 000 RK4 steps, position loop at 100 Hz,
//! attitude loop and mixer at 500 Hz, metrics at every step) with the default vehicle along
//! a synthetic curved plan sampled every 1 s.
//!
//! Throughput is reported in "elements" = simulated seconds, so criterion's elements/s is the
//! simulated-seconds-per-wall-second figure. Baseline in the same run: the open-loop model
//! alone (the same 400 000 RK4 steps at a constant hover command, no controller, no
//! reference), which is the floor the closed loop is measured against.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{Vector3, Vector4};
use quadrotor::{
    ControllerSettings, MAX_PHYSICS_STEP, Model, Reference, ReferenceSample, SimSettings, State,
    Tracker, VehicleParams,
};

const SECONDS: usize = 800;
/// Physics steps per simulated second at the 2 ms step.
const STEPS_PER_SECOND: usize = 500;

/// Planner-like samples every 1 s (particle model, eq. 5–7) at 5 m/s with a swinging heading.
fn plan() -> Reference {
    let mut p = Vector3::new(0.0, 0.0, 50.0);
    let mut v = Vector3::new(5.0, 0.0, 0.0);
    let mut samples = Vec::with_capacity(SECONDS + 1);
    for k in 0..=SECONDS {
        let t = k as f64;
        let rate = 0.15 * (2.0 * std::f64::consts::PI * t / 60.0).sin();
        let vh = Vector3::new(v.x, v.y, 0.0);
        let a = Vector3::new(-v.y, v.x, 0.0) * rate + vh.normalize() * (5.0 - vh.norm())
            - Vector3::new(0.0, 0.0, 0.5 * v.z);
        samples.push(ReferenceSample {
            t,
            position: p,
            velocity: v,
            acceleration: a,
        });
        p += v + a * 0.5;
        v += a;
    }
    Reference::cubic(samples).expect("valid samples")
}

fn bench_flight(c: &mut Criterion) {
    let vehicle = VehicleParams::default();
    let tracker = Tracker::new(
        vehicle.clone(),
        ControllerSettings::default(),
        SimSettings::default(),
    )
    .expect("valid settings");
    let reference = plan();
    let model = Model::new(vehicle.clone()).expect("valid vehicle");
    let start = State::hover(&vehicle, Vector3::new(0.0, 0.0, 50.0), 0.0);
    let hover = Vector4::repeat(vehicle.hover_rotor_speed());
    let steps = SECONDS * STEPS_PER_SECOND;
    assert!((STEPS_PER_SECOND as f64 * MAX_PHYSICS_STEP - 1.0).abs() < 1e-12);

    // The measured flight is a real one: it completes and tracks the plan.
    let check = tracker.fly(&reference, None, None).expect("valid input");
    assert_eq!(check.status, quadrotor::FlightStatus::Completed);
    assert!(check.metrics.max_error_m < 0.5, "{:?}", check.metrics);

    let mut group = c.benchmark_group("flight_800s_500Hz");
    group.sample_size(10);
    group.throughput(Throughput::Elements(SECONDS as u64));
    group.bench_function("open_loop_model_baseline", |b| {
        b.iter(|| {
            let mut s = start;
            for _ in 0..steps {
                model.step(&mut s, black_box(&hover), MAX_PHYSICS_STEP);
            }
            black_box(s)
        });
    });
    group.bench_function("closed_loop_tracker", |b| {
        b.iter(|| {
            let flight = tracker
                .fly(black_box(&reference), None, None)
                .expect("valid input");
            black_box(flight.metrics)
        });
    });
    group.finish();
}

criterion_group!(benches, bench_flight);
criterion_main!(benches);
