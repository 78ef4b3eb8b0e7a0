//! A target 8 m behind a building (docs/method.md 1.1): on the paper's field the building's
//! repulsion at the target (`3 exp(-0.8) = 1.35 N`) exceeds the attraction (1 N), so neither
//! the traditional nor the improved method arrives; guided planning and `auto`, whose legs
//! use the goal-aware repulsion, do (at a step of 0.25 s: see the test).

use apf_field::{Field, Obstacle, RepulsionLaw};
use nalgebra::{UnitQuaternion, Vector3};
use planner::{Method, Settings, Status, guided, improved, traditional};

use crate::common::v3;
use crate::traps::{PAPER, guide_settings, plane_ground, repulsion};

/// A building 20 m deep, 80 m wide and 60 m tall across the line, its far face at `x = 210`;
/// the target 8 m behind that face, at 20 m altitude; the start 200 m before the building.
fn behind_the_building() -> (Field, Vector3<f64>) {
    let building = Obstacle::cuboid(
        v3(200.0, 0.0, 30.0),
        v3(10.0, 40.0, 30.0),
        UnitQuaternion::identity(),
    )
    .expect("valid cuboid")
    .with_repulsion(repulsion());
    let field = Field::new(
        PAPER,
        v3(218.0, 0.0, 20.0),
        vec![building],
        Some(plane_ground()),
    )
    .expect("valid field");
    (field, v3(0.0, 0.0, 20.0))
}

#[test]
fn a_target_beside_a_building_is_reached_by_guided_and_auto_only() {
    let (field, start) = behind_the_building();
    assert_eq!(field.repulsion_law(), RepulsionLaw::Paper);
    // The net force of the paper's field at the target pushes away from it.
    assert!(field.field_force(&field.target()).x > 0.3);
    // A step of 0.25 s: at the default 1 s a particle entering the target's neighbourhood
    // across the line settles on a discrete orbit about 2.7 m from the target (with the plain
    // attraction in free space too), never within the arrival tolerance.
    let settings = Settings {
        dt: 0.25,
        max_steps: 20_000,
        ..Settings::default()
    };
    let trad = traditional::plan(&field, start, &settings).expect("valid input");
    assert_ne!(trad.status, Status::Arrived, "{}", trad.reason);
    let imp = improved::plan(&field, start, &settings).expect("valid input");
    assert_ne!(imp.status, Status::Arrived, "{}", imp.reason);

    let gs = guide_settings(None);
    let plan = guided::plan(&field, start, &settings, &gs).expect("valid input");
    assert_eq!(plan.method, Method::Guided);
    assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
    assert!(
        plan.reason
            .contains("legs on the goal-aware (n = 2) repulsion"),
        "{}",
        plan.reason
    );
    let last = plan.samples.last().expect("samples").p;
    assert!((last - field.target()).norm() <= settings.arrive_tolerance + 1e-9);

    let auto = guided::auto(&field, start, &settings, &gs).expect("valid input");
    assert_eq!(auto.status, Status::Arrived, "{}", auto.reason);
    assert!(
        auto.reason.starts_with("improved did not arrive"),
        "{}",
        auto.reason
    );

    // The scenario's own power is kept for the legs.
    let cubic = field
        .with_repulsion_law(RepulsionLaw::goal_aware(3.0).expect("valid power"))
        .expect("valid law");
    let plan = guided::plan(&cubic, start, &settings, &gs).expect("valid input");
    assert!(
        plan.reason.contains("goal-aware (n = 3)"),
        "{}",
        plan.reason
    );
}

/// The theorem's `C1` stays a bound of `|sum F_c|` under the goal-aware law: sampled around
/// the target, inside the building too, the repulsion never exceeds it; with the paper's law
/// the bound is the plain `eps l` sum.
#[test]
fn c1_bounds_the_goal_aware_repulsion() {
    let (paper, _) = behind_the_building();
    assert!((planner::theorem::repulsion_bound(&paper) - 5.0).abs() < 1e-12);
    for n in [1.0, 2.0, 3.0] {
        let field = paper
            .clone()
            .with_repulsion_law(RepulsionLaw::goal_aware(n).expect("valid power"))
            .expect("valid law");
        let c1 = planner::theorem::repulsion_bound(&field);
        let t = field.target();
        let mut largest: f64 = 0.0;
        let steps = 24;
        for i in 0..=steps {
            for j in 0..=steps {
                for k in 0..=steps {
                    let f = |a: usize| a as f64 / steps as f64 * 2.0 - 1.0;
                    let p = t + v3(31.0 * f(i), 31.0 * f(j), 20.0 * f(k));
                    let attraction = if p == t {
                        Vector3::zeros()
                    } else {
                        (t - p).normalize() * field.params().attraction_gain
                    };
                    largest = largest.max((field.field_force(&p) - attraction).norm());
                }
            }
        }
        assert!(largest > 3.0, "n = {n}: {largest}");
        assert!(largest <= c1, "n = {n}: sampled {largest} > C1 {c1}");
    }
}
