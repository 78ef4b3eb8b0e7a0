//! The writers of whole output: a swarm's tree and a swarm's missions, replaced whole or not
//! at all.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use apfplan::output::OutputFile;

use super::{OutputError, write_missions, write_run, write_swarm};

/// Every entry under `dir`: a file with its bytes, a folder as `None`.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Option<Vec<u8>>>) {
        for e in fs::read_dir(dir).expect("readable") {
            let p = e.expect("entry").path();
            let rel = p.strip_prefix(root).expect("under root").to_path_buf();
            if p.is_dir() {
                out.insert(rel, None);
                walk(root, &p, out);
            } else {
                out.insert(rel, Some(fs::read(&p).expect("file")));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn file(name: &str, text: &str) -> OutputFile {
    OutputFile::text(name, text.to_owned())
}

/// A swarm's folders: each UAV's `improved.csv` and `summary.json`, and `swarm/`.
fn swarm(uavs: &[&str], tag: &str) -> Vec<(String, Vec<OutputFile>)> {
    let mut folders: Vec<(String, Vec<OutputFile>)> = uavs
        .iter()
        .map(|u| {
            (
                (*u).to_owned(),
                vec![
                    file("improved.csv", &format!("{u} {tag}\n")),
                    file("summary.json", &format!("{{\"{u}\": \"{tag}\"}}\n")),
                ],
            )
        })
        .collect();
    folders.push((
        "swarm".into(),
        vec![file("summary.json", &format!("{{\"swarm\": \"{tag}\"}}\n"))],
    ));
    folders
}

/// What `write_swarm(out, folders)` leaves: exactly these folders and files.
fn expected(folders: &[(String, Vec<OutputFile>)]) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    for (name, files) in folders {
        out.insert(PathBuf::from(name), None);
        for f in files {
            out.insert(Path::new(name).join(&f.name), Some(f.bytes.clone()));
        }
    }
    out
}

/// The entries beside `out` other than `out` and its lock file (a staging or previous
/// folder left behind).
fn leftovers(parent: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(parent)
        .expect("readable")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n != "out" && n != ".out.apfplan-lock")
        .collect();
    names.sort();
    names
}

/// A swarm write that fails part-way (a file that cannot be created, in the last folder, after
/// every other file was staged) leaves the previous swarm byte for byte; the next write
/// replaces it whole: the folder of a UAV no longer there is gone, the new UAV's folder is
/// there, and no staging folder is left.
#[test]
fn a_failed_swarm_write_leaves_the_previous_swarm_whole() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    let first = swarm(&["a", "b", "c"], "first");
    write_swarm(&out, &first).expect("first write");
    assert_eq!(snapshot(&out), expected(&first));
    let before = snapshot(&out);

    let mut failing = swarm(&["a", "b", "d"], "second");
    failing
        .last_mut()
        .expect("the swarm folder")
        .1
        .push(file("bad\0name", "never written"));
    let err = write_swarm(&out, &failing).expect_err("a name with a NUL byte cannot be created");
    assert!(matches!(err, OutputError::Write { .. }), "{err:?}");
    assert_eq!(snapshot(&out), before, "the previous swarm is changed");
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());

    let third = swarm(&["a", "d"], "third");
    write_swarm(&out, &third).expect("third write");
    assert_eq!(snapshot(&out), expected(&third));
    assert_eq!(leftovers(tmp.path()), Vec::<String>::new());
}

/// A swarm replaces a single run's files and the hidden files of a per-folder write inside
/// it; it carries the swarm's missions folder and the mission files of the UAV folders that
/// stay; a foreign file in a UAV folder refuses the write with nothing changed.
#[test]
fn a_swarm_write_keeps_the_missions_and_refuses_foreign_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    write_run(&out, &[file("summary.json", "single\n")]).expect("single run");
    fs::write(out.join(".a.apfplan-lock"), "").expect("old lock");
    let first = swarm(&["a", "b"], "first");
    write_swarm(&out, &first).expect("over a single run");
    assert_eq!(snapshot(&out), expected(&first));

    write_missions(&out.join("missions"), "plan", &[file("a.plan", "A\n")]).expect("missions");
    fs::write(out.join("a").join("mission.plan"), "own\n").expect("a's own mission");
    let second = swarm(&["a"], "second");
    write_swarm(&out, &second).expect("second write");
    let mut want = expected(&second);
    want.insert("missions".into(), None);
    want.insert("missions/a.plan".into(), Some(b"A\n".to_vec()));
    want.insert("a/mission.plan".into(), Some(b"own\n".to_vec()));
    assert_eq!(snapshot(&out), want);

    fs::write(out.join("a").join("notes.txt"), "mine\n").expect("foreign");
    let before = snapshot(&out);
    let err = write_swarm(&out, &first).expect_err("a foreign file");
    assert!(
        matches!(&err, OutputError::Foreign { entry, .. } if entry == "notes.txt"),
        "{err:?}"
    );
    assert_eq!(snapshot(&out), before);
}

/// The missions of one format replace that format's files whole (a UAV gone loses its file)
/// and keep the other formats'.
#[test]
fn missions_of_one_format_keep_the_others() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    write_missions(
        &out,
        "plan",
        &[file("a.plan", "A1\n"), file("b.plan", "B1\n")],
    )
    .expect("plans");
    write_missions(&out, "waypoints", &[file("a.waypoints", "AW\n")]).expect("waypoints");
    write_missions(&out, "plan", &[file("a.plan", "A2\n")]).expect("plans again");
    let names: BTreeMap<PathBuf, Option<Vec<u8>>> = [("a.plan", "A2\n"), ("a.waypoints", "AW\n")]
        .iter()
        .map(|(n, t)| (PathBuf::from(n), Some(t.as_bytes().to_vec())))
        .collect();
    assert_eq!(snapshot(&out), names);
    fs::write(out.join("summary.json"), "{}\n").expect("foreign");
    let err = write_missions(&out, "plan", &[]).expect_err("a foreign file");
    assert!(matches!(err, OutputError::Foreign { .. }), "{err:?}");
}
