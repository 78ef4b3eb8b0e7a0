//! The appendix theorem in discrete time (method.md section 7): where its hypotheses hold,
//! every step of both methods keeps `|v| <= v_m`, `|a| <= a_m` and `|u| <= u_m`; with
//! `mu dt > m` the speed bound can fail.

use apf_field::{FieldParams, Repulsion};
use nalgebra::Vector3;
use planner::theorem::{repulsion_bound, theorem_for};
use planner::{Settings, Status, improved, traditional};
use proptest::prelude::*;

use crate::common::{ball_field, v3};

/// Random parameters, with `v_m`, `a_m` set just above what the theorem needs.
/// Field parameters, repulsion, balls, target, `u_m`, `dt`.
type Case = (
    FieldParams,
    Repulsion,
    Vec<(Vector3<f64>, f64)>,
    Vector3<f64>,
    f64,
    f64,
);

fn case() -> impl Strategy<Value = Case> {
    (
        0.5..2.0f64,  // m
        0.05..1.0f64, // mu dt / m
        0.5..2.0f64,  // k_a
        (2.0..30.0f64, 0.05..0.3f64, 5.0..30.0f64),
        prop::collection::vec(
            (20.0..140.0f64, -15.0..15.0f64, -15.0..15.0f64, 3.0..10.0f64),
            0..4,
        ),
        0.02..0.3f64, // u_m
        0.5..2.0f64,  // dt
    )
        .prop_map(|(m, ratio, k_a, (eps, l, d0), balls, u_m, dt)| {
            let params = FieldParams {
                attraction_gain: k_a,
                damping: ratio * m / dt,
                mass: m,
            };
            let rep = Repulsion::new(eps, l, d0).expect("valid repulsion");
            let balls = balls
                .into_iter()
                .map(|(x, y, z, r)| (v3(x, y, 40.0 + z), r))
                .collect();
            (params, rep, balls, v3(160.0, 20.0, 40.0), u_m, dt)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn bounds_hold_at_every_step_when_the_hypotheses_do(
        (params, rep, balls, target, u_m, dt) in case()
    ) {
        let start = v3(0.0, 0.0, 40.0);
        prop_assume!(balls.iter().all(|(c, r)| (start - c).norm() > r + 1.0 && (target - c).norm() > r + 1.0));
        let field = ball_field(params, target, &balls, rep, false);
        // C1 of the neighbourhood bound never exceeds the plain sum.
        prop_assert!(repulsion_bound(&field) <= field.repulsion_sum() + 1e-12);
        let (m, mu) = (params.mass, params.damping);
        let (c1, c2) = (repulsion_bound(&field), params.attraction_gain);
        let v_max = (c1 + c2 + m * u_m) / mu * 1.001;
        let a_max = (c1 + c2 + mu * v_max) / m + u_m + 1e-3;
        let settings = Settings { dt, u_max: u_m, v_max, a_max, max_iterations: 6, max_steps: 2000, ..Settings::default() };
        let report = theorem_for(&field, &settings);
        prop_assert!(report.guaranteed, "{report:?}");
        for plan in [
            traditional::plan(&field, start, &settings).expect("valid"),
            improved::plan(&field, start, &settings).expect("valid"),
        ] {
            for s in &plan.samples {
                prop_assert!(s.v.norm() <= v_max + 1e-9, "{} k={} |v|={} > {v_max}", plan.method, s.k, s.v.norm());
                prop_assert!(s.a.norm() <= a_max + 1e-9, "{} k={} |a|={} > {a_max}", plan.method, s.k, s.a.norm());
                prop_assert!(s.u.norm() <= u_m + 1e-12, "{} k={} |u|={}", plan.method, s.k, s.u.norm());
            }
        }
    }
}

#[test]
fn with_mu_dt_above_m_the_speed_bound_fails() {
    // mu dt = 2.5 m: every other hypothesis holds (C1 = 0, C2 = 1, u_m = 0.1, v_m = 1, a_m = 10),
    // yet v(k+1) = (1 - mu dt/m) v(k) + dt F/m = -1.5 v(k) + F grows without bound.
    let params = FieldParams {
        attraction_gain: 1.0,
        damping: 2.5,
        mass: 1.0,
    };
    let field = ball_field(
        params,
        v3(5000.0, 0.0, 0.0),
        &[],
        Repulsion::new(1.0, 0.1, 1.0).expect("valid"),
        false,
    );
    let settings = Settings {
        dt: 1.0,
        v_max: 1.0,
        a_max: 10.0,
        max_steps: 40,
        ..Settings::default()
    };
    let report = theorem_for(&field, &settings);
    assert!(!report.discrete_condition);
    assert!(report.speed_condition && report.accel_condition && report.initial_speed_ok);
    assert!(!report.guaranteed);
    // The planner reports the growth as a plan that runs away, cut before it leaves the speed
    // the field allows (ten times (C2 + m u_m)/mu, under 5 m/s here).
    let plan = traditional::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    assert_eq!(plan.status, Status::Diverged, "{}", plan.reason);
    assert!(plan.reason.contains("unstable"), "{}", plan.reason);
    assert!(
        plan.metrics.max_speed_mps < 5.0,
        "{}",
        plan.metrics.max_speed_mps
    );
    // The same field with dt = 0.2 (mu dt = 0.5 <= m) keeps the bound V = (C1 + C2 + m u_m)/mu.
    let settings = Settings {
        dt: 0.2,
        max_steps: 400,
        ..settings
    };
    assert!(theorem_for(&field, &settings).guaranteed);
    let plan = traditional::plan(&field, v3(0.0, 0.0, 0.0), &settings).expect("valid");
    assert!(plan.metrics.max_speed_mps <= settings.v_max);
    assert_ne!(plan.status, Status::Collided);
}

#[test]
fn c1_is_the_deepest_overlap_of_repulsion_zones() {
    use apf_field::{Field, Ground, Obstacle};
    let rep = |eps: f64| Repulsion::new(eps, 0.1, 10.0).expect("valid");
    let ball = |x: f64, eps: f64| {
        Obstacle::ball(v3(x, 0.0, 50.0), 5.0)
            .expect("valid")
            .with_repulsion(rep(eps))
    };
    // Zones: balls at x = 0 and 25 (grown boxes [-15, 15] and [10, 40] overlap), x = 100 alone,
    // and the ground below z = 10 (clear of all three, whose zones start at z = 35).
    let obstacles = vec![ball(0.0, 10.0), ball(25.0, 20.0), ball(100.0, 50.0)];
    let ground = Ground::plane(0.0).expect("valid").with_repulsion(rep(5.0));
    let params = FieldParams {
        attraction_gain: 1.0,
        damping: 0.2,
        mass: 1.0,
    };
    let field = Field::new(params, v3(200.0, 0.0, 50.0), obstacles, Some(ground)).expect("valid");
    // eps l: 1, 2, 5 and 0.5; the deepest point holds the far ball alone (5), not 1 + 2 = 3.
    assert!(
        (repulsion_bound(&field) - 5.0).abs() < 1e-12,
        "{}",
        repulsion_bound(&field)
    );
    assert!((field.repulsion_sum() - 8.5).abs() < 1e-12);
    // Lowered to the ground, the far ball's zone meets the ground's: 5 + 0.5.
    let obstacles = vec![
        ball(0.0, 10.0),
        Obstacle::ball(v3(100.0, 0.0, 12.0), 5.0)
            .expect("valid")
            .with_repulsion(rep(50.0)),
    ];
    let ground = Ground::plane(0.0).expect("valid").with_repulsion(rep(5.0));
    let field = Field::new(params, v3(200.0, 0.0, 50.0), obstacles, Some(ground)).expect("valid");
    assert!(
        (repulsion_bound(&field) - 5.5).abs() < 1e-12,
        "{}",
        repulsion_bound(&field)
    );
}
