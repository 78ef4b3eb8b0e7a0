//! `apfplan export`: the files parse back to the plan within the tolerance, every waypoint
//! segment keeps the margin on every shipped scenario, the WPL file of a small scene is
//! golden, the `.plan` has every key of QGroundControl's format, an SRTM ground is placed
//! through the origin, and bad input exits 2 with its golden message.
//!
//! Test data: `crates/apfplan/tests/export/` (the small scene, its golden WPL file, and the
//! bad inputs of `bad/` with their `*.stderr`); `APFPLAN_BLESS=1` rewrites the golden files.

use std::path::{Path, PathBuf};

use mission::geo::{Geodetic, LocalFrame};
use mission::simplify::point_segment_distance;
use mission::{Command, Mission};
use nalgebra::Vector3;
use serde_json::Value;

use crate::common::{Run, golden, root, run, shipped, toml_names};

/// Rounding of a `.plan` or GeoJSON round trip (shortest decimals, exact up to the geodetic
/// inverse's 1e-14 rad), m.
pub(crate) const EXACT: f64 = 1e-6;
/// Rounding of a WPL round trip: 9 decimals of a degree (0.11 mm) and 3 of a metre, m.
pub(crate) const WPL_ROUNDING: f64 = 1e-3;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export")
}

/// Runs `apfplan export FILE --format FORMAT --out <temp>/NAME EXTRA..` from the workspace
/// root; returns the run and the file's text when one was written.
fn export(file: &Path, format: &str, extra: &[&str]) -> (Run, Option<String>) {
    let out = tempfile::tempdir().expect("tempdir");
    let target = out.path().join("sub").join("mission.out");
    let mut args = vec![
        "export",
        file.to_str().expect("utf-8"),
        "--format",
        format,
        "--out",
        target.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let r = run(&root(), &args);
    let text = std::fs::read_to_string(&target).ok();
    if let Ok(entries) = std::fs::read_dir(out.path().join("sub")) {
        for e in entries.flatten() {
            assert_eq!(
                e.path(),
                target,
                "only the mission file is written (no temporary file is left)"
            );
        }
    }
    (r, text)
}

/// The improved plan's points, computed as the binary computes them (the same library call
/// on the same scenario, in the field with its motions; the planner is deterministic).
fn improved_points(sc: &apfplan::scenario::Scenario) -> (planner::Status, Vec<Vector3<f64>>) {
    let field = apfplan::timed::planning_field(sc).expect("the field");
    let plan = planner::improved::plan(&field, sc.mission.start, &sc.settings())
        .expect("the planner accepts a loaded scenario");
    (plan.status, plan.samples.iter().map(|s| s.p).collect())
}

pub(crate) fn frame(sc: &apfplan::scenario::Scenario) -> LocalFrame {
    sc.geo.as_ref().expect("the scenario has [geo]").frame
}

/// The local waypoints `w_0 .. w_m` a mission file encodes, checked against the structure
/// `Mission::from_local` documents: take-off (22) at `w_0`'s latitude and longitude, then
/// waypoints (16), then land (21) at `w_m`'s latitude and longitude on the home altitude, all
/// in frame 3. `w_0` is the home position (a start on the ground) or the take-off item's
/// position (a start in the air), whichever `start` is: the file must hold one of the two
/// within `eps`.
pub(crate) fn mission_waypoints(
    m: &Mission,
    frame: &LocalFrame,
    start: &Vector3<f64>,
    eps: f64,
) -> Vec<Vector3<f64>> {
    let n = m.items.len();
    assert!(n >= 3, "take-off, at least one waypoint, land");
    assert_eq!(m.items[0].command, Command::Takeoff);
    assert_eq!(m.items[n - 1].command, Command::Land);
    assert!(
        m.items[1..n - 1]
            .iter()
            .all(|i| i.command == Command::Waypoint)
    );
    assert!(
        m.items[n - 1].rel_alt_m.abs() <= eps,
        "land on the home altitude"
    );
    let home = frame.to_local(&m.home).expect("home");
    let takeoff = frame
        .to_local(&m.items[0].position(&m.home).expect("take-off"))
        .expect("take-off");
    // The climb follows the geodetic vertical, which tilts from the local z axis by
    // (distance from the origin) / R: the two points differ horizontally by that much per
    // metre of climb.
    let tilt = home.xy().norm() / 6.3e6;
    assert!(
        (home.xy() - takeoff.xy()).norm() <= (takeoff.z - home.z).abs() * tilt + eps,
        "the take-off climbs vertically above home"
    );
    let w0 = if (home - start).norm() <= (takeoff - start).norm() {
        home
    } else {
        takeoff
    };
    assert!(
        (w0 - start).norm() <= eps,
        "the file starts at the plan's start: {w0} vs {start}"
    );
    let mut w = vec![w0];
    w.extend(m.waypoints_local(frame).expect("waypoints"));
    let (land, last) = (&m.items[n - 1], &m.items[n - 2]);
    assert!(
        (land.lat_deg - last.lat_deg).abs() <= 1e-12
            && (land.lon_deg - last.lon_deg).abs() <= 1e-12,
        "land at the last waypoint's latitude and longitude"
    );
    w
}

/// The waypoints are plan points in plan order (the last the plan's end), and every plan point between two of them lies
/// within `tolerance + eps` of their segment. Returns the plan index of each waypoint.
pub(crate) fn assert_within_tolerance(
    plan: &[Vector3<f64>],
    waypoints: &[Vector3<f64>],
    tolerance: f64,
    eps: f64,
) -> Vec<usize> {
    let mut indices = Vec::with_capacity(waypoints.len());
    let mut from = 0;
    for w in waypoints {
        let k = (from..plan.len())
            .find(|&k| (plan[k] - w).norm() <= eps)
            .unwrap_or_else(|| panic!("waypoint {w} is not a plan point after index {from}"));
        indices.push(k);
        from = k + 1;
    }
    assert_eq!(
        indices.last(),
        Some(&(plan.len() - 1)),
        "the last waypoint is the plan's end"
    );
    for (s, pair) in indices.windows(2).enumerate() {
        let (a, b) = (&waypoints[s], &waypoints[s + 1]);
        for p in &plan[pair[0]..=pair[1]] {
            let d = point_segment_distance(p, a, b);
            assert!(
                d <= tolerance + eps,
                "plan point {p} is {d} m from waypoint segment {s}, more than {tolerance} m"
            );
        }
    }
    indices
}

/// Every leg of a mission's flown path (home, top of the take-off climb, waypoints, land
/// point) but the vertical take-off climb and the final descent keeps `margin` from every
/// obstacle and the ground (proven by sphere tracing to within 1 mm, plus `eps` of file
/// rounding).
pub(crate) fn assert_flown_clear(
    sc: &apfplan::scenario::Scenario,
    flown: &[Vector3<f64>],
    margin: f64,
    eps: f64,
) {
    let n = flown.len();
    assert!(n >= 4, "home, take-off, a waypoint, land");
    for (s, w) in flown[1..n - 1].windows(2).enumerate() {
        assert!(
            sc.field()
                .segment_is_clear(&w[0], &w[1], (margin - 1e-3 - eps).max(0.0), 1e-3)
                .expect("finite"),
            "{}: leg {s} ({} -> {}) comes closer than {margin} m",
            sc.name,
            w[0],
            w[1]
        );
    }
}

#[test]
fn every_format_parses_back_to_the_plan_within_the_tolerance() {
    for (file, tolerance) in [
        (data().join("small.toml"), 1.0),
        (data().join("small.toml"), 0.25),
        (root().join("scenarios/paper-example1-a.toml"), 1.0),
    ] {
        let sc = apfplan::scenario::load(&file).expect("loads");
        let fr = frame(&sc);
        let (status, plan) = improved_points(&sc);
        assert_eq!(status, planner::Status::Arrived, "{}", sc.name);
        let tol = tolerance.to_string();
        let mut waypoint_lists = Vec::new();
        let mut flown = Vec::new();
        for format in ["qgc-plan", "waypoints", "geojson"] {
            let (r, text) = export(&file, format, &["--tolerance", &tol, "--quiet"]);
            assert_eq!(r.code, 0, "{} {format}: {}", sc.name, r.stderr);
            let text = text.expect("the file is written");
            let (waypoints, eps) = match format {
                "qgc-plan" => {
                    let m = mission::qgc_plan::parse_plan(&text).expect("parses");
                    flown = m.flown_path_local(&fr).expect("flown");
                    assert_flown_clear(&sc, &flown, 2.0, EXACT);
                    (mission_waypoints(&m, &fr, &plan[0], EXACT), EXACT)
                }
                "waypoints" => {
                    let m = mission::wpl::parse_wpl(&text).expect("parses");
                    assert_flown_clear(
                        &sc,
                        &m.flown_path_local(&fr).expect("flown"),
                        2.0,
                        WPL_ROUNDING,
                    );
                    (
                        mission_waypoints(&m, &fr, &plan[0], WPL_ROUNDING),
                        WPL_ROUNDING,
                    )
                }
                _ => {
                    // The GeoJSON line is the flown path up to the target.
                    let line = geojson_path(&text, &fr);
                    assert_eq!(line.len(), flown.len() - 1);
                    for (a, b) in line.iter().zip(&flown) {
                        assert!((a - b).norm() <= EXACT, "{a} vs {b}");
                    }
                    let mut w = vec![line[0]];
                    w.extend_from_slice(&line[2..]);
                    (w, EXACT)
                }
            };
            // The waypoints after the take-off climb are plan points within the tolerance.
            let indices = assert_within_tolerance(&plan, &waypoints[1..], tolerance, eps);
            assert!(
                waypoints.len() < plan.len(),
                "{}: the plan is simplified ({} of {} points)",
                sc.name,
                waypoints.len(),
                plan.len()
            );
            waypoint_lists.push(indices);
        }
        assert!(
            waypoint_lists.windows(2).all(|w| w[0] == w[1]),
            "{}: the three formats carry the same waypoints",
            sc.name
        );
    }
}

/// The `LineString` of a GeoJSON export in local coordinates; checks the document's shape.
pub(crate) fn geojson_path(text: &str, frame: &LocalFrame) -> Vec<Vector3<f64>> {
    let doc: Value = serde_json::from_str(text).expect("GeoJSON is JSON");
    assert_eq!(doc["type"], "FeatureCollection");
    let features = doc["features"].as_array().expect("features");
    assert_eq!(features[0]["type"], "Feature");
    assert_eq!(features[0]["properties"]["kind"], "path");
    assert_eq!(features[0]["geometry"]["type"], "LineString");
    for f in &features[1..] {
        assert_eq!(f["properties"]["kind"], "obstacle");
        assert_eq!(f["geometry"]["type"], "Polygon");
        let ring = f["geometry"]["coordinates"][0].as_array().expect("ring");
        assert!(
            ring.len() >= 4 && ring.first() == ring.last(),
            "closed ring"
        );
        // Counter-clockwise (RFC 7946 section 3.1.6): a positive shoelace area in lon/lat.
        let xy: Vec<(f64, f64)> = ring
            .iter()
            .map(|c| (c[0].as_f64().expect("lon"), c[1].as_f64().expect("lat")))
            .collect();
        let area2: f64 = xy
            .windows(2)
            .map(|w| {
                (w[0].0 - xy[0].0) * (w[1].1 - xy[0].1) - (w[1].0 - xy[0].0) * (w[0].1 - xy[0].1)
            })
            .sum();
        assert!(area2 > 0.0, "counter-clockwise ring");
    }
    features[0]["geometry"]["coordinates"]
        .as_array()
        .expect("coordinates")
        .iter()
        .map(|c| {
            let c: Vec<f64> = c
                .as_array()
                .expect("position")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect();
            assert_eq!(c.len(), 3, "[lon, lat, alt]");
            frame
                .to_local(&Geodetic::new(c[1], c[0], c[2]).expect("valid position"))
                .expect("local")
        })
        .collect()
}

#[test]
fn every_shipped_scenario_exports_waypoints_clear_of_every_obstacle_by_the_margin() {
    let files = shipped();
    assert!(!files.is_empty());
    // One thread per scenario: the paper's example 2 plans for seconds.
    std::thread::scope(|s| {
        for file in &files {
            s.spawn(move || shipped_scenario(file));
        }
    });
}

/// The guided plan's points, as the binary computes them (`engine::guide_settings`: the
/// default guide over the scenario's space).
fn guided_points(sc: &apfplan::scenario::Scenario) -> (planner::Status, Vec<Vector3<f64>>) {
    let guide = planner::guide::GuideSettings {
        bounds: Some(apf_field::Bounds {
            min: sc.space.min,
            max: sc.space.max,
        }),
        ..planner::guide::GuideSettings::default()
    };
    let field = apfplan::timed::planning_field(sc).expect("the field");
    let plan = planner::guided::plan(&field, sc.mission.start, &sc.settings(), &guide)
        .expect("the planner accepts a loaded scenario");
    (plan.status, plan.samples.iter().map(|s| s.p).collect())
}

/// Exports `file` with `method` and checks the mission against the plan; when the binary
/// refuses a plan that did not arrive (exit 3), checks the refusal (nothing written, the
/// reason said) and returns false. A scenario with moving obstacles whose mission crosses a
/// mover's swept box is refused so (nothing written, the mover named) and counts as done.
fn shipped_export(file: &Path, method: &str) -> bool {
    let sc = apfplan::scenario::load(file).expect("shipped scenarios load");
    let margin = 2.0;
    let (r, text) = export(file, "qgc-plan", &["--json", "--method", method]);
    let moving = !apfplan::timed::movers(&sc).is_empty();
    if r.code == 3 && moving && r.stderr.contains("moves (the box it sweeps from t = 0 on)") {
        assert!(text.is_none(), "{}: no file", sc.name);
        return true;
    }
    if r.code == 3 {
        // No mission to fly: nothing written, the reason said.
        assert!(
            text.is_none(),
            "{}: no file for a plan that did not arrive",
            sc.name
        );
        let error: serde_json::Value = serde_json::from_str(&r.stdout).expect("error object");
        assert_eq!(error["error"]["kind"].as_str(), Some("unflyable"));
        assert!(
            r.stderr.starts_with(&format!(
                "error: the {method} plan did not reach the target ("
            )),
            "{}",
            r.stderr
        );
        return false;
    }
    assert_eq!(r.code, 0, "{} {method}: {}", sc.name, r.stderr);
    let (status, plan) = match method {
        "improved" => improved_points(&sc),
        _ => guided_points(&sc),
    };
    assert_eq!(status, planner::Status::Arrived, "{} {method}", sc.name);
    let m = mission::qgc_plan::parse_plan(&text.expect("written")).expect("parses");
    let fr = frame(&sc);
    let w = mission_waypoints(&m, &fr, &plan[0], EXACT);
    assert_within_tolerance(&plan, &w[1..], 1.0, EXACT);
    assert_flown_clear(&sc, &m.flown_path_local(&fr).expect("flown"), margin, EXACT);
    // The report says the same.
    let report: Value = serde_json::from_str(&r.stdout).expect("--json prints the report");
    assert_eq!(report["waypoints"].as_u64(), Some(w.len() as u64));
    assert_eq!(report["plan_points"].as_u64(), Some(plan.len() as u64));
    assert_eq!(report["method"].as_str(), Some(method));
    let c = report["min_clearance_m"].as_f64().expect("a clearance");
    assert!(c >= margin, "{}: {c}", sc.name);
    true
}

/// The improved method's mission; where that plan does not arrive (the paper's example 2,
/// with the paper's control bound), the refusal and then the guided method's mission.
fn shipped_scenario(file: &Path) {
    if !shipped_export(file, "improved") {
        assert!(
            shipped_export(file, "guided"),
            "{}: neither the improved nor the guided plan arrives",
            file.display()
        );
    }
}

#[test]
fn the_wpl_file_of_a_small_scene_is_golden() {
    let (r, text) = export(
        &data().join("small.toml"),
        "waypoints",
        &["--tolerance", "2", "--margin", "3", "--quiet"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.is_empty(), "--quiet: {}", r.stderr);
    let text = text.expect("written");
    // The documented column order, tab-separated, on every row (the golden file pins the
    // numbers byte for byte).
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split('\t').collect();
        assert_eq!(
            f.len(),
            12,
            "INDEX CURRENT_WP COORD_FRAME COMMAND P1-P4 LAT LON ALT AUTOCONTINUE"
        );
        assert_eq!(f[0], i.to_string(), "INDEX");
        assert_eq!(f[1], if i == 0 { "1" } else { "0" }, "CURRENT_WP");
        assert_eq!(f[2], if i == 0 { "0" } else { "3" }, "COORD_FRAME");
        assert_eq!(f[11], "1", "AUTOCONTINUE");
    }
    assert!(text.ends_with('\n'));
    golden(&data().join("small.waypoints"), &text);
}

/// `mission.items[k]` of a `.plan`: QGroundControl's `SimpleItem` keys.
fn check_simple_item(item: &Value, k: usize) {
    let o = item.as_object().expect("item object");
    assert_eq!(o["type"], "SimpleItem");
    assert!(o["autoContinue"].is_boolean());
    assert!(o["command"].is_u64());
    assert_eq!(
        o["doJumpId"].as_u64(),
        Some(k as u64 + 1),
        "doJumpId 1, 2, ..."
    );
    assert_eq!(o["frame"].as_u64(), Some(3), "altitude relative to home");
    let params = o["params"].as_array().expect("params");
    assert_eq!(params.len(), 7);
    assert!(params.iter().all(|p| p.is_number() || p.is_null()));
    assert!(params[4..].iter().all(Value::is_number), "lat, lon, alt");
    assert_eq!(o["Altitude"].as_f64(), params[6].as_f64());
    assert_eq!(o["AltitudeMode"].as_u64(), Some(1));
    assert!(o["AMSLAltAboveTerrain"].is_null());
}

#[test]
fn a_plan_file_has_every_key_of_the_qgroundcontrol_format() {
    let file = data().join("small.toml");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let (r, text) = export(&file, "qgc-plan", &["--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc: Value = serde_json::from_str(&text.expect("written")).expect("JSON");
    let root = doc.as_object().expect("object");
    // Top level.
    assert_eq!(root["fileType"], "Plan");
    assert_eq!(root["version"].as_u64(), Some(1));
    assert!(root["groundStation"].is_string());
    let fence = root["geoFence"].as_object().expect("geoFence");
    assert_eq!(fence["version"].as_u64(), Some(2));
    assert!(fence["circles"].is_array() && fence["polygons"].is_array());
    let rally = root["rallyPoints"].as_object().expect("rallyPoints");
    assert_eq!(rally["version"].as_u64(), Some(2));
    assert!(rally["points"].is_array());
    // The mission object.
    let m = root["mission"].as_object().expect("mission");
    assert_eq!(m["version"].as_u64(), Some(2));
    assert!(m["firmwareType"].is_u64());
    assert!(m["vehicleType"].is_u64());
    assert!(m["cruiseSpeed"].as_f64().is_some_and(|v| v > 0.0));
    assert!(m["hoverSpeed"].as_f64().is_some_and(|v| v > 0.0));
    assert_eq!(m["globalPlanAltitudeMode"].as_u64(), Some(1));
    let home = m["plannedHomePosition"].as_array().expect("home");
    assert_eq!(home.len(), 3);
    // Home is the start on the ground: the local point (start.x, start.y, 0).
    let start = sc.mission.start;
    let want = frame(&sc)
        .to_geodetic(&Vector3::new(start.x, start.y, 0.0))
        .expect("geodetic");
    assert!((home[0].as_f64().expect("lat") - want.lat_deg).abs() <= 1e-12);
    assert!((home[1].as_f64().expect("lon") - want.lon_deg).abs() <= 1e-12);
    assert!((home[2].as_f64().expect("alt") - want.alt_m).abs() <= 1e-6);
    let items = m["items"].as_array().expect("items");
    for (k, item) in items.iter().enumerate() {
        check_simple_item(item, k);
    }
    let commands: Vec<u64> = items
        .iter()
        .map(|i| i["command"].as_u64().expect("command"))
        .collect();
    assert_eq!(commands[0], 22, "take-off first");
    assert_eq!(commands[commands.len() - 1], 21, "land last");
    assert!(commands[1..commands.len() - 1].iter().all(|&c| c == 16));
    // Land at the target: the plan's end lies within the arrival tolerance of it.
    let land = &items[items.len() - 1]["params"];
    let target = frame(&sc).to_geodetic(&sc.mission.target).expect("target");
    let land_local = frame(&sc)
        .to_local(
            &Geodetic::new(
                land[4].as_f64().expect("lat"),
                land[5].as_f64().expect("lon"),
                target.alt_m,
            )
            .expect("valid"),
        )
        .expect("local");
    assert!(
        (land_local.xy() - sc.mission.target.xy()).norm() <= sc.mission.arrive_tolerance,
        "land at the target: {land_local}"
    );
}

/// A synthetic 3 arc-second tile `N47E008.hgt`: heights `h(row, col) = -1400 + (1200 - row)
/// + 2 col` m (integers, so the file holds the function exactly; it is affine in latitude and
/// longitude: `row = 1200 (48 - lat)`, `col = 1200 (lon - 8)`), with one void at `void`.
fn synthetic_tile(void: Option<(usize, usize)>) -> Vec<u8> {
    let n: u16 = 1201;
    let mut bytes = Vec::with_capacity(2 * usize::from(n) * usize::from(n));
    for row in 0..n {
        for col in 0..n {
            let h = if void == Some((usize::from(row), usize::from(col))) {
                mission::srtm::VOID
            } else {
                i16::try_from(-1400 + (1200 - i32::from(row)) + 2 * i32::from(col)).expect("fits")
            };
            bytes.extend_from_slice(&h.to_be_bytes());
        }
    }
    bytes
}

/// The terrain height of [`synthetic_tile`] at a latitude and longitude (the affine function).
fn synthetic_height(lat: f64, lon: f64) -> f64 {
    -1400.0 + 1200.0 - 1200.0 * (48.0 - lat) + 2.0 * 1200.0 * (lon - 8.0)
}

const SRTM_SCENE: &str = r#"name = "srtm-scene"
[space]
min = [0.0, 0.0, -40.0]
max = [400.0, 400.0, 120.0]
[geo]
origin = { lat = 47.397742, lon = 8.545594, alt = 400.0 }
[mission]
start = [20.0, 20.0, 20.0]
target = [380.0, 380.0, 40.0]
[ground]
kind = "srtm"
tiles = ["dem/N47E008.hgt"]
resolution = 20.0
"#;

#[test]
fn an_srtm_ground_is_placed_through_the_origin() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::create_dir(dir.path().join("dem")).expect("mkdir");
    std::fs::write(dir.path().join("dem/N47E008.hgt"), synthetic_tile(None)).expect("tile");
    let scene = dir.path().join("srtm.toml");
    std::fs::write(&scene, SRTM_SCENE).expect("scene");
    let sc = apfplan::scenario::load(&scene).expect("an srtm scene loads");
    let fr = frame(&sc);
    // At every grid node (x, y) the ground's local height z is the terrain point: (x, y, z)
    // converted to WGS-84 lies at the tile's height there (1e-6 m of the fixed point).
    let mut nodes = 0;
    for i in 0..=20 {
        for j in 0..=20 {
            let (x, y) = (f64::from(i) * 20.0, f64::from(j) * 20.0);
            let z = sc.field().ground_height(x, y).expect("over the grid");
            let g = fr.to_geodetic(&Vector3::new(x, y, z)).expect("geodetic");
            let h = synthetic_height(g.lat_deg, g.lon_deg);
            assert!(
                (g.alt_m - h).abs() <= 1e-5,
                "node ({x}, {y}): {} vs {h}",
                g.alt_m
            );
            nodes += 1;
        }
    }
    assert_eq!(nodes, 441);
    // The origin lies 13.3 m above the terrain below it (h = 386.67 m there).
    let below = synthetic_height(47.397_742, 8.545_594);
    let z0 = sc.field().ground_height(0.0, 0.0).expect("origin");
    assert!(
        (z0 - (below - 400.0)).abs() <= 1e-3,
        "{z0} vs {}",
        below - 400.0
    );
    // The scene exports, every waypoint segment above the terrain by the margin.
    let (r, text) = export(&scene, "waypoints", &["--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let m = mission::wpl::parse_wpl(&text.expect("written")).expect("parses");
    let (status, plan) = improved_points(&sc);
    assert_eq!(status, planner::Status::Arrived);
    let w = mission_waypoints(&m, &fr, &plan[0], WPL_ROUNDING);
    assert_eq!(
        assert_within_tolerance(&plan, &w, 1.0, WPL_ROUNDING)[0],
        0,
        "a start in the air keeps the margin from the start on: no plan point is dropped"
    );
    assert_flown_clear(
        &sc,
        &m.flown_path_local(&fr).expect("flown"),
        2.0,
        WPL_ROUNDING,
    );
    // Home is on the terrain below the start: the tile's height there.
    let ground = sc.field().ground_height(20.0, 20.0).expect("ground");
    let home = fr
        .to_geodetic(&Vector3::new(20.0, 20.0, ground))
        .expect("home");
    assert!((m.home.alt_m - home.alt_m).abs() <= WPL_ROUNDING);
}

#[test]
fn srtm_voids_are_an_error_or_the_stated_fill() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::create_dir(dir.path().join("dem")).expect("mkdir");
    // The origin lies in the cell of rows 722-723, columns 654-655; the grid's node (0, 0)
    // needs all four samples.
    std::fs::write(
        dir.path().join("dem/N47E008.hgt"),
        synthetic_tile(Some((723, 655))),
    )
    .expect("tile");
    std::fs::write(dir.path().join("srtm.toml"), SRTM_SCENE).expect("scene");
    let r = run(dir.path(), &["check", "srtm.toml"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let first = r.stderr.lines().next().unwrap_or("");
    assert_eq!(
        first,
        "error: srtm.toml:12:9: ground.tiles: SRTM tile N47E008.hgt: void sample at row 723, \
         column 655; apfplan does not guess terrain: set `voids = { fill = HEIGHT }` to use one \
         stated height for every void"
    );
    let filled = format!("{SRTM_SCENE}voids = {{ fill = 386.0 }}\n");
    std::fs::write(dir.path().join("filled.toml"), filled).expect("scene");
    let sc = apfplan::scenario::load(&dir.path().join("filled.toml")).expect("loads with a fill");
    let z = sc.field().ground_height(0.0, 0.0).expect("origin");
    let g = frame(&sc)
        .to_geodetic(&Vector3::new(0.0, 0.0, z))
        .expect("geodetic");
    // The bilinear weight of the filled corner is (row 722.7.. -> 723) x (col 654.7.. -> 655).
    let (fr, fc) = (
        (48.0 - g.lat_deg) * 1200.0 - 722.0,
        (g.lon_deg - 8.0) * 1200.0 - 654.0,
    );
    let void_true = -1400.0 + (1200.0 - 723.0) + 2.0 * 655.0;
    let expected = synthetic_height(g.lat_deg, g.lon_deg) + fr * fc * (386.0 - void_true);
    assert!(
        (g.alt_m - expected).abs() <= 1e-5,
        "{} vs {expected}",
        g.alt_m
    );
}

#[test]
fn bad_export_input_exits_2_with_its_golden_message() {
    let dir = data().join("bad");
    let names = toml_names(&dir);
    for required in [
        "no-geo",
        "bad-origin",
        "origin-lon",
        "origin-nan",
        "origin-missing-alt",
        "missing-tile",
        "srtm-without-geo",
        "bad-tile-name",
        "bad-tile-size",
        "bad-voids",
    ] {
        assert!(names.contains(&format!("{required}.toml")), "{required}");
    }
    for name in &names {
        let out = tempfile::tempdir().expect("tempdir");
        let target = out.path().join("o").join("m.plan");
        let r = run(
            &dir,
            &[
                "export",
                name,
                "--format",
                "qgc-plan",
                "--out",
                target.to_str().expect("utf-8"),
            ],
        );
        assert_eq!(r.code, 2, "{name}: {}", r.stderr);
        assert!(r.stdout.is_empty(), "{name}");
        assert!(!r.stderr.contains("panicked"), "{name}");
        assert!(!out.path().join("o").exists(), "{name}: nothing is written");
        assert!(
            r.stderr.starts_with(&format!("error: {name}:")),
            "{name}: the message names the file: {}",
            r.stderr
        );
        golden(&dir.join(name.replace(".toml", ".stderr")), &r.stderr);
        // A scenario without [geo] is valid for everything but export.
        let check = run(&dir, &["check", name]);
        assert_eq!(
            check.code,
            if name == "no-geo.toml" { 0 } else { 2 },
            "{name}"
        );
    }
}

#[test]
fn bad_export_flags_exit_2() {
    let file = data().join("small.toml");
    let f = file.to_str().expect("utf-8");
    for args in [
        &["export", f][..],
        &["export", f, "--format", "kml"],
        &["export", f, "--format", "waypoints", "--tolerance", "0"],
        &["export", f, "--format", "waypoints", "--tolerance", "nan"],
        &["export", f, "--format", "waypoints", "--margin", "-1"],
    ] {
        let r = run(&root(), args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stdout.is_empty());
    }
}

#[test]
fn a_plan_closer_than_the_margin_away_from_its_ends_is_refused_with_exit_3() {
    // The small scene's plan passes within 18 m of the ball; a 20 m margin cannot be kept.
    let (r, text) = export(&data().join("small.toml"), "waypoints", &["--margin", "20"]);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(text.is_none());
    assert!(
        r.stderr.starts_with("error: the plan passes ")
            && r.stderr
                .contains("closer than the margin of 20 m outside the vertical"),
        "{}",
        r.stderr
    );
}

#[test]
fn the_default_output_file_is_out_name_mission_ext() {
    let cwd = tempfile::tempdir().expect("tempdir");
    let file = data().join("small.toml");
    for (format, name) in [
        ("qgc-plan", "mission.plan"),
        ("waypoints", "mission.waypoints"),
        ("geojson", "mission.geojson"),
    ] {
        let r = run(
            cwd.path(),
            &["export", file.to_str().expect("utf-8"), "--format", format],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(
            cwd.path().join("out/export-small").join(name).is_file(),
            "{format}"
        );
    }
}

/// The scenario of `file` with a `[geo]` origin added by text when it has none.
fn with_geo(file: &Path) -> apfplan::scenario::Scenario {
    let text = std::fs::read_to_string(file).expect("reads");
    if text.contains("\n[geo]") {
        return apfplan::scenario::load(file).expect("loads");
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let copy = dir.path().join(file.file_name().expect("a file"));
    let geo = "\n[geo]\norigin = { lat = 47.397742, lon = 8.545594, alt = 488.0 }\n";
    // Tables after the top-level keys: append the table at the end.
    std::fs::write(&copy, format!("{text}{geo}")).expect("writes");
    apfplan::scenario::load(&copy).expect("loads")
}

/// Whatever the margin, an export is refused or every flown leg outside the vertical take-off
/// climb and the final descent keeps it, and the report's clearance is a number at least the
/// margin (a margin above the cruise height once made the whole path count as take-off).
fn margins_hold(file: &Path) {
    let sc = with_geo(file);
    let mut plan =
        planner::improved::plan(sc.field(), sc.mission.start, &sc.settings()).expect("plans");
    if plan.status != planner::Status::Arrived {
        let guide = planner::guide::GuideSettings {
            bounds: Some(apf_field::Bounds {
                min: sc.space.min,
                max: sc.space.max,
            }),
            ..planner::guide::GuideSettings::default()
        };
        plan = planner::guided::plan(sc.field(), sc.mission.start, &sc.settings(), &guide)
            .expect("plans");
    }
    assert_eq!(plan.status, planner::Status::Arrived, "{}", sc.name);
    let fr = frame(&sc);
    for margin in [0.0, 1.0, 5.0, 20.0, 35.0, 100.0, 1000.0] {
        let settings = apfplan::export::ExportSettings {
            margin,
            ..Default::default()
        };
        match apfplan::export::export(&sc, &plan, &settings) {
            Err(apfplan::export::ExportError::Unflyable(
                apfplan::export::Unflyable::TooClose { clearance, .. },
            )) => assert!(clearance < margin, "{} {margin}: {clearance}", sc.name),
            // With moving obstacles, the box a mover sweeps is the obstacle checked.
            Err(apfplan::export::ExportError::Unflyable(
                apfplan::export::Unflyable::CrossesMover { clearance, .. },
            )) => assert!(
                clearance < margin && !apfplan::timed::movers(&sc).is_empty(),
                "{} {margin}: {clearance}",
                sc.name
            ),
            Err(e) => panic!("{} {margin}: {e}", sc.name),
            Ok(ex) => {
                let m = mission::qgc_plan::parse_plan(&ex.text).expect("parses");
                assert_flown_clear(&sc, &m.flown_path_local(&fr).expect("flown"), margin, EXACT);
                let c = ex.report.min_clearance_m.expect("a real clearance");
                assert!(c.is_finite() && c >= margin, "{} {margin}: {c}", sc.name);
            }
        }
    }
}

#[test]
fn no_margin_from_0_to_1000_m_lets_a_mission_pass_closer_anywhere_but_take_off_and_landing() {
    let mut files = shipped();
    files.push(data().join("small.toml"));
    std::thread::scope(|s| {
        for file in &files {
            s.spawn(move || margins_hold(file));
        }
    });
}

#[test]
fn geojson_footprints_are_the_true_outlines_of_rotated_and_round_obstacles() {
    let sc = apfplan::scenario::load(&data().join("small.toml")).expect("loads");
    let mut out = Vec::new();
    for o in &sc.obstacles {
        apfplan::export::footprints_of(&o.name, &o.shape, &mut out).expect("footprint");
    }
    // The ball of radius 15 m: a polygon of CIRCLE_SIDES sides whose edges all lie at least
    // 15 m from the centre (it contains the ball's disc) and at most 15 m / cos(pi/n).
    assert_eq!(out.len(), 1);
    let ring = &out[0].ring;
    assert_eq!(ring.len(), mission::geojson::CIRCLE_SIDES);
    let c = nalgebra::Vector2::new(100.0, 75.0);
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        let d = (b - a).perp(&(c - a)).abs() / (b - a).norm();
        assert!(
            (d - 15.0).abs() <= 1e-9,
            "edge {k} at {d} m from the centre"
        );
    }
    assert_eq!((out[0].bottom_z, out[0].top_z), (5.0, 35.0));
    // A building rotated by 30 degrees about z: its footprint is the rotated rectangle.
    let building = apfplan::scenario::Shape::Cuboid {
        center: Vector3::new(0.0, 0.0, 10.0),
        half_extents: Vector3::new(20.0, 5.0, 10.0),
        rotation_deg: Vector3::new(0.0, 0.0, 30.0),
    };
    let mut out = Vec::new();
    apfplan::export::footprints_of("b", &building, &mut out).expect("footprint");
    let ring = &out[0].ring;
    assert_eq!(ring.len(), 4, "a rectangle: {ring:?}");
    let (s30, c30) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        let corner = nalgebra::Vector2::new(
            20.0 * sx * c30 - 5.0 * sy * s30,
            20.0 * sx * s30 + 5.0 * sy * c30,
        );
        assert!(
            ring.iter().any(|v| (v - corner).norm() <= 1e-9),
            "corner {corner} in {ring:?}"
        );
    }
    // A compound is one footprint per part.
    let compound = apfplan::scenario::Shape::Compound {
        parts: vec![building.clone(), building],
    };
    let mut out = Vec::new();
    apfplan::export::footprints_of("u", &compound, &mut out).expect("footprint");
    assert_eq!(out.len(), 2);
}

/// The small scene with one more obstacle (TOML text), planned by the improved method and
/// exported with the default settings.
fn export_small_with(
    obstacle: &str,
) -> Result<apfplan::export::Export, apfplan::export::ExportError> {
    let text = std::fs::read_to_string(data().join("small.toml")).expect("reads");
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("small.toml");
    std::fs::write(&file, format!("{text}\n{obstacle}")).expect("writes");
    let sc = apfplan::scenario::load(&file).expect("loads");
    let plan =
        planner::improved::plan(sc.field(), sc.mission.start, &sc.settings()).expect("plans");
    assert_eq!(plan.status, planner::Status::Arrived, "{}", plan.reason);
    apfplan::export::export(&sc, &plan, &apfplan::export::ExportSettings::default())
}

#[test]
fn the_descent_at_the_target_may_land_on_a_roof_but_not_pass_beside_a_wall() {
    // The target (180, 150, 30) above a roof at 10 m: the descent lands on it.
    let roof = "[[obstacle]]\nname = \"roof\"\nkind = \"cuboid\"\ncenter = [180.0, 150.0, 5.0]\nhalf_extents = [6.0, 6.0, 5.0]\n";
    let ex = export_small_with(roof).expect("a descent onto a roof is flown");
    assert!(ex.report.min_clearance_m.expect("a clearance") >= 2.0);
    // A pillar up to 10 m whose side is 1 m from the target's vertical: the descent passes
    // 1 m from it, closer than the 2 m margin.
    let pillar = "[[obstacle]]\nname = \"pillar\"\nkind = \"cuboid\"\ncenter = [183.0, 150.0, 5.0]\nhalf_extents = [2.0, 2.0, 5.0]\n";
    match export_small_with(pillar) {
        Err(apfplan::export::ExportError::Unflyable(apfplan::export::Unflyable::TooClose {
            clearance,
            what,
            ..
        })) => {
            assert!(
                clearance < 2.0 && what.contains("pillar"),
                "{clearance} {what}"
            );
        }
        other => panic!(
            "a descent beside a wall is refused: {:?}",
            other.map(|e| e.report)
        ),
    }
}

/// The `.plan` of the small scene, byte for byte, with the scene's `[space]` as its geofence:
/// one inclusion polygon at the space's x-y corners; the ceiling, which the format cannot
/// hold, is in the report.
#[test]
#[allow(clippy::float_cmp)] // the shortest decimals read back to the same f64, exactly
fn the_plan_file_of_a_small_scene_is_golden_and_fenced_by_its_space() {
    let file = data().join("small.toml");
    let (r, text) = export(
        &file,
        "qgc-plan",
        &["--tolerance", "2", "--margin", "3", "--quiet"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = text.expect("written");
    golden(&data().join("small.plan"), &text);
    let sc = apfplan::scenario::load(&file).expect("loads");
    let fence = mission::qgc_plan::parse_fence(&text).expect("the fence reads back");
    assert_eq!(fence.len(), 1, "one polygon");
    assert!(fence[0].inclusion, "an inclusion fence");
    let (lo, hi) = (sc.space.min, sc.space.max);
    for (vertex, (x, y)) in
        fence[0]
            .vertices
            .iter()
            .zip([(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)])
    {
        let g = frame(&sc)
            .to_geodetic(&Vector3::new(x, y, 0.0))
            .expect("geodetic");
        // Shortest decimals read back to the same f64.
        assert_eq!(*vertex, [g.lat_deg, g.lon_deg], "corner ({x}, {y})");
    }
    assert_eq!(fence[0].vertices.len(), 4);
    // The mission reads back beside the fence, and nothing but the documented keys is there.
    let m = mission::qgc_plan::parse_plan(&text).expect("the mission reads back");
    assert_eq!(m.items.first().map(|i| i.command), Some(Command::Takeoff));
    let doc: Value = serde_json::from_str(&text).expect("JSON");
    let keys: Vec<&str> = doc["geoFence"]
        .as_object()
        .expect("geoFence")
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(keys, ["circles", "polygons", "version"]);
    // The ceiling: the space's max z above home (home on the ground at z = 0, so 60 m up to
    // the tangent plane's drop over the start's 22 m from the origin, micrometres).
    let plan =
        planner::improved::plan(sc.field(), sc.mission.start, &sc.settings()).expect("plans");
    let export = apfplan::export::export(&sc, &plan, &apfplan::export::ExportSettings::default())
        .expect("exports");
    let report = &export.report;
    assert!(
        (report.ceiling_above_home_m - hi.z).abs() < 1e-3,
        "{}",
        report.ceiling_above_home_m
    );
    assert!((report.ceiling_amsl_m - (report.home[2] + report.ceiling_above_home_m)).abs() < 1e-9);
    assert!(
        report.to_text().contains("has no fence altitude"),
        "{}",
        report.to_text()
    );
    assert!(report.to_json().contains("\"ceiling_above_home_m\""));
}
