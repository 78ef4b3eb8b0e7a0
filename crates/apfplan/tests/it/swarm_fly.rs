//! `apfplan fly` on a swarm with decentralized coordination (docs/method.md section 14.4):
//! the keys of the communication, what `plan` and `fly` refuse, a small swap flown on the
//! debug build (every UAV arrives, the flown separation at every physics step never below the
//! required one, the vehicles within the tracking margin the check assumes), the same bytes on
//! one thread and two; and, on the release build, the antipodal swaps of 8, 16 and 32 UAVs on
//! a circle of radius 100 m and the other shipped swarms flown decentralized:
//!
//! ```sh
//! cargo test --release -p apfplan --test it swarm_fly -- --ignored --nocapture
//! ```

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use crate::common::{bin, root, run};

/// `n` UAVs evenly on a circle of radius `r` at 50 m height, each flying to the opposite
/// point; `extra` goes into `[swarm]`.
fn circle(n: usize, r: f64, extra: &str) -> String {
    let half = r + 50.0;
    let mut s = format!(
        "name = \"circle-{n}\"\n[space]\nmin = [{m}, {m}, 0.0]\nmax = [{half}, {half}, 100.0]\n\
         [ground]\nkind = \"plane\"\nheight = 0.0\nepsilon = 10.0\ndecay = 0.2\n\
         safety_distance = 15.0\n[swarm]\nseparation = 2.0\ncoordination = \"decentralized\"\n\
         {extra}\n",
        m = -half
    );
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        let (x, y) = (r * a.cos(), r * a.sin());
        let _ = write!(
            s,
            "\n[[uav]]\nname = \"u{i:02}\"\nstart = [{x:.3}, {y:.3}, 50.0]\n\
             target = [{:.3}, {:.3}, 50.0]\n",
            -x, -y
        );
    }
    s
}

/// Runs `apfplan ARGS` in `dir` with rayon's pool at `threads`.
fn run_threads(dir: &Path, args: &[&str], threads: usize) -> crate::common::Run {
    let out = Command::new(bin())
        .args(args)
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", threads.to_string())
        .output()
        .expect("the binary runs");
    crate::common::Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Flies `scenario` (a path) with `extra` flags into `dir/out`; the swarm summary.
fn fly(dir: &Path, scenario: &Path, extra: &[&str], threads: usize) -> serde_json::Value {
    let out = dir.join("out");
    let mut args = vec![
        "fly",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let r = run_threads(dir, &args, threads);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(out.join("swarm/summary.json")).expect("swarm summary");
    serde_json::from_str(&text).expect("JSON")
}

/// Every UAV arrived, the flown separation never below the required one, every vehicle within
/// the tracking margin; the figures printed for BENCHMARKS.md and the README.
fn assert_safe_and_arrived(name: &str, v: &serde_json::Value) {
    assert_safe(name, v);
    let s = &v["swarm"];
    assert_eq!(s["arrived"], s["of"], "{name}: {v}");
    for u in v["uavs"].as_array().expect("uavs") {
        assert_eq!(u["arrived"], true, "{name}: {u}");
        assert_eq!(u["status"], "arrived", "{name}: {u}");
    }
}

/// The flown separation never below the required one, every vehicle within the tracking
/// margin, `arrived` only for a UAV whose status is `arrived`; the figures printed.
fn assert_safe(name: &str, v: &serde_json::Value) {
    let s = &v["swarm"];
    let d = &v["decentralized"];
    let sep = s["separation_m"].as_f64().expect("separation");
    let min = s["min_separation_m"].as_f64().expect("min separation");
    println!(
        "| {name} | {} | {} | {min:.2} m ({sep} m) | {:.1} s | {:.2} / {:.2} ms | {:.3} m | {} |",
        s["of"],
        s["arrived"],
        s["makespan_s"].as_f64().unwrap_or(f64::NAN),
        s["replan_ms_per_uav"]["median"]
            .as_f64()
            .unwrap_or(f64::NAN),
        s["replan_ms_per_uav"]["p99"].as_f64().unwrap_or(f64::NAN),
        d["max_tracking_error_m"].as_f64().unwrap_or(f64::NAN),
        d["deadlocks"].as_array().map_or(0, Vec::len),
    );
    assert_eq!(s["coordination"], "decentralized");
    assert!(min >= sep, "{name}: flown separation {min} < {sep}: {s}");
    assert_eq!(d["within_tracking_margin"], true, "{name}: {d}");
    for u in v["uavs"].as_array().expect("uavs") {
        assert_eq!(
            u["arrived"] == true,
            u["status"] == "arrived",
            "{name}: {u}"
        );
    }
}

#[test]
fn communication_keys_are_read_and_checked() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let good = circle(
        4,
        30.0,
        "period = 0.5\nlatency = 0.1\ndrop_rate = 0.2\nseed = 7",
    );
    let sc = apfplan::scenario::from_source(apfplan::scenario::Source {
        file: "c.toml".into(),
        dir: ".".into(),
        text: good,
    })
    .expect("loads");
    let c = sc.swarm.expect("a swarm").comms;
    assert_eq!(
        (c.period, c.latency, c.drop_rate, c.seed),
        (0.5, 0.1, 0.2, 7)
    );
    for (extra, key, says) in [
        ("latency = 1.0", "latency", "below the period"),
        (
            "period = 0.0031",
            "period",
            "whole multiple of the physics step",
        ),
        ("drop_rate = 1.0", "drop_rate", "[0, 1)"),
        ("latency = -1.0", "latency", ">= 0"),
    ] {
        let text = circle(4, 30.0, extra);
        std::fs::write(dir.path().join("c.toml"), &text).expect("writable");
        let r = run(dir.path(), &["check", "c.toml"]);
        assert_eq!(r.code, 2, "{extra}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{extra}: {}", r.stderr);
        let line = text
            .lines()
            .position(|l| l.starts_with(key))
            .expect("the key")
            + 1;
        assert!(
            r.stderr.contains(&format!("c.toml:{line}:")),
            "{extra}: {}",
            r.stderr
        );
    }
}

#[test]
fn plan_refuses_a_decentralized_swarm_and_fly_a_priority_one() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join("c.toml"), circle(4, 30.0, "")).expect("writable");
    let r = run(dir.path(), &["plan", "c.toml", "--out", "o"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("apfplan fly"), "{}", r.stderr);
    for flag in [&["--offline"][..], &["--method", "guided"]] {
        let mut args = vec!["fly", "c.toml", "--out", "o"];
        args.extend_from_slice(flag);
        let r = run(dir.path(), &args);
        assert_eq!(r.code, 2, "{flag:?}: {}", r.stderr);
    }
    assert!(!dir.path().join("o").exists());
    let priority = root().join("scenarios/swarm/swarm-antipodal-8.toml");
    let r = run(dir.path(), &["fly", priority.to_str().expect("utf-8")]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("--coordination decentralized"),
        "{}",
        r.stderr
    );
    let one = root().join("scenarios/paper-example1-a.toml");
    let r = run(
        dir.path(),
        &[
            "fly",
            one.to_str().expect("utf-8"),
            "--coordination",
            "decentralized",
        ],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("needs a swarm"), "{}", r.stderr);
}

#[test]
fn fly_refuses_uavs_starting_too_close_by_name() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let text = circle(4, 30.0, "").replace(
        "start = [-30.000, 0.000, 50.0]",
        "start = [29.0, 0.5, 50.0]",
    );
    std::fs::write(dir.path().join("c.toml"), &text).expect("writable");
    let r = run(dir.path(), &["fly", "c.toml", "--out", "o"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("`u02`") && r.stderr.contains("`u00`"),
        "{}",
        r.stderr
    );
    assert!(!dir.path().join("o").exists());
}

#[test]
fn a_small_swap_flies_apart_and_arrives_the_same_on_one_thread_and_two() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scene = dir.path().join("c.toml");
    std::fs::write(&scene, circle(4, 30.0, "")).expect("writable");
    let one = dir.path().join("one");
    let two = dir.path().join("two");
    std::fs::create_dir_all(&one).expect("a folder");
    std::fs::create_dir_all(&two).expect("a folder");
    let v = fly(&one, &scene, &[], 1);
    assert_safe_and_arrived("circle-4", &v);
    let w = fly(&two, &scene, &[], 2);
    // Every byte but the compute times: the replan_ms column of fly.csv and the *_ms,
    // real_time figures of the summaries.
    for u in ["u00", "u01", "u02", "u03"] {
        let read = |d: &Path, f: &str| {
            std::fs::read_to_string(d.join("out").join(u).join(f)).expect("a UAV's file")
        };
        let header = read(&one, "fly.csv");
        assert!(header.starts_with(
            "t,x,y,z,vx,vy,vz,x_ref,y_ref,z_ref,vx_ref,vy_ref,vz_ref,ax_cmd,ay_cmd,az_cmd,\
             nearest,nearest_clearance_m,replan_ms\n"
        ));
        let strip = |s: String| {
            s.lines()
                .map(|l| l.rsplit_once(',').map_or(l, |(a, _)| a).to_owned())
                .collect::<Vec<_>>()
        };
        assert_eq!(
            strip(read(&one, "fly.csv")),
            strip(read(&two, "fly.csv")),
            "{u}"
        );
        assert_eq!(
            read(&one, "first-window.csv"),
            read(&two, "first-window.csv")
        );
    }
    let timeless = |mut v: serde_json::Value| {
        fn scrub(v: &mut serde_json::Value) {
            match v {
                serde_json::Value::Object(m) => {
                    m.retain(|k, _| {
                        !(k.ends_with("_ms") || k.contains("_ms_") || k == "real_time_factor")
                    });
                    m.values_mut().for_each(scrub);
                }
                serde_json::Value::Array(a) => a.iter_mut().for_each(scrub),
                _ => {}
            }
        }
        scrub(&mut v);
        v
    };
    assert_eq!(timeless(v), timeless(w));
}

#[test]
fn drops_and_latency_keep_the_separation() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scene = dir.path().join("c.toml");
    std::fs::write(
        &scene,
        circle(4, 30.0, "latency = 0.2\ndrop_rate = 0.3\nseed = 11"),
    )
    .expect("writable");
    let v = fly(dir.path(), &scene, &[], 2);
    let s = &v["swarm"];
    let min = s["min_separation_m"].as_f64().expect("min");
    assert!(min >= 2.0, "{s}");
    assert!(
        v["decentralized"]["unheard"].as_u64().expect("unheard") > 0,
        "{v}"
    );
    assert_eq!(v["decentralized"]["latency_s"], 0.2);
}

/// The antipodal swap of `n` on a circle of radius 100 m, decentralized.
fn antipodal(n: usize) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scene = dir.path().join("c.toml");
    std::fs::write(&scene, circle(n, 100.0, "")).expect("writable");
    let v = fly(dir.path(), &scene, &[], 2);
    assert_safe_and_arrived(&format!("antipodal-{n}"), &v);
}

#[test]
#[ignore = "8 quadrotors over 60 s of flight: run on the release build (module doc)"]
fn antipodal_8_arrive_apart() {
    antipodal(8);
}

#[test]
#[ignore = "16 quadrotors: run on the release build (module doc)"]
fn antipodal_16_arrive_apart() {
    antipodal(16);
}

#[test]
#[ignore = "32 quadrotors: run on the release build (module doc)"]
fn antipodal_32_arrive_apart() {
    antipodal(32);
}

#[test]
#[ignore = "every shipped swarm flown: run on the release build (module doc)"]
fn shipped_swarms_fly_decentralized_apart() {
    // Every flight keeps the separation with the vehicles within the tracking margin; the
    // antipodal swaps also all arrive. The others are printed for the README (some UAVs of the
    // street grid, the gap and the paper's traps do not arrive within the time limit: the
    // window replanner has no guide, docs/method.md section 14.4).
    for name in [
        "swarm-antipodal-8",
        "swarm-antipodal-32",
        "swarm-crossing-flows",
        "swarm-formation-gap",
        "swarm-paper-example1",
        "swarm-paper-example2",
    ] {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let scene = root().join(format!("scenarios/swarm/{name}.toml"));
        let v = fly(dir.path(), &scene, &["--coordination", "decentralized"], 2);
        if name.starts_with("swarm-antipodal") {
            assert_safe_and_arrived(name, &v);
        } else {
            assert_safe(name, &v);
        }
    }
}

#[test]
#[ignore = "fifty generated swarms of 4 to 64 UAVs flown: run on the release build (module doc)"]
fn fifty_generated_swarms_fly_decentralized_apart() {
    use scenes::swarm::{SwarmKind, generate};
    for kind in SwarmKind::ALL {
        let (mut uavs, mut arrived, mut violations, mut ratio) = (0u64, 0u64, 0usize, 0.0);
        let mut ms = Vec::new();
        for index in 0..25 {
            let g = generate(kind, 2026, index);
            let dir = tempfile::tempdir().expect("a temporary folder");
            let scene = dir.path().join("g.toml");
            std::fs::write(&scene, &g.toml).expect("writable");
            let v = fly(dir.path(), &scene, &["--coordination", "decentralized"], 2);
            let s = &v["swarm"];
            let sep = s["separation_m"].as_f64().expect("separation");
            if s["min_separation_m"].as_f64().is_some_and(|m| m < sep) {
                violations += 1;
            }
            assert_eq!(
                v["decentralized"]["within_tracking_margin"], true,
                "{}",
                g.name
            );
            uavs += s["of"].as_u64().expect("of");
            arrived += s["arrived"].as_u64().expect("arrived");
            // The makespan against the sum of the UAVs' straight-line times at the cruise
            // speed (5 m/s): one UAV after the other, flying straight.
            let sc = apfplan::scenario::load(&scene).expect("loads");
            let straight: f64 = sc
                .swarm
                .as_ref()
                .expect("a swarm")
                .uavs
                .iter()
                .map(|u| (u.mission.target - u.mission.start).norm() / 5.0)
                .sum();
            ratio += s["makespan_s"].as_f64().expect("makespan") / straight / 25.0;
            ms.push(s["replan_ms_per_uav"]["median"].as_f64().expect("ms"));
        }
        ms.sort_by(f64::total_cmp);
        println!(
            "| {} | 25 | {uavs} | {arrived} ({:.1} %) | {violations} | {ratio:.3} | {:.2} |",
            kind.name(),
            100.0 * arrived as f64 / uavs as f64,
            ms[ms.len() / 2]
        );
        assert_eq!(violations, 0, "{}", kind.name());
    }
}

/// Every file under `dir` (paths relative to it) with its bytes.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<std::path::PathBuf, Vec<u8>> {
    fn walk(
        root: &Path,
        dir: &Path,
        out: &mut std::collections::BTreeMap<std::path::PathBuf, Vec<u8>>,
    ) {
        for e in std::fs::read_dir(dir).expect("readable") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                let rel = p.strip_prefix(root).expect("under the root").to_path_buf();
                out.insert(rel, std::fs::read(&p).expect("a file"));
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

#[test]
fn a_swarm_flight_replaces_its_folder_whole_or_not_at_all() {
    // Three, then four, then two UAVs into one folder, each flight 2 s long.
    let dir = tempfile::tempdir().expect("a temporary folder");
    let scene = |n: usize| {
        let path = dir.path().join(format!("c{n}.toml"));
        std::fs::write(&path, circle(n, 30.0, "") + "\n[fly]\nmax_time = 2.0\n").expect("writable");
        path
    };
    let fly_into = |n: usize| {
        let path = scene(n);
        run(
            dir.path(),
            &["fly", path.to_str().expect("utf-8"), "--out", "out", "-q"],
        )
    };
    let out = dir.path().join("out");
    let r = fly_into(3);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let first = snapshot(&out);
    let folders = |s: &std::collections::BTreeMap<std::path::PathBuf, Vec<u8>>| {
        let mut f: Vec<String> = s
            .keys()
            .filter_map(|p| p.parent())
            .map(|p| p.to_string_lossy().into_owned())
            .collect();
        f.dedup();
        f
    };
    assert_eq!(folders(&first), ["swarm", "u00", "u01", "u02"]);

    // A foreign file in the last UAV's folder refuses the next flight before anything is
    // written: every UAV's folder and the swarm's stay the first flight's, byte for byte.
    std::fs::write(out.join("u02/notes.txt"), "mine\n").expect("writable");
    let r = fly_into(4);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("notes.txt"), "{}", r.stderr);
    std::fs::remove_file(out.join("u02/notes.txt")).expect("removable");
    assert_eq!(snapshot(&out), first, "a refused flight changed the folder");

    // A flight of two replaces the folder whole: the third UAV's folder goes with it.
    let r = fly_into(2);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let second = snapshot(&out);
    assert_eq!(folders(&second), ["swarm", "u00", "u01"]);
    assert_ne!(
        second[Path::new("swarm/summary.json")],
        first[Path::new("swarm/summary.json")]
    );
    let beside: Vec<String> = std::fs::read_dir(dir.path())
        .expect("readable")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.starts_with(".out.") && n != ".out.apfplan-lock")
        .collect();
    assert!(beside.is_empty(), "{beside:?}");
}
