//! Open-loop physics identities of the rigid-body model and the mixer.

use nalgebra::{Matrix3, Vector3, Vector4};
use proptest::prelude::*;
use quadrotor::{MAX_PHYSICS_STEP, Mixer, Model, State, VehicleParams};

use crate::common::vehicles;

const H: f64 = MAX_PHYSICS_STEP;

fn fly_open_loop(model: &Model, state: &mut State, w_cmd: &Vector4<f64>, seconds: f64) {
    let n = (seconds / H).round() as usize;
    for _ in 0..n {
        model.step(state, w_cmd, H);
    }
}

/// At `w_h = sqrt(m g / (4 k_f))` on every rotor the model stays put: drift under 1e-9 m and
/// tilt under 1e-12 rad in 10 s, for each parameter set.
#[test]
fn hover_speed_holds_position_for_10_s() {
    for (name, v) in vehicles() {
        let model = Model::new(v.clone()).unwrap();
        let p0 = Vector3::new(3.0, -2.0, 50.0);
        let mut s = State::hover(&v, p0, 0.3);
        let w = Vector4::repeat(v.hover_rotor_speed());
        fly_open_loop(&model, &mut s, &w, 10.0);
        let drift = (s.position - p0).norm();
        assert!(drift < 1e-9, "{name}: drift {drift:e} m");
        assert!(s.tilt() < 1e-12, "{name}: tilt {:e}", s.tilt());
    }
}

/// Thrust only, level, from rest: the vertical acceleration is `(T - m g) / m` (derivative to
/// 1e-12 relative); without drag the height after 2 s is `a t^2 / 2` (RK4 is exact on this
/// quadratic, 1e-9 m); with the default vehicle's linear drag `D` it is
/// `a tau (t - tau (1 - exp(-t / tau)))`, `tau = m / D` (1e-8 m).
#[test]
fn thrust_only_vertical_acceleration() {
    for (name, v) in vehicles() {
        let model = Model::new(v.clone()).unwrap();
        let w = Vector4::repeat(1.2 * v.hover_rotor_speed());
        let mut s = State::hover(&v, Vector3::zeros(), 0.0);
        s.rotor_speeds = w;
        let thrust = 4.0 * v.k_f * w[0] * w[0];
        let a = (thrust - v.mass * v.gravity) / v.mass;
        let d = model.derivative(&s, &w);
        assert!((d.velocity.z - a).abs() < 1e-12 * a.abs(), "{name}");
        assert!(d.velocity.xy().norm() < 1e-12, "{name}");
        assert!(d.rotor_speeds.norm() < 1e-12, "{name}");

        let t = 2.0;
        fly_open_loop(&model, &mut s, &w, t);
        let drag = v.drag_linear.z;
        let expected = if drag == 0.0 {
            0.5 * a * t * t
        } else {
            let tau = v.mass / drag;
            a * tau * (t - tau * (1.0 - (-t / tau).exp()))
        };
        let tol = if drag == 0.0 { 1e-9 } else { 1e-8 };
        assert!(
            (s.position.z - expected).abs() < tol,
            "{name}: z {} expected {expected}",
            s.position.z
        );
        assert!(s.position.xy().norm() < 1e-12, "{name}");
    }
}

/// Torque-free rotation (rotors stopped, no angular drag) conserves the world-frame angular
/// momentum `L = R J omega` and the energy `omega' J omega / 2`. For RK4 at h = 2 ms with
/// `|omega| h` about 0.01 the relative drift over 10 s stays under 1e-9 (measured about
/// 1.6e-11 for L, 1e-12 for the energy). A full, non-diagonal inertia exercises the gyroscopic term `omega x J omega`.
#[test]
fn torque_free_rotation_conserves_angular_momentum() {
    let mut v = VehicleParams::hummingbird();
    v.inertia = Matrix3::new(
        3.65e-3, 0.2e-3, -0.1e-3, //
        0.2e-3, 3.68e-3, 0.3e-3, //
        -0.1e-3, 0.3e-3, 7.03e-3,
    );
    let model = Model::new(v.clone()).unwrap();
    let mut s = State::hover(&v, Vector3::zeros(), 0.0);
    s.rotor_speeds = Vector4::zeros();
    s.body_rates = Vector3::new(2.0, -1.5, 3.0);
    let l0 = model.angular_momentum(&s);
    let e0 = 0.5 * s.body_rates.dot(&(v.inertia * s.body_rates));
    let mut worst_l: f64 = 0.0;
    let mut worst_e: f64 = 0.0;
    for _ in 0..10 {
        fly_open_loop(&model, &mut s, &Vector4::zeros(), 1.0);
        let l = model.angular_momentum(&s);
        let e = 0.5 * s.body_rates.dot(&(v.inertia * s.body_rates));
        worst_l = worst_l.max((l - l0).norm() / l0.norm());
        worst_e = worst_e.max((e - e0).abs() / e0);
    }
    println!("angular momentum drift {worst_l:e}, energy drift {worst_e:e}");
    assert!(worst_l < 1e-9, "angular momentum drift {worst_l:e}");
    assert!(worst_e < 1e-9, "energy drift {worst_e:e}");
    // The body rates did change (the motion is not a trivial spin about a principal axis).
    assert!((s.body_rates - Vector3::new(2.0, -1.5, 3.0)).norm() > 0.1);
    assert!((s.attitude.norm() - 1.0).abs() < 1e-12);
}

/// Speeding up the clockwise rotors (`s_i = -1`) and slowing the counter-clockwise ones at
/// equal collective thrust turns the body counter-clockwise seen from above (positive yaw
/// rate): the rotors' drag torque acts on the body against their spin. The yaw acceleration
/// is `2 k_m (w_cw^2 - w_ccw^2) / J_zz` and roll/pitch stay zero (1e-9 rad/s).
#[test]
fn yaw_torque_spins_the_body_against_the_faster_rotors() {
    for (name, v) in vehicles() {
        let model = Model::new(v.clone()).unwrap();
        let wh = v.hover_rotor_speed();
        let w_cw = wh * 1.05;
        let w_ccw = (2.0 * wh * wh - w_cw * w_cw).sqrt();
        let spins = v.rotor_spins();
        let w = Vector4::from_fn(|i, _| if spins[i] < 0.0 { w_cw } else { w_ccw });
        let mut s = State::hover(&v, Vector3::zeros(), 0.0);
        s.rotor_speeds = w;
        let d = model.derivative(&s, &w);
        let expected = 2.0 * v.k_m * (w_cw * w_cw - w_ccw * w_ccw) / v.inertia[(2, 2)];
        assert!(expected > 0.0);
        assert!(
            (d.body_rates.z - expected).abs() < 1e-9 * expected,
            "{name}"
        );
        assert!(
            (d.velocity.z).abs() < 1e-9,
            "{name}: collective thrust changed"
        );
        // 0.05 s: short enough that the fastest vehicle has not yawed past 180 degrees.
        fly_open_loop(&model, &mut s, &w, 0.05);
        assert!(s.body_rates.z > 0.0, "{name}");
        assert!(s.body_rates.xy().norm() < 1e-9, "{name}");
        let (_, _, yaw) = s.euler_angles();
        assert!(yaw > 0.0, "{name}: yaw {yaw}");

        // The mixer agrees: a positive yaw-torque request speeds up the clockwise rotors.
        let mixer = Mixer::new(&model).unwrap();
        let out = mixer.mix(v.mass * v.gravity, &Vector3::new(0.0, 0.0, 1e-3 * v.mass));
        for i in 0..4 {
            if spins[i] < 0.0 {
                assert!(out.rotor_speeds[i] > wh, "{name}: rotor {i}");
            } else {
                assert!(out.rotor_speeds[i] < wh, "{name}: rotor {i}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Within the rotors' reach the mixer is exact: the wrench of its rotor speeds equals the
    /// request (1e-9 relative to the hover thrust) and it reports no saturation.
    #[test]
    fn mixer_inverts_the_allocation(
        which in 0usize..3,
        thrust_frac in 0.6f64..1.4,
        tx in -1.0f64..1.0, ty in -1.0f64..1.0, tz in -1.0f64..1.0,
    ) {
        let (_, v) = vehicles()[which].clone();
        let model = Model::new(v.clone()).unwrap();
        let mixer = Mixer::new(&model).unwrap();
        let weight = v.mass * v.gravity;
        // Torques small enough to stay unsaturated: 2 % of hover thrust times the arm, and
        // 2 % of the hover yaw-torque authority.
        let arm = v.arm_length * std::f64::consts::FRAC_1_SQRT_2;
        let torque = Vector3::new(
            tx * 0.02 * weight * arm,
            ty * 0.02 * weight * arm,
            tz * 0.02 * weight * v.k_m / v.k_f,
        );
        let out = mixer.mix(thrust_frac * weight, &torque);
        prop_assert!(!out.saturated);
        let (t, tau) = model.wrench(&out.rotor_speeds);
        prop_assert!((t - thrust_frac * weight).abs() < 1e-9 * weight);
        prop_assert!((tau - torque).norm() < 1e-9 * weight * v.arm_length);
    }
}

/// Under saturation the mixer keeps roll/pitch and collective thrust and gives up yaw.
#[test]
fn mixer_gives_up_yaw_first() {
    let v = VehicleParams::default();
    let model = Model::new(v.clone()).unwrap();
    let mixer = Mixer::new(&model).unwrap();
    let weight = v.mass * v.gravity;
    let torque = Vector3::new(0.05, -0.03, 5.0);
    let out = mixer.mix(weight, &torque);
    assert!(out.saturated);
    let (t, tau) = model.wrench(&out.rotor_speeds);
    assert!((t - weight).abs() < 1e-9 * weight, "thrust {t}");
    assert!((tau.xy() - torque.xy()).norm() < 1e-9, "roll/pitch {tau}");
    assert!(tau.z > 0.0 && tau.z < torque.z, "yaw {}", tau.z);
    for w in out.rotor_speeds.iter() {
        assert!(*w >= v.rotor_speed_min && *w <= v.rotor_speed_max);
    }
}

/// Drag: coasting level at hover thrust with linear drag `D`, the horizontal velocity decays
/// as `v0 exp(-D t / m)`; falling level with the rotors stopped and quadratic drag `D2` on
/// body z, the speed tends to `sqrt(m g / D2)`; spinning about body z with angular drag `K`,
/// the rate decays as `w0 exp(-K t / J_zz)`. Tolerances 1e-9 relative (1e-6 for the
/// terminal speed after 30 s, ten time constants).
#[test]
fn drag_terms_match_their_closed_forms() {
    let v = VehicleParams::default();
    let model = Model::new(v.clone()).unwrap();
    let mut s = State::hover(&v, Vector3::zeros(), 0.0);
    s.velocity.x = 5.0;
    let w = Vector4::repeat(v.hover_rotor_speed());
    fly_open_loop(&model, &mut s, &w, 2.0);
    let expected = 5.0 * (-v.drag_linear.x * 2.0 / v.mass).exp();
    assert!(
        (s.velocity.x - expected).abs() < 1e-9 * expected,
        "{}",
        s.velocity.x
    );

    let mut v2 = VehicleParams::hummingbird();
    v2.drag_quadratic = Vector3::new(0.0, 0.0, 0.05);
    let model = Model::new(v2.clone()).unwrap();
    let mut s = State::hover(&v2, Vector3::zeros(), 0.0);
    s.rotor_speeds = Vector4::zeros();
    fly_open_loop(&model, &mut s, &Vector4::zeros(), 30.0);
    let terminal = (v2.mass * v2.gravity / 0.05).sqrt();
    assert!(
        (s.velocity.z + terminal).abs() < 1e-6 * terminal,
        "{}",
        s.velocity.z
    );

    let model = Model::new(v.clone()).unwrap();
    let mut s = State::hover(&v, Vector3::zeros(), 0.0);
    s.body_rates = Vector3::new(0.0, 0.0, 4.0);
    fly_open_loop(&model, &mut s, &w, 1.0);
    let expected = 4.0 * (-v.angular_drag.z / v.inertia[(2, 2)]).exp();
    assert!(
        (s.body_rates.z - expected).abs() < 1e-9 * expected,
        "{}",
        s.body_rates.z
    );
}

/// RK4 is fourth order: for a tumbling manoeuvre (unequal rotor commands, motor lag, drag)
/// over 1 s, the end-state differences between steps `h`, `h/2`, `h/4` (h = 2 ms) shrink by
/// a factor near `2^4 = 16` (asserted between 10 and 22).
#[test]
fn rk4_converges_at_fourth_order() {
    let v = VehicleParams::default();
    let model = Model::new(v.clone()).unwrap();
    let wh = v.hover_rotor_speed();
    let w = Vector4::new(1.1 * wh, 0.95 * wh, 1.02 * wh, 0.9 * wh);
    let run = |h: f64| {
        let mut s = State::hover(&v, Vector3::zeros(), 0.2);
        s.velocity = Vector3::new(3.0, -1.0, 0.5);
        let n = (1.0 / h).round() as usize;
        for _ in 0..n {
            model.step(&mut s, &w, h);
        }
        s
    };
    let diff = |a: &State, b: &State| {
        (a.position - b.position).norm()
            + (a.velocity - b.velocity).norm()
            + (a.body_rates - b.body_rates).norm()
            + a.attitude.angle_to(&b.attitude)
    };
    let (s1, s2, s4) = (run(H), run(H / 2.0), run(H / 4.0));
    let (d12, d24) = (diff(&s1, &s2), diff(&s2, &s4));
    let ratio = d12 / d24;
    println!("RK4 differences {d12:e}, {d24:e}, ratio {ratio}");
    assert!(
        s1.body_rates.norm() > 1.0,
        "the manoeuvre should rotate the body"
    );
    assert!((10.0..22.0).contains(&ratio), "ratio {ratio}");
}
