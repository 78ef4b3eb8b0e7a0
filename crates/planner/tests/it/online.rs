//! A world that moves: `Settings::start_time` in every planner, and the online replanner
//! against a crossing mover (prediction matters, the bound holds, determinism).

use apf_field::{Field, FieldParams, Motion, Obstacle, Repulsion};
use nalgebra::Vector3;
use planner::online::{Replanner, WindowPlan, WindowStatus};
use planner::receding::{self, Window};
use planner::{Method, Settings, TerminalVelocity, improved, traditional};

use crate::common::{ball_field, u_trap, v3};

/// The UAV flies along the x axis at cruise speed 5 m/s from the origin (`z = 20`); a ball of
/// radius 4 m crosses the axis at `x = 30` at `t = 6 s`, exactly when the UAV would be there.
/// Its repulsion is weak (`eps l = 0.3 N`), so the field alone does not avoid it.
fn crossing(motion: bool) -> Field {
    let ball = Obstacle::ball(v3(30.0, -18.0, 20.0), 4.0)
        .unwrap()
        .with_name("crossing")
        .with_repulsion(Repulsion::new(3.0, 0.1, 10.0).unwrap());
    let field = Field::new(
        FieldParams::default(),
        v3(200.0, 0.0, 20.0),
        vec![ball],
        None,
    )
    .unwrap();
    let m = if motion {
        Motion::constant_velocity(v3(0.0, 3.0, 0.0)).unwrap()
    } else {
        Motion::still()
    };
    field.with_motions(vec![m]).unwrap()
}

fn online_settings() -> Settings {
    Settings {
        dt: 0.1,
        u_max: 0.5,
        parallel: false,
        ..Settings::default()
    }
}

const START: Vector3<f64> = Vector3::new(0.0, 0.0, 20.0);
const CRUISE: Vector3<f64> = Vector3::new(5.0, 0.0, 0.0);

/// The smallest proven clearance of a window plan on the moving segments between its
/// samples, in `world` (every obstacle at its true pose).
fn min_clearance(world: &Field, plan: &WindowPlan) -> f64 {
    plan.samples
        .windows(2)
        .map(|w| {
            let (t0, t1) = (plan.t0 + w[0].t, plan.t0 + w[1].t);
            world
                .segment_clearance_moving(&w[0].p, &w[1].p, t0, t1, 1e-3, 256)
                .unwrap()
                .map_or(f64::INFINITY, |c| c.lower_bound)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_predicted_plan_keeps_clear_where_the_frozen_one_collides() {
    let world = crossing(true);
    let settings = online_settings();
    // What a vehicle at the start knows at t = 0: the mover at constant velocity.
    let sensed = world.sensed(0.0, &START, None).unwrap();
    let mut replanner = Replanner::new(settings.clone(), 100).unwrap();
    let plan = replanner.replan(&sensed, 0.0, START, CRUISE).unwrap();
    assert_eq!(plan.status, WindowStatus::Underway, "{}", plan.reason);
    assert_eq!(plan.samples.len(), 101);
    let predicted = min_clearance(&world, &plan);
    assert!(predicted > 0.0, "{predicted}");
    for s in &plan.samples {
        assert!(
            s.u.norm() <= settings.u_max * (1.0 + 1e-12),
            "{}",
            s.u.norm()
        );
    }
    // With a margin of 2 m the plan keeps at least that at the steps' ends.
    let mut careful = Replanner::new(settings.clone(), 100)
        .unwrap()
        .with_margin(2.0)
        .unwrap();
    let wide = careful.replan(&sensed, 0.0, START, CRUISE).unwrap();
    assert_eq!(wide.status, WindowStatus::Underway, "{}", wide.reason);
    for s in &wide.samples {
        let c = world.clearance_at(&s.p, s.t).unwrap().distance;
        assert!(c >= 2.0, "{c}");
    }
    assert!(min_clearance(&world, &wide) > 1.5);
    // The reactive APF flies into it.
    let mut reactive = Replanner::new(settings.clone(), 100)
        .unwrap()
        .with_method(Method::Traditional)
        .unwrap();
    let flown = reactive.replan(&sensed, 0.0, START, CRUISE).unwrap();
    assert_eq!(flown.status, WindowStatus::Blocked, "{}", flown.reason);
    assert!(flown.reason.contains("crossing"), "{}", flown.reason);
    assert!(flown.samples.iter().all(|s| s.u == Vector3::zeros()));
    // Planned against the mover frozen where it is at t = 0, the plan flies straight on and
    // meets it in the world that moves.
    let frozen = crossing(false);
    let mut blind = Replanner::new(settings, 100).unwrap();
    let naive = blind.replan(&frozen, 0.0, START, CRUISE).unwrap();
    assert_eq!(naive.status, WindowStatus::Underway, "{}", naive.reason);
    let met = min_clearance(&world, &naive);
    assert!(met < 0.0 && met < predicted, "{met} vs {predicted}");
}

#[test]
fn replanning_is_deterministic_and_warm_starts_from_the_shifted_plan() {
    let world = crossing(true);
    let run = || {
        let mut r = Replanner::new(online_settings(), 100).unwrap();
        let mut plans = Vec::new();
        let (mut p, mut v) = (START, CRUISE);
        for i in 0..4 {
            let t0 = f64::from(i) * 0.5;
            let sensed = world.sensed(t0, &p, Some(80.0)).unwrap();
            let plan = r.replan(&sensed, t0, p, v).unwrap();
            // The vehicle flies the first half second of the plan.
            let (p1, v1, _) = plan.reference(t0 + 0.5);
            (p, v) = (p1, v1);
            plans.push(plan);
        }
        plans
    };
    let (a, b) = (run(), run());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.samples, y.samples);
        assert_eq!(x.status, y.status);
        assert_eq!(x.reason, y.reason);
        assert_eq!(x.lq_outcomes, y.lq_outcomes);
        assert_eq!(x.relinearisations, y.relinearisations);
        assert!(x.status != WindowStatus::Blocked, "{}", x.reason);
        assert!(min_clearance(&world, x) > 0.0);
    }
    // The reference follows the samples: at a sample time it is the sample.
    let plan = &a[1];
    let s = plan.samples[7];
    let (p, v, acc) = plan.reference(plan.t0 + s.t);
    assert!((p - s.p).norm() < 1e-9 && (v - s.v).norm() < 1e-9 && (acc - s.a).norm() == 0.0);
}

#[test]
fn a_window_that_reaches_the_target_stops_there_with_v_zero_asked() {
    let field = ball_field(
        FieldParams::default(),
        v3(30.0, 0.0, 20.0),
        &[],
        Repulsion::default(),
        false,
    );
    let settings = Settings {
        terminal_velocity: TerminalVelocity::Zero,
        ..online_settings()
    };
    let mut r = Replanner::new(settings.clone(), 200).unwrap();
    let plan = r.replan(&field, 3.0, v3(0.0, 0.0, 20.0), CRUISE).unwrap();
    assert_eq!(plan.status, WindowStatus::Arrived, "{}", plan.reason);
    let end = plan.samples.last().unwrap();
    assert!((end.p - field.target()).norm() <= settings.arrive_tolerance);
    assert!(end.v.norm() <= settings.stop_tolerance, "{}", end.v.norm());
    assert!(
        plan.samples
            .iter()
            .all(|s| s.u.norm() <= settings.u_max * (1.0 + 1e-12))
    );
    // Bad input is refused.
    assert!(Replanner::new(settings.clone(), 0).is_err());
    assert!(
        Replanner::new(settings, 10)
            .unwrap()
            .with_method(Method::Guided)
            .is_err()
    );
    assert!(r.replan(&field, f64::NAN, START, CRUISE).is_err());
}

#[test]
fn a_field_without_motions_plans_the_same_at_any_start_time() {
    let field = ball_field(
        FieldParams::default(),
        v3(300.0, 0.0, 40.0),
        &[(v3(150.0, 3.0, 40.0), 20.0)],
        Repulsion::default(),
        true,
    );
    let start = v3(0.0, 0.0, 40.0);
    let at = |t: f64| Settings {
        start_time: t,
        ..Settings::default()
    };
    let strip = |mut p: planner::Plan| {
        p.plan_time_ms = 0.0;
        if let Some(s) = p.iterations.as_mut() {
            s.field_time_ms = 0.0;
            s.lq_time_ms = 0.0;
            s.rollout_time_ms = 0.0;
        }
        p
    };
    for t in [17.25, -3.0] {
        assert_eq!(
            strip(traditional::plan(&field, start, &at(0.0)).unwrap()),
            strip(traditional::plan(&field, start, &at(t)).unwrap())
        );
        assert_eq!(
            strip(improved::plan(&field, start, &at(0.0)).unwrap()),
            strip(improved::plan(&field, start, &at(t)).unwrap())
        );
        let w = Window::Fixed(50);
        assert_eq!(
            strip(receding::plan(&field, start, &at(0.0), w).unwrap()),
            strip(receding::plan(&field, start, &at(t), w).unwrap())
        );
    }
    let trap = Field::new(
        FieldParams::default(),
        v3(150.0, 0.0, 0.0),
        vec![u_trap(60.0)],
        None,
    )
    .unwrap();
    let g = planner::guide::GuideSettings::default();
    assert_eq!(
        strip(planner::guided::plan(&trap, Vector3::zeros(), &at(0.0), &g).unwrap()),
        strip(planner::guided::plan(&trap, Vector3::zeros(), &at(9.5), &g).unwrap())
    );
}

#[test]
fn every_planner_sees_the_obstacles_at_start_time_plus_k_dt() {
    // A ball moving at constant velocity, planned from start time T, is the ball placed
    // where it is at T, planned from 0.
    let w = v3(-2.0, 1.0, 0.0);
    let big_t = 12.0;
    let make = |center: Vector3<f64>| {
        Field::new(
            FieldParams::default(),
            v3(300.0, 0.0, 40.0),
            vec![Obstacle::ball(center, 20.0).unwrap()],
            None,
        )
        .unwrap()
        .with_motions(vec![Motion::constant_velocity(w).unwrap()])
        .unwrap()
    };
    let moving = make(v3(170.0, -9.0, 40.0));
    let placed = make(v3(170.0, -9.0, 40.0) + w * big_t);
    let at = |t: f64| Settings {
        start_time: t,
        ..Settings::default()
    };
    let start = v3(0.0, 0.0, 40.0);
    let close = |a: &planner::Plan, b: &planner::Plan, eps: f64| {
        assert_eq!(a.status, b.status);
        assert_eq!(a.samples.len(), b.samples.len());
        let gap = a
            .samples
            .iter()
            .zip(&b.samples)
            .map(|(x, y)| (x.p - y.p).norm())
            .fold(0.0, f64::max);
        assert!(gap < eps, "{gap}");
    };
    let a = traditional::plan(&moving, start, &at(big_t)).unwrap();
    let b = traditional::plan(&placed, start, &at(0.0)).unwrap();
    close(&a, &b, 1e-6);
    // Not the same as ignoring the time.
    let c = traditional::plan(&moving, start, &at(0.0)).unwrap();
    assert!(
        a.samples
            .iter()
            .zip(&c.samples)
            .any(|(x, y)| (x.p - y.p).norm() > 0.1)
    );
    let w50 = Window::Fixed(50);
    close(
        &receding::plan(&moving, start, &at(big_t), w50).unwrap(),
        &receding::plan(&placed, start, &at(0.0), w50).unwrap(),
        1e-6,
    );
    close(
        &improved::plan(&moving, start, &at(big_t)).unwrap(),
        &improved::plan(&placed, start, &at(0.0)).unwrap(),
        1e-3,
    );
}
