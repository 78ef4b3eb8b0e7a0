//! Every generated certificate checked independently of the generator: the file is loaded by
//! the real loader (`apfplan::scenario`), the certificate is read back from the file's
//! comments, and it is proven with the loaded field's own queries (`segment_is_clear`,
//! `segment_is_clear_moving`), never with the `scenes` crate's code.
//!
//! * A static scene: the polyline runs from the start to the target inside the space and
//!   every segment keeps the stated clearance.
//! * A traffic scene: the space-time path starts at the start at 0 s, ends at the target
//!   within `[fly] max_time`, never flies faster than it states, and every leg keeps the
//!   stated clearance from every mover at its true pose at each time and from every building.
//! * A swarm: the schedule names every UAV once; each path runs from its UAV's start to its
//!   target inside the space keeping the stated clearance from the field; while it flies,
//!   every other UAV waits at its start (later in the order) or its target (earlier), and
//!   the path and every two waiting UAVs keep the stated distance, at least the separation.
//!
//! Over many seeds and indices, with option values drawn across their whole ranges (a
//! property test with few cases, so that it stays quick in a debug build).

use std::path::PathBuf;

use apfplan::scenario::{self, Scenario, Source};
use nalgebra::Vector3;
use proptest::prelude::*;
use scenes::options::{Options, Spec};
use scenes::swarm::SwarmKind;
use scenes::traffic::Traffic;
use scenes::{Family, OptionError};

use crate::families::proven;

fn load(name: &str, toml: &str) -> Scenario {
    scenario::from_source(Source {
        file: format!("{name}.toml"),
        dir: PathBuf::from("."),
        text: toml.to_owned(),
    })
    .unwrap_or_else(|e| panic!("{name}: {e}\n{toml}"))
}

/// The numbers of a `[a, b, ...]` list.
fn numbers(s: &str) -> Vec<f64> {
    s.trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .map(|x| {
            x.trim()
                .parse()
                .unwrap_or_else(|_| panic!("a number: {x:?}"))
        })
        .collect()
}

/// The value after `prefix` on every comment line that starts with it.
fn comments<'a>(text: &'a str, prefix: &'a str) -> impl Iterator<Item = &'a str> + 'a {
    text.lines().filter_map(move |l| l.strip_prefix(prefix))
}

/// The number just before `unit` after the first `after` in `text`: `at least 5.000 m` ->
/// 5.0.
fn stated(text: &str, after: &str, unit: &str) -> f64 {
    let rest = &text[text.find(after).unwrap_or_else(|| panic!("no {after:?}")) + after.len()..];
    let end = rest.find(unit).expect("the unit");
    rest[..end].trim().parse().expect("a stated number")
}

fn v(p: &[f64]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

/// The distance from `p` to the segment `a -> b`.
fn to_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let s = if d.norm_squared() > 0.0 {
        ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * s)).norm()
}

/// Checks a static scene's polyline certificate against the loaded field.
fn check_static(name: &str, toml: &str) {
    let sc = load(name, toml);
    let pts: Vec<Vector3<f64>> = comments(toml, "# certificate = ")
        .map(|s| v(&numbers(s)))
        .collect();
    let clearance = stated(toml, "with a clearance of at least", " m");
    assert!(pts.len() >= 2, "{name}: no certificate");
    assert_eq!(pts[0], sc.mission.start, "{name}");
    assert_eq!(pts[pts.len() - 1], sc.mission.target, "{name}");
    for p in &pts {
        assert!(sc.space.contains(p), "{name}: {p:?} outside the space");
    }
    for w in pts.windows(2) {
        assert!(
            proven(sc.field(), w[0], w[1], clearance, 8),
            "{name}: {:?} -> {:?} not proven {clearance} m clear",
            w[0],
            w[1]
        );
    }
}

/// Whether the flight `a` at `t0` -> `b` at `t1` is proven clear at `margin` in the moving
/// world, halving it in time and space (to depth 8) where a proof does not fit the query
/// budget.
fn proven_moving(
    field: &apf_field::Field,
    (a, t0): (Vector3<f64>, f64),
    (b, t1): (Vector3<f64>, f64),
    margin: f64,
    depth: u32,
) -> bool {
    if field
        .segment_is_clear_moving(&a, &b, t0, t1, margin, 0.05)
        .expect("a finite flight")
    {
        return true;
    }
    let m = ((a + b) / 2.0, f64::midpoint(t0, t1));
    depth > 0
        && proven_moving(field, (a, t0), m, margin, depth - 1)
        && proven_moving(field, m, (b, t1), margin, depth - 1)
}

/// Checks a traffic scene's space-time certificate against the loaded moving field.
fn check_traffic(name: &str, toml: &str) {
    let sc = load(name, toml);
    let path: Vec<(Vector3<f64>, f64)> = comments(toml, "# certificate = ")
        .map(|s| {
            let n = numbers(s);
            assert_eq!(n.len(), 4, "{name}: [t, x, y, z]");
            (v(&n[1..]), n[0])
        })
        .collect();
    let clearance = stated(toml, "keeping at least", " m from every mover");
    let speed = stated(toml, "(s, m; in the comments) at most", " m/s");
    assert!(path.len() >= 2, "{name}: no certificate");
    assert_eq!(path[0], (sc.mission.start, 0.0), "{name}");
    let (end, t_end) = path[path.len() - 1];
    assert_eq!(end, sc.mission.target, "{name}");
    assert!(t_end <= sc.fly.max_time, "{name}: lands at {t_end} s");
    assert!(speed <= sc.vehicle.v_max, "{name}: {speed} m/s");
    let motions = sc.obstacles.iter().map(|o| o.motion.clone()).collect();
    let field = sc
        .field()
        .clone()
        .with_motions(motions)
        .expect("the moving field");
    for w in path.windows(2) {
        let ((a, t0), (b, t1)) = (w[0], w[1]);
        assert!(sc.space.contains(&a) && sc.space.contains(&b), "{name}");
        assert!(t1 > t0, "{name}: time runs backwards at {t0} s");
        assert!(
            (b - a).norm() <= speed * (t1 - t0) + 1e-9,
            "{name}: faster than {speed} m/s from {t0} s"
        );
        assert!(
            proven_moving(&field, w[0], w[1], clearance, 8),
            "{name}: the leg from {t0} s to {t1} s not proven {clearance} m clear"
        );
    }
}

/// Checks a swarm's sequential schedule against the loaded field and the loaded UAVs.
fn check_swarm(name: &str, toml: &str) {
    let sc = load(name, toml);
    let swarm = sc.swarm.as_ref().expect("a swarm");
    let uavs = &swarm.uavs;
    let index = |n: &str| {
        uavs.iter()
            .position(|u| u.name == n)
            .unwrap_or_else(|| panic!("{name}: no UAV {n}"))
    };
    let line = comments(toml, "# schedule = ").next().expect("a schedule");
    let order: Vec<usize> = line
        .trim_matches(|c| c == '[' || c == ']')
        .split(',')
        .map(|s| index(s.trim().trim_matches('"')))
        .collect();
    let mut sorted = order.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        (0..uavs.len()).collect::<Vec<_>>(),
        "{name}: every UAV once"
    );
    let mut paths = vec![Vec::new(); uavs.len()];
    for l in comments(toml, "# certificate ") {
        let (who, rest) = l.split_once(" = ").expect("uNN = [...]");
        paths[index(who)] = rest
            .trim()
            .trim_start_matches("[[")
            .trim_end_matches("]]")
            .split("], [")
            .map(|p| v(&numbers(p)))
            .collect::<Vec<_>>();
    }
    let clearance = stated(toml, "every path keeps at least", " m");
    let apart = stated(toml, "and at least", " m (more than the separation)");
    assert!(apart >= swarm.separation, "{name}");
    for (m, &i) in order.iter().enumerate() {
        let path = &paths[i];
        assert!(path.len() >= 2, "{name}: no path for {}", uavs[i].name);
        assert_eq!(path[0], uavs[i].mission.start, "{name}");
        assert_eq!(path[path.len() - 1], uavs[i].mission.target, "{name}");
        let waiting: Vec<Vector3<f64>> = order[m + 1..]
            .iter()
            .map(|&j| uavs[j].mission.start)
            .chain(order[..m].iter().map(|&j| uavs[j].mission.target))
            .collect();
        for w in path.windows(2) {
            assert!(
                sc.space.contains(&w[0]) && sc.space.contains(&w[1]),
                "{name}"
            );
            assert!(
                proven(sc.field(), w[0], w[1], clearance, 8),
                "{name}: {} {:?} -> {:?} not proven {clearance} m clear",
                uavs[i].name,
                w[0],
                w[1]
            );
            for p in &waiting {
                let d = to_segment(p, &w[0], &w[1]);
                assert!(
                    d >= apart,
                    "{name}: {} passes {d} m from {p:?}",
                    uavs[i].name
                );
            }
        }
        for (k, p) in waiting.iter().enumerate() {
            for q in &waiting[k + 1..] {
                assert!((p - q).norm() >= apart, "{name}: {p:?} {q:?}");
            }
        }
    }
}

/// A family's name, its options drawn from `(choice, fraction)`: the option `choice` (none
/// past the last) set to the value at `fraction` of its range, rounded for a count.
fn options(family: &str, choice: usize, fraction: f64) -> Options {
    let mut o = Options::of(family);
    if let Some(s) = o.specs().get(choice).copied() {
        o.set(s.name, &value(&s, fraction))
            .expect("a value in range");
    }
    o
}

fn value(s: &Spec, fraction: f64) -> String {
    let x = s.allowed.0 + fraction * (s.allowed.1 - s.allowed.0);
    if s.integer {
        format!("{}", x.round())
    } else {
        format!("{x}")
    }
}

/// The generator's `Ok`, or `None` for a documented refusal (no draw fits those options).
fn fits<T>(r: Result<T, OptionError>) -> Option<T> {
    match r {
        Ok(t) => Some(t),
        Err(e @ OptionError::NoFit { .. }) => {
            eprintln!("refused: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn default_traffic_and_swarm_certificates_hold_on_the_loaded_world() {
    for t in Traffic::ALL {
        for index in 0..2 {
            let g = scenes::traffic::generate(t, 2026, index);
            check_traffic(&g.name, &g.toml);
        }
    }
    for k in SwarmKind::ALL {
        for index in 0..2 {
            let g = scenes::swarm::generate(k, 2026, index);
            check_swarm(&g.name, &g.toml);
        }
    }
}

/// The message of the panic `f` raises; fails when it raises none.
fn refusal(f: impl FnOnce() + std::panic::UnwindSafe) -> String {
    let e = std::panic::catch_unwind(f).expect_err("the check refuses it");
    e.downcast_ref::<String>().cloned().unwrap_or_default()
}

/// The `[x, y, z]` after `key = ` on the first line after `name = "<obstacle>"`.
fn key_of(toml: &str, obstacle: &str, key: &str) -> Vec<f64> {
    let from = toml
        .find(&format!("name = \"{obstacle}\""))
        .expect("the obstacle");
    let line = toml[from..]
        .lines()
        .find_map(|l| l.strip_prefix(&format!("{key} = ")))
        .expect("the key");
    let list = &line[line.find('[').expect("[")..=line.find(']').expect("]")];
    numbers(list)
}

#[test]
fn the_checks_refuse_a_certificate_through_an_obstacle_or_a_mover() {
    // A U-shaped trap: the straight line from the start to the target runs through its back
    // wall.
    let g = scenes::generate(Family::Trap, 1, 0);
    let pts: Vec<&str> = g
        .toml
        .lines()
        .filter(|l| l.starts_with("# certificate = "))
        .collect();
    let inner = &pts[1..pts.len() - 1];
    let kept: Vec<&str> = g.toml.lines().filter(|l| !inner.contains(l)).collect();
    let cut = kept.join("\n");
    let msg = refusal(|| check_static(&g.name, &cut));
    assert!(msg.contains("not proven"), "{msg}");

    // Open traffic: the climb's end moved onto a mover at that time, the path allowed 30 m/s
    // (the vehicle's v_max) so that only the clearance can refuse it.
    let g = scenes::traffic::generate(Traffic::Open, 2026, 0);
    let lines: Vec<&str> = g.toml.lines().collect();
    let first = lines
        .iter()
        .position(|l| l.starts_with("# certificate = "))
        .expect("a path");
    let (start, second) = (
        numbers(&lines[first][16..]),
        numbers(&lines[first + 1][16..]),
    );
    let t1 = second[0];
    let onto = (0..g.movers)
        .map(|i| {
            let (c, w) = (
                key_of(&g.toml, &format!("mover-{i}"), "center"),
                key_of(&g.toml, &format!("mover-{i}"), "motion"),
            );
            [0, 1, 2].map(|k| c[k] + w[k] * t1)
        })
        .find(|p| {
            let d: f64 = (0..3)
                .map(|k| (p[k] - start[k + 1]).powi(2))
                .sum::<f64>()
                .sqrt();
            d <= 30.0 * t1 && p[1].abs() < 190.0 && (-40.0..540.0).contains(&p[0])
        })
        .expect("a mover within reach");
    let moved = format!(
        "# certificate = [{t1}, {}, {}, {}]",
        onto[0], onto[1], onto[2]
    );
    let text = g.toml.replace(lines[first + 1], &moved).replace(
        "in the comments) at most 4 m/s",
        "in the comments) at most 30 m/s",
    );
    let msg = refusal(|| check_traffic(&g.name, &text));
    assert!(msg.contains("not proven"), "{msg}");

    // A city swarm: the first UAV's path crossing the city at 5 m instead of above it.
    let g = scenes::swarm::generate(SwarmKind::City, 2026, 0);
    let cruise = format!("{:.3}", g.schedule.cruise);
    let line = g
        .toml
        .lines()
        .find(|l| l.starts_with("# certificate u00 = "))
        .expect("a path");
    let low = line.replace(&format!(", {cruise}]"), ", 5.000]");
    let msg = refusal(|| check_swarm(&g.name, &g.toml.replace(line, &low)));
    assert!(msg.contains("not proven"), "{msg}");
}

/// Generates scene `index` of the family or kind named `family` under `seed` with `o` and
/// checks its certificate; a documented refusal (no draw fits) is left unchecked.
fn generate_and_check(family: &str, seed: u64, index: u64, o: &Options) {
    if let Some(t) = Traffic::ALL.into_iter().find(|t| t.name() == family) {
        if let Some(g) = fits(scenes::traffic::generate_with(t, seed, index, o)) {
            check_traffic(&g.name, &g.toml);
        }
    } else if let Some(k) = SwarmKind::ALL.into_iter().find(|k| k.name() == family) {
        if let Some(g) = fits(scenes::swarm::generate_with(k, seed, index, o)) {
            check_swarm(&g.name, &g.toml);
        }
    } else {
        let f: Family = family.parse().expect("a static family");
        if let Some(g) = fits(scenes::generate_with(f, seed, index, o)) {
            check_static(&g.name, &g.toml);
        }
    }
}

#[test]
fn every_option_at_both_ends_of_its_range_gives_certificates_that_hold() {
    for (family, specs) in scenes::options::FAMILIES {
        for (choice, _) in specs.iter().enumerate() {
            for fraction in [0.0, 1.0] {
                let o = options(family, choice, fraction);
                generate_and_check(family, 7, 1, &o);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    #[test]
    fn every_certificate_holds_for_options_across_their_ranges(
        family in 0..scenes::options::FAMILIES.len(),
        seed in 0u64..1_000_000,
        index in 0u64..1000,
        choice in 0usize..8,
        fraction in 0.0..=1.0f64,
    ) {
        let name = scenes::options::FAMILIES[family].0;
        generate_and_check(name, seed, index, &options(name, choice, fraction));
    }
}
