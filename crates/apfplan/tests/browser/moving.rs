//! A moving world and a swarm: the data model that `fly` fills, from hand-written files (the
//! loaders of `fly.csv` and `obstacles.csv`) and, for several UAVs, built here in Rust.

use std::fmt::Write as _;
use std::time::Duration;

use serde_json::json;

use apfplan::output::OutputFile;
use apfplan::view::{ViewData, series};

use super::{Bench, apfplan, assert_clean, assert_not_blank, bench, interpolate, open};

/// A scene with a ball that moves and a cuboid that does not.
const MOVERS: &str = r#"name = "movers"
[space]
min = [0.0, 0.0, 0.0]
max = [100.0, 100.0, 50.0]
[mission]
start = [5.0, 5.0, 10.0]
target = [95.0, 95.0, 10.0]
[ground]
kind = "plane"
height = 0.0
[[obstacle]]
name = "drone-b"
kind = "ball"
center = [50.0, 20.0, 10.0]
radius = 4.0
[[obstacle]]
name = "block"
kind = "cuboid"
center = [50.0, 60.0, 10.0]
half_extents = [8.0, 5.0, 10.0]
rotation = [0.0, 0.0, 30.0]
"#;

/// `fly.csv` of a UAV flying the diagonal at 10 m, 2 m/s each way, every 0.5 s for 45 s,
/// with `columns` added to the header and `values` to every row.
fn diagonal_flight(columns: &str, values: &str) -> String {
    let mut fly = format!("t,x,y,z,vx,vy,vz{columns}\n");
    for k in 0..=90u32 {
        let t = f64::from(k) * 0.5;
        let _ = writeln!(
            fly,
            "{t},{},{},10,2,2,0{values}",
            5.0 + 2.0 * t,
            5.0 + 2.0 * t
        );
    }
    fly
}

/// The columns `cols` of a CSV text's rows (the header skipped) that `keep` accepts.
fn csv_rows(text: &str, cols: [usize; 4], keep: impl Fn(&[&str]) -> bool) -> Vec<[f64; 4]> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<&str>>())
        .filter(|f| keep(f))
        .map(|f| cols.map(|c| f[c].parse().expect("a number")))
        .collect()
}

/// The position the page answers to `query` (a `window.apfplan` call) is `expected`, to
/// 1e-6 m.
fn assert_shown(b: &mut super::cdp::Browser, s: &str, query: &str, expected: [f64; 3], what: &str) {
    let shown: [f64; 3] =
        serde_json::from_value(b.eval(s, &format!("window.apfplan.{query}"))).expect("a position");
    assert!(
        (0..3).all(|k| (shown[k] - expected[k]).abs() < 1e-6),
        "{what}: {query} is {shown:?}, the file {expected:?}"
    );
}

/// A moving world's files (hand-written here until `fly` writes them): the UAV of `fly.csv`
/// and the ball that `obstacles.csv` moves, both where the files have them at the slider's
/// time; the ball leaves the static obstacles.
#[test]
fn a_moving_worlds_uav_and_obstacle_follow_their_csv_files() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let scenario = dir.path().join("movers.toml");
    std::fs::write(&scenario, MOVERS).expect("write the scenario");
    let out = dir.path().join("fly");
    std::fs::create_dir(&out).expect("the run's folder");
    std::fs::write(
        out.join("summary.json"),
        r#"{"scenario": "movers", "runs": []}"#,
    )
    .expect("summary");
    let fly = diagonal_flight(",ux,uy,uz", ",0,0.01,0");
    let mut obstacles = String::from("t,name,x,y,z\n");
    for k in 0..=90u32 {
        let t = f64::from(k) * 0.5;
        let _ = writeln!(
            obstacles,
            "{t},drone-b,{},20,{}",
            50.0 - 0.7 * t,
            10.0 + 0.1 * t
        );
    }
    std::fs::write(out.join("fly.csv"), &fly).expect("fly.csv");
    std::fs::write(out.join("obstacles.csv"), &obstacles).expect("obstacles.csv");
    apfplan(
        dir.path(),
        &[
            "view",
            out.to_str().expect("utf-8"),
            "--scenario",
            scenario.to_str().expect("utf-8"),
            "--quiet",
        ],
    );
    let page = open(&mut b, &out.join("view.html"));
    let s = page.session.as_str();
    let counts = b.eval(s, "window.apfplan.counts()");
    assert_eq!(counts["uavs"], json!({"uav": 1}), "{counts}");
    assert_eq!(counts["paths"], json!({"uav": 1}), "{counts}");
    assert_eq!(counts["movers"], json!({"drone-b": 1}), "{counts}");
    assert_eq!(counts["obstacles"], json!({"block": 1}), "{counts}");
    let uav = csv_rows(&fly, [0, 1, 2, 3], |_| true);
    let ball = csv_rows(&obstacles, [0, 2, 3, 4], |_| true);
    for t in [0.0, 0.25, 7.3, 22.5, 44.99, 45.0] {
        b.eval(s, &format!("window.apfplan.setTime({t:?})"));
        let what = format!("t = {t}");
        assert_shown(&mut b, s, "uavPosition('uav')", interpolate(&uav, t), &what);
        assert_shown(
            &mut b,
            s,
            "moverPosition('drone-b')",
            interpolate(&ball, t),
            &what,
        );
    }
    assert_not_blank(&b.screenshot(s), "movers", 0.15);
    assert_clean(&mut b, s);
}

/// Two UAVs crossing 2 m apart: each its own marker and sensor sphere, both where their series
/// put them, and the closest approach marked and named in the legend.
#[test]
fn a_swarm_shows_every_uav_its_sensor_range_and_the_closest_approach() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let scenario = dir.path().join("movers.toml");
    std::fs::write(&scenario, MOVERS).expect("write the scenario");
    let sc = apfplan::scenario::load(&scenario).expect("a valid scene");
    let fly = diagonal_flight("", "");
    let files = [
        OutputFile::text(
            "summary.json",
            r#"{"scenario": "movers", "runs": []}"#.to_owned(),
        ),
        OutputFile::text("fly.csv", fly),
    ];
    let mut data = ViewData::from_files(&sc, &files).expect("a moving world");
    let mut wingman = data.uavs[0].clone();
    wingman.name = "wingman".into();
    wingman.p = wingman
        .t
        .iter()
        .map(|t| [95.0 - 2.0 * t, 5.0 + 2.0 * t, 12.0])
        .collect();
    wingman.v = Some(vec![[-2.0, 2.0, 0.0]; wingman.t.len()]);
    data.uavs.push(wingman);
    data.sensor_range = Some(8.0);
    data.closest_approach = series::closest_approach(&data.uavs);
    let ca = data.closest_approach.clone().expect("two UAVs");
    assert!(
        (ca.t - 22.5).abs() < 1e-12 && (ca.distance - 2.0).abs() < 1e-12,
        "{ca:?}"
    );
    let page = dir.path().join("swarm.html");
    std::fs::write(&page, data.to_html()).expect("write the page");
    let opened = open(&mut b, &page);
    let s = opened.session.as_str();
    let counts = b.eval(s, "window.apfplan.counts()");
    assert_eq!(counts["uavs"], json!({"uav": 1, "wingman": 1}), "{counts}");
    assert_eq!(counts["paths"], json!({"uav": 1, "wingman": 1}), "{counts}");
    assert_eq!(
        counts["sensors"],
        json!({"uav": 1, "wingman": 1}),
        "{counts}"
    );
    assert_eq!(counts["approach"], json!(1), "{counts}");
    for t in [0.0, 10.25, 22.5, 44.0] {
        b.eval(s, &format!("window.apfplan.setTime({t:?})"));
        for u in &data.uavs {
            let rows: Vec<[f64; 4]> =
                u.t.iter()
                    .zip(&u.p)
                    .map(|(t, p)| [*t, p[0], p[1], p[2]])
                    .collect();
            let shown: [f64; 3] = serde_json::from_value(
                b.eval(s, &format!("window.apfplan.uavPosition('{}')", u.name)),
            )
            .expect("a position");
            let expected = interpolate(&rows, t);
            assert!(
                (0..3).all(|k| (shown[k] - expected[k]).abs() < 1e-6),
                "{}: {shown:?} {expected:?}",
                u.name
            );
        }
    }
    let legend = b.eval(s, "document.getElementById('legend').textContent");
    assert!(
        legend
            .as_str()
            .is_some_and(|l| l.contains("closest approach 2.00 m, uav and wingman at t = 22.5 s")),
        "{legend}"
    );
    std::thread::sleep(Duration::from_millis(100));
    assert_not_blank(&b.screenshot(s), "swarm", 0.15);
    assert_clean(&mut b, s);
}

/// Real flights: `apfplan fly --view` on every shipped moving scene writes a page whose UAV
/// and movers sit, at every slider time, where `fly.csv` and `obstacles.csv` put them, with the
/// movers drawn as movers and not as static obstacles; each page's picture is kept.
#[test]
fn every_shipped_flight_plays_back_from_its_files() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let mut scenes: Vec<String> = std::fs::read_dir(super::root().join("scenarios"))
        .expect("scenarios/")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| {
            n.starts_with("moving-")
                && std::path::Path::new(n)
                    .extension()
                    .is_some_and(|e| e == "toml")
        })
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 7, "{scenes:?}");
    for scene in &scenes {
        plays_back(&mut b, dir.path(), scene.trim_end_matches(".toml"));
    }
}

/// One shipped moving scene flown with `--view`, its page checked against its files.
fn plays_back(b: &mut super::cdp::Browser, dir: &std::path::Path, name: &str) {
    let scenario = super::root().join(format!("scenarios/{name}.toml"));
    let out = dir.join(name);
    super::run_with_view(dir, "fly", &scenario, &out);
    let fly = std::fs::read_to_string(out.join("fly.csv")).expect("fly.csv");
    let obstacles = std::fs::read_to_string(out.join("obstacles.csv")).expect("obstacles.csv");
    let uav = csv_rows(&fly, [0, 1, 2, 3], |_| true);
    let names: std::collections::BTreeSet<&str> = obstacles
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1))
        .collect();
    // (`moving-sensor-u` moves nothing: what it hides, it hides by the sensor's range.)
    let page = open(b, &out.join("view.html"));
    let s = page.session.as_str();
    let counts = b.eval(s, "window.apfplan.counts()");
    assert_eq!(
        counts["uavs"].as_object().map(serde_json::Map::len),
        Some(1),
        "{counts}"
    );
    let meshes = super::expected_meshes(&scenario);
    for mover in &names {
        assert_eq!(counts["movers"][mover], meshes[mover], "{name}: {counts}");
        assert!(
            counts["obstacles"].get(*mover).is_none(),
            "{name}: {counts}"
        );
    }
    let uav_name = counts["uavs"]
        .as_object()
        .and_then(|m| m.keys().next().cloned())
        .expect("one UAV");
    let movers: Vec<(&str, Vec<[f64; 4]>)> = names
        .iter()
        .map(|&m| (m, csv_rows(&obstacles, [0, 2, 3, 4], |f| f[1] == m)))
        .collect();
    let (first, last) = (uav[0][0], uav[uav.len() - 1][0]);
    for k in 0..=20 {
        let t = first + (last - first) * f64::from(k) / 20.0;
        b.eval(s, &format!("window.apfplan.setTime({t:?})"));
        let what = format!("{name}, t = {t}");
        let query = format!("uavPosition({uav_name:?})");
        assert_shown(b, s, &query, interpolate(&uav, t), &what);
        for (mover, rows) in &movers {
            let query = format!("moverPosition({mover:?})");
            assert_shown(b, s, &query, interpolate(rows, t), &what);
        }
    }
    // Mid-flight; scenes without a ground are mostly background: a lower share of drawn
    // pixels than a scene with a ground.
    b.eval(
        s,
        &format!("window.apfplan.setTime({:?})", 0.5 * (first + last)),
    );
    let png = b.screenshot(s);
    super::keep_picture(&png, &format!("fly-{name}"));
    assert_not_blank(&png, &format!("{name} flight"), 0.01);
    assert_clean(b, s);
}
