//! Missions built from a plan in local coordinates: the rules of take-off, landing, yaw and
//! footprints.

use mission::MissionError;
use mission::geo::{Geodetic, LocalFrame};
use mission::qgc_plan::write_plan;
use mission::wpl::write_wpl;
use nalgebra::Vector3;

use mission::Mission;

#[test]
fn mission_from_local_rules() {
    let frame = LocalFrame::new(Geodetic::new(10.0, 20.0, 0.0).unwrap()).unwrap();
    let ground_start = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(10.0, 0.0, 8.0),
        Vector3::new(50.0, 0.0, 30.0),
    ];
    let m =
        Mission::from_local(&frame, &ground_start, &mission::MissionSettings::default()).unwrap();
    // A start on the ground climbs to the first waypoint's altitude (8 m) by default, or to
    // the take-off altitude asked for.
    assert!((m.items[0].rel_alt_m - 8.0).abs() < 1e-3);
    let asked = mission::MissionSettings {
        takeoff_altitude: Some(2.5),
        ..Default::default()
    };
    let m_asked = Mission::from_local(&frame, &ground_start, &asked).unwrap();
    assert_eq!(m_asked.items[0].rel_alt_m, 2.5);
    // Yaw unset by default (NaN, not 0 = north).
    assert!(m.items.iter().all(|i| i.params[3].is_none()));
    let low = mission::MissionSettings {
        takeoff_altitude: Some(0.1),
        ..Default::default()
    };
    assert!(Mission::from_local(&frame, &ground_start, &low).is_err());
    // The flown path stays within the take-off altitude of the waypoint path.
    let flown = m_asked.flown_path_local(&frame).unwrap();
    let top = flown[1];
    assert!((top - Vector3::new(0.0, 0.0, 2.5)).norm() < 1e-3);
    assert!(crate::common::dist_to_polyline(&top, &ground_start) <= 2.5 + 1e-6);
    assert_eq!(m_asked.items.len(), 4);
    let codes: Vec<u16> = m_asked.items.iter().map(|i| i.command.code()).collect();
    assert_eq!(codes, vec![22, 16, 16, 21]);
    // A plan along the ground still climbs to the smallest take-off altitude.
    let flat = [Vector3::zeros(), Vector3::new(10.0, 0.0, 0.0)];
    let m_flat = Mission::from_local(&frame, &flat, &mission::MissionSettings::default()).unwrap();
    assert_eq!(m_flat.items[0].rel_alt_m, mission::MIN_TAKEOFF_ALTITUDE);
    // A start in the air (above home_z) takes off to the start's own altitude.
    let air = mission::MissionSettings {
        home_z: Some(-25.0),
        ..Default::default()
    };
    let m_air = Mission::from_local(&frame, &ground_start, &air).unwrap();
    assert!((m_air.items[0].rel_alt_m - 25.0).abs() < 1e-6);
    // Start below home.
    let below = mission::MissionSettings {
        home_z: Some(5.0),
        ..Default::default()
    };
    assert!(Mission::from_local(&frame, &ground_start, &below).is_err());
    assert!(matches!(
        Mission::from_local(
            &frame,
            &ground_start[..1],
            &mission::MissionSettings::default()
        ),
        Err(MissionError::TooFewPoints { .. })
    ));
    let bad_speed = mission::MissionSettings {
        hover_speed: 0.0,
        ..Default::default()
    };
    assert!(Mission::from_local(&frame, &ground_start, &bad_speed).is_err());
    let mut m2 = m.clone();
    m2.items[1].lat_deg = f64::NAN;
    assert!(write_plan(&m2).is_err());
    assert!(write_wpl(&m2).is_err());
}

#[test]
fn footprint_hulls_and_circles_are_true_outlines() {
    use mission::geojson::Footprint;
    use nalgebra::Vector2;
    // A square turned by 45 degrees with interior and repeated points: its four corners,
    // counter-clockwise, bottom and top from the points.
    let d = 10.0_f64.sqrt();
    let pts = [
        Vector3::new(d, 0.0, 0.0),
        Vector3::new(0.0, d, 5.0),
        Vector3::new(-d, 0.0, 1.0),
        Vector3::new(0.0, -d, 2.0),
        Vector3::new(0.0, 0.0, 3.0),
        Vector3::new(d, 0.0, 4.0),
    ];
    let f = Footprint::hull(Some("sq".into()), &pts).unwrap();
    assert_eq!(f.ring.len(), 4, "{:?}", f.ring);
    let area2: f64 = (0..4).map(|k| f.ring[k].perp(&f.ring[(k + 1) % 4])).sum();
    assert!(
        (area2 - 4.0 * d * d).abs() < 1e-9,
        "counter-clockwise, area 2 d^2"
    );
    assert_eq!((f.bottom_z, f.top_z), (0.0, 5.0));
    // Collinear points have no area.
    let line = [
        Vector3::zeros(),
        Vector3::new(1.0, 1.0, 0.0),
        Vector3::new(2.0, 2.0, 1.0),
    ];
    assert!(Footprint::hull(None, &line).is_err());
    // A circle of radius 3: every edge of the polygon is tangent to it (3 m from the centre).
    let c = Vector2::new(5.0, -2.0);
    let f = Footprint::circle(None, c, 3.0, 12, 0.0, 1.0).unwrap();
    assert_eq!(f.ring.len(), 12);
    for k in 0..12 {
        let (a, b) = (f.ring[k], f.ring[(k + 1) % 12]);
        let dist = (b - a).perp(&(c - a)) / (b - a).norm();
        assert!(
            (dist - 3.0).abs() < 1e-12,
            "edge {k}: {dist} (positive: centre on the left)"
        );
    }
    assert!(Footprint::circle(None, c, 0.0, 12, 0.0, 1.0).is_err());
    assert!(Footprint::circle(None, c, 1.0, 2, 0.0, 1.0).is_err());
}

#[test]
fn yaw_follows_the_next_leg_when_asked_and_a_waypoint_at_the_take_off_top_is_merged() {
    let frame = LocalFrame::new(Geodetic::new(10.0, 20.0, 0.0).unwrap()).unwrap();
    // Lift-off straight up to 10 m, a waypoint 0.3 m from the top of the climb, then east,
    // then north.
    let w = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.0, 0.3, 10.0),
        Vector3::new(100.0, 0.3, 10.0),
        Vector3::new(100.0, 100.3, 10.0),
    ];
    let follow = mission::MissionSettings {
        yaw: mission::Yaw::FollowLeg,
        ..Default::default()
    };
    let m = Mission::from_local(&frame, &w, &follow).unwrap();
    let codes: Vec<u16> = m.items.iter().map(|i| i.command.code()).collect();
    assert_eq!(
        codes,
        vec![22, 16, 16, 21],
        "the waypoint 0.3 m from the top is merged"
    );
    assert!((m.items[0].rel_alt_m - 10.0).abs() < 1e-6);
    // Take-off faces the leg to (100, 0.3): east, within the 0.3 m offset's angle.
    let yaws: Vec<Option<f64>> = m.items.iter().map(|i| i.params[3]).collect();
    let east = yaws[0].unwrap();
    assert!((east - 90.0).abs() < 0.2, "{east}");
    let north = yaws[1].unwrap();
    assert!(north.abs() < 1e-6, "{north}");
    assert_eq!(yaws[2], None, "the last waypoint has no next leg");
    assert_eq!(yaws[3], None, "land keeps the yaw unset");
    // Without merging, the waypoint stays.
    let keep = mission::MissionSettings {
        merge_distance: 0.1,
        ..Default::default()
    };
    assert_eq!(
        Mission::from_local(&frame, &w, &keep).unwrap().items.len(),
        5
    );
    assert_eq!(
        mission::heading_deg(&Vector3::zeros(), &Vector3::new(0.0, -1.0, 0.0)),
        Some(180.0)
    );
    assert_eq!(
        mission::heading_deg(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 5.0)),
        None
    );
}
