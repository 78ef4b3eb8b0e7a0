//! Drawing fixtures through every figure, checked by parsing the SVG.

use super::*;
use crate::output::TrackRow;
use crate::scenario::Scenario;
use nalgebra::Vector3;

/// A plan along straight legs through `via`, sampled every second (a drawing fixture: the
/// planner's own output is drawn by the binary's tests).
fn fixture(
    method: planner::Method,
    status: planner::Status,
    via: &[Vector3<f64>],
) -> planner::Plan {
    let mut pts = Vec::new();
    for w in via.windows(2) {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a few hundred"
        )]
        let n = ((w[1] - w[0]).norm() / 5.0).ceil().max(1.0) as usize;
        for i in 0..n {
            pts.push(w[0] + (w[1] - w[0]) * (i as f64 / n as f64));
        }
    }
    pts.push(*via.last().unwrap());
    let samples: Vec<planner::Sample> = pts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let v = if k + 1 < pts.len() {
                pts[k + 1] - p
            } else {
                Vector3::zeros()
            };
            planner::Sample {
                k,
                t: k as f64,
                p: *p,
                v,
                a: Vector3::new(0.1, 0.0, 0.0) * (k as f64 * 0.1).sin(),
                u: Vector3::new(0.05, 0.0, 0.0) * (k as f64 * 0.05).cos(),
            }
        })
        .collect();
    planner::Plan {
        method,
        status,
        reason: "fixture".into(),
        metrics: planner::Metrics {
            steps: samples.len() - 1,
            flight_time_s: (samples.len() - 1) as f64,
            path_length_m: 0.0,
            final_distance_m: 0.0,
            min_clearance_m: 1.0,
            max_speed_mps: 5.0,
            max_accel_mps2: 0.1,
            max_control_mps2: 0.05,
            cost: planner::Cost::default(),
            space_excursion_m: 0.0,
        },
        samples,
        plan_time_ms: 0.0,
        iterations: None,
    }
}

fn scene() -> Scenario {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/all-kinds.toml");
    crate::scenario::load(&path).unwrap()
}

fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::to_owned))
        .collect()
}

#[test]
fn plots_are_well_formed_with_their_series() {
    let sc = scene();
    let s = sc.mission.start;
    let t = sc.mission.target;
    let plans = vec![
        fixture(
            planner::Method::Traditional,
            planner::Status::Stuck,
            &[s, Vector3::new(250.0, 420.0, 30.0)],
        ),
        fixture(
            planner::Method::Improved,
            planner::Status::Arrived,
            &[s, Vector3::new(250.0, 480.0, 30.0), t],
        ),
    ];
    let files = plan_plots(&sc, &plans).unwrap();
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["plan-top.svg", "plan-3d.svg", "profiles.svg"]);
    let rows: Vec<TrackRow> = plans[1]
        .samples
        .iter()
        .map(|x| TrackRow {
            t: x.t,
            reference: [x.p.x, x.p.y, x.p.z],
            position: [x.p.x + 0.5, x.p.y, x.p.z],
            attitude_deg: [0.0; 3],
            error: 0.5,
        })
        .collect();
    let track = track_plots(&sc, &plans[1], &rows).unwrap();
    if let Ok(dir) = std::env::var("APFPLAN_PLOT_DIR") {
        for f in files.iter().chain(&track) {
            std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
        }
    }
    let text = |i: usize| texts(std::str::from_utf8(&files[i].bytes).unwrap()).join("\n");
    let top = text(0);
    for needle in [
        "traditional APF: stuck",
        "improved method: arrived",
        "start (0, 300, 5)",
        "target (600, 600, 40)",
        "x (m)",
        "y (m)",
        "terrain",
        "rotated-building",
        "floating ball (threat zone)",
        "obstacle (footprint)",
    ] {
        assert!(
            top.contains(needle),
            "plan-top.svg lacks `{needle}`:\n{top}"
        );
    }
    let view = text(1);
    for needle in [
        "traditional APF",
        "improved method",
        "obstacles",
        "floating balls",
        "terrain",
        "start",
        "target",
    ] {
        assert!(view.contains(needle), "plan-3d.svg lacks `{needle}`");
    }
    let prof = text(2);
    for needle in [
        "|v| (m/s)",
        "|a| (m/s²)",
        "|u| (m/s²)",
        "t (s)",
        "traditional APF",
        "improved method",
        "bound on |u|: 0.100 m/s²",
    ] {
        assert!(prof.contains(needle), "profiles.svg lacks `{needle}`");
    }
    let tr = texts(std::str::from_utf8(&track[0].bytes).unwrap()).join("\n");
    for needle in [
        "plan (improved method)",
        "flown by the quadrotor",
        "tracking error",
        "error (m)",
        "z (m)",
    ] {
        assert!(tr.contains(needle), "track.svg lacks `{needle}`");
    }
}
