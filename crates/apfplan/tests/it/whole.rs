//! Output folders are whole: after a kill at any moment, a failed write or two runs at once,
//! the folder holds one complete run (the previous or the new), nothing beside it but the
//! lock file, and a folder holding files apfplan did not write is refused.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{bin, root, run};

/// The files of `plan --method traditional`.
const TRADITIONAL: &[&str] = &[
    "plan-3d.svg",
    "plan-top.svg",
    "profiles.svg",
    "summary.json",
    "traditional.csv",
];

/// The files of `plan` (both methods).
const BOTH: &[&str] = &[
    "improved.csv",
    "plan-3d.svg",
    "plan-top.svg",
    "profiles.svg",
    "summary.json",
    "traditional.csv",
];

fn scene() -> PathBuf {
    root().join("scenarios/paper-example1-a.toml")
}

/// `apfplan plan <scene> --method METHOD --out OUT --quiet`.
fn plan_command(out: &Path, method: &str) -> Command {
    let mut c = Command::new(bin());
    c.arg("plan")
        .arg(scene())
        .args(["--method", method, "--out"])
        .arg(out)
        .arg("--quiet")
        .current_dir(root());
    c
}

/// Runs `plan` to its end; returns its exit code and stderr.
fn plan(out: &Path, method: &str) -> (i32, String) {
    let o = plan_command(out, method).output().expect("the binary runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|&n| n.to_owned()).collect()
}

/// The bytes of every file of `dir`, by name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    names(dir)
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).expect("read");
            (n, bytes)
        })
        .collect()
}

/// `out` holds the run of one command whole: its summary names exactly the methods whose CSVs
/// are there, each CSV has the summary's steps + 1 rows.
fn assert_whole(out: &Path, expected: &[&[&str]]) {
    let got = names(out);
    assert!(
        expected.iter().any(|e| set(e) == got),
        "{}: a mix of runs: {got:?}",
        out.display()
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("summary.json is whole");
    for r in summary["runs"].as_array().expect("runs") {
        let method = r["method"].as_str().expect("method");
        let csv = std::fs::read_to_string(out.join(format!("{method}.csv"))).expect("csv");
        assert_eq!(
            csv.lines().count() as u64,
            r["steps"].as_u64().expect("steps") + 2,
            "{method}.csv: header and steps + 1 rows"
        );
    }
    let csvs = got
        .iter()
        .filter(|n| Path::new(n).extension().is_some_and(|x| x == "csv"))
        .count();
    assert_eq!(csvs, summary["runs"].as_array().expect("runs").len());
}

/// Beside `out` in `parent` there is only the lock file: no staging folder, no previous run.
fn assert_no_litter(parent: &Path) {
    let got = names(parent);
    assert_eq!(
        got,
        set(&["o", ".o.apfplan-lock"]),
        "{}: litter",
        parent.display()
    );
}

#[test]
fn a_run_killed_at_any_moment_leaves_the_previous_or_the_new_run_whole() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("o");
    let (code, stderr) = plan(&out, "traditional");
    assert_eq!(code, 0, "{stderr}");
    let previous = contents(&out);
    // How long a whole run takes, to spread the kills over it (more near its end, where the
    // files are written).
    let started = Instant::now();
    let (code, stderr) = plan(&tmp.path().join("timing"), "both");
    assert_eq!(code, 0, "{stderr}");
    let whole = started.elapsed();
    std::fs::remove_dir_all(tmp.path().join("timing")).expect("remove");
    std::fs::remove_file(tmp.path().join(".timing.apfplan-lock")).expect("remove");
    let deadline = Instant::now() + Duration::from_secs(120);
    let (mut replaced, mut kept) = (0, 0);
    for i in 0..40u32 {
        if Instant::now() > deadline {
            break;
        }
        // A low-discrepancy spread over [0.3, 1.1] of the run's time.
        let fraction = 0.3 + 0.8 * (f64::from(i) * 0.618_033_988_75).fract();
        let mut child = plan_command(&out, if i % 2 == 0 { "both" } else { "traditional" })
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        std::thread::sleep(whole.mul_f64(fraction));
        let _ = child.kill(); // SIGKILL
        child.wait().expect("wait");
        assert_whole(&out, &[TRADITIONAL, BOTH]);
        if contents(&out) == previous {
            kept += 1;
        } else {
            replaced += 1;
        }
        // The next run sweeps what a killed one left, then replaces the folder whole.
        let (code, stderr) = plan(&out, "traditional");
        assert_eq!(code, 0, "{stderr}");
        assert_whole(&out, &[TRADITIONAL]);
        assert_no_litter(tmp.path());
    }
    // Both outcomes were seen, so the kills did land before and after the swap.
    assert!(kept > 0 && replaced > 0, "kept {kept}, replaced {replaced}");
}

#[test]
fn two_runs_at_once_leave_one_of_them_whole() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("o");
    for _ in 0..3 {
        let children: Vec<_> = ["both", "traditional"]
            .into_iter()
            .map(|m| {
                plan_command(&out, m)
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .expect("spawn")
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().expect("wait");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        assert_whole(&out, &[TRADITIONAL, BOTH]);
        assert_no_litter(tmp.path());
    }
}

#[test]
fn a_failed_write_leaves_the_previous_run_whole() {
    // A file size limit makes a write fail mid-run as a full disk does (EFBIG instead of
    // ENOSPC: the same error path); the signal it raises is ignored, so the write returns an
    // error instead of killing the process.
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("o");
    let (code, stderr) = plan(&out, "traditional");
    assert_eq!(code, 0, "{stderr}");
    let previous = contents(&out);
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec \"$0\" track {} --out {} --quiet",
        scene().display(),
        out.display()
    );
    let o = Command::new("sh")
        .args(["-c", &script, bin()])
        .current_dir(root())
        .output()
        .expect("sh runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("error: cannot write `"), "{stderr}");
    assert_eq!(contents(&out), previous, "the previous run is untouched");
    assert_no_litter(tmp.path());
}

#[test]
fn a_folder_holding_other_files_is_refused_and_left_alone() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("o");
    std::fs::create_dir(&out).expect("mkdir");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    let (code, stderr) = plan(&out, "traditional");
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("holds `notes.txt`, which apfplan did not write"),
        "{stderr}"
    );
    assert_eq!(names(&out), set(&["notes.txt"]));
    // `--out .` in a folder of other files: refused the same way.
    let r = run(
        &out,
        &["plan", "--method", "traditional", "--out", ".", "--quiet"],
    );
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("`notes.txt`"), "{}", r.stderr);
    assert_eq!(names(&out), set(&["notes.txt"]));
}

#[test]
fn a_run_keeps_the_mission_file_of_an_export_and_drops_the_other_runs_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("o");
    let (code, stderr) = plan(&out, "both");
    assert_eq!(code, 0, "{stderr}");
    std::fs::write(out.join("mission.plan"), "{}").expect("write");
    std::fs::write(out.join(".apfplan-stale.tmp"), "half").expect("write");
    let (code, stderr) = plan(&out, "traditional");
    assert_eq!(code, 0, "{stderr}");
    let mut expected = set(TRADITIONAL);
    expected.insert("mission.plan".into());
    assert_eq!(names(&out), expected);
    assert_eq!(
        std::fs::read_to_string(out.join("mission.plan")).expect("read"),
        "{}"
    );
}
