//! Hostile input: scenes and settings the model cannot fly must end quickly, with a status that
//! says so, never with a plan that flies through an obstacle or across astronomical distances.
//! Each of these ran for minutes before the planner stopped runaway rollouts.

use std::time::Instant;

use apf_field::{Field, FieldParams, Ground, HeightGrid, Repulsion};
use nalgebra::{Vector2, Vector3};
use planner::guide::GuideSettings;
use planner::{Plan, Settings, Status, guided, improved, traditional};

use crate::common::{ball_field, v3};

/// The paper's field constants (`k_a` 1 N, `mu` 0.2 N s/m, `m` 1 kg).
fn paper_params() -> FieldParams {
    FieldParams {
        mass: 1.0,
        damping: 0.2,
        attraction_gain: 1.0,
    }
}

/// A plane ground at z = 0 whose repulsion is stiff beyond anything the explicit step resolves:
/// `eps l` = 3e12 N at contact, and the target 20 m above it, inside that zone.
fn stiff_ground() -> (Field, Vector3<f64>) {
    let ground = Ground::plane(0.0)
        .expect("valid plane")
        .with_repulsion(Repulsion::new(3e13, 0.1, 30.0).expect("valid repulsion"));
    let field = Field::new(
        paper_params(),
        v3(1000.0, 1000.0, 20.0),
        vec![],
        Some(ground),
    )
    .expect("valid");
    (field, v3(0.0, 0.0, 500.0))
}

/// A small terrain: one 400 m Gaussian peak on the straight line from the start to the target,
/// over a 2 km square grid of 25 m cells.
fn ridge() -> (Field, Vector3<f64>) {
    let (cols, rows, cell) = (81, 81, 25.0);
    let heights = (0..rows * cols)
        .map(|i| {
            let (x, y) = ((i % cols) as f64 * cell, (i / cols) as f64 * cell);
            400.0 * (-((x - 1000.0) / 300.0).powi(2) - ((y - 1000.0) / 300.0).powi(2)).exp()
        })
        .collect();
    let grid = HeightGrid {
        rows,
        cols,
        origin: Vector2::zeros(),
        cell_size: cell,
        heights,
    };
    let ground = Ground::height_field(&grid)
        .expect("valid grid")
        .with_repulsion(Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion"));
    let field = Field::new(
        paper_params(),
        v3(1800.0, 1800.0, 50.0),
        vec![],
        Some(ground),
    )
    .expect("valid");
    (field, v3(200.0, 200.0, 50.0))
}

/// Runs `f`, asserting it took less than `seconds` (a generous bound for the debug profile;
/// the runs here take well under a second).
fn timed(seconds: f64, what: &str, f: impl FnOnce() -> Plan) -> Plan {
    let clock = Instant::now();
    let plan = f();
    let took = clock.elapsed().as_secs_f64();
    assert!(took < seconds, "{what} took {took:.1} s");
    plan
}

/// No sample of `plan` lies farther than `bound` metres from `origin`.
fn assert_within(plan: &Plan, origin: Vector3<f64>, bound: f64) {
    for s in &plan.samples {
        assert!((s.p - origin).norm() <= bound, "{s:?} beyond {bound} m");
    }
}

/// Every step of an arriving plan is clear of the obstacles and the ground.
fn assert_clear_if_arrived(field: &Field, plan: &Plan) {
    if plan.status != Status::Arrived {
        return;
    }
    for w in plan.samples.windows(2) {
        let clear = field
            .segment_is_clear(&w[0].p, &w[1].p, 0.0, 1e-6)
            .expect("finite segment");
        assert!(clear, "the step {:?} -> {:?} is not clear", w[0].p, w[1].p);
    }
}

#[test]
fn a_repulsion_too_stiff_for_the_step_ends_as_diverged_within_the_scene() {
    // The explicit step lands deep in the ground's zone and throws the particle out at
    // 1e10 m/s: below the speed bound of a 3e12 N repulsion, but 1e10 m from the scene.
    let (field, start) = stiff_ground();
    let settings = Settings::default();
    let plans = [
        timed(10.0, "traditional", || {
            traditional::plan(&field, start, &settings).expect("valid")
        }),
        timed(10.0, "improved", || {
            improved::plan(&field, start, &settings).expect("valid")
        }),
        timed(20.0, "guided", || {
            guided::plan(&field, start, &settings, &GuideSettings::default()).expect("valid")
        }),
    ];
    for plan in &plans {
        assert_eq!(plan.status, Status::Diverged, "{}", plan.reason);
        assert!(plan.reason.contains("from the scene"), "{}", plan.reason);
        // The scene spans about 1.5 km; the cut plan stays within its reach.
        assert_within(plan, start, 1e5);
    }
}

#[test]
fn an_unstable_step_on_a_terrain_ends_quickly_and_never_arrives_through_the_ridge() {
    // dt = 5e5 s: mu dt = 1e5 m. One step jumps from the start across the peak to the target,
    // the next (an intermediate leg of the guided plan) to 1e11 m, where every query of the
    // terrain walks its blocks.
    let (field, start) = ridge();
    let settings = Settings {
        dt: 5e5,
        ..Settings::default()
    };
    let trad = timed(10.0, "traditional", || {
        traditional::plan(&field, start, &settings).expect("valid")
    });
    assert_eq!(trad.status, Status::Collided, "{}", trad.reason);
    let plans = [
        trad,
        timed(20.0, "improved", || {
            improved::plan(&field, start, &settings).expect("valid")
        }),
        timed(30.0, "guided", || {
            guided::plan(&field, start, &settings, &GuideSettings::default()).expect("valid")
        }),
    ];
    for plan in &plans {
        assert_clear_if_arrived(&field, plan);
        assert_within(plan, start, 1e6);
    }
}

#[test]
fn a_long_step_that_would_arrive_through_a_ball_collides() {
    // dt = 100 s: the first step flies straight from the start to the target through the ball.
    let repulsion = Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion");
    let target = v3(190.0, 190.0, 20.0);
    let field = ball_field(
        paper_params(),
        target,
        &[(v3(100.0, 100.0, 20.0), 15.0)],
        repulsion,
        false,
    );
    let start = v3(10.0, 10.0, 20.0);
    let settings = Settings {
        dt: 100.0,
        ..Settings::default()
    };
    let trad = timed(10.0, "traditional", || {
        traditional::plan(&field, start, &settings).expect("valid")
    });
    assert_eq!(trad.status, Status::Collided, "{}", trad.reason);
    let plan = timed(20.0, "improved", || {
        improved::plan(&field, start, &settings).expect("valid")
    });
    assert_clear_if_arrived(&field, &plan);
}
