//! Real swarms: `apfplan plan <swarm scenario> --view` on shipped swarms, the page
//! (`OUT/swarm/view.html`) checked against the files the run wrote: every UAV's marker where
//! its plan CSV puts it in world time, one path per UAV, the closest approach of
//! `swarm/summary.json` at the two UAVs' positions then (and that approach checked against an
//! exact computation over the CSV files here).

use std::path::Path;

use serde_json::{Value, json};

use super::cdp::Browser;
use super::{Bench, assert_clean, assert_not_blank, bench, interpolate, open, root};

/// The shipped swarms the test plans every time (the quick ones: 8 UAVs in the open, 4 through
/// a gap between buildings); with `APFPLAN_BLESS` every shipped swarm, for its picture.
const ALWAYS: [&str; 2] = ["swarm-antipodal-8", "swarm-formation-gap"];

/// One UAV of a run: its name and its rows `(t, x, y, z)` in world time.
struct Uav {
    name: String,
    rows: Vec<[f64; 4]>,
}

/// The least distance between the centres of two tracks (linear between rows, each holding
/// at its first row before it and at its last after it) and its time, exactly: on every
/// interval between the merged row times the difference moves linearly.
fn exact_approach(a: &[[f64; 4]], b: &[[f64; 4]]) -> (f64, f64) {
    let mut times: Vec<f64> = a.iter().chain(b).map(|r| r[0]).collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let diff = |t: f64| {
        let (p, q) = (interpolate(a, t), interpolate(b, t));
        [p[0] - q[0], p[1] - q[1], p[2] - q[2]]
    };
    let norm = |d: [f64; 3]| d[0].hypot(d[1]).hypot(d[2]);
    let mut best = (norm(diff(times[0])), times[0]);
    for w in times.windows(2) {
        let (r0, r1) = (diff(w[0]), diff(w[1]));
        let d = [r1[0] - r0[0], r1[1] - r0[1], r1[2] - r0[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let s = if dd > 0.0 {
            (-(r0[0] * d[0] + r0[1] * d[1] + r0[2] * d[2]) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let dist = norm([r0[0] + s * d[0], r0[1] + s * d[1], r0[2] + s * d[2]]);
        if dist < best.0 {
            best = (dist, w[0] + s * (w[1] - w[0]));
        }
    }
    best
}

/// The UAVs of a swarm's output folder, in the order of its summary, their plans' times moved
/// to world time (start time plus delay).
fn read_uavs(out: &Path, summary: &Value) -> Vec<Uav> {
    let json = |p: &Path| -> Value {
        serde_json::from_slice(&std::fs::read(p).expect("a summary")).expect("JSON")
    };
    summary["uavs"]
        .as_array()
        .expect("uavs")
        .iter()
        .map(|line| {
            let name = line["name"].as_str().expect("a name").to_owned();
            let own = json(&out.join(&name).join("summary.json"));
            let method = own["runs"][0]["method"].as_str().expect("a method");
            let start = line["start_time_s"].as_f64().expect("a start time")
                + line["delay_s"].as_f64().expect("a delay");
            let csv = std::fs::read_to_string(out.join(&name).join(format!("{method}.csv")))
                .expect("the plan CSV");
            let rows = csv
                .lines()
                .skip(1)
                .map(|l| {
                    let f: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
                    [start + f[1], f[2], f[3], f[4]]
                })
                .collect();
            Uav { name, rows }
        })
        .collect()
}

/// Where the page puts `query`'s answer, as a point.
fn point(b: &mut Browser, s: &str, query: &str) -> [f64; 3] {
    serde_json::from_value(b.eval(s, &format!("window.apfplan.{query}"))).expect("a point")
}

fn assert_near(shown: [f64; 3], expected: [f64; 3], what: &str) {
    assert!(
        (0..3).all(|k| (shown[k] - expected[k]).abs() < 1e-6),
        "{what}: the page shows {shown:?}, the files {expected:?}"
    );
}

/// `apfplan view OUT` and `apfplan view OUT/swarm` write the page `--view` wrote, byte for byte.
fn views_the_same_page(dir: &Path, scenario: &Path, out: &Path) {
    let page = out.join("swarm/view.html");
    let written = std::fs::read(&page).expect("the page --view wrote");
    for folder in [out.to_path_buf(), out.join("swarm")] {
        std::fs::remove_file(&page).expect("remove the page");
        super::apfplan(
            dir,
            &[
                "view",
                folder.to_str().expect("utf-8"),
                "--scenario",
                scenario.to_str().expect("utf-8"),
                "--quiet",
            ],
        );
        let again = std::fs::read(&page).expect("the page view wrote");
        assert!(again == written, "{}: another page", folder.display());
    }
}

/// One shipped swarm planned with `--view`, its page checked against its files.
fn swarm_plays_back(b: &mut Browser, dir: &Path, name: &str) {
    let scenario = root().join(format!("scenarios/swarm/{name}.toml"));
    let out = dir.join(name);
    super::run_with_view(dir, "plan", &scenario, &out);
    views_the_same_page(dir, &scenario, &out);
    let summary: Value = serde_json::from_slice(
        &std::fs::read(out.join("swarm/summary.json")).expect("the swarm's summary"),
    )
    .expect("JSON");
    let uavs = read_uavs(&out, &summary);
    // The closest approach of the summary is the exact one over the files' tracks.
    let mut exact = (f64::INFINITY, f64::NAN, 0, 0);
    for i in 0..uavs.len() {
        for j in i + 1..uavs.len() {
            let (d, t) = exact_approach(&uavs[i].rows, &uavs[j].rows);
            if d < exact.0 {
                exact = (d, t, i, j);
            }
        }
    }
    let sw = &summary["swarm"];
    let recorded = sw["min_separation_m"].as_f64().expect("a distance");
    let t_min = sw["t_at_min_s"].as_f64().expect("a time");
    let pair = [&uavs[exact.2].name, &uavs[exact.3].name];
    assert!(
        (exact.0 - recorded).abs() < 1e-6
            && (exact.1 - t_min).abs() < 1e-6
            && sw["pair_at_min"] == json!(pair),
        "{name}: the files' closest approach {exact:?} of {pair:?}, the summary's {sw}"
    );

    let page = open(b, &out.join("swarm/view.html"));
    let s = page.session.as_str();
    assert_scene(b, s, name, &scenario, &uavs);
    // Every marker where its CSV puts it, from before the first start to after the last end.
    let end = uavs
        .iter()
        .map(|u| u.rows[u.rows.len() - 1][0])
        .fold(0.0, f64::max);
    let mut times: Vec<f64> = (0..=24)
        .map(|k| f64::from(k) * (end + 4.0) / 24.0)
        .collect();
    times.push(t_min);
    for t in times {
        b.eval(s, &format!("window.apfplan.setTime({t:?})"));
        for u in &uavs {
            let shown = point(b, s, &format!("uavPosition({:?})", u.name));
            assert_near(
                shown,
                interpolate(&u.rows, t),
                &format!("{name} {} at t = {t}", u.name),
            );
        }
    }
    // The closest approach: its pair and time from the summary, its two ends where the two
    // UAVs are then.
    let ca = b.eval(s, "window.apfplan.approach()");
    assert_eq!(
        (&ca["a"], &ca["b"], ca["t"].as_f64()),
        (&sw["pair_at_min"][0], &sw["pair_at_min"][1], Some(t_min)),
        "{name}: {ca}"
    );
    b.eval(s, &format!("window.apfplan.setTime({t_min:?})"));
    for (end, u) in [("pa", &uavs[exact.2]), ("pb", &uavs[exact.3])] {
        let drawn: [f64; 3] = serde_json::from_value(ca[end].clone()).expect("a point");
        let what = format!("{name}: the closest approach's {end}");
        assert_near(drawn, interpolate(&u.rows, t_min), &what);
        assert_near(
            drawn,
            point(b, s, &format!("uavPosition({:?})", u.name)),
            &what,
        );
    }
    assert_named(b, s, name, &uavs);
    std::thread::sleep(std::time::Duration::from_millis(200));
    let png = b.screenshot(s);
    assert_not_blank(&png, name, 0.01);
    super::keep_picture(&png, name);
    assert_clean(b, s);
}

/// The scene graph: one marker and one path per UAV, no plan of a method, every obstacle,
/// the closest approach with its two ends.
fn assert_scene(b: &mut Browser, s: &str, name: &str, scenario: &Path, uavs: &[Uav]) {
    let counts = b.eval(s, "window.apfplan.counts()");
    let each: serde_json::Map<String, Value> =
        uavs.iter().map(|u| (u.name.clone(), json!(1))).collect();
    let each = Value::Object(each);
    assert_eq!(counts["uavs"], each, "{name}: one marker per UAV: {counts}");
    assert_eq!(counts["paths"], each, "{name}: one path per UAV: {counts}");
    assert_eq!(counts["plans"], json!({}), "{name}: {counts}");
    assert_eq!(
        counts["obstacles"],
        super::expected_meshes(scenario),
        "{name}: {counts}"
    );
    assert_eq!(
        (&counts["approach"], &counts["approachEnds"]),
        (&json!(1), &json!(2)),
        "{name}: {counts}"
    );
}

/// The legend names every UAV; the readout has a line for each at the slider's time.
fn assert_named(b: &mut Browser, s: &str, name: &str, uavs: &[Uav]) {
    let legend = b.eval(s, "document.getElementById('legend').textContent");
    let readout = b.eval(s, "document.getElementById('readout').textContent");
    let (legend, readout) = (
        legend.as_str().expect("text"),
        readout.as_str().expect("text"),
    );
    assert!(legend.contains("closest approach"), "{name}: {legend}");
    for u in uavs {
        assert!(
            legend.contains(&u.name),
            "{name}: the legend lacks {}",
            u.name
        );
        assert!(
            readout
                .lines()
                .any(|l| l.starts_with(&format!("{} (", u.name))),
            "{name}: the readout lacks {}: {readout}",
            u.name
        );
    }
}

/// Shipped swarms planned and played back from their files (every shipped swarm when
/// blessing the pictures).
#[test]
fn shipped_swarms_play_back_from_their_files() {
    let Some(Bench { _turn, mut b, dir }) = bench() else {
        return;
    };
    let mut names: Vec<String> = ALWAYS.iter().map(|n| (*n).to_owned()).collect();
    if std::env::var_os("APFPLAN_BLESS").is_some() {
        names = std::fs::read_dir(root().join("scenarios/swarm"))
            .expect("scenarios/swarm/")
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter_map(|n| n.strip_suffix(".toml").map(str::to_owned))
            .collect();
        names.sort();
        assert!(names.len() >= 6, "{names:?}");
    }
    for name in &names {
        swarm_plays_back(&mut b, dir.path(), name);
    }
}
