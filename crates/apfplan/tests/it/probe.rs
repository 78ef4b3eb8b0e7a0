//! `probe` agrees with the field breakdown of `apf-field`.

use nalgebra::Vector3;

use crate::common::{root, run, shipped};

fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    let a = v.as_array().expect("array");
    Vector3::new(
        a[0].as_f64().expect("number"),
        a[1].as_f64().expect("number"),
        a[2].as_f64().expect("number"),
    )
}

#[test]
fn probe_reports_the_fields_breakdown() {
    let mut files = shipped();
    files.push(root().join("tests/data/all-kinds.toml"));
    let points = [
        (
            Vector3::new(330.0, 440.0, 40.0),
            Vector3::new(1.0, -2.0, 0.5),
        ),
        (Vector3::new(410.0, 90.0, 30.0), Vector3::zeros()),
        (Vector3::new(300.0, 300.0, 50.0), Vector3::zeros()),
        (Vector3::new(0.0, 250.0, 0.0), Vector3::zeros()),
    ];
    for file in &files {
        let sc = apfplan::scenario::load(file).expect("shipped scenarios load");
        let f = file.to_str().expect("utf-8");
        for (p, v) in &points {
            let at = format!("{},{},{}", p.x, p.y, p.z);
            let vel = format!("{},{},{}", v.x, v.y, v.z);
            let r = run(
                &root(),
                &[
                    "probe",
                    f,
                    "--at",
                    &at,
                    "--velocity",
                    &vel,
                    "--json",
                    "--quiet",
                ],
            );
            assert_eq!(r.code, 0, "{}", r.stderr);
            assert!(
                r.stderr.is_empty(),
                "--quiet prints nothing on stderr: {}",
                r.stderr
            );
            let j: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on stdout");
            let b = sc.field().breakdown(p, v).expect("finite input");
            // JSON is printed in the shortest round-trip form; the parser used here is not
            // correctly rounded in the last bit, hence the 1e-12 relative tolerance.
            let same = |a: Vector3<f64>, b: Vector3<f64>| {
                assert!((a - b).norm() <= 1e-12 * (1.0 + b.norm()), "{a} != {b}");
            };
            let same_f = |a: Option<f64>, b: f64| {
                let a = a.expect("number");
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} != {b}");
            };
            same(vec3(&j["attraction_n"]), b.attraction);
            same(vec3(&j["damping_n"]), b.damping);
            same(vec3(&j["total_force_n"]), b.total_force);
            same(vec3(&j["acceleration_mps2"]), b.acceleration);
            let terms = j["terms"].as_array().expect("terms");
            assert_eq!(terms.len(), b.terms.len());
            let mut sum = Vector3::zeros();
            for (t, e) in terms.iter().zip(&b.terms) {
                same(vec3(&t["nearest_point"]), e.proximity.point);
                same_f(t["distance_m"].as_f64(), e.proximity.signed_distance);
                assert_eq!(t["inside"].as_bool(), Some(e.proximity.inside));
                same(vec3(&t["repulsion_n"]), e.force);
                sum += e.force;
            }
            assert!((vec3(&j["repulsion_total_n"]) - sum).norm() <= 1e-12);
            // The total is the sum of its terms (eq. r = (F_y + sum F_c + F_z)/m).
            let total = b.attraction + sum + b.damping;
            assert!((total - b.total_force).norm() <= 1e-9 * (1.0 + total.norm()));
        }
    }
}

/// A point outside `[space]` is answered with a warning naming the space; a point beyond the
/// coordinates' bound is refused (exit 2), never answered with distances that overflow.
#[test]
fn probe_outside_the_space_warns_and_beyond_the_bound_is_refused() {
    let root = crate::common::root();
    let f = "scenarios/paper-example1-b.toml";
    for at in ["330,440,-1", "-0.5,440,40"] {
        let r = crate::common::run(&root, &["probe", f, "--at", at, "--json"]);
        assert_eq!(r.code, 0, "{at}: {}", r.stderr);
        assert!(r.stderr.contains("outside [space]"), "{at}: {}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON");
        assert!(v["total_force_n"][0].is_f64(), "{at}: {}", r.stdout);
    }
    for at in ["1e308,0,0", "0,-2e7,0"] {
        let r = crate::common::run(&root, &["probe", f, "--at", at, "--json"]);
        assert_eq!(r.code, 2, "{at}: {}", r.stderr);
        assert!(r.stderr.contains("within +-1e7"), "{at}: {}", r.stderr);
    }
}
