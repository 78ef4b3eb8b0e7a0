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
                description.contains("keep 15 m plus its radius from every mover's path")
                    && description.contains("certificate: a space-time path"),
                "{name}: {description}"
            );
            assert!(text.contains("# certificate = [0, "), "{name}: no path");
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
            assert!(
                text.contains("# schedule = [") && text.contains("certificate: a sequential"),
                "{name}: no schedule"
            );
            let path = format!("{kind}/{name}");
            let r = run(tmp.path(), &["check", &path, "--json", "-q"]);
            assert_eq!(r.code, 0, "{path} does not load: {}", r.stdout);
        }
    }
}

/// Family options: a value sets what it names and is written into the file; a value outside
/// its range or an option of another family is exit 2 naming the option, the family and the
/// range.
#[test]
fn family_options_are_checked_and_written_into_each_file() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let r = run(
        tmp.path(),
        &[
            "generate", "forest", "--seed", "3", "--count", "1", "--trees", "60", "--size",
            "400..500", "--out", "f", "-q",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = fs::read_to_string(tmp.path().join("f/forest-s3-000.toml")).expect("written");
    assert!(
        text.contains("# Options: --size 400..500 --trees 60"),
        "{text}"
    );
    assert!(text.matches("[[obstacle]]").count() <= 60);
    let check = run(tmp.path(), &["check", "f/forest-s3-000.toml", "-q"]);
    assert_eq!(check.code, 0, "{}", check.stderr);
    for (args, says) in [
        (
            &["generate", "city", "--size", "100", "--out", "x"][..],
            "--size 100 is outside the range of city's --size: 200..5000 m",
        ),
        (
            &["generate", "swarm-city", "--uavs", "65", "--out", "x"][..],
            "--uavs 65 is outside the range of swarm-city's --uavs: 2..64",
        ),
        (
            &["generate", "city", "--trees", "100", "--out", "x"][..],
            "--trees is not an option of city",
        ),
        (
            &["generate", "forest", "--trees", "1.5", "--out", "x"][..],
            "not a whole number",
        ),
    ] {
        let r = run(tmp.path(), args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
    }
    assert!(
        !tmp.path().join("x").exists(),
        "nothing written on a bad option"
    );
}

/// `apfplan generate --help` lists every option of every family with its default and range.
#[test]
fn generate_help_lists_every_option_of_every_family() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let r = run(tmp.path(), &["generate", "--help"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for (family, specs) in scenes::options::FAMILIES {
        let at = r
            .stdout
            .find(&format!("\n  {family}:\n"))
            .unwrap_or_else(|| panic!("{family} not listed"));
        let block = &r.stdout[at..];
        for s in specs {
            let line = format!(
                "--{} {} (within {}",
                s.name,
                s.default_text(),
                s.allowed_text()
            );
            assert!(block.contains(&line), "{family}: {line}");
        }
    }
}
