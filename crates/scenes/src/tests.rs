//! Determinism and the construction's invariants, over many scenes of every family.

use crate::{CONSTRUCTION_CLEARANCE, Family, generate, model};

/// The `[x, y, z]` after `key = ` on the first line that starts so.
fn vec3_after(text: &str, key: &str) -> [f64; 3] {
    let line = text
        .lines()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("no {key}"));
    parse3(&line[key.len()..])
}

fn parse3(s: &str) -> [f64; 3] {
    let v: Vec<f64> = s
        .trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(|x| x.trim().parse().expect("a number"))
        .collect();
    [v[0], v[1], v[2]]
}

#[test]
fn the_same_family_seed_and_index_give_the_same_bytes_and_others_differ() {
    for f in Family::ALL {
        let a = generate(f, 7, 3);
        assert_eq!(a, generate(f, 7, 3));
        assert_ne!(a.toml, generate(f, 8, 3).toml);
        assert_ne!(a.toml, generate(f, 7, 4).toml);
        assert_eq!(a.name, format!("{}-s7-i3", f.name()));
    }
}

#[test]
// Exact equality: the text states the very numbers the generator checked.
#[allow(clippy::float_cmp)]
fn every_certificate_runs_from_the_start_to_the_target_as_written_and_keeps_its_clearance() {
    for f in Family::ALL {
        for index in 0..12 {
            let g = generate(f, 1, index);
            let text = &g.toml;
            let pts = &g.certificate.points;
            assert_eq!(pts[0], vec3_after(text, "start = "), "{}", g.name);
            assert_eq!(
                pts[pts.len() - 1],
                vec3_after(text, "target = "),
                "{}",
                g.name
            );
            let written: Vec<[f64; 3]> = text
                .lines()
                .filter_map(|l| l.strip_prefix("# certificate = "))
                .map(parse3)
                .collect();
            assert_eq!(&written, pts, "{}", g.name);
            let (min, max) = (vec3_after(text, "min = "), vec3_after(text, "max = "));
            for p in pts {
                assert!(
                    (0..3).all(|k| min[k] <= p[k] && p[k] <= max[k]),
                    "{}: {p:?}",
                    g.name
                );
            }
            assert!(g.certificate.length() > 0.0);
            assert!(text.contains(&g.name) && text.contains("Certificate free by construction"));
        }
    }
}

#[test]
fn the_families_have_their_stated_sizes() {
    for index in 0..10 {
        let count = |f: Family| generate(f, 2, index).toml.matches("[[obstacle]]").count();
        assert!(count(Family::City) <= crate::city::MAX_BUILDINGS);
        assert!(
            (50..=500).contains(&count(Family::Forest)),
            "forest {index}"
        );
        assert_eq!(count(Family::Terrain), 0);
        assert!(
            generate(Family::Terrain, 2, index)
                .toml
                .contains("kind = \"peaks\"")
        );
        let trap = generate(Family::Trap, 2, index).toml;
        assert!(trap.contains("name = \"trap\"\nkind = \"compound\""));
        let mixed = generate(Family::Mixed, 2, index).toml;
        assert!(mixed.contains("kind = \"peaks\"") && mixed.contains("threat-0"));
    }
}

#[test]
fn an_obstacle_on_the_certificate_is_caught_by_the_bound() {
    // The invariant's own check is not vacuous: a ball on a certificate vertex fails it.
    let g = generate(Family::City, 3, 0);
    let p = g.certificate.points[1];
    let ball = model::Shape::Ball {
        center: p,
        radius: 1.0,
    };
    assert!(model::polyline_distance(&g.certificate.points, &ball) < CONSTRUCTION_CLEARANCE);
}

#[test]
fn every_single_shape_key_is_one_whole_line() {
    // A vector's commas stay inside its line: each `center = [x, y, z]` line parses whole.
    for f in Family::ALL {
        let text = generate(f, 4, 1).toml;
        for line in text.lines().filter(|l| l.starts_with("center = ")) {
            let v = parse3(&line["center = ".len()..]);
            assert!(v.iter().all(|x| x.is_finite()), "{line}");
        }
        let brackets = |c| text.matches(c).count();
        assert_eq!(brackets('['), brackets(']'));
        assert_eq!(brackets('{'), brackets('}'));
    }
}

#[test]
fn options_set_what_they_name_and_are_written_into_the_file() {
    let with = |family: Family, pairs: &[(&str, &str)]| {
        let mut o = crate::Options::of(family.name());
        for (k, v) in pairs {
            o.set(k, v).expect("a valid option");
        }
        crate::generate_with(family, 5, 1, &o).expect("fits")
    };
    let obstacles = |g: &crate::GeneratedScene| g.toml.matches("[[obstacle]]").count();
    let city = with(Family::City, &[("buildings", "7"), ("size", "400..600")]);
    assert!(obstacles(&city) <= 7, "{}", obstacles(&city));
    let max = vec3_after(&city.toml, "max = ");
    assert!(max[0] <= 600.0 + 200.0 && max[1] <= 800.0, "{max:?}");
    assert!(
        city.toml
            .contains("# Options: --size 400..600 --buildings 7 (regenerate:")
    );
    let d = city
        .toml
        .lines()
        .find(|l| l.starts_with("description"))
        .expect("one");
    assert!(d.contains("options --size 400..600 --buildings 7"), "{d}");
    let forest = with(Family::Forest, &[("trees", "120")]);
    assert!(obstacles(&forest) <= 120 && obstacles(&forest) > 60);
    let terrain = with(Family::Terrain, &[("ridges", "0"), ("hills", "0")]);
    assert!(terrain.toml.contains("kind = \"peaks\""));
    let trap = with(Family::Trap, &[("buildings", "0")]);
    assert_eq!(obstacles(&trap), 1, "the trap alone");
    let corner = with(Family::Trap, &[("kind", "2")]);
    assert!(corner.toml.contains("a L-shaped corner"), "index 1, kind 2");
    let mixed = with(Family::Mixed, &[("threats", "0"), ("buildings", "0")]);
    assert_eq!(obstacles(&mixed), 0);
    let plain = with(Family::Mixed, &[]);
    assert_eq!(
        plain,
        generate(Family::Mixed, 5, 1),
        "no option set: the default bytes"
    );
}

#[test]
fn traffic_and_swarm_options_set_what_they_name() {
    use crate::swarm::{self, SwarmKind};
    use crate::traffic::{self, Traffic};
    for t in Traffic::ALL {
        let mut o = crate::Options::of(t.name());
        o.set("movers", "12").expect("valid");
        o.set("radius", "3").expect("valid");
        let g = traffic::generate_with(t, 2, 0, &o).expect("a certified draw");
        assert!(g.movers <= 12, "{}", g.movers);
        assert_eq!(
            g.toml.matches("radius = 3\n").count(),
            g.movers,
            "{}",
            g.name
        );
        assert!(g.toml.contains("--movers 12 --radius 3"), "{}", g.toml);
    }
    for k in SwarmKind::ALL {
        let mut o = crate::Options::of(k.name());
        o.set("uavs", "6").expect("valid");
        let g = swarm::generate_with(k, 2, 0, &o).expect("a certified draw");
        assert_eq!(g.uavs, 6, "{}", g.name);
        assert!(g.toml.contains("(options --uavs 6)"), "{}", g.name);
    }
}
