//! The `.plan` geofence: QGroundControl's fence polygon objects written byte for byte, read
//! back, and bad polygons refused with the path of what is wrong.

use mission::geo::Geodetic;
use mission::qgc_plan::{FencePolygon, parse_fence, parse_plan, write_plan, write_plan_fenced};
use mission::{Command, Mission, MissionError, MissionItem};

fn mission() -> Mission {
    Mission {
        home: Geodetic::new(47.3977419, 8.5455938, 488.0).unwrap(),
        items: vec![
            MissionItem::new(Command::Takeoff, 47.3977419, 8.5455938, 10.0),
            MissionItem::new(Command::Land, 47.39912345678, 8.54755, 0.0),
        ],
        firmware_type: 12,
        vehicle_type: 2,
        cruise_speed: 15.0,
        hover_speed: 5.0,
    }
}

fn rectangle() -> FencePolygon {
    FencePolygon {
        inclusion: true,
        vertices: vec![
            [47.397, 8.545],
            [47.397, 8.548125],
            [47.4, 8.548125],
            [47.4, 8.545],
        ],
    }
}

/// QGroundControl's fence polygon object, as the writer lays it out in `geoFence.polygons`.
const FENCE_POLYGONS: &str = r#""polygons": [
            {
                "inclusion": true,
                "polygon": [
                    [
                        47.397,
                        8.545
                    ],
                    [
                        47.397,
                        8.548125
                    ],
                    [
                        47.4,
                        8.548125
                    ],
                    [
                        47.4,
                        8.545
                    ]
                ],
                "version": 1
            }
        ],"#;

#[test]
fn a_fenced_plan_is_the_plain_plan_with_the_polygon_in_the_geofence() {
    let plain = write_plan(&mission()).unwrap();
    let fenced = write_plan_fenced(&mission(), &[rectangle()]).unwrap();
    // Everything but `geoFence.polygons` is the plain file's bytes (pinned by files.rs).
    assert_eq!(fenced, plain.replace(r#""polygons": [],"#, FENCE_POLYGONS));
    assert_eq!(write_plan_fenced(&mission(), &[]).unwrap(), plain);
    // Read back: the polygon exactly, the mission as written.
    assert_eq!(parse_fence(&fenced).unwrap(), vec![rectangle()]);
    assert_eq!(parse_plan(&fenced).unwrap(), mission());
    assert_eq!(parse_fence(&plain).unwrap(), vec![]);
}

#[test]
fn bad_fence_polygons_are_refused_with_their_path() {
    let path = |e: MissionError| match e {
        MissionError::Plan { path, .. } => path,
        other => panic!("{other}"),
    };
    let two = FencePolygon {
        inclusion: true,
        vertices: vec![[47.0, 8.0], [47.1, 8.0]],
    };
    let e = write_plan_fenced(&mission(), &[rectangle(), two]).unwrap_err();
    assert_eq!(path(e), "geoFence.polygons[1]");
    let mut far = rectangle();
    far.vertices[2] = [91.0, 8.0];
    let e = write_plan_fenced(&mission(), &[far]).unwrap_err();
    assert_eq!(path(e), "geoFence.polygons[0].polygon[2]");
    let fenced = write_plan_fenced(&mission(), &[rectangle()]).unwrap();
    let e = parse_fence(&fenced.replace(r#""inclusion": true"#, r#""inclusion": 1"#)).unwrap_err();
    assert_eq!(path(e), "geoFence.polygons[0].inclusion");
    let e = parse_fence(&fenced.replace(
        "\"version\": 2\n    },\n    \"groundStation\"",
        "\"version\": 3\n    },\n    \"groundStation\"",
    ))
    .unwrap_err();
    assert_eq!(path(e), "geoFence.version");
}
