//! The appendix theorem in discrete time (docs/method.md section 7): where its hypotheses hold,
//! every step of both methods keeps `|v| <= V = (C1 + C2 + m u_m)/mu`,
//! `|a| <= A = (C1 + C2 + mu V)/m + u_m` and `|u| <= u_m`, so `|v| <= v_m` and `|a| <= a_m`
//! for any `v_m >= V`, `a_m >= A`; the bounds are tight (a flight reaches 90 % of each); with
//! `mu dt > m` the speed bound can fail.

use std::cell::Cell;

use apf_field::{FieldParams, Repulsion};
use approx::{assert_abs_diff_eq, assert_relative_eq, relative_eq};
use nalgebra::Vector3;
use planner::theorem::{repulsion_bound, theorem_for};
use planner::{Horizon, Plan, Settings, Status, improved, traditional};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use crate::common::{ball_field, v3};

/// Cases of the property test: at least 256, run in about 40 s in the debug test profile.
const CASES: u32 = 256;
/// The bounds are tight: some flight reaches this fraction of `V` and some of `A`.
const TIGHT: f64 = 0.9;

/// Where a case starts.
#[derive(Clone, Copy, Debug)]
enum Start {
    /// At rest 160 m from the target, among the balls: the flight cruises, and the speed
    /// approaches `V` where `C1` and `m u_m` are small against `k_a`.
    Cruise,
    /// A few metres from the only ball, the target straight away from it, flying into the ball at
    /// the fraction `speed` of `V`: the repulsion (near `eps l` that close), the attraction
    /// and the damping all point the same way, so `|a|` approaches `A`.
    Zone { speed: f64 },
}

/// One random case: field constants, the repulsion of every ball, the balls, the target, the
/// start, `u_m`, `dt`, and `v_m`, `a_m` as multiples of the bounds `V`, `A` (from 0.95: some
/// cases break a hypothesis, and the theorem must say so).
#[derive(Clone, Debug)]
struct Case {
    params: FieldParams,
    rep: Repulsion,
    balls: Vec<(Vector3<f64>, f64)>,
    target: Vector3<f64>,
    start: Vector3<f64>,
    kind: Start,
    u_m: f64,
    dt: f64,
    v_scale: f64,
    a_scale: f64,
}

/// Cruise cases: up to three balls between the start (0, 0, 40) and the target (160, 20, 40),
/// centred 20 m or more from both along x with radii of at most 10 m, so the start and the
/// target lie outside every ball by construction (no case is rejected).
fn cruise() -> impl Strategy<Value = Case> {
    (
        (0.5..2.0f64, 0.05..1.0f64, 0.5..2.0f64), // m, mu dt / m, k_a
        (2.0..30.0f64, 0.05..0.3f64, 5.0..30.0f64),
        prop::collection::vec(
            (20.0..140.0f64, -15.0..15.0f64, -15.0..15.0f64, 3.0..10.0f64),
            0..4,
        ),
        (0.02..0.3f64, 0.5..2.0f64), // u_m, dt
        (0.95..1.25f64, 0.95..1.25f64),
    )
        .prop_map(
            |((m, ratio, k_a), (eps, l, d0), balls, (u_m, dt), (v_scale, a_scale))| Case {
                params: FieldParams {
                    attraction_gain: k_a,
                    damping: ratio * m / dt,
                    mass: m,
                },
                rep: Repulsion::new(eps, l, d0).expect("valid repulsion"),
                balls: balls
                    .into_iter()
                    .map(|(x, y, z, r)| (v3(x, y, 40.0 + z), r))
                    .collect(),
                target: v3(160.0, 20.0, 40.0),
                start: v3(0.0, 0.0, 40.0),
                kind: Start::Cruise,
                u_m,
                dt,
                v_scale,
                a_scale,
            },
        )
}

/// Zone cases: one ball of radius 3-10 m at (0, 0, 40); the start 2-8 m from its surface in a
/// random horizontal direction, inside a repulsion zone of 10-30 m whose decay `l`
/// (0.002-0.01 1/m) keeps the force above 92 % of `eps l` there; the target 60-150 m further
/// out on the same ray. Strong damping (`mu dt / m` 0.5-1, `dt` 0.1-0.5 s) keeps the plunge
/// towards the ball short.
fn zone() -> impl Strategy<Value = Case> {
    (
        (0.5..2.0f64, 0.5..1.0f64, 0.5..2.0f64), // m, mu dt / m, k_a
        (1.0..5.0f64, 0.002..0.01f64, 10.0..30.0f64), // eps l, l, d0
        (3.0..10.0f64, 2.0..8.0f64, 0.0..360.0f64, 60.0..150.0f64), // r, gap, bearing, D
        (0.9..1.0f64, 0.005..0.05f64, 0.1..0.5f64), // speed, u_m, dt
        (0.95..1.25f64, 0.95..1.25f64),
    )
        .prop_map(
            |((m, ratio, k_a), (c1, l, d0), (r, gap, bearing, far), (speed, u_m, dt), scales)| {
                let centre = v3(0.0, 0.0, 40.0);
                let n = v3(bearing.to_radians().cos(), bearing.to_radians().sin(), 0.0);
                Case {
                    params: FieldParams {
                        attraction_gain: k_a,
                        damping: ratio * m / dt,
                        mass: m,
                    },
                    rep: Repulsion::new(c1 / l, l, d0).expect("valid repulsion"),
                    balls: vec![(centre, r)],
                    target: centre + n * (r + gap + far),
                    start: centre + n * (r + gap),
                    kind: Start::Zone { speed },
                    u_m,
                    dt,
                    v_scale: scales.0,
                    a_scale: scales.1,
                }
            },
        )
}

/// The largest `|v(k)|`, `k >= 1` (the dynamics, not the start) and `|a(k)|` of a plan, and
/// the assertion that each step keeps `V`, `A`, `u_m` and `|F| <= C1 + C2`.
fn check_steps(plan: &Plan, b: &Bounds) -> Result<(f64, f64), TestCaseError> {
    let (mut v_top, mut a_top) = (0.0_f64, 0.0_f64);
    for s in &plan.samples {
        let (v, a, u) = (s.v.norm(), s.a.norm(), s.u.norm());
        let k = s.k;
        prop_assert!(
            v <= b.v * (1.0 + 1e-12),
            "{} k={k} |v|={v} > V={}",
            plan.method,
            b.v
        );
        prop_assert!(
            a <= b.a * (1.0 + 1e-12),
            "{} k={k} |a|={a} > A={}",
            plan.method,
            b.a
        );
        prop_assert!(u <= b.u_m * (1.0 + 1e-12), "{} k={k} |u|={u}", plan.method);
        if s.k + 1 < plan.samples.len() {
            // The field's force F = m (a - u) + mu v obeys |F| <= C1 + C2: C1 bounds the
            // repulsion where the flight goes (the last sample applies nothing).
            let f = (s.a - s.u) * b.m + s.v * b.mu;
            prop_assert!(
                f.norm() <= b.c * (1.0 + 1e-12),
                "k={k} |F|={} > {}",
                f.norm(),
                b.c
            );
        }
        if k >= 1 {
            v_top = v_top.max(v);
        }
        a_top = a_top.max(a);
    }
    Ok((v_top, a_top))
}

/// The theorem's bounds for one case, computed here from its constants.
struct Bounds {
    m: f64,
    mu: f64,
    u_m: f64,
    /// `C1 + C2`.
    c: f64,
    /// `V`.
    v: f64,
    /// `A`.
    a: f64,
}

/// The steps of the flight from the start to the target at the cruise speed `k_a/mu`, in
/// `10..=400`.
fn cruise_steps(case: &Case) -> usize {
    let cruise = case.params.attraction_gain / case.params.damping;
    let steps = ((case.target - case.start).norm() / (cruise * case.dt)).ceil();
    // Clamped to 10..=400 first, so the conversion is exact.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = steps.clamp(10.0, 400.0) as usize;
    n
}

/// What the run found over all its cases.
#[derive(Default)]
struct Tally {
    cases: Cell<u32>,
    guaranteed: Cell<u32>,
    /// The largest `max_k>=1 |v(k)| / V` of a cruise case.
    speed_top: Cell<f64>,
    /// The largest `max_k |a(k)| / A`.
    accel_top: Cell<f64>,
}

/// One case: the report's verdict equals the hypotheses evaluated here, its bounds are `V` and
/// `A`, and every step of both methods keeps them (and `v_m`, `a_m` when the hypotheses hold).
fn run_case(case: &Case, tally: &Tally) -> Result<(), TestCaseError> {
    tally.cases.set(tally.cases.get() + 1);
    let field = ball_field(case.params, case.target, &case.balls, case.rep, false);
    for (c, r) in &case.balls {
        prop_assert!((case.start - c).norm() > r + 1.0 && (case.target - c).norm() > r + 1.0);
    }
    let (m, mu, k_a) = (
        case.params.mass,
        case.params.damping,
        case.params.attraction_gain,
    );
    let c1 = repulsion_bound(&field);
    // C1 of the zones never exceeds the plain sum of eps l.
    prop_assert!(c1 <= case.rep.max_force() * case.balls.len() as f64 * (1.0 + 1e-12));
    let c = c1 + k_a;
    let v_bound = (c + m * case.u_m) / mu;
    let a_bound = (c + mu * v_bound) / m + case.u_m;
    let b = Bounds {
        m,
        mu,
        u_m: case.u_m,
        c,
        v: v_bound,
        a: a_bound,
    };
    let start_velocity = match case.kind {
        Start::Cruise => Vector3::zeros(),
        Start::Zone { speed } => (case.balls[0].0 - case.start).normalize() * (speed * v_bound),
    };
    let v_max = case.v_scale * v_bound;
    let a_max = case.a_scale * ((c + mu * v_max) / m + case.u_m);
    let settings = Settings {
        dt: case.dt,
        u_max: case.u_m,
        v_max,
        a_max,
        start_velocity,
        // A fixed horizon (the flight at cruise speed) and few re-linearisations keep 256
        // improved plans quick; the bounds concern every applied control, whatever the horizon.
        horizon: Horizon::Fixed(cruise_steps(case)),
        max_iterations: 4,
        max_steps: 2000,
        ..Settings::default()
    };
    // The hypotheses, evaluated here: mu dt <= m, |v(0)| <= V, m u_m <= mu v_m - C1 - C2,
    // m u_m <= m a_m - C1 - C2 - mu v_m.
    let holds = mu * case.dt <= m
        && start_velocity.norm() <= v_bound
        && m * case.u_m <= mu * v_max - c
        && m * case.u_m <= m * a_max - c - mu * v_max;
    let report = theorem_for(&field, &settings);
    prop_assert_eq!(report.guaranteed, holds, "{:?}", report);
    prop_assert!(relative_eq!(
        report.speed_bound,
        v_bound,
        max_relative = 1e-12
    ));
    prop_assert!(relative_eq!(
        report.accel_bound,
        a_bound,
        max_relative = 1e-12
    ));
    tally
        .guaranteed
        .set(tally.guaranteed.get() + u32::from(holds));
    for plan in [
        traditional::plan(&field, case.start, &settings).expect("valid"),
        improved::plan(&field, case.start, &settings).expect("valid"),
    ] {
        let (v_top, a_top) = check_steps(&plan, &b)?;
        if holds {
            prop_assert!(plan.metrics.max_speed_mps <= v_max);
            prop_assert!(plan.metrics.max_accel_mps2 <= a_max);
        }
        if matches!(case.kind, Start::Cruise) {
            tally
                .speed_top
                .set(tally.speed_top.get().max(v_top / v_bound));
        }
        tally
            .accel_top
            .set(tally.accel_top.get().max(a_top / a_bound));
    }
    Ok(())
}

/// Every case meets [`run_case`]; over all cases some flight reaches 90 % of `V` after its
/// start and some reaches 90 % of `A`, and both verdicts of the theorem occur. A deterministic
/// generator makes the run reproducible.
#[test]
fn bounds_hold_at_every_step_and_are_tight() {
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let tally = Tally::default();
    let strategy = prop_oneof![cruise(), zone()];
    if let Err(e) = runner.run(&strategy, |case| run_case(&case, &tally)) {
        panic!("{e}");
    }
    let (cases, guaranteed) = (tally.cases.get(), tally.guaranteed.get());
    assert!(cases >= CASES, "{cases} cases ran");
    // Both verdicts occur: the scales straddle the bounds.
    assert!(
        guaranteed > 0 && guaranteed < cases,
        "{guaranteed} of {cases} cases meet the hypotheses"
    );
    let (speed, accel) = (tally.speed_top.get(), tally.accel_top.get());
    println!("largest |v|/V {speed:.3}, |a|/A {accel:.3}; {guaranteed} of {cases} guaranteed");
    assert!(
        speed >= TIGHT,
        "the fastest flight reaches only {speed:.3} of V"
    );
    assert!(
        accel >= TIGHT,
        "the largest |a| reaches only {accel:.3} of A"
    );
}

/// Deep in a repulsion zone and flying into the ball at 95 % of `V`, with the target straight
/// away from it: repulsion, attraction and damping add up, and `|a(0)|` comes within 90 % of
/// `A` for both methods, while no step exceeds it.
#[test]
fn the_acceleration_bound_is_nearly_reached_in_a_repulsion_zone() {
    let params = FieldParams {
        attraction_gain: 1.0,
        damping: 2.0,
        mass: 1.0,
    };
    // eps l = 4 N, the start 3 m from the ball: 4 exp(-0.015) = 3.94 N.
    let rep = Repulsion::new(800.0, 0.005, 20.0).expect("valid repulsion");
    let centre = v3(0.0, 0.0, 40.0);
    let start = v3(8.0, 0.0, 40.0);
    let field = ball_field(params, v3(100.0, 0.0, 40.0), &[(centre, 5.0)], rep, false);
    let (c1, u_m) = (rep.max_force(), 0.01);
    assert_relative_eq!(repulsion_bound(&field), c1, max_relative = 1e-12);
    let c = c1 + params.attraction_gain;
    let v_bound = (c + params.mass * u_m) / params.damping;
    let a_bound = (c + params.damping * v_bound) / params.mass + u_m;
    let settings = Settings {
        dt: 0.25,
        u_max: u_m,
        // Just above the bounds, so that rounding cannot break the hypotheses.
        v_max: 1.001 * v_bound,
        a_max: 1.001 * ((c + params.damping * 1.001 * v_bound) / params.mass + u_m),
        start_velocity: v3(-0.95 * v_bound, 0.0, 0.0),
        ..Settings::default()
    };
    assert!(theorem_for(&field, &settings).guaranteed);
    for plan in [
        traditional::plan(&field, start, &settings).expect("valid"),
        improved::plan(&field, start, &settings).expect("valid"),
    ] {
        assert_ne!(
            plan.status,
            Status::Collided,
            "{}: {}",
            plan.method,
            plan.reason
        );
        let top = plan.samples.iter().map(|s| s.a.norm()).fold(0.0, f64::max);
        assert!(
            top <= a_bound * (1.0 + 1e-12),
            "{}: {top} > {a_bound}",
            plan.method
        );
        assert!(
            top >= TIGHT * a_bound,
            "{}: {top} < 0.9 of {a_bound}",
            plan.method
        );
        assert!(plan.metrics.max_speed_mps <= v_bound * (1.0 + 1e-12));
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
    assert_abs_diff_eq!(repulsion_bound(&field), 5.0, epsilon = 1e-12);
    assert_abs_diff_eq!(field.repulsion_sum(), 8.5, epsilon = 1e-12);
    // Lowered to the ground, the far ball's zone meets the ground's: 5 + 0.5.
    let obstacles = vec![
        ball(0.0, 10.0),
        Obstacle::ball(v3(100.0, 0.0, 12.0), 5.0)
            .expect("valid")
            .with_repulsion(rep(50.0)),
    ];
    let ground = Ground::plane(0.0).expect("valid").with_repulsion(rep(5.0));
    let field = Field::new(params, v3(200.0, 0.0, 50.0), obstacles, Some(ground)).expect("valid");
    assert_abs_diff_eq!(repulsion_bound(&field), 5.5, epsilon = 1e-12);
}
