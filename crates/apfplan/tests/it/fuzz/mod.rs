//! A mutation fuzzer of the `apfplan` binary, on the stable toolchain.
//!
//! Each case copies a seed input (a shipped scenario, a test scene with its OBJ mesh and ESRI
//! grid, the export scene, a scene on a synthetic SRTM tile, or a file of the bad-input
//! corpus) into a fresh folder, applies one to three seeded edits ([`mutate`]) to the scenario
//! or to one of its data files, and runs one command (`check`, `probe`, `plan` with any
//! method, or `export` in any format) under a wall-clock limit and a memory limit
//! (`ulimit -v`, `ulimit -t` in `sh`). The run fails on a panic, a signal (an abort on a
//! failed allocation included), a time-out, an exit code outside 0-3, an error without a
//! message, a NaN or infinity in any output, or a folder left with a partial or temporary
//! file ([`oracle`]).
//!
//! The quick run is part of the test suite: `APFPLAN_FUZZ_CASES` cases (default
//! [`QUICK_CASES`]) from the seed `APFPLAN_FUZZ_SEED` (default 1), on two threads. A long run:
//!
//! ```sh
//! APFPLAN_FUZZ_CASES=100000 APFPLAN_FUZZ_SEED=7 \
//!     cargo test --release -p apfplan --test it fuzz -- --nocapture
//! ```
//!
//! `APFPLAN_FUZZ_COMMANDS` focuses a run on some commands, a comma-separated list of `check`,
//! `probe`, `plan` and `export` (default: all four); a focused run also plans with every method
//! on every seed, the slow ones included. A run on planning alone:
//!
//! ```sh
//! APFPLAN_FUZZ_COMMANDS=plan,export APFPLAN_FUZZ_CASES=300 cargo test -p apfplan --test it fuzz
//! ```
//!
//! A failing case is kept under the target directory's `fuzz-failures/` with the command
//! that failed, so it can be rerun by hand and turned into a corpus file.

mod mutate;
mod oracle;

use std::path::{Path, PathBuf};

use crate::common::root;
use mutate::{Rng, mutate_text, mutate_tile};
use oracle::{Limits, Verdict, run_case};

/// Cases of the quick run in the test suite.
pub const QUICK_CASES: u64 = 1500;

/// A seed input: the scenario, the data files beside it, and what may run on it.
struct Seed {
    /// Name of the scenario file in the case folder.
    scenario: &'static str,
    /// Its text.
    text: String,
    /// Data files it reads: (name in the case folder, bytes, text or binary).
    data: Vec<(String, Vec<u8>, bool)>,
    /// Whether the improved and guided methods are cheap enough here in a debug build.
    plans_fast: bool,
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn text(p: &Path) -> String {
    String::from_utf8(read(p)).expect("utf-8 seed")
}

/// A gently rolling 3-arc-second tile named `N47E008.hgt`, heights 470-500 m.
fn synthetic_tile() -> Vec<u8> {
    let n = 1201usize;
    let mut t = Vec::with_capacity(n * n * 2);
    for r in 0..n {
        for c in 0..n {
            let h = 485.0 + 15.0 * ((r as f64) * 0.01).sin() * ((c as f64) * 0.013).cos();
            // Heights of 470-500 m, well inside i16.
            #[allow(clippy::cast_possible_truncation)]
            let h = h.round() as i16;
            t.extend_from_slice(&h.to_be_bytes());
        }
    }
    t
}

fn seeds() -> Vec<Seed> {
    let root = root();
    let mut v = Vec::new();
    for name in ["paper-example1-a", "paper-example1-b", "paper-example2"] {
        v.push(Seed {
            scenario: "scene.toml",
            text: text(&root.join(format!("scenarios/{name}.toml"))),
            data: vec![],
            plans_fast: name != "paper-example2",
        });
    }
    let data = root.join("tests/data");
    v.push(Seed {
        scenario: "scene.toml",
        text: text(&data.join("all-kinds.toml")),
        data: vec![
            ("hill.asc".into(), read(&data.join("hill.asc")), true),
            ("tower.obj".into(), read(&data.join("tower.obj")), true),
        ],
        plans_fast: false,
    });
    let small = text(&root.join("crates/apfplan/tests/export/small.toml"));
    let srtm = small.replace(
        "[ground]\nkind = \"plane\"\nheight = 0.0\n",
        "[ground]\nkind = \"srtm\"\ntiles = [\"N47E008.hgt\"]\n",
    );
    assert_ne!(srtm, small, "the export scene's ground is a plane at 0");
    v.push(Seed {
        scenario: "scene.toml",
        text: small,
        data: vec![],
        plans_fast: true,
    });
    v.push(Seed {
        scenario: "scene.toml",
        text: srtm,
        data: vec![("N47E008.hgt".into(), synthetic_tile(), false)],
        plans_fast: true,
    });
    let corpus = root.join("tests/corpus");
    for name in crate::common::toml_names(&corpus).into_iter().step_by(4) {
        v.push(Seed {
            scenario: "scene.toml",
            text: String::from_utf8_lossy(&read(&corpus.join(&name))).into_owned(),
            data: vec![],
            plans_fast: false,
        });
    }
    v
}

/// The commands a case may run: all of them, or those `APFPLAN_FUZZ_COMMANDS` names.
struct Focus {
    /// The commands, a subset of [`COMMANDS`].
    commands: Vec<&'static str>,
    /// Whether every method runs on every seed (a focused run).
    every_method: bool,
}

/// The commands the fuzzer runs.
const COMMANDS: [&str; 4] = ["check", "probe", "plan", "export"];

impl Focus {
    fn from_env() -> Focus {
        let Ok(list) = std::env::var("APFPLAN_FUZZ_COMMANDS") else {
            return Focus {
                commands: COMMANDS.to_vec(),
                every_method: false,
            };
        };
        let commands: Vec<&'static str> = list
            .split(',')
            .map(|c| {
                let c = c.trim();
                *COMMANDS
                    .iter()
                    .find(|k| **k == c)
                    .unwrap_or_else(|| panic!("APFPLAN_FUZZ_COMMANDS: unknown command {c:?}"))
            })
            .collect();
        Focus {
            commands,
            every_method: true,
        }
    }

    /// A command drawn as the unfocused run draws it (9 in 20 `check`, 3 `probe`, 5 `plan`,
    /// 3 `export`), drawn again until it is one of the focus.
    fn draw(&self, rng: &mut Rng) -> &'static str {
        loop {
            let command = match rng.below(20) {
                0..=8 => "check",
                9..=11 => "probe",
                12..=16 => "plan",
                _ => "export",
            };
            if self.commands.contains(&command) {
                return command;
            }
        }
    }
}

/// One case: writes the mutated inputs into `dir` and returns the arguments to run.
fn build_case(seed: &Seed, focus: &Focus, rng: &mut Rng, dir: &Path) -> Vec<String> {
    let mut scenario = seed.text.clone();
    let mut data = seed.data.clone();
    for _ in 0..=rng.below(2) {
        if !data.is_empty() && rng.chance(0.3) {
            let k = rng.below(data.len());
            let (_, bytes, is_text) = &mut data[k];
            *bytes = if *is_text {
                mutate_text(&String::from_utf8_lossy(bytes), rng, false).into_bytes()
            } else {
                mutate_tile(bytes, rng)
            };
        } else {
            scenario = mutate_text(&scenario, rng, true);
        }
    }
    std::fs::write(dir.join(seed.scenario), &scenario).expect("write scenario");
    for (name, bytes, _) in &data {
        std::fs::write(dir.join(name), bytes).expect("write data");
    }
    if scenario.contains("\"fifo\"") {
        let made = std::process::Command::new("mkfifo")
            .arg(dir.join("fifo"))
            .status()
            .is_ok_and(|s| s.success());
        assert!(made, "mkfifo is needed for the fuzzer's special-file cases");
    }
    let s = seed.scenario.to_owned();
    let mut methods = vec!["traditional"];
    if seed.plans_fast || focus.every_method {
        methods.extend(["improved", "both", "guided", "auto"]);
    }
    let args: Vec<&str> = match focus.draw(rng) {
        "check" => vec!["check", &s, "--json"],
        "probe" => {
            let at = *rng.pick(&[
                "100,100,30",
                "330,440,40",
                "0,0,0",
                "1e308,0,0",
                "50,50,-1e9",
            ]);
            vec!["probe", &s, "--at", at, "--json"]
        }
        "plan" => vec![
            "plan",
            &s,
            "--method",
            *rng.pick(&methods[..]),
            "--out",
            "out",
            "--json",
        ],
        _ => {
            let format = *rng.pick(&["qgc-plan", "waypoints", "geojson"]);
            let margin = *rng.pick(&["0", "5", "35", "1000"]);
            vec![
                "export",
                &s,
                "--format",
                format,
                "--margin",
                margin,
                "--out",
                "mission.out",
            ]
        }
    };
    args.into_iter().map(str::to_owned).collect()
}

fn env_u64(key: &str, default: u64) -> u64 {
    std::env::var(key).ok().map_or(default, |v| {
        v.parse()
            .unwrap_or_else(|_| panic!("{key}={v}: not a number"))
    })
}

/// The quick fuzzing run of the test suite (see the module documentation).
#[test]
fn fuzz_the_binary_with_mutated_inputs() {
    let cases = env_u64("APFPLAN_FUZZ_CASES", QUICK_CASES);
    let seed = env_u64("APFPLAN_FUZZ_SEED", 1);
    let seeds = seeds();
    let focus = Focus::from_env();
    let base = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-{seed}"));
    let failures = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fuzz-failures");
    let _ = std::fs::remove_dir_all(&base);
    let limits = Limits::default();
    let threads: usize = 2;
    let verdicts: Vec<(u64, Vec<String>, Verdict)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let (seeds, base, limits, focus) = (&seeds, &base, &limits, &focus);
                scope.spawn(move || {
                    let mut out = Vec::new();
                    for case in (t as u64..cases).step_by(threads) {
                        let mut rng = Rng::new(seed, case);
                        let s = rng.pick(seeds);
                        let dir = base.join(case.to_string());
                        std::fs::create_dir_all(&dir).expect("case folder");
                        let args = build_case(s, focus, &mut rng, &dir);
                        let verdict = run_case(&dir, &args, limits);
                        if verdict.is_ok() {
                            let _ = std::fs::remove_dir_all(&dir);
                        }
                        out.push((case, args, verdict));
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("fuzz thread"))
            .collect()
    });
    let mut by_code = [0usize; 4];
    let mut bad = Vec::new();
    for (case, args, v) in &verdicts {
        match v {
            Verdict::Ok(code) => by_code[usize::try_from(*code).expect("0..=3")] += 1,
            Verdict::Failed(why) => {
                let kept = failures.join(format!("{seed}-{case}"));
                let _ = std::fs::remove_dir_all(&kept);
                let _ = std::fs::create_dir_all(failures.as_path());
                let _ = std::fs::rename(base.join(case.to_string()), &kept);
                bad.push(format!(
                    "case {case}: apfplan {} (in {}): {why}",
                    args.join(" "),
                    kept.display()
                ));
            }
        }
    }
    eprintln!(
        "fuzz: seed {seed}, {cases} cases: exit 0: {}, 1: {}, 2: {}, 3: {}, failed: {}",
        by_code[0],
        by_code[1],
        by_code[2],
        by_code[3],
        bad.len()
    );
    assert_eq!(verdicts.len() as u64, cases, "every case ran");
    assert!(
        bad.is_empty(),
        "{} of {cases} cases failed:\n{}",
        bad.len(),
        bad.iter().take(40).cloned().collect::<Vec<_>>().join("\n")
    );
}
