//! The binary on every shipped scenario (and the all-kinds test scene): exit 0, the summary
//! JSON of docs/formats.md section 3.1 with the right types, the CSVs of section 4, well-formed
//! SVG plots with the expected series.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::common::{root, run, shipped};

/// Every scene the binary must plan: the shipped scenarios and the all-kinds test scene.
fn scenes() -> Vec<PathBuf> {
    let mut v = shipped();
    assert!(!v.is_empty(), "no shipped scenario");
    v.push(root().join("tests/data/all-kinds.toml"));
    v
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number: {v}"))
}

/// The summary JSON has every field of docs/formats.md section 3.1 with its type.
fn check_summary(j: &Value, name: &str, methods: &[&str]) {
    assert_eq!(j["scenario"].as_str(), Some(name));
    let runs = j["runs"].as_array().expect("runs is an array");
    let got: Vec<&str> = runs
        .iter()
        .map(|r| r["method"].as_str().expect("method"))
        .collect();
    assert_eq!(got, methods);
    for r in runs {
        let status = r["status"].as_str().expect("status is a string");
        assert!(
            ["arrived", "stuck", "max_steps", "collided", "left_space"].contains(&status),
            "status {status}"
        );
        assert!(r["steps"].is_u64(), "steps is an integer");
        for key in [
            "flight_time_s",
            "path_length_m",
            "final_distance_m",
            "max_speed_mps",
            "max_accel_mps2",
            "max_control_mps2",
            "space_excursion_m",
            "plan_time_ms",
        ] {
            assert!(num(r, key).is_finite() && num(r, key) >= 0.0, "{key}");
        }
        assert!(
            r["min_clearance_m"].is_f64() || r["min_clearance_m"].is_null(),
            "min_clearance_m"
        );
        let c = &r["cost"];
        let (t, d, a) = (num(c, "total"), num(c, "distance"), num(c, "accel"));
        assert!(
            (t - (d + a)).abs() <= 1e-9 * (1.0 + t.abs()),
            "total = distance + accel"
        );
        assert!(r["reason"].is_string());
        if r["method"] == "improved" {
            assert!(r["iterations"]["horizon"].is_u64());
        }
    }
}

/// `<method>.csv`: the header and one row per sample `k = 0..=steps`, `t = k dt`; returns the
/// rows.
fn check_plan_csv(path: &Path, steps: u64, dt: f64) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(apfplan::output::PLAN_CSV_HEADER));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(
        rows.len() as u64,
        steps + 1,
        "{}: one row per step and the start",
        path.display()
    );
    let mut table = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        let f: Vec<f64> = row.split(',').map(|x| x.parse().expect("number")).collect();
        assert_eq!(f.len(), 14);
        assert!(f.iter().all(|x| x.is_finite()));
        assert!((f[0] - k as f64).abs() < 0.5, "k column");
        let t = k as f64 * dt;
        if k + 1 < rows.len() {
            assert!(
                (f[1] - t).abs() <= 1e-9 * (1.0 + t),
                "{}: t = {} at k = {k}",
                path.display(),
                f[1]
            );
        } else {
            // The last sample may end inside the last step (the arrival point on its segment).
            assert!(
                f[1] > t - dt && f[1] <= t + 1e-9,
                "{}: last t = {}",
                path.display(),
                f[1]
            );
        }
        table.push(f);
    }
    table
}

/// Stroke colour of the traditional plan's lines in the plots.
const TRADITIONAL: &str = "#D62728";
/// Stroke colour of the improved plan's lines.
const IMPROVED: &str = "#1F77B4";
/// Stroke colour of the flown path.
const FLOWN: &str = "#2CA02C";

/// A well-formed SVG whose text holds every needle and that has a line series (a polyline of
/// at least three points) in each of the `series` colours.
fn check_svg(path: &Path, needles: &[&str], series: &[&str]) {
    let text = std::fs::read_to_string(path).expect("svg");
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not well-formed XML: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let all: String = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text())
        .collect::<Vec<_>>()
        .join("\n");
    for n in needles {
        assert!(all.contains(n), "{} lacks `{n}`", path.display());
    }
    for colour in series {
        let found = doc.descendants().any(|n| {
            n.has_tag_name("polyline")
                && n.attribute("stroke")
                    .is_some_and(|c| c.eq_ignore_ascii_case(colour))
                && n.attribute("points")
                    .is_some_and(|p| p.split_whitespace().count() >= 3)
        });
        assert!(found, "{} has no line series in {colour}", path.display());
    }
}

/// The colour of the first plan of a summary that stops short, if any.
fn stuck_colour(summary: &Value) -> Option<&'static str> {
    summary["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .find(|r| r["status"] != "arrived")
        .map(|r| {
            if r["method"] == "traditional" {
                TRADITIONAL
            } else {
                IMPROVED
            }
        })
}

/// Properties of a drawn top view read from the SVG, and the number of circles checked:
/// * every text's anchor inside the view box, grown by half its estimated width (0.4 em a
///   character) where it is centred and not rotated;
/// * every circular footprint (a polygon of 64 vertices) as wide as high to 3% and 1.5 px of
///   rounding (equal scales on x and y);
/// * a stuck plan's marker (a filled polygon in its colour) drawn after its path.
fn check_top_view(path: &Path, stuck_colour: Option<&str>) -> usize {
    let text = std::fs::read_to_string(path).expect("svg");
    let doc = roxmltree::Document::parse(&text).expect("well-formed SVG");
    let svg = doc.root_element();
    let dim = |k: &str| -> f64 { svg.attribute(k).expect(k).parse().expect("number") };
    let (w, h) = (dim("width"), dim("height"));
    let attr = |n: roxmltree::Node, k: &str| -> f64 {
        n.attribute(k).and_then(|v| v.parse().ok()).unwrap_or(0.0)
    };
    for t in doc.descendants().filter(|n| n.has_tag_name("text")) {
        let (x, y) = (attr(t, "x"), attr(t, "y"));
        let chars = t.text().map_or(0, |s| s.trim().chars().count()) as f64;
        // A rotated text runs up the page: only its anchor is checked.
        let rotated = t.attribute("transform").is_some();
        let half = if t.attribute("text-anchor") == Some("middle") && !rotated {
            0.2 * attr(t, "font-size") * chars
        } else {
            0.0
        };
        assert!(
            x - half >= 0.0 && x + half <= w && (0.0..=h).contains(&y),
            "{}: text {:?} at ({x}, {y}) outside {w} x {h}",
            path.display(),
            t.text()
        );
    }
    let mut circles = 0;
    for poly in doc.descendants().filter(|n| n.has_tag_name("polygon")) {
        let pts: Vec<(f64, f64)> = poly
            .attribute("points")
            .unwrap_or("")
            .split_whitespace()
            .filter_map(|p| p.split_once(','))
            .filter_map(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
            .collect();
        if pts.len() == 64 {
            let span = |f: fn(&(f64, f64)) -> f64| {
                let v = pts.iter().map(f);
                v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
            };
            let (dx, dy) = (span(|p| p.0), span(|p| p.1));
            if dx >= 10.0 {
                circles += 1;
                assert!(
                    (dx - dy).abs() <= 1.5 + 0.03 * dx.max(dy),
                    "{}: a circle drawn {dx} x {dy} px",
                    path.display()
                );
            }
        }
    }
    if let Some(c) = stuck_colour {
        let nodes: Vec<roxmltree::Node> = doc.descendants().collect();
        let is = |n: &roxmltree::Node, tag: &str, k: &str| {
            n.has_tag_name(tag) && n.attribute(k).is_some_and(|v| v.eq_ignore_ascii_case(c))
        };
        let last_line = nodes.iter().rposition(|n| is(n, "polyline", "stroke"));
        let last_marker = nodes.iter().rposition(|n| is(n, "polygon", "fill"));
        assert!(
            last_line.is_some() && last_marker > last_line,
            "{}: the stuck marker in {c} is not drawn after its path",
            path.display()
        );
    }
    circles
}

/// J of docs/method.md section 3 from the CSV rows: `alpha/2 sum |dp|^2` and `beta/2 sum |a|^2`
/// over the applied steps (every row but the last) equal the summary's `cost` parts.
fn check_cost(run: &Value, rows: &[Vec<f64>], alpha: f64, beta: f64, m: &str) {
    let sq = |r: &[f64], i: usize| r[i] * r[i] + r[i + 1] * r[i + 1] + r[i + 2] * r[i + 2];
    let distance: f64 = rows
        .windows(2)
        .map(|w| {
            let d: Vec<f64> = (2..5).map(|i| w[1][i] - w[0][i]).collect();
            0.5 * alpha * sq(&d, 0)
        })
        .sum();
    let accel: f64 = rows[..rows.len() - 1]
        .iter()
        .map(|r| 0.5 * beta * sq(r, 8))
        .sum();
    let cost = &run["cost"];
    for (key, value) in [("distance", distance), ("accel", accel)] {
        let reported = num(cost, key);
        assert!(
            (value - reported).abs() <= 1e-6 * (1.0 + reported.abs()),
            "{m}: cost.{key} {reported} vs {value} from the rows"
        );
    }
}

fn no_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).expect("out dir").flatten() {
        let p = e.path();
        assert!(
            p.extension().is_none_or(|x| x != "tmp"),
            "temporary file left: {}",
            p.display()
        );
    }
}

#[test]
fn plan_on_every_shipped_scenario() {
    for file in scenes() {
        let sc = apfplan::scenario::load(&file).expect("loads");
        let out = tempfile::tempdir().expect("tempdir");
        let dir = out.path().join("o");
        let r = run(
            &root(),
            &[
                "plan",
                file.to_str().expect("utf-8"),
                "--out",
                dir.to_str().expect("utf-8"),
                "--json",
            ],
        );
        assert_eq!(r.code, 0, "{}: {}", file.display(), r.stderr);
        let stdout: Value = serde_json::from_str(&r.stdout).expect("only JSON on stdout");
        let file_json: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"),
        )
        .expect("summary.json is JSON");
        assert_eq!(stdout, file_json, "stdout and summary.json agree");
        check_summary(&stdout, &sc.name, &["traditional", "improved"]);
        for (i, m) in ["traditional", "improved"].iter().enumerate() {
            let run = &stdout["runs"][i];
            let steps = run["steps"].as_u64().expect("steps");
            let rows = check_plan_csv(&dir.join(format!("{m}.csv")), steps, sc.planner.dt);
            // The CSV carries the plan the summary describes: its path length and largest
            // |u| recomputed from the rows agree with the summary's figures.
            let length: f64 = rows
                .windows(2)
                .map(|w| {
                    ((w[1][2] - w[0][2]).powi(2)
                        + (w[1][3] - w[0][3]).powi(2)
                        + (w[1][4] - w[0][4]).powi(2))
                    .sqrt()
                })
                .sum();
            let summary_length = num(run, "path_length_m");
            assert!(
                (length - summary_length).abs() <= 1e-6 * (1.0 + summary_length),
                "{m}: {length} vs {summary_length}"
            );
            check_cost(run, &rows, sc.planner.alpha, sc.planner.beta, m);
            let u_max = rows
                .iter()
                .map(|r| (r[11] * r[11] + r[12] * r[12] + r[13] * r[13]).sqrt())
                .fold(0.0, f64::max);
            assert!(
                (u_max - num(run, "max_control_mps2")).abs() <= 1e-9,
                "{m}: max |u|"
            );
            if sc.vehicle.control_bound == planner::ControlBound::Ball {
                assert!(
                    u_max <= sc.vehicle.u_max * (1.0 + 1e-9),
                    "{m}: |u| <= u_max"
                );
            }
        }
        check_svg(
            &dir.join("plan-top.svg"),
            &[
                "traditional APF",
                "improved method",
                "start (",
                "target (",
                "x (m)",
                "y (m)",
            ],
            &[TRADITIONAL, IMPROVED],
        );
        check_top_view(&dir.join("plan-top.svg"), stuck_colour(&stdout));
        check_svg(
            &dir.join("plan-3d.svg"),
            &["traditional APF", "improved method", "start", "target"],
            &[TRADITIONAL, IMPROVED],
        );
        check_svg(
            &dir.join("profiles.svg"),
            &[
                "|v| (m/s)",
                "|a| (m/s²)",
                "|u| (m/s²)",
                "t (s)",
                "traditional APF",
                "improved method",
                "bound on |u|",
            ],
            &[TRADITIONAL, IMPROVED],
        );
        no_temp_files(&dir);
    }
}

/// `C1` of `check --json`: the bound of the zones at rest; with moving obstacles, of their
/// zones swept over the plans' times (at least the one at rest), and the report says what it
/// covers.
fn check_c1(sc: &apfplan::scenario::Scenario, j: &Value, stderr: &str) {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
    let c1 = num(&j["theorem"], "c1_n");
    let at_rest = planner::theorem::repulsion_bound(sc.field());
    if apfplan::timed::movers(sc).is_empty() {
        assert!(close(c1, at_rest));
        assert!(j.get("moving").is_none(), "{}", sc.name);
        return;
    }
    let horizon = f64::from(u32::try_from(sc.planner.max_steps).expect("steps")) * sc.planner.dt;
    let swept = apfplan::timed::swept_field(sc, 0.0, horizon, None).expect("swept");
    assert!(close(c1, planner::theorem::repulsion_bound(&swept.field)));
    assert!(c1 >= at_rest - 1e-12, "{}", sc.name);
    assert!(close(num(&j["moving"], "c1_at_rest_n"), at_rest));
    assert!(stderr.contains("moving obstacles: "), "{stderr}");
}

#[test]
fn check_reports_the_theorem_for_every_shipped_scenario() {
    for file in scenes() {
        let sc = apfplan::scenario::load(&file).expect("loads");
        let r = run(&root(), &["check", file.to_str().expect("utf-8"), "--json"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(
            r.stderr.contains("appendix theorem"),
            "the human report goes to stderr"
        );
        let j: Value = serde_json::from_str(&r.stdout).expect("JSON");
        assert_eq!(j["scenario"].as_str(), Some(sc.name.as_str()));
        assert_eq!(j["valid"].as_bool(), Some(true));
        let t = &j["theorem"];
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + b.abs());
        check_c1(&sc, &j, &r.stderr);
        assert!(
            num(t, "c1_n") <= sc.field().repulsion_sum() + 1e-12,
            "C1 <= sum eps_i l_i"
        );
        assert!(close(num(t, "c2_n"), sc.field().attraction_bound()));
        for key in [
            "discrete_condition",
            "initial_speed_ok",
            "speed_condition",
            "accel_condition",
            "bounds_guaranteed",
        ] {
            assert!(t[key].is_boolean(), "{key}");
        }
        // The figures are the formulas of docs/method.md section 7 on the reported inputs.
        let (m, mu, c) = (
            num(t, "mass_kg"),
            num(t, "damping_ns_per_m"),
            num(t, "c1_n") + num(t, "c2_n"),
        );
        let (u, vm, am) = (
            num(t, "u_bound_mps2"),
            num(t, "v_max_mps"),
            num(t, "a_max_mps2"),
        );
        assert!(close(num(t, "speed_bound_mps"), (c + m * u) / mu));
        // The largest admissible u_max: the formula's value when every hypothesis can hold
        // at it, otherwise null with the reason, which the text prints after "none: ".
        let formula = (mu * vm - c).min(m * am - c - mu * vm) / m;
        if let Some(u) = t["largest_u_max_mps2"].as_f64() {
            assert!(close(u, formula));
            assert!(u >= 0.0, "{}: {u}", sc.name);
            assert!(t["largest_u_max_reason"].is_null(), "{}", sc.name);
        } else {
            assert!(t["largest_u_max_mps2"].is_null(), "{}", sc.name);
            let why = t["largest_u_max_reason"].as_str().expect("a reason");
            assert!(
                r.stderr
                    .contains(&format!("largest admissible u_max             none: {why}")),
                "{}",
                r.stderr
            );
            // The reason names the hypothesis that fails.
            let expected = if formula < 0.0 {
                "fails even with u_max = 0"
            } else if mu * num(t, "dt_s") > m {
                "the discrete condition fails whatever u_max is"
            } else {
                "|v(0)| = "
            };
            assert!(why.contains(expected), "{}: {why}", sc.name);
        }
        assert_eq!(
            t["discrete_condition"].as_bool(),
            Some(mu * num(t, "dt_s") <= m)
        );
        // The bound on |u| the settings enforce: u_max for the ball, sqrt(3) u_max for a box.
        let settings = sc.settings();
        let per_norm = match settings.control_bound {
            planner::ControlBound::Ball => 1.0,
            _ => 3f64.sqrt(),
        };
        assert!(close(u, per_norm * settings.u_max));
        let v = num(t, "speed_bound_mps");
        assert!(close(num(t, "accel_bound_mps2"), (c + mu * v) / m + u));
        let flag = |k: &str| t[k].as_bool().expect("a boolean");
        assert_eq!(
            flag("bounds_guaranteed"),
            flag("discrete_condition")
                && flag("initial_speed_ok")
                && flag("speed_condition")
                && flag("accel_condition")
        );
        // The shipped paper scenarios are chosen so that the theorem applies to them.
        if sc.name.starts_with("paper-") {
            assert!(flag("bounds_guaranteed"), "{}", sc.name);
        }
    }
}

#[test]
fn plan_without_a_scenario_plans_the_default_into_out_name() {
    let cwd = tempfile::tempdir().expect("tempdir");
    let r = run(cwd.path(), &["plan", "--method", "traditional", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // stderr is not a terminal here: no progress bar, no control characters, only the table.
    assert!(
        !r.stderr.contains('\r') && !r.stderr.contains('\u{1b}'),
        "{:?}",
        r.stderr
    );
    assert!(r.stderr.contains("traditional  stuck"), "{}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout).expect("JSON");
    check_summary(&j, "paper-example1-b", &["traditional"]);
    let dir = cwd.path().join("out/paper-example1-b");
    assert!(dir.join("summary.json").is_file());
    assert!(dir.join("traditional.csv").is_file());
    assert!(!dir.join("improved.csv").exists());
}

#[test]
fn an_unwritable_output_folder_exits_1_and_writes_nothing() {
    let cwd = tempfile::tempdir().expect("tempdir");
    std::fs::write(cwd.path().join("file"), "not a folder").expect("write");
    let r = run(
        cwd.path(),
        &[
            "plan",
            "--method",
            "traditional",
            "--out",
            "file/sub",
            "--quiet",
        ],
    );
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr
            .starts_with("error: cannot create the output folder"),
        "{}",
        r.stderr
    );
    assert!(
        r.stderr.contains("caused by:"),
        "the cause chain is printed: {}",
        r.stderr
    );
}

#[test]
fn track_flies_the_improved_plan() {
    let file = root().join("scenarios/paper-example1-a.toml");
    let out = tempfile::tempdir().expect("tempdir");
    let dir = out.path().join("t");
    let r = run(
        &root(),
        &[
            "track",
            file.to_str().expect("utf-8"),
            "--out",
            dir.to_str().expect("utf-8"),
            "--json",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: Value = serde_json::from_str(&r.stdout).expect("JSON");
    check_summary(&j, "paper-example1-a", &["improved"]);
    let t = &j["tracking"];
    assert!(num(t, "max_error_m") >= num(t, "rms_error_m") && num(t, "rms_error_m") >= 0.0);
    let text = std::fs::read_to_string(dir.join("track.csv")).expect("track.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(apfplan::output::TRACK_CSV_HEADER));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .collect();
    assert!(rows.len() > 2);
    assert!(
        rows.iter()
            .all(|r| r.len() == 11 && r.iter().all(|x| x.is_finite()))
    );
    let max_err = rows.iter().map(|r| r[10]).fold(0.0, f64::max);
    assert!(
        max_err <= num(t, "max_error_m") + 1e-9,
        "sampled errors are within the maximum"
    );
    check_svg(
        &dir.join("track.svg"),
        &[
            "plan (improved method)",
            "flown by the quadrotor",
            "tracking error",
            "error (m)",
        ],
        &[IMPROVED, FLOWN],
    );
    assert!(
        check_top_view(&dir.join("track.svg"), None) > 0,
        "the trees of example 1 are drawn as circles"
    );
    check_plan_csv(
        &dir.join("improved.csv"),
        j["runs"][0]["steps"].as_u64().expect("steps"),
        1.0,
    );
}

/// On a space wider than deep (800 m by 600 m), `track.svg`'s top view keeps equal scales: the
/// trees stay circles.
#[test]
fn track_draws_a_wide_space_to_scale() {
    let text =
        std::fs::read_to_string(root().join("scenarios/paper-example1-a.toml")).expect("scenario");
    let wide = text.replacen(
        "max = [600.0, 600.0, 100.0]",
        "max = [800.0, 600.0, 100.0]",
        1,
    );
    assert_ne!(wide, text, "the space of example 1 is 600 m by 600 m");
    let out = tempfile::tempdir().expect("tempdir");
    let file = out.path().join("wide.toml");
    std::fs::write(&file, wide).expect("write");
    let dir = out.path().join("t");
    let r = run(
        &root(),
        &[
            "track",
            file.to_str().expect("utf-8"),
            "--out",
            dir.to_str().expect("utf-8"),
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(check_top_view(&dir.join("track.svg"), None) > 0);
    check_top_view(&dir.join("plan-top.svg"), None);
}
