//! Closed-loop responses: steps, a circle, a curved plan, infeasible references.

use nalgebra::Vector3;
use quadrotor::{
    ControllerSettings, FlightStatus, InfeasibilityKind, Reference, ReferenceSample, SimSettings,
    State, Tracker, VehicleParams, YawMode,
};

use crate::common::{circle, curved_plan, sample_path_length, tracker, vehicles};

/// Step response along `axis` from hover: (overshoot m, time after which the error stays
/// under 5 cm s, error after 10 s m).
fn step_response(vehicle: &VehicleParams, axis: usize) -> (f64, f64, f64) {
    let t = tracker(vehicle);
    let start = Vector3::new(0.0, 0.0, 10.0);
    let mut target = start;
    target[axis] += 1.0;
    let reference = Reference::constant(target, 10.0).unwrap();
    let flight = t
        .fly(&reference, Some(State::hover(vehicle, start, 0.0)), None)
        .unwrap();
    assert_eq!(flight.status, FlightStatus::Completed);
    let mut overshoot: f64 = 0.0;
    let mut settle = 0.0;
    for s in &flight.samples {
        overshoot = overshoot.max(s.position[axis] - target[axis]);
        if s.error > 0.05 {
            settle = s.t;
        }
    }
    (
        overshoot,
        settle,
        (flight.final_state.position - target).norm(),
    )
}

/// A 1 m step in x and in z, from hover, with each parameter set and its default gains:
/// overshoot under 8 % (measured 3.4–4.8 %), error below 5 cm from 3 s on (measured 0.7–2.2
/// s) and under 1 cm after 10 s.
#[test]
fn step_of_one_metre_in_x_and_z_settles_with_each_vehicle() {
    for (name, v) in vehicles() {
        for axis in [0, 2] {
            let (overshoot, settle, final_err) = step_response(&v, axis);
            println!("{name} axis {axis}: overshoot {overshoot:.4} m, settled at {settle:.2} s");
            assert!(
                overshoot < 0.08,
                "{name} axis {axis}: overshoot {overshoot}"
            );
            assert!(settle < 3.0, "{name} axis {axis}: settled at {settle} s");
            assert!(
                final_err < 0.01,
                "{name} axis {axis}: final error {final_err}"
            );
        }
    }
}

/// A 5 m circle at 2 m/s (0.8 m/s^2 centripetal), sampled every 0.5 s, flown for 40 s
/// (2.5 turns): max error under 5 cm with each vehicle (measured 1.7 cm, 0.7 mm, 2.2 cm).
#[test]
fn circle_of_5_m_at_2_mps_is_tracked_with_each_vehicle() {
    for (name, v) in vehicles() {
        let flight = tracker(&v)
            .fly(&circle(5.0, 2.0, 40.0, 0.5), None, None)
            .unwrap();
        println!("{name} circle: {:?}", flight.metrics);
        assert_eq!(flight.status, FlightStatus::Completed, "{name}");
        assert!(flight.metrics.max_error_m < 0.05, "{name}");
        assert!(flight.metrics.rms_error_m <= flight.metrics.max_error_m);
        assert!(flight.metrics.saturated_time_s == 0.0, "{name}");
        // The vehicle really went round: the flown path ends near the reference.
        let last = flight.samples.last().unwrap();
        assert!((last.t - 40.0).abs() < 1e-9);
        assert!((last.position - last.reference).norm() < 0.05);
    }
}

/// The synthetic plan (800 m, 5 m/s, 1 s samples of the particle model with acceleration
/// steps at each sample, lateral acceleration up to about 1 m/s^2, climb and descent) with
/// the default vehicle (whose linear drag of 1 N/(m/s) needs about 27 degrees of tilt at
/// 5 m/s): max error under 2 m (the paper's figure) and under the aim of 0.5 m; measured
/// 1.2 cm, so a regression bound of 5 cm is asserted too.
#[test]
fn curved_800_m_plan_at_5_mps_default_vehicle_within_half_a_metre() {
    let reference = curved_plan();
    let length = sample_path_length(&reference);
    assert!((795.0..810.0).contains(&length), "length {length}");
    let flight = tracker(&VehicleParams::default())
        .fly(&reference, None, None)
        .unwrap();
    println!("default vehicle, curved plan: {:?}", flight.metrics);
    assert_eq!(flight.status, FlightStatus::Completed);
    assert!(flight.metrics.max_error_m < 2.0);
    assert!(flight.metrics.max_error_m < 0.5);
    assert!(flight.metrics.max_error_m < 0.05);
    // Drag (5 N at 5 m/s) and the turns need about 28 degrees of tilt.
    assert!(flight.metrics.max_tilt_rad < 30f64.to_radians());
    // The tilt metric (every physics step) bounds the recorded samples' tilt,
    // `cos(tilt) = cos(roll) cos(pitch)`, and is close to its maximum.
    let sample_tilt = flight
        .samples
        .iter()
        .map(|s| (s.roll.cos() * s.pitch.cos()).acos())
        .fold(0.0, f64::max);
    assert!(flight.metrics.max_tilt_rad >= sample_tilt - 1e-9);
    assert!(flight.metrics.max_tilt_rad < sample_tilt + 0.01);
    // One sample every 0.1 s from 0 to 160 s.
    assert_eq!(flight.samples.len(), 1601);
    for (k, s) in flight.samples.iter().enumerate() {
        assert!((s.t - k as f64 * 0.1).abs() < 1e-9);
        assert!((s.error - (s.position - s.reference).norm()).abs() < 1e-12);
    }
}

/// The metrics see a real error: starting 1 m beside the plan, the max error is the initial
/// offset (to 1e-9 m) and the controller brings it under 5 cm within 5 s.
#[test]
fn initial_offset_shows_in_the_metrics_and_is_removed() {
    let v = VehicleParams::default();
    let reference = curved_plan();
    let r0 = reference.eval(0.0);
    let mut start = State::trimmed(&v, &r0, 0.0);
    start.position.y += 1.0;
    let flight = tracker(&v).fly(&reference, Some(start), None).unwrap();
    assert!((flight.metrics.max_error_m - 1.0).abs() < 1e-9);
    let late = flight.samples.iter().filter(|s| s.t >= 5.0);
    let worst_late = late.map(|s| s.error).fold(0.0, f64::max);
    assert!(worst_late < 0.05, "error after 5 s {worst_late}");
}

/// With the heading along the velocity, the body x axis follows the circle's tangent: after
/// the first turn the yaw is within 3 degrees of the velocity heading.
#[test]
fn yaw_along_velocity_follows_the_tangent() {
    let v = VehicleParams::default();
    let settings = ControllerSettings {
        yaw: YawMode::AlongVelocity { min_speed: 0.5 },
        ..ControllerSettings::for_vehicle(&v)
    };
    let t = Tracker::new(v, settings, SimSettings::default()).unwrap();
    let flight = t.fly(&circle(5.0, 2.0, 30.0, 0.5), None, None).unwrap();
    assert!(flight.metrics.max_error_m < 0.05);
    for s in flight.samples.iter().filter(|s| s.t > 16.0) {
        let heading = s.velocity.y.atan2(s.velocity.x);
        let diff = (s.yaw - heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(
            diff.abs() < 3f64.to_radians(),
            "t {} yaw off by {diff}",
            s.t
        );
    }
}

fn climb(accel_z: f64, accel_x: f64) -> Reference {
    // Constant acceleration for 3 s from rest, sampled every 0.5 s.
    let a = Vector3::new(accel_x, 0.0, accel_z);
    let samples = (0..=6)
        .map(|k| {
            let t = k as f64 * 0.5;
            ReferenceSample {
                t,
                position: Vector3::new(0.0, 0.0, 100.0) + a * (0.5 * t * t),
                velocity: a * t,
                acceleration: a,
            }
        })
        .collect();
    Reference::cubic(samples).unwrap()
}

/// A reference that needs 1.5 g of climb acceleration (2.5 g of thrust) is beyond the
/// default vehicle's thrust-to-weight ratio of 2.04: the flight reports `ThrustAboveMax`
/// with the numbers, is still simulated with finite results, and shows rotor saturation.
#[test]
fn too_much_thrust_is_reported_not_nan() {
    let v = VehicleParams::default();
    let t = tracker(&v);
    let reference = climb(1.5 * v.gravity, 0.0);
    let flight = t.fly(&reference, None, None).unwrap();
    let FlightStatus::Infeasible(inf) = flight.status else {
        panic!("expected infeasible, got {:?}", flight.status);
    };
    let InfeasibilityKind::ThrustAboveMax {
        required_n,
        available_n,
    } = inf.kind
    else {
        panic!("expected ThrustAboveMax, got {:?}", inf.kind);
    };
    assert!(inf.t.abs() < 1e-12);
    assert!((available_n - 20.0).abs() < 1e-9);
    assert!((required_n - 2.5 * v.mass * v.gravity).abs() < 1e-9);
    assert!(flight.metrics.max_error_m.is_finite() && flight.metrics.max_error_m > 1.0);
    assert!(flight.metrics.saturated_time_s > 1.0);
    assert!(flight.final_state.is_finite());
    assert_eq!(t.check_feasibility(&reference), Some(inf));
}

/// Falling faster than gravity, or a horizontal acceleration that needs more tilt than the
/// limit, are reported with their own kinds; a gentle climb is feasible.
#[test]
fn downward_and_tilt_infeasibility_kinds() {
    let v = VehicleParams::default();
    let t = tracker(&v);
    let down = t.check_feasibility(&climb(-1.2 * v.gravity, 0.0)).unwrap();
    assert!(matches!(
        down.kind,
        InfeasibilityKind::DownwardBeyondGravity { required_vertical_n } if required_vertical_n < 0.0
    ));
    let tilt = t.check_feasibility(&climb(0.0, 1.5 * v.gravity)).unwrap();
    let InfeasibilityKind::TiltAboveLimit {
        required_rad,
        limit_rad,
    } = tilt.kind
    else {
        panic!("expected TiltAboveLimit, got {:?}", tilt.kind);
    };
    assert!((required_rad - 1.5f64.atan()).abs() < 1e-9);
    assert!((limit_rad - 45f64.to_radians()).abs() < 1e-12);
    assert_eq!(t.check_feasibility(&climb(1.0, 0.0)), None);
}

/// The progress callback is called with increasing fractions ending at exactly 1.
#[test]
fn progress_reports_increasing_fractions() {
    let t = tracker(&VehicleParams::default());
    let mut seen = Vec::new();
    let mut cb = |f: f64| seen.push(f);
    t.fly(&circle(5.0, 2.0, 4.0, 0.5), None, Some(&mut cb))
        .unwrap();
    assert!(
        seen.len() >= 50 && seen.len() <= 101,
        "{} calls",
        seen.len()
    );
    assert!(seen.windows(2).all(|w| w[1] > w[0]));
    assert!(seen[0] > 0.0);
    assert_eq!(*seen.last().unwrap(), 1.0);
}

/// Other loop rates work: physics at 1 ms, position loop at 50 Hz, attitude at 250 Hz, output
/// every 1 s (the planner's dt) still fly the curved plan within 0.5 m; output rows fall on
/// whole seconds.
#[test]
fn other_loop_rates_and_output_interval() {
    let v = VehicleParams::default();
    let settings = ControllerSettings {
        position_period: 0.02,
        attitude_period: 0.004,
        ..ControllerSettings::for_vehicle(&v)
    };
    let sim = SimSettings {
        physics_step: 0.001,
        output_interval: 1.0,
        settle_time: 0.0,
    };
    let t = Tracker::new(v, settings, sim).unwrap();
    let flight = t.fly(&curved_plan(), None, None).unwrap();
    assert_eq!(flight.status, FlightStatus::Completed);
    assert!(flight.metrics.max_error_m < 0.5, "{:?}", flight.metrics);
    assert_eq!(flight.samples.len(), 161);
    for (k, s) in flight.samples.iter().enumerate() {
        assert!((s.t - k as f64).abs() < 1e-9);
    }
    assert!((flight.metrics.duration_s - 160.0).abs() < 1e-9);
    println!("50/250 Hz loops, 1 ms physics: {:?}", flight.metrics);
}

/// `settle_time` flies on after the last sample toward the final position at rest: a plan
/// that ends at rest 1 m away is reached (error under 1 cm after 8 s of settling).
#[test]
fn settle_time_extends_the_flight() {
    let v = VehicleParams::default();
    let sim = SimSettings {
        settle_time: 8.0,
        ..SimSettings::default()
    };
    let t = Tracker::new(v.clone(), ControllerSettings::for_vehicle(&v), sim).unwrap();
    let start = Vector3::new(0.0, 0.0, 10.0);
    let reference = Reference::constant(start + Vector3::x(), 2.0).unwrap();
    let flight = t
        .fly(&reference, Some(State::hover(&v, start, 0.0)), None)
        .unwrap();
    assert!((flight.metrics.duration_s - 10.0).abs() < 1e-9);
    assert_eq!(flight.samples.len(), 101);
    assert!(flight.samples.last().unwrap().error < 0.01);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]

    /// Random planner-like references (1 s samples of the particle model for 60 s at about
    /// 5 m/s: every second a fresh random turning acceleration of up to 1.5 m/s^2
    /// perpendicular to the velocity, a vertical one of up to 0.5 m/s^2, and a pull back to
    /// 5 m/s horizontally and to level flight) are feasible for the default vehicle (at most
    /// about 35 degrees of tilt with its drag) and flown within 0.5 m.
    #[test]
    fn random_planner_references_are_tracked(
        accels in proptest::collection::vec((-1.5f64..1.5, -0.5f64..0.5), 60),
    ) {
        let mut p = Vector3::new(0.0, 0.0, 50.0);
        let mut vel = Vector3::new(5.0, 0.0, 0.0);
        let mut samples = Vec::new();
        for (k, (turn, az)) in accels.iter().enumerate() {
            let vh = Vector3::new(vel.x, vel.y, 0.0);
            let a = Vector3::new(-vh.y, vh.x, 0.0) * (turn / vh.norm())
                + vh * (0.5 * (5.0 - vh.norm()) / vh.norm())
                + Vector3::new(0.0, 0.0, az - 0.5 * vel.z);
            samples.push(ReferenceSample { t: k as f64, position: p, velocity: vel, acceleration: a });
            p += vel + a * 0.5;
            vel += a;
        }
        let reference = Reference::cubic(samples).unwrap();
        let flight = tracker(&VehicleParams::default()).fly(&reference, None, None).unwrap();
        proptest::prop_assert_eq!(flight.status, FlightStatus::Completed);
        proptest::prop_assert!(flight.metrics.max_error_m < 0.5, "{:?}", flight.metrics);
    }
}
