//! `apfplan generate`: the same family and seed give the same bytes, every file loads with
//! `apfplan check`, and each carries its certificate in a comment and in `description`.

use std::fs;
use std::path::Path;

use crate::common::run;

/// Runs `apfplan generate FAMILY --seed SEED --count COUNT --out OUT` in `dir`.
pub fn generate(dir: &Path, family: &str, seed: &str, count: &str, out: &str) {
    let r = run(
        dir,
        &[
            "generate", family, "--seed", seed, "--count", count, "--out", out, "-q",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = fs::read_dir(dir)
        .expect("the folder")
        .map(|e| {
            let p = e.expect("entry").path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, fs::read(&p).expect("file"))
        })
        .collect();
    v.sort();
    v
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_other_bytes() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "trap", "2026", "3", "a");
    generate(tmp.path(), "trap", "2026", "3", "b");
    generate(tmp.path(), "trap", "2027", "3", "c");
    let (a, b, c) = (
        files(&tmp.path().join("a")),
        files(&tmp.path().join("b")),
        files(&tmp.path().join("c")),
    );
    let names: Vec<&str> = a.iter().map(|f| f.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "trap-s2026-000.toml",
            "trap-s2026-001.toml",
            "trap-s2026-002.toml"
        ]
    );
    assert_eq!(a, b);
    for (x, y) in a.iter().zip(&c) {
        assert_ne!(x.1, y.1, "{} and {} are the same scene", x.0, y.0);
    }
}

#[test]
fn every_family_writes_files_that_load_and_carry_their_certificate() {
    let tmp = tempfile::tempdir().expect("tempdir");
    for family in ["city", "forest", "terrain", "trap", "mixed"] {
        generate(tmp.path(), family, "5", "2", family);
        for (name, bytes) in files(&tmp.path().join(family)) {
            let text = String::from_utf8(bytes).expect("UTF-8");
            assert!(
                text.lines().any(|l| l.starts_with("# certificate = [")),
                "{name}: no certificate comment"
            );
            let description = text
                .lines()
                .find(|l| l.starts_with("description = "))
                .expect("a description");
            assert!(
                description.contains("Certificate free by construction"),
                "{name}: {description}"
            );
            let path = format!("{family}/{name}");
            let r = run(tmp.path(), &["check", &path, "--json", "-q"]);
            assert_eq!(r.code, 0, "{path} does not load: {}", r.stdout);
        }
    }
}

#[test]
fn first_extends_a_set_with_the_same_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    generate(tmp.path(), "forest", "9", "3", "all");
    let r = run(
        tmp.path(),
        &[
            "generate", "forest", "--seed", "9", "--first", "2", "--count", "1", "--out", "tail",
            "-q",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let all = files(&tmp.path().join("all"));
    assert_eq!(files(&tmp.path().join("tail")), all[2..]);
    let bad = run(tmp.path(), &["generate", "swamp", "--out", "x"]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
}

/// Moving traffic for `apfplan fly`: the same seed gives the same bytes, every file loads,
/// states its guarantee in `description`, and holds moving obstacles.
#[test]
fn traffic_kinds_write_moving_scenes_that_load() {
    let tmp = tempfile::tempdir().expect("tempdir");
    for kind in ["traffic-city", "traffic-open", "traffic-platoon"] {
        generate(tmp.path(), kind, "3", "2", kind);
        generate(tmp.path(), kind, "3", "2", &format!("{kind}-again"));
        let written = files(&tmp.path().join(kind));
        assert_eq!(written, files(&tmp.path().join(format!("{kind}-again"))));
        assert_eq!(written.len(), 2, "{kind}");
        for (name, bytes) in written {
            assert!(name.starts_with(&format!("{kind}-s3-")), "{name}");
            let text = String::from_utf8(bytes).expect("UTF-8");
            let description = text
                .lines()
                .find(|l| l.starts_with("description = "))
                .expect("a description");
            assert!(
                description.contains("keep 15 m plus its radius from every mover's path"),
                "{name}: {description}"
            );
            assert!(text.contains("motion = {"), "{name}: no mover");
            let path = format!("{kind}/{name}");
            let r = run(tmp.path(), &["check", &path, "--json", "-q"]);
            assert_eq!(r.code, 0, "{path} does not load: {}", r.stdout);
        }
    }
}

/// Swarms for `apfplan plan`: the same seed gives the same bytes, and every file loads.
#[test]
fn swarm_kinds_write_swarms_that_load() {
    let tmp = tempfile::tempdir().expect("tempdir");
    for kind in ["swarm-city", "swarm-terrain"] {
        generate(tmp.path(), kind, "4", "2", kind);
        generate(tmp.path(), kind, "4", "2", &format!("{kind}-again"));
        let written = files(&tmp.path().join(kind));
        assert_eq!(written, files(&tmp.path().join(format!("{kind}-again"))));
        assert_eq!(written.len(), 2, "{kind}");
        for (name, bytes) in written {
            let text = String::from_utf8(bytes).expect("UTF-8");
            assert!(text.contains("[[uav]]"), "{name}: no UAV");
            let path = format!("{kind}/{name}");
            let r = run(tmp.path(), &["check", &path, "--json", "-q"]);
            assert_eq!(r.code, 0, "{path} does not load: {}", r.stdout);
        }
    }
}
