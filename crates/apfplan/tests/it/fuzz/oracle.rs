//! Runs one case under limits and judges what the binary did.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::bin;

/// Keys whose value may be JSON `null` by the output formats' own definition (never a NaN in
/// disguise): a clearance with nothing to clear, an absent reason, unset mission params.
const NULLABLE: &[&str] = &[
    "min_clearance_m",
    "reason",
    "params",
    "AMSLAltAboveTerrain",
    "largest_u_max_mps2",
    "largest_u_max_reason",
];

/// The limits of one run.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Wall-clock time before the run is killed and judged hung.
    pub wall: Duration,
    /// Address space (`ulimit -v`, KiB): past it an allocation fails and the run aborts.
    pub memory_kib: u64,
    /// CPU seconds (`ulimit -t`).
    pub cpu_s: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            wall: Duration::from_secs(30),
            memory_kib: 4 << 20,
            cpu_s: 60,
        }
    }
}

/// The judgement of one run.
#[derive(Debug)]
pub enum Verdict {
    /// The run ended within its limits with this exit code and clean outputs.
    Ok(i32),
    /// What went wrong.
    Failed(String),
}

impl Verdict {
    /// Whether the run passed.
    pub fn is_ok(&self) -> bool {
        matches!(self, Verdict::Ok(_))
    }
}

/// Runs `apfplan ARGS` in `dir` under `limits` and judges it.
pub fn run_case(dir: &Path, args: &[String], limits: &Limits) -> Verdict {
    let out = dir.join("_stdout");
    let err = dir.join("_stderr");
    let script = format!(
        "ulimit -v {} && ulimit -t {} && exec \"$0\" \"$@\"",
        limits.memory_kib, limits.cpu_s
    );
    let mut child = match Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).expect("stdout file"))
        .stderr(std::fs::File::create(&err).expect("stderr file"))
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return Verdict::Failed(format!("could not start: {e}")),
    };
    let t0 = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if t0.elapsed() > limits.wall => {
                let _ = child.kill();
                let _ = child.wait();
                return Verdict::Failed(format!("time-out after {:?}", limits.wall));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Verdict::Failed(format!("wait: {e}")),
        }
    };
    let stdout = String::from_utf8_lossy(&std::fs::read(&out).unwrap_or_default()).into_owned();
    let stderr = String::from_utf8_lossy(&std::fs::read(&err).unwrap_or_default()).into_owned();
    let tail = || stderr.lines().rev().take(3).collect::<Vec<_>>().join(" | ");
    if let Some(sig) = status.signal() {
        return Verdict::Failed(format!("killed by signal {sig}: {}", tail()));
    }
    let code = status.code().unwrap_or(-1);
    if stderr.contains("panicked") {
        return Verdict::Failed(format!("panic (exit {code}): {}", tail()));
    }
    if !(0..=3).contains(&code) {
        return Verdict::Failed(format!("exit code {code}: {}", tail()));
    }
    if code != 0 && stderr.trim().is_empty() {
        return Verdict::Failed(format!("exit {code} without a message"));
    }
    if let Err(why) = judge_outputs(dir, args, code, &stdout) {
        return Verdict::Failed(why);
    }
    Verdict::Ok(code)
}

fn judge_outputs(dir: &Path, args: &[String], code: i32, stdout: &str) -> Result<(), String> {
    litter(dir)?;
    let out = dir.join("out");
    let mission = dir.join("mission.out");
    if code != 0 {
        if args.iter().any(|a| a == "--json") {
            let v: serde_json::Value = serde_json::from_str(stdout)
                .map_err(|e| format!("exit {code} with --json: stdout is not JSON: {e}"))?;
            if v["error"]["exit_code"].as_i64() != Some(i64::from(code)) {
                return Err(format!(
                    "exit {code} with --json: stdout is not its error: {v}"
                ));
            }
        }
        let left = std::fs::read_dir(&out).map_or(0, Iterator::count);
        if left > 0 {
            return Err(format!("exit {code} but {left} files written to out/"));
        }
        if mission.exists() {
            return Err(format!("exit {code} but a mission file written"));
        }
        return Ok(());
    }
    if args.iter().any(|a| a == "--json") {
        let v: serde_json::Value =
            serde_json::from_str(stdout).map_err(|e| format!("--json stdout is not JSON: {e}"))?;
        walk(&v, "stdout")?;
    } else {
        no_nan_text(stdout, "stdout")?;
    }
    if args[0] == "plan" {
        if !out.join("summary.json").is_file() {
            return Err("plan exited 0 without out/summary.json".into());
        }
        for e in std::fs::read_dir(&out).map_err(|e| e.to_string())? {
            let p = e.map_err(|e| e.to_string())?.path();
            let name = p
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let body = std::fs::read_to_string(&p).map_err(|e| format!("{name}: {e}"))?;
            let ext = p
                .extension()
                .map(|x| x.to_string_lossy().to_ascii_lowercase());
            if ext.as_deref() == Some("csv") {
                csv_finite(&body, &name)?;
            } else if ext.as_deref() == Some("json") {
                let v: serde_json::Value =
                    serde_json::from_str(&body).map_err(|e| format!("{name}: {e}"))?;
                walk(&v, &name)?;
            } else {
                no_nan_text(&body, &name)?;
            }
        }
    }
    if args[0] == "export" {
        let body = std::fs::read_to_string(&mission).map_err(|e| format!("mission: {e}"))?;
        if body.starts_with("QGC WPL") {
            for (i, row) in body.lines().enumerate().skip(1) {
                let cols: Vec<&str> = row.split('\t').collect();
                for c in cols.iter().skip(8).take(3) {
                    finite_cell(c).map_err(|e| format!("mission line {}: {e}", i + 1))?;
                }
            }
        } else {
            let v: serde_json::Value =
                serde_json::from_str(&body).map_err(|e| format!("mission: {e}"))?;
            walk(&v, "mission")?;
        }
    }
    Ok(())
}

/// No temporary or partial file anywhere under the case folder.
fn litter(dir: &Path) -> Result<(), String> {
    for e in std::fs::read_dir(dir).map_err(|e| e.to_string())? {
        let p = e.map_err(|e| e.to_string())?.path();
        let name = p
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let tmp = p.extension().is_some_and(|x| x.eq_ignore_ascii_case("tmp"));
        if (name.contains(".apfplan") && !name.ends_with(".apfplan-lock")) || tmp {
            return Err(format!("left behind: {}", p.display()));
        }
        if p.is_dir() && !p.is_symlink() {
            litter(&p)?;
        }
    }
    Ok(())
}

fn finite_cell(c: &str) -> Result<(), String> {
    match c.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(()),
        _ => Err(format!("`{c}` is not a finite number")),
    }
}

fn csv_finite(body: &str, name: &str) -> Result<(), String> {
    for (i, row) in body.lines().enumerate().skip(1) {
        for c in row.split(',') {
            finite_cell(c).map_err(|e| format!("{name} line {}: {e}", i + 1))?;
        }
    }
    Ok(())
}

fn no_nan_text(body: &str, name: &str) -> Result<(), String> {
    for word in body.split(|c: char| !c.is_ascii_alphanumeric()) {
        if matches!(word, "NaN" | "nan" | "inf" | "Infinity" | "infinity") {
            return Err(format!("{name} holds `{word}`"));
        }
    }
    Ok(())
}

/// Every number finite (JSON cannot hold NaN; serializers write it as `null`), `null` only
/// where a format allows it.
fn walk(v: &serde_json::Value, path: &str) -> Result<(), String> {
    match v {
        serde_json::Value::Null => {
            let key = path.rsplit('.').next().unwrap_or(path);
            let key = key.split('[').next().unwrap_or(key);
            if NULLABLE.contains(&key) {
                Ok(())
            } else {
                Err(format!("null (a NaN?) at {path}"))
            }
        }
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| walk(x, &format!("{path}[{i}]"))),
        serde_json::Value::Object(m) => m
            .iter()
            .try_for_each(|(k, x)| walk(x, &format!("{path}.{k}"))),
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if x.is_finite() => Ok(()),
            _ => Err(format!("non-finite number at {path}")),
        },
        _ => Ok(()),
    }
}
