//! `apfplan export` on a swarm: one file per UAV (`<uav>.plan`, `.waypoints`, `.geojson`)
//! in every format, each parsing back to that UAV's plan within the tolerance and flown clear
//! by the margin, the report with each UAV's take-off time and the swarm's certified
//! separation; a UAV that cannot be exported fails the export naming it, with nothing written.

use std::path::Path;

use nalgebra::Vector3;
use serde_json::Value;

use crate::common::{root, run};
use crate::export::{
    EXACT, WPL_ROUNDING, assert_flown_clear, assert_within_tolerance, frame, geojson_path,
    mission_waypoints,
};

/// The points of a plan CSV (`x, y, z` in columns 2 to 4), exact: the file holds the
/// shortest decimals that read back to the same numbers.
fn csv_points(path: &Path) -> Vec<Vector3<f64>> {
    let text = std::fs::read_to_string(path).expect("a plan file");
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l
                .split(',')
                .skip(2)
                .take(3)
                .map(|x| x.parse().expect("a number"))
                .collect();
            Vector3::new(c[0], c[1], c[2])
        })
        .collect()
}

/// The plan file of a UAV's folder (`improved.csv` or `guided.csv`).
fn plan_points(folder: &Path) -> Vec<Vector3<f64>> {
    let name = ["improved.csv", "guided.csv"]
        .into_iter()
        .find(|n| folder.join(n).exists())
        .expect("a plan file");
    csv_points(&folder.join(name))
}

/// The shipped two-UAV swarm (paper example 1 from A and B at once) in every format: the
/// files `a.*` and `b.*` and nothing else, each one's waypoints the same plan points of that
/// UAV's plan (as `apfplan plan` writes it) within the tolerance, every leg clear by the margin;
/// the report's take-off times and certified separation are those of the swarm's summary.
#[test]
fn a_shipped_swarm_exports_one_file_per_uav_in_every_format() {
    let scenario = root().join("scenarios/swarm/swarm-paper-example1.toml");
    let sc = apfplan::scenario::load(&scenario).expect("loads");
    let fr = frame(&sc);
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let s = scenario.to_str().expect("utf-8");
    let o = out.to_str().expect("utf-8");
    let r = run(dir.path(), &["plan", s, "--out", o, "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("swarm/summary.json")).expect("summary"),
    )
    .expect("JSON");
    let missions = out.join("missions");
    let m = missions.to_str().expect("utf-8");
    let mut reports = Vec::new();
    for (format, ext) in [
        ("qgc-plan", "plan"),
        ("waypoints", "waypoints"),
        ("geojson", "geojson"),
    ] {
        let r = run(
            dir.path(),
            &["export", s, "--format", format, "--out", m, "--json"],
        );
        assert_eq!(r.code, 0, "{format}: {}", r.stderr);
        assert!(
            r.stderr.contains("take off at t =")
                && r.stderr.contains("mission files carry no time"),
            "{}",
            r.stderr
        );
        let report: Value = serde_json::from_str(&r.stdout).expect("JSON report");
        for (k, uav) in ["a", "b"].into_iter().enumerate() {
            let line = &report["uavs"][k];
            assert_eq!(line["name"], uav);
            assert_eq!(line["file"], format!("{uav}.{ext}"));
            let text = std::fs::read_to_string(missions.join(format!("{uav}.{ext}")))
                .expect("the UAV's file");
            let plan = plan_points(&out.join(uav));
            let waypoints = match format {
                "qgc-plan" => {
                    let m = mission::qgc_plan::parse_plan(&text).expect("parses");
                    assert_flown_clear(&sc, &m.flown_path_local(&fr).expect("flown"), 2.0, EXACT);
                    mission_waypoints(&m, &fr, &plan[0], EXACT)
                }
                "waypoints" => {
                    let m = mission::wpl::parse_wpl(&text).expect("parses");
                    let flown = m.flown_path_local(&fr).expect("flown");
                    assert_flown_clear(&sc, &flown, 2.0, WPL_ROUNDING);
                    mission_waypoints(&m, &fr, &plan[0], WPL_ROUNDING)
                }
                _ => {
                    let line = geojson_path(&text, &fr);
                    let mut w = vec![line[0]];
                    w.extend_from_slice(&line[2..]);
                    w
                }
            };
            let eps = if format == "waypoints" {
                WPL_ROUNDING
            } else {
                EXACT
            };
            assert_within_tolerance(&plan, &waypoints[1..], 1.0, eps);
            let own = &summary["uavs"][k];
            let takeoff = own["start_time_s"].as_f64().expect("start")
                + own["delay_s"].as_f64().expect("delay");
            assert_eq!(line["takeoff_time_s"].as_f64(), Some(takeoff));
            assert_eq!(line["end_time_s"], own["end_time_s"]);
        }
        let sw = &report["swarm"];
        assert_eq!(sw["separation_m"], summary["swarm"]["separation_m"]);
        assert_eq!(sw["min_separation_m"], summary["swarm"]["min_separation_m"]);
        assert!(
            sw["min_separation_m"].as_f64().expect("a pair")
                >= sw["separation_m"].as_f64().expect("separation")
        );
        reports.push(report);
    }
    // The three formats of one swarm, side by side, and nothing else in the folder.
    let mut names: Vec<String> = std::fs::read_dir(&missions)
        .expect("the missions")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "a.geojson",
            "a.plan",
            "a.waypoints",
            "b.geojson",
            "b.plan",
            "b.waypoints"
        ]
    );
    // A second plan of the swarm keeps its missions.
    let r = run(dir.path(), &["plan", s, "--out", o, "--quiet"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(missions.join("b.waypoints").is_file());
}

/// Two UAVs of a scene on the Earth: `a` flies in the open, `b` lands 1.5 m from a wall, closer
/// than the export's default margin of 2 m.
const TOO_CLOSE: &str = r#"
name = "swarm-too-close"
[space]
min = [0.0, 0.0, 0.0]
max = [200.0, 200.0, 60.0]
[geo]
origin = { lat = 39.9590, lon = 116.3103, alt = 50.0 }
[field]
safety_distance = 1.0
[[uav]]
name = "a"
start = [20.0, 20.0, 20.0]
target = [60.0, 150.0, 20.0]
[[uav]]
name = "b"
start = [20.0, 100.0, 20.0]
target = [150.0, 100.0, 20.0]
[swarm]
separation = 2.0
[[obstacle]]
name = "wall"
kind = "cuboid"
center = [152.5, 100.0, 20.0]
half_extents = [1.0, 10.0, 20.0]
"#;

/// `b` cannot be exported: exit 3 naming `b` (and not `a`), and no file written.
#[test]
fn a_uav_that_cannot_be_exported_fails_the_export_naming_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenario = dir.path().join("too-close.toml");
    std::fs::write(&scenario, TOO_CLOSE).expect("written");
    let missions = dir.path().join("missions");
    let export = |extra: &[&str]| {
        let mut args = vec![
            "export",
            scenario.to_str().expect("utf-8"),
            "--format",
            "qgc-plan",
            "--out",
            missions.to_str().expect("utf-8"),
        ];
        args.extend_from_slice(extra);
        run(dir.path(), &args)
    };
    let r = export(&[]);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(
        r.stderr.contains("uav `b` cannot be exported"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("uav `a`"), "{}", r.stderr);
    assert!(r.stderr.contains("closer than the margin"), "{}", r.stderr);
    assert!(!missions.exists(), "nothing is written");
    // With a margin below 1.5 m both are flyable.
    let r = export(&["--margin", "1"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(missions.join("a.plan").is_file() && missions.join("b.plan").is_file());
}
