//! Simplification: deviation within the tolerance, clearance by the margin, plan segments
//! kept where the plan itself is closer, typed errors.

use apf_field::{Field, FieldParams, Ground, Obstacle};
use mission::MissionError;
use mission::simplify::{SimplifySettings, simplify};
use nalgebra::Vector3;
use proptest::prelude::*;

use crate::common::{arc_ball, arc_plan, dist_to_segment, empty_field};

fn settings(tolerance: f64, margin: f64) -> SimplifySettings {
    SimplifySettings {
        tolerance,
        margin,
        clearance_tolerance: 0.01,
    }
}

/// Every replaced plan point is within `tol` of its segment; first and last are kept; the
/// points are the plan's points at the indices.
fn assert_within(plan: &[Vector3<f64>], s: &mission::simplify::Simplified, tol: f64) {
    assert_eq!(s.indices.first(), Some(&0));
    assert_eq!(s.indices.last(), Some(&(plan.len() - 1)));
    assert!(s.indices.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(s.points.len(), s.indices.len());
    assert_eq!(s.segments.len(), s.indices.len() - 1);
    for (k, &i) in s.indices.iter().enumerate() {
        assert_eq!(s.points[k], plan[i]);
    }
    for w in s.indices.windows(2) {
        for p in &plan[w[0] + 1..w[1]] {
            let d = dist_to_segment(p, &plan[w[0]], &plan[w[1]]);
            assert!(d <= tol, "deviation {d} > {tol}");
        }
    }
}

#[test]
fn a_straight_line_becomes_two_waypoints() {
    let plan: Vec<_> = (0..50)
        .map(|k| Vector3::new(2.0 * k as f64, k as f64, 0.5 * k as f64))
        .collect();
    let s = simplify(&plan, &empty_field(plan[49]), &settings(0.01, 0.0)).unwrap();
    assert_eq!(s.indices, vec![0, 49]);
    assert!(s.all_clear());
    assert_eq!(s.segments[0].min_clearance, None);
    assert!(s.segments[0].max_deviation < 1e-12);
}

#[test]
fn the_farthest_point_is_kept() {
    // A tent: the apex deviates 10 m from the chord, the side points 4 / sqrt(2) = 2.83 m
    // from the half chords.
    let plan = vec![
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(5.0, 0.0, 1.0),
        Vector3::new(10.0, 0.0, 10.0),
        Vector3::new(15.0, 0.0, 1.0),
        Vector3::new(20.0, 0.0, 0.0),
    ];
    let s = simplify(&plan, &empty_field(plan[4]), &settings(3.0, 0.0)).unwrap();
    assert_eq!(s.indices, vec![0, 2, 4]);
    let s = simplify(&plan, &empty_field(plan[4]), &settings(2.5, 0.0)).unwrap();
    assert_eq!(s.indices, vec![0, 1, 2, 3, 4]);
    let s = simplify(&plan, &empty_field(plan[4]), &settings(10.5, 0.0)).unwrap();
    assert_eq!(s.indices, vec![0, 4]);
    assert!((s.segments[0].max_deviation - 10.0).abs() < 1e-12);
}

#[test]
fn segments_around_a_ball_keep_the_margin() {
    let plan = arc_plan(200);
    let margin = 5.0;
    // With a loose tolerance and no obstacle the chord alone would do, and it cuts through
    // the ball: the clearance check is what keeps more points.
    let loose = simplify(&plan, &empty_field(plan[200]), &settings(100.0, margin)).unwrap();
    assert_eq!(loose.indices, vec![0, 200]);
    let field = Field::new(FieldParams::default(), plan[200], vec![arc_ball()], None).unwrap();
    let chord = field
        .segment_clearance(&plan[0], &plan[200], 0.01, 10_000)
        .unwrap()
        .unwrap();
    assert!(
        chord.clearance.distance < 0.0,
        "the chord must cut the ball"
    );
    for tol in [100.0, 5.0, 0.5] {
        let s = simplify(&plan, &field, &settings(tol, margin)).unwrap();
        assert!(s.indices.len() > 2);
        assert_within(&plan, &s, tol);
        assert!(s.all_clear());
        for (seg, w) in s.segments.iter().zip(s.points.windows(2)) {
            // Independent check: the clearance's lower bound along the segment.
            let c = field
                .segment_clearance(&w[0], &w[1], 0.001, 100_000)
                .unwrap()
                .unwrap();
            assert!(
                c.lower_bound >= margin - 1e-3,
                "segment clearance {}",
                c.lower_bound
            );
            assert!(seg.min_clearance.unwrap() >= margin - 0.011);
            assert!(seg.clears_margin);
        }
    }
}

#[test]
fn plan_segments_closer_than_the_margin_are_kept_and_reported() {
    // A take-off from the ground plane z = 0: the first points have clearance < margin.
    let plan: Vec<_> = (0..=40)
        .map(|k| {
            let t = k as f64 / 40.0;
            Vector3::new(200.0 * t, 0.0, 30.0 * t.sqrt())
        })
        .collect();
    let ground = Ground::plane(0.0).unwrap();
    let field = Field::new(FieldParams::default(), plan[40], vec![], Some(ground)).unwrap();
    let margin = 3.0;
    let s = simplify(&plan, &field, &settings(1.0, margin)).unwrap();
    assert_within(&plan, &s, 1.0);
    assert!(!s.all_clear());
    for seg in &s.segments {
        if seg.clears_margin {
            assert!(seg.min_clearance.unwrap() >= margin - 0.011);
        } else {
            // Only the plan's own segments may miss the margin.
            assert_eq!(seg.to, seg.from + 1);
            let z = plan[seg.from].z.min(plan[seg.to].z);
            assert!(z < margin + 0.011, "a plan segment at z >= {z} flagged");
        }
    }
    // The first segment leaves the ground, so it is the plan's first segment.
    assert_eq!(s.indices[1], 1);
}

#[test]
fn bad_input_is_a_typed_error() {
    let f = empty_field(Vector3::zeros());
    let one = [Vector3::zeros()];
    assert!(matches!(
        simplify(&one, &f, &SimplifySettings::default()),
        Err(MissionError::TooFewPoints { got: 1, .. })
    ));
    let nan = [Vector3::zeros(), Vector3::new(f64::NAN, 0.0, 0.0)];
    assert!(matches!(
        simplify(&nan, &f, &SimplifySettings::default()),
        Err(MissionError::NonFinite { .. })
    ));
    let two = [Vector3::zeros(), Vector3::x()];
    for bad in [
        settings(0.0, 1.0),
        settings(1.0, -1.0),
        settings(f64::INFINITY, 1.0),
    ] {
        assert!(simplify(&two, &f, &bad).is_err(), "{bad:?}");
    }
    let mut bad = settings(1.0, 1.0);
    bad.clearance_tolerance = 0.0;
    assert!(simplify(&two, &f, &bad).is_err());
}

fn polyline() -> impl Strategy<Value = Vec<Vector3<f64>>> {
    prop::collection::vec((-20.0f64..20.0, -20.0f64..20.0, -5.0f64..5.0), 2..120).prop_map(
        |steps| {
            let mut p = Vector3::zeros();
            steps
                .into_iter()
                .map(|(x, y, z)| {
                    p += Vector3::new(x, y, z);
                    p
                })
                .collect()
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_polylines_stay_within_the_tolerance(plan in polyline(), tol in 0.05f64..30.0) {
        let s = simplify(&plan, &empty_field(plan[plan.len() - 1]), &settings(tol, 0.0)).unwrap();
        assert_within(&plan, &s, tol);
        for seg in &s.segments {
            prop_assert!(seg.max_deviation <= tol);
        }
    }

    #[test]
    fn random_polylines_past_a_ball_keep_the_margin(plan in polyline(), tol in 0.5f64..30.0) {
        // A ball placed beside the walk's middle point, 8 m from it; the margin is 2 m.
        let mid = plan[plan.len() / 2];
        let ball = Obstacle::ball(mid + Vector3::new(0.0, 0.0, 12.0), 4.0).unwrap();
        let field = Field::new(FieldParams::default(), plan[plan.len() - 1], vec![ball], None).unwrap();
        let s = simplify(&plan, &field, &settings(tol, 2.0)).unwrap();
        assert_within(&plan, &s, tol);
        for (seg, w) in s.segments.iter().zip(s.points.windows(2)) {
            if seg.to > seg.from + 1 {
                prop_assert!(seg.clears_margin);
                let c = field.segment_clearance(&w[0], &w[1], 0.001, 100_000).unwrap().unwrap();
                prop_assert!(c.lower_bound >= 2.0 - 1e-3, "clearance {}", c.lower_bound);
            }
        }
    }
}
