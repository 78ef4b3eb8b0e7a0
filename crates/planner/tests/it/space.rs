//! The space (`Settings::space`): no plan returned as arrived leaves it. The traditional APF
//! keeps its dynamics and ends `collided` with a reason saying where it left; the improved
//! method rejects rollouts that leave it; a start outside it and a space that is not a box
//! are refused.

use apf_field::{Bounds, Field, FieldParams, Repulsion};
use planner::{PlanError, Settings, Status, improved, traditional};

use crate::common::{ball_field, v3};

/// A free scene (no obstacles, no ground), target 100 m along x, and settings launching the
/// particle across the way at 3 m/s inside a corridor `|y| <= 8 m`.
fn corridor() -> (Field, Settings, Bounds) {
    let field = ball_field(
        FieldParams::default(),
        v3(100.0, 0.0, 10.0),
        &[],
        Repulsion::default(),
        false,
    );
    let space = Bounds {
        min: v3(-10.0, -8.0, 0.0),
        max: v3(110.0, 8.0, 20.0),
    };
    let settings = Settings {
        start_velocity: v3(0.0, 3.0, 0.0),
        u_max: 1.0,
        space: Some(space),
        ..Settings::default()
    };
    (field, settings, space)
}

#[test]
fn the_traditional_apf_reports_leaving_the_space() {
    let (field, settings, space) = corridor();
    let start = v3(0.0, 0.0, 10.0);
    // Unbounded, the paper's dynamics drift beyond the corridor and still arrive.
    let free = Settings {
        space: None,
        ..settings.clone()
    };
    let plan = traditional::plan(&field, start, &free).expect("valid");
    assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
    let widest = plan.samples.iter().map(|s| s.p.y).fold(0.0, f64::max);
    assert!(widest > space.max.y, "widest {widest} m");
    // Bounded, the same dynamics end at the first step outside, reported as collided.
    let plan = traditional::plan(&field, start, &settings).expect("valid");
    assert_eq!(plan.status, Status::Collided, "{}", plan.reason);
    assert!(
        plan.reason.starts_with("left the space: (") && plan.reason.contains("y = "),
        "{}",
        plan.reason
    );
    let (last, flown) = plan.samples.split_last().expect("samples");
    assert!(!space.contains(&last.p), "{:?}", last.p);
    assert!(flown.iter().all(|s| space.contains(&s.p)));
}

#[test]
fn the_improved_method_arrives_within_the_space() {
    let (field, settings, space) = corridor();
    let start = v3(0.0, 0.0, 10.0);
    let plan = improved::plan(&field, start, &settings).expect("valid");
    assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
    let outside: Vec<_> = plan
        .samples
        .iter()
        .filter(|s| !space.contains(&s.p))
        .map(|s| (s.k, s.p))
        .collect();
    assert!(outside.is_empty(), "{outside:?}");
    assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance + 1e-9);
}

#[test]
fn a_start_outside_the_space_and_a_space_that_is_no_box_are_refused() {
    let (field, settings, _) = corridor();
    let e = traditional::plan(&field, v3(0.0, 9.0, 10.0), &settings).expect_err("outside");
    assert!(
        matches!(&e, PlanError::InvalidStart(m) if m.contains("outside the space: y = 9.000")),
        "{e}"
    );
    for (min, max) in [
        (v3(0.0, 0.0, 0.0), v3(1.0, 0.0, 1.0)),
        (v3(0.0, 0.0, f64::NAN), v3(1.0, 1.0, 1.0)),
        (v3(0.0, 0.0, 0.0), v3(f64::INFINITY, 1.0, 1.0)),
    ] {
        let bad = Settings {
            space: Some(Bounds { min, max }),
            ..Settings::default()
        };
        assert!(
            matches!(
                bad.validate(),
                Err(PlanError::InvalidSetting { name: "space", .. })
            ),
            "{min:?} {max:?}"
        );
    }
}
