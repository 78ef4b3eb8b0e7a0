//! Shared builders: vehicles, references.

use nalgebra::Vector3;
use quadrotor::{
    ControllerSettings, Reference, ReferenceSample, SimSettings, Tracker, VehicleParams,
};

/// The three parameter sets with their names.
pub fn vehicles() -> [(&'static str, VehicleParams); 3] {
    [
        ("px4_sih", VehicleParams::px4_sih()),
        ("hummingbird", VehicleParams::hummingbird()),
        ("crazyflie2", VehicleParams::crazyflie2()),
    ]
}

/// A tracker with the vehicle's default gains and the default 500 Hz simulation.
pub fn tracker(vehicle: &VehicleParams) -> Tracker {
    Tracker::new(
        vehicle.clone(),
        ControllerSettings::for_vehicle(vehicle),
        SimSettings::default(),
    )
    .expect("the shipped parameter sets are valid")
}

/// A horizontal circle of `radius` (m) flown at `speed` (m/s) at 10 m height, centred so that
/// it starts at the origin's column, sampled every `dt` s from the exact motion.
pub fn circle(radius: f64, speed: f64, duration: f64, dt: f64) -> Reference {
    let w = speed / radius;
    let n = (duration / dt).round() as usize;
    let samples = (0..=n)
        .map(|k| {
            let t = k as f64 * dt;
            let (s, c) = (w * t).sin_cos();
            ReferenceSample {
                t,
                position: Vector3::new(radius * c - radius, radius * s, 10.0),
                velocity: Vector3::new(-radius * w * s, radius * w * c, 0.0),
                acceleration: Vector3::new(-radius * w * w * c, -radius * w * w * s, 0.0),
            }
        })
        .collect();
    Reference::cubic(samples).expect("valid circle samples")
}

/// A synthetic plan like the planner's: samples every 1 s of the particle model
/// `p(k+1) = p + v + a/2`, `v(k+1) = v + a` (eq. 5–7 with dt = 1 s), flown at 5 m/s for 800 m
/// (160 s) with a heading that swings by up to about 70 degrees (lateral acceleration up to
/// about 1 m/s^2) and a climb and descent of 15 m; the acceleration is piecewise constant
/// and jumps at every sample, as the planner's does.
pub fn curved_plan() -> Reference {
    let dt = 1.0;
    let speed = 5.0;
    let mut p = Vector3::new(0.0, 0.0, 20.0);
    let mut v = Vector3::new(speed, 0.0, 0.0);
    let mut samples = Vec::new();
    for k in 0..=160 {
        let t = k as f64 * dt;
        // Heading rate (rad/s) and vertical acceleration as smooth functions of time.
        let psi_rate = 0.2
            * (2.0 * std::f64::consts::PI * t / 50.0).sin()
            * (2.0 * std::f64::consts::PI * t / 160.0).cos();
        let az = 0.15 * (2.0 * std::f64::consts::PI * t / 40.0).sin();
        let vh = Vector3::new(v.x, v.y, 0.0);
        let lateral = Vector3::new(-v.y, v.x, 0.0) * psi_rate;
        // Hold the horizontal speed at 5 m/s.
        let along = vh.normalize() * (speed - vh.norm());
        let a = if k == 160 {
            Vector3::zeros()
        } else {
            lateral + along + Vector3::new(0.0, 0.0, az - 0.5 * v.z)
        };
        samples.push(ReferenceSample {
            t,
            position: p,
            velocity: v,
            acceleration: a,
        });
        p += v * dt + a * (0.5 * dt * dt);
        v += a * dt;
    }
    Reference::cubic(samples).expect("valid plan samples")
}

/// Path length of a reference's samples (polyline), m.
pub fn sample_path_length(reference: &Reference) -> f64 {
    reference
        .samples()
        .windows(2)
        .map(|w| (w[1].position - w[0].position).norm())
        .sum()
}
