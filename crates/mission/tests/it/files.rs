//! Mission files: golden bytes and round trips through the readers.

use apf_field::{Bounds, Field, FieldParams};
use mission::MissionError;
use mission::geo::{Geodetic, LocalFrame};
use mission::simplify::{SimplifySettings, simplify};
use nalgebra::{Vector2, Vector3};

use crate::common::{arc_ball, arc_plan, dist_to_polyline};
use mission::geojson::{Footprint, write_geojson};
use mission::qgc_plan::{parse_plan, write_plan};
use mission::wpl::{parse_wpl, write_wpl};
use mission::{Command, Mission, MissionItem};

/// A small mission with literal coordinates (no conversions, so the bytes are exact).
pub fn small_mission() -> Mission {
    let mut wp = MissionItem::new(Command::Waypoint, 47.3986, 8.5462, 15.5);
    wp.params[0] = Some(2.0);
    Mission {
        home: Geodetic::new(47.3977419, 8.5455938, 488.0).unwrap(),
        items: vec![
            MissionItem::new(Command::Takeoff, 47.3977419, 8.5455938, 10.0),
            wp,
            MissionItem::new(Command::Waypoint, 47.39912345678, 8.54755, 20.25),
            MissionItem::new(Command::Land, 47.39912345678, 8.54755, 0.0),
        ],
        firmware_type: 12,
        vehicle_type: 2,
        cruise_speed: 15.0,
        hover_speed: 5.0,
    }
}

const GOLDEN_PLAN: &str = r#"{
    "fileType": "Plan",
    "geoFence": {
        "circles": [],
        "polygons": [],
        "version": 2
    },
    "groundStation": "apfplan",
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 12,
        "globalPlanAltitudeMode": 1,
        "hoverSpeed": 5,
        "items": [
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 10,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 22,
                "doJumpId": 1,
                "frame": 3,
                "params": [
                    0,
                    0,
                    0,
                    null,
                    47.3977419,
                    8.5455938,
                    10
                ],
                "type": "SimpleItem"
            },
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 15.5,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 16,
                "doJumpId": 2,
                "frame": 3,
                "params": [
                    2,
                    0,
                    0,
                    null,
                    47.3986,
                    8.5462,
                    15.5
                ],
                "type": "SimpleItem"
            },
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 20.25,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 16,
                "doJumpId": 3,
                "frame": 3,
                "params": [
                    0,
                    0,
                    0,
                    null,
                    47.39912345678,
                    8.54755,
                    20.25
                ],
                "type": "SimpleItem"
            },
            {
                "AMSLAltAboveTerrain": null,
                "Altitude": 0,
                "AltitudeMode": 1,
                "autoContinue": true,
                "command": 21,
                "doJumpId": 4,
                "frame": 3,
                "params": [
                    0,
                    0,
                    0,
                    null,
                    47.39912345678,
                    8.54755,
                    0
                ],
                "type": "SimpleItem"
            }
        ],
        "plannedHomePosition": [
            47.3977419,
            8.5455938,
            488
        ],
        "vehicleType": 2,
        "version": 2
    },
    "rallyPoints": {
        "points": [],
        "version": 2
    },
    "version": 1
}
"#;

/// The documented column order, spelled out with explicit tabs.
const GOLDEN_WPL: &str = "QGC WPL 110\n\
0\t1\t0\t16\t0.000000\t0.000000\t0.000000\t0.000000\t47.397741900\t8.545593800\t488.000\t1\n\
1\t0\t3\t22\t0.000000\t0.000000\t0.000000\tnan\t47.397741900\t8.545593800\t10.000\t1\n\
2\t0\t3\t16\t2.000000\t0.000000\t0.000000\tnan\t47.398600000\t8.546200000\t15.500\t1\n\
3\t0\t3\t16\t0.000000\t0.000000\t0.000000\tnan\t47.399123457\t8.547550000\t20.250\t1\n\
4\t0\t3\t21\t0.000000\t0.000000\t0.000000\tnan\t47.399123457\t8.547550000\t0.000\t1\n";

#[test]
fn plan_file_golden() {
    assert_eq!(write_plan(&small_mission()).unwrap(), GOLDEN_PLAN);
}

#[test]
fn plan_file_has_every_documented_field() {
    let v: serde_json::Value =
        serde_json::from_str(&write_plan(&small_mission()).unwrap()).unwrap();
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["version"], 1);
    assert!(v["groundStation"].is_string());
    let m = &v["mission"];
    assert_eq!(m["version"], 2);
    for key in ["firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"] {
        assert!(m[key].is_number(), "{key}");
    }
    assert_eq!(m["plannedHomePosition"].as_array().unwrap().len(), 3);
    let items = m["items"].as_array().unwrap();
    let commands: Vec<i64> = items
        .iter()
        .map(|i| i["command"].as_i64().unwrap())
        .collect();
    assert_eq!(commands, vec![22, 16, 16, 21]);
    for (k, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["frame"], 3);
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"], k + 1);
        assert_eq!(it["params"].as_array().unwrap().len(), 7);
        assert_eq!(it["Altitude"], it["params"][6]);
        assert_eq!(it["AltitudeMode"], 1);
        assert!(it["AMSLAltAboveTerrain"].is_null());
    }
    assert_eq!(v["geoFence"]["version"], 2);
    assert!(v["geoFence"]["circles"].as_array().unwrap().is_empty());
    assert!(v["geoFence"]["polygons"].as_array().unwrap().is_empty());
    assert_eq!(v["rallyPoints"]["version"], 2);
    assert!(v["rallyPoints"]["points"].as_array().unwrap().is_empty());
}

#[test]
fn wpl_file_golden() {
    let text = write_wpl(&small_mission()).unwrap();
    assert_eq!(text, GOLDEN_WPL);
    for line in text.lines().skip(1) {
        assert_eq!(line.split('\t').count(), 12, "{line:?}");
    }
}

#[test]
fn readers_give_back_the_mission() {
    let m = small_mission();
    assert_eq!(parse_plan(&write_plan(&m).unwrap()).unwrap(), m);
    // WPL rounds to its stated decimals and carries no vehicle information.
    let back = parse_wpl(&write_wpl(&m).unwrap()).unwrap();
    assert_eq!(back.items.len(), m.items.len());
    assert_eq!(back.home, m.home);
    for (a, b) in back.items.iter().zip(&m.items) {
        assert_eq!(a.command, b.command);
        assert_eq!(a.params, b.params);
        assert!((a.lat_deg - b.lat_deg).abs() <= 5e-10);
        assert!((a.lon_deg - b.lon_deg).abs() <= 5e-10);
        assert!((a.rel_alt_m - b.rel_alt_m).abs() <= 5e-4);
    }
    // Unset params travel as null / nan.
    let mut unset = m.clone();
    unset.items[1].params[3] = None;
    assert_eq!(parse_plan(&write_plan(&unset).unwrap()).unwrap(), unset);
    let wpl = write_wpl(&unset).unwrap();
    assert!(wpl.lines().nth(3).unwrap().contains("\tnan\t"));
    assert_eq!(parse_wpl(&wpl).unwrap().items[1].params[3], None);
}

#[test]
fn geojson_golden() {
    // About (0, 0, 0), where the local frame is (east, north, up) = ECEF (y, z, x).
    let frame = LocalFrame::new(Geodetic::new(0.0, 0.0, 0.0).unwrap()).unwrap();
    let path = [
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, 100.0),
        Vector3::new(200.0, 100.0, 100.0),
    ];
    // Clockwise as given: the writer turns it counter-clockwise.
    let tower = Footprint {
        name: Some("tower".into()),
        ring: vec![
            Vector2::new(100.0, 0.0),
            Vector2::new(100.0, 50.0),
            Vector2::new(150.0, 0.0),
        ],
        bottom_z: 0.0,
        top_z: 30.0,
    };
    let expected = concat!(
        r#"{"features":[{"geometry":{"coordinates":[[0.0,0.0,0.0],[0.0,0.0,100.0],"#,
        r#"[0.0017966023995127135,0.0009043552019809379,100.00392486248165]],"type":"LineString"},"#,
        r#""properties":{"kind":"path"},"type":"Feature"},{"geometry":{"coordinates":"#,
        r#"[[[0.0013474729259308582,0.0],[0.0008983152840459143,0.00045218473845975976],"#,
        r#"[0.0008983152840459143,0.0],[0.0013474729259308582,0.0]]],"type":"Polygon"},"#,
        r#""properties":{"kind":"obstacle","max_alt_m":30.001088930293918,"#,
        r#""min_alt_m":0.001088934950530529,"name":"tower"},"type":"Feature"}],"#,
        r#""type":"FeatureCollection"}"#,
        "\n"
    );
    assert_eq!(write_geojson(&frame, &path, &[tower]).unwrap(), expected);
}

#[test]
fn geojson_structure_and_values() {
    let frame = LocalFrame::new(Geodetic::new(45.0, 6.0, 400.0).unwrap()).unwrap();
    let path = arc_plan(10);
    let b = Bounds {
        min: Vector3::new(180.0, 0.0, 0.0),
        max: Vector3::new(220.0, 40.0, 45.0),
    };
    let fp = Footprint::from_bounds(None, &b);
    let named = Footprint::from_obstacle(&arc_ball().with_name("ball"));
    assert_eq!(named.name.as_deref(), Some("ball"));
    assert_eq!(named.ring[0], Vector2::new(175.0, -5.0));
    assert_eq!((named.bottom_z, named.top_z), (-5.0, 45.0));
    let v: serde_json::Value =
        serde_json::from_str(&write_geojson(&frame, &path, &[fp]).unwrap()).unwrap();
    assert_eq!(v["type"], "FeatureCollection");
    let f = v["features"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    let line = f[0]["geometry"]["coordinates"].as_array().unwrap();
    assert_eq!(line.len(), path.len());
    for (c, p) in line.iter().zip(&path) {
        let g = frame.to_geodetic(p).unwrap();
        let c: Vec<f64> = c
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(c, vec![g.lon_deg, g.lat_deg, g.alt_m]);
    }
    let ring = f[1]["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.len(), 5);
    assert_eq!(ring[0], ring[4]);
    assert!(f[1]["properties"]["name"].is_null());
    let top = f[1]["properties"]["max_alt_m"].as_f64().unwrap();
    assert!((top - 445.0).abs() < 0.01, "{top}");
    // Counter-clockwise in (lon, lat).
    let pts: Vec<(f64, f64)> = ring
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    let area2: f64 = pts
        .windows(2)
        .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
        .sum();
    assert!(area2 > 0.0);
}

#[test]
fn geojson_keeps_a_tiny_footprint_far_from_the_origin() {
    // A ball of radius 1e-11 m at x = 50 m: the shoelace products cancel to exactly zero about
    // the origin, but not about the ring's first vertex.
    let frame = LocalFrame::new(Geodetic::new(45.0, 6.0, 400.0).unwrap()).unwrap();
    let b = Bounds {
        min: Vector3::new(50.0 - 1e-11, 50.0 - 1e-11, 40.0 - 1e-11),
        max: Vector3::new(50.0 + 1e-11, 50.0 + 1e-11, 40.0 + 1e-11),
    };
    let fp = Footprint::from_bounds(Some("speck".into()), &b);
    let text = write_geojson(&frame, &arc_plan(3), &[fp]).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["features"].as_array().unwrap().len(), 2);
    assert_eq!(v["features"][1]["properties"]["name"], "speck");
}

#[test]
fn geojson_bad_input_is_a_typed_error() {
    let frame = LocalFrame::new(Geodetic::new(45.0, 6.0, 400.0).unwrap()).unwrap();
    let path = arc_plan(3);
    assert!(matches!(
        write_geojson(&frame, &path[..1], &[]),
        Err(MissionError::TooFewPoints { .. })
    ));
    let flat = Footprint {
        name: None,
        ring: vec![
            Vector2::zeros(),
            Vector2::new(1.0, 1.0),
            Vector2::new(2.0, 2.0),
        ],
        bottom_z: 0.0,
        top_z: 1.0,
    };
    assert!(matches!(
        write_geojson(&frame, &path, std::slice::from_ref(&flat)),
        Err(MissionError::OutOfRange { .. })
    ));
    let mut two = flat.clone();
    two.ring.truncate(2);
    assert!(write_geojson(&frame, &path, &[two]).is_err());
    let mut upside = flat.clone();
    upside.ring[2] = Vector2::new(0.0, 5.0);
    upside.top_z = -1.0;
    assert!(write_geojson(&frame, &path, &[upside]).is_err());
    let mut nan = flat;
    nan.ring[0].x = f64::NAN;
    assert!(matches!(
        write_geojson(&frame, &path, &[nan]),
        Err(MissionError::NonFinite { .. })
    ));
}

/// The acceptance round trip: plan, simplify, export, parse back, compare with the plan.
#[test]
fn export_parse_back_and_compare_with_the_plan() {
    let frame = LocalFrame::new(Geodetic::new(47.397742, 8.545594, 488.0).unwrap()).unwrap();
    let plan = arc_plan(300);
    let field = Field::new(FieldParams::default(), plan[300], vec![arc_ball()], None).unwrap();
    let tolerance = 0.5;
    let margin = 5.0;
    let settings = SimplifySettings {
        tolerance,
        margin,
        clearance_tolerance: 0.01,
    };
    let s = simplify(&plan, &field, &settings).unwrap();
    assert!(s.all_clear());
    assert!(
        s.points.len() < plan.len() / 4,
        "{} waypoints",
        s.points.len()
    );
    // The plan starts 20 m above the ground at z = 0.
    let ms = mission::MissionSettings {
        home_z: Some(0.0),
        ..Default::default()
    };
    let m = Mission::from_local(&frame, &s.points, &ms).unwrap();
    assert_eq!(m.items.len(), s.points.len() + 1);
    // The path as flown, vertical take-off and landing legs included, keeps the margin too.
    let flown = m.flown_path_local(&frame).unwrap();
    assert_eq!(flown.len(), m.items.len() + 1);
    let checks = mission::simplify::check_segments(&flown, &field, margin, 0.01).unwrap();
    assert!(
        checks
            .iter()
            .all(|c| c.clears_margin && c.min_clearance.unwrap() >= margin - 0.011)
    );
    assert_eq!(m.items[0].command, Command::Takeoff);
    assert!((m.items[0].rel_alt_m - 20.0).abs() < 1e-6);
    assert_eq!(m.items.last().unwrap().command, Command::Land);
    // (file, how far its rounding may move a point)
    let files = [
        (parse_plan(&write_plan(&m).unwrap()).unwrap(), 1e-6),
        (parse_wpl(&write_wpl(&m).unwrap()).unwrap(), 2e-3),
    ];
    for (back, rounding) in files {
        let home = frame.to_local(&back.home).unwrap();
        assert!((home - Vector3::new(0.0, 0.0, 0.0)).norm() < rounding);
        let takeoff = frame
            .to_local(&back.items[0].position(&back.home).unwrap())
            .unwrap();
        assert!(
            (takeoff - plan[0]).norm() < rounding,
            "take-off at {takeoff}"
        );
        let mut route = vec![takeoff];
        route.extend(back.waypoints_local(&frame).unwrap());
        assert_eq!(route.len(), s.points.len());
        for (a, b) in route.iter().zip(&s.points) {
            assert!((a - b).norm() < rounding, "{a} vs {b}");
        }
        // Every plan point is within the tolerance of the route read back ...
        for p in &plan {
            let d = dist_to_polyline(p, &route);
            assert!(d <= tolerance + rounding, "plan point {p} is {d} m off");
        }
        // ... every route point lies on the plan ...
        for p in &route {
            assert!(dist_to_polyline(p, &plan) < rounding);
        }
        // ... and every segment read back keeps the margin from the ball.
        for w in route.windows(2) {
            let c = field
                .segment_clearance(&w[0], &w[1], 0.001, 100_000)
                .unwrap()
                .unwrap();
            assert!(
                c.lower_bound >= margin - rounding - 1e-3,
                "{}",
                c.lower_bound
            );
        }
        let land = frame
            .to_local(&back.items.last().unwrap().position(&back.home).unwrap())
            .unwrap();
        // The land point is on home's altitude below the target, along the target's
        // vertical, which leans from the local z axis by 400 m / 6400 km: 1.3 mm over 20 m.
        assert!((land.xy() - plan[300].xy()).norm() < 2e-3 + rounding);
        assert!(land.z.abs() < 0.02, "land altitude {}", land.z);
    }
}
