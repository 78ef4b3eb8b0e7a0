//! Geodetic conversions: known values from the closed-form formulas, round trips.

use mission::MissionError;
use mission::geo::{Geodetic, LocalFrame, WGS84_A, WGS84_F, ecef_to_geodetic, geodetic_to_ecef};
use nalgebra::Vector3;
use proptest::prelude::*;

/// The prime-vertical radius, written out here independently of the crate.
fn n_of(lat_deg: f64) -> f64 {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let s = lat_deg.to_radians().sin();
    WGS84_A / (1.0 - e2 * s * s).sqrt()
}

/// The forward formula, written out here independently of the crate.
fn ecef(lat_deg: f64, lon_deg: f64, h: f64) -> Vector3<f64> {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (p, l) = (lat_deg.to_radians(), lon_deg.to_radians());
    let n = n_of(lat_deg);
    Vector3::new(
        (n + h) * p.cos() * l.cos(),
        (n + h) * p.cos() * l.sin(),
        (n * (1.0 - e2) + h) * p.sin(),
    )
}

fn geo(lat: f64, lon: f64, alt: f64) -> Geodetic {
    Geodetic::new(lat, lon, alt).unwrap()
}

#[test]
fn ecef_of_the_axes_is_a_and_b() {
    let b = WGS84_A * (1.0 - WGS84_F);
    let cases = [
        (geo(0.0, 0.0, 0.0), Vector3::new(WGS84_A, 0.0, 0.0)),
        (geo(0.0, 90.0, 0.0), Vector3::new(0.0, WGS84_A, 0.0)),
        (geo(90.0, 0.0, 0.0), Vector3::new(0.0, 0.0, b)),
        (geo(-90.0, 0.0, 100.0), Vector3::new(0.0, 0.0, -b - 100.0)),
        (
            geo(0.0, 180.0, 10.0),
            Vector3::new(-WGS84_A - 10.0, 0.0, 0.0),
        ),
    ];
    for (g, expected) in cases {
        let r = geodetic_to_ecef(&g);
        assert!((r - expected).norm() < 1e-6, "{g:?}: {r} vs {expected}");
        let back = ecef_to_geodetic(&r).unwrap();
        assert!((back.lat_deg - g.lat_deg).abs() < 1e-12, "{back:?}");
        assert!((back.alt_m - g.alt_m).abs() < 1e-6, "{back:?}");
    }
    // b = 6356752.314245 m, the published WGS-84 semi-minor axis.
    assert!((b - 6_356_752.314_245).abs() < 1e-6);
}

#[test]
fn thousand_metres_east_at_45_north() {
    // ENU east is horizontal and perpendicular to the origin's meridian plane, so the point
    // 1000 m east of an origin at longitude lon0 and height h0 has longitude
    // lon0 + atan(1000 / ((N + h0) cos lat0)) exactly.
    for (lon0, h0) in [(0.0, 0.0), (8.5, 300.0), (-120.25, -50.0)] {
        let frame = LocalFrame::new(geo(45.0, lon0, h0)).unwrap();
        let g = frame.to_geodetic(&Vector3::new(1000.0, 0.0, 0.0)).unwrap();
        let expected = lon0
            + (1000.0 / ((n_of(45.0) + h0) * 45f64.to_radians().cos()))
                .atan()
                .to_degrees();
        assert!(
            (g.lon_deg - expected).abs() < 1e-9,
            "{} vs {expected}",
            g.lon_deg
        );
        assert!(
            (g.lon_deg - lon0 - 0.01268).abs() < 5e-6,
            "{}",
            g.lon_deg - lon0
        );
        // The tangent plane rises above the ellipsoid by about d^2 / 2 R = 7.8 cm.
        assert!((g.alt_m - h0 - 0.0784).abs() < 2e-3, "{}", g.alt_m - h0);
        // And the point's ECEF position is exactly the origin's plus 1000 m east.
        let r = geodetic_to_ecef(&g);
        let east = Vector3::new(-lon0.to_radians().sin(), lon0.to_radians().cos(), 0.0);
        assert!((r - (ecef(45.0, lon0, h0) + east * 1000.0)).norm() < 1e-6);
    }
}

#[test]
fn points_on_the_meridian_invert_to_their_latitude() {
    // A point on the ellipsoid at a known latitude north of the origin, made with the
    // forward formula: its local coordinates invert back to that latitude.
    let frame = LocalFrame::new(geo(45.0, 6.0, 0.0)).unwrap();
    for dlat in [0.0001, 0.009, 0.05, -0.2] {
        let lat = 45.0 + dlat;
        let p = frame.ecef_to_local(&ecef(lat, 6.0, 0.0)).unwrap();
        assert!(p.x.abs() < 1e-6, "east {}", p.x);
        let g = frame.to_geodetic(&p).unwrap();
        assert!((g.lat_deg - lat).abs() < 1e-9, "{} vs {lat}", g.lat_deg);
        assert!((g.lon_deg - 6.0).abs() < 1e-9);
        assert!(g.alt_m.abs() < 1e-6);
    }
    // 0.009 deg north is about M * dlat with the meridian radius
    // M = a (1 - e^2) / (1 - e^2 sin^2 lat)^1.5 (chord and arc differ by micrometres).
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let s = 45f64.to_radians().sin();
    let m = WGS84_A * (1.0 - e2) / (1.0 - e2 * s * s).powf(1.5);
    let p = frame.ecef_to_local(&ecef(45.009, 6.0, 0.0)).unwrap();
    assert!((p.y - m * 0.009f64.to_radians()).abs() < 0.2, "{}", p.y);
}

#[test]
fn origin_maps_to_zero() {
    let o = geo(47.397742, 8.545594, 488.0);
    let frame = LocalFrame::new(o).unwrap();
    assert!(frame.to_local(&o).unwrap().norm() < 1e-8);
    let g = frame.to_geodetic(&Vector3::zeros()).unwrap();
    assert!((g.lat_deg - o.lat_deg).abs() < 1e-12);
    assert!((g.lon_deg - o.lon_deg).abs() < 1e-12);
    assert!((g.alt_m - o.alt_m).abs() < 1e-8);
    // Up is the ellipsoid normal at the origin: 100 m up keeps latitude and longitude.
    let up = frame.to_geodetic(&Vector3::new(0.0, 0.0, 100.0)).unwrap();
    assert!((up.lat_deg - o.lat_deg).abs() < 1e-12);
    assert!((up.alt_m - o.alt_m - 100.0).abs() < 1e-8);
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(
        Geodetic::new(91.0, 0.0, 0.0),
        Err(MissionError::OutOfRange {
            what: "latitude",
            ..
        })
    ));
    assert!(matches!(
        Geodetic::new(0.0, -180.5, 0.0),
        Err(MissionError::OutOfRange {
            what: "longitude",
            ..
        })
    ));
    assert!(matches!(
        Geodetic::new(f64::NAN, 0.0, 0.0),
        Err(MissionError::NonFinite { .. })
    ));
    let frame = LocalFrame::new(geo(10.0, 10.0, 0.0)).unwrap();
    assert!(matches!(
        frame.to_geodetic(&Vector3::new(f64::INFINITY, 0.0, 0.0)),
        Err(MissionError::NonFinite { .. })
    ));
    assert!(matches!(
        ecef_to_geodetic(&Vector3::new(1.0, 2.0, 3.0)),
        Err(MissionError::OutOfRange { .. })
    ));
    let bad = Geodetic {
        lat_deg: 100.0,
        lon_deg: 0.0,
        alt_m: 0.0,
    };
    assert!(LocalFrame::new(bad).is_err());
    assert!(frame.to_local(&bad).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn geodetic_ecef_round_trip(lat in -90.0f64..=90.0, lon in -179.999f64..179.999, alt in -1000.0f64..20_000.0) {
        let g = geo(lat, lon, alt);
        let back = ecef_to_geodetic(&geodetic_to_ecef(&g)).unwrap();
        // 1e-12 rad of latitude.
        prop_assert!((back.lat_deg - lat).abs() < 1e-12f64.to_degrees(), "{back:?}");
        if lat.abs() < 89.999 {
            prop_assert!((back.lon_deg - lon).abs() < 1e-12f64.to_degrees() / lat.to_radians().cos().max(1e-3));
        }
        prop_assert!((back.alt_m - alt).abs() < 1e-6, "{back:?}");
    }

    #[test]
    fn local_geodetic_local_round_trip(
        lat0 in -85.0f64..85.0, lon0 in -180.0f64..180.0, h0 in -100.0f64..3000.0,
        x in -20_000.0f64..20_000.0, y in -20_000.0f64..20_000.0, z in -500.0f64..5000.0,
    ) {
        let frame = LocalFrame::new(geo(lat0, lon0, h0)).unwrap();
        let p = Vector3::new(x, y, z);
        let g = frame.to_geodetic(&p).unwrap();
        let q = frame.to_local(&g).unwrap();
        prop_assert!((q - p).norm() < 1e-6, "{p} -> {g:?} -> {q}");
    }
}
