//! `ocp-lq-solve`: solves an LQ problem given as JSON and prints the solution as JSON.
//!
//! ```sh
//! cargo run --release -p ocp-lq --features cli --bin ocp-lq-solve -- crates/ocp-lq/problems/double-integrator.json
//! ```
//!
//! A binary behind the `cli` feature (not an example, which would build the crate's
//! benchmark and test dependencies first).
//!
//! Before allocating, the solver's memory is estimated by
//! [`Solver::workspace_bytes`](ocp_lq::Solver::workspace_bytes); a problem that needs more
//! than the budget (2 GiB, raised by `--memory-budget GIB`) is refused as invalid input, with
//! the estimate in the message, before anything is allocated:
//!
//! ```sh
//! ocp-lq-solve --memory-budget 16 long-horizon.json
//! ```
//!
//! The problem (matrices as lists of rows; a `stages` list of one entry applies to every step;
//! `c`, `S`, `q`, `r`, `terminal.q`, `terminal.equality`, `u_bounds`, `input_mode` optional):
//!
//! ```json
//! { "horizon": 50, "x0": [1.0, 0.0],
//!   "stages": [ { "A": [[1.0, 0.1], [0.0, 1.0]], "B": [[0.005], [0.1]], "c": [0.0, 0.0],
//!                 "Q": [[1.0, 0.0], [0.0, 0.1]], "S": [[0.0], [0.0]], "R": [[0.01]],
//!                 "q": [0.0, 0.0], "r": [0.0] } ],
//!   "terminal": { "Q": [[10.0, 0.0], [0.0, 1.0]], "q": [0.0, 0.0],
//!                 "equality": { "C": [[1.0, 0.0]], "d": [0.0] } },
//!   "u_bounds": { "kind": "box", "lower": [-1.0], "upper": [1.0] },
//!   "input_mode": "optimal" }
//! ```
//!
//! `u_bounds` may also be `{ "kind": "ball", "radius": 1.0 }`; `input_mode` is `"optimal"`
//! (default) or `"clip"` (the paper's clipping heuristic). The answer on stdout is
//! `{ "status": "solved", "cost", "x", "u", "terminal_multiplier", "iterations", "residuals" }`
//! with exit status 0 (also for `"clipped"`); an infeasible or unsolved problem prints its
//! status, the last iterate and an `error` and exits with 1; bad input prints
//! `{ "status": "invalid", "error": ... }` and exits with 2. `cost` is the cost of `x`, `u` for
//! `"solved"` (the optimum) and `"clipped"` (the clipped rollout), and `null` for every other
//! status, whose last iterate is no solution.

use std::process::ExitCode;

use ocp_lq::nalgebra::{DMatrix, DVector, Dyn};
use ocp_lq::{
    InputConstraint, InputMode, Problem, Settings, Solution, Solver, Stage, Status, Terminal,
    TerminalEquality,
};
use serde::Deserialize;
use serde_json::json;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemFile {
    horizon: usize,
    x0: Vec<f64>,
    stages: Vec<StageFile>,
    terminal: TerminalFile,
    #[serde(default)]
    u_bounds: Option<Bounds>,
    #[serde(default)]
    input_mode: Option<Mode>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case, reason = "the JSON keys are the paper's matrix names")]
struct StageFile {
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    #[serde(default)]
    c: Option<Vec<f64>>,
    Q: Vec<Vec<f64>>,
    #[serde(default)]
    S: Option<Vec<Vec<f64>>>,
    R: Vec<Vec<f64>>,
    #[serde(default)]
    q: Option<Vec<f64>>,
    #[serde(default)]
    r: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case, reason = "the JSON keys are the paper's matrix names")]
struct TerminalFile {
    Q: Vec<Vec<f64>>,
    #[serde(default)]
    q: Option<Vec<f64>>,
    #[serde(default)]
    equality: Option<EqualityFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case, reason = "the JSON keys are the paper's matrix names")]
struct EqualityFile {
    C: Vec<Vec<f64>>,
    d: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
enum Bounds {
    Box { lower: Vec<f64>, upper: Vec<f64> },
    Ball { radius: f64 },
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum Mode {
    Optimal,
    Clip,
}

/// A matrix from a list of rows; `what` names it in the error.
fn matrix(rows: &[Vec<f64>], what: &str) -> Result<DMatrix<f64>, String> {
    let ncols = rows.first().map_or(0, Vec::len);
    if rows.iter().any(|r| r.len() != ncols) {
        return Err(format!("{what}: rows of different lengths"));
    }
    Ok(DMatrix::from_row_iterator(
        rows.len(),
        ncols,
        rows.iter().flatten().copied(),
    ))
}

fn build(f: &ProblemFile) -> Result<Problem<Dyn, Dyn>, String> {
    let nx = f.x0.len();
    let mut stages = Vec::with_capacity(f.stages.len());
    for (k, s) in f.stages.iter().enumerate() {
        let b = matrix(&s.B, &format!("stage {k} B"))?;
        let nu = b.ncols();
        stages.push(Stage {
            a: matrix(&s.A, &format!("stage {k} A"))?,
            c: s.c
                .as_ref()
                .map_or_else(|| DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            q: matrix(&s.Q, &format!("stage {k} Q"))?,
            s: match &s.S {
                Some(m) => matrix(m, &format!("stage {k} S"))?,
                None => DMatrix::zeros(nx, nu),
            },
            r: matrix(&s.R, &format!("stage {k} R"))?,
            q_lin: s
                .q
                .as_ref()
                .map_or_else(|| DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            r_lin: s
                .r
                .as_ref()
                .map_or_else(|| DVector::zeros(nu), |v| DVector::from_column_slice(v)),
            b,
        });
    }
    let t = &f.terminal;
    let equality = match &t.equality {
        Some(e) => Some(TerminalEquality {
            c: matrix(&e.C, "terminal equality C")?,
            d: DVector::from_column_slice(&e.d),
        }),
        None => None,
    };
    Ok(Problem {
        horizon: f.horizon,
        x0: DVector::from_column_slice(&f.x0),
        stages,
        terminal: Terminal {
            q: matrix(&t.Q, "terminal Q")?,
            q_lin: t
                .q
                .as_ref()
                .map_or_else(|| DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            equality,
        },
        input_constraint: match &f.u_bounds {
            None => InputConstraint::None,
            Some(Bounds::Box { lower, upper }) => InputConstraint::Box {
                lower: DVector::from_column_slice(lower),
                upper: DVector::from_column_slice(upper),
            },
            Some(Bounds::Ball { radius }) => InputConstraint::Ball { radius: *radius },
        },
    })
}

fn rows(v: &[DVector<f64>]) -> Vec<Vec<f64>> {
    v.iter().map(|x| x.as_slice().to_vec()).collect()
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Solved => "solved",
        Status::Clipped => "clipped",
        Status::Infeasible => "infeasible",
        Status::MaxIterations => "max_iterations",
        Status::NumericalError => "numerical_error",
    }
}

/// Whether the answer reports a cost: only when `x`, `u` are a solution (the optimum, or the
/// clipped rollout of the heuristic).
fn reports_cost(status: Status) -> bool {
    matches!(status, Status::Solved | Status::Clipped)
}

fn answer(sol: &Solution<Dyn, Dyn>) -> serde_json::Value {
    let r = &sol.residuals;
    let mut v = json!({
        "status": status_name(sol.status),
        "cost": reports_cost(sol.status).then_some(sol.cost),
        "x": rows(&sol.x),
        "u": rows(&sol.u),
        "terminal_multiplier": sol.terminal_multiplier.as_slice(),
        "iterations": sol.iterations,
        "residuals": {
            "stationarity": r.stationarity,
            "terminal": r.terminal,
            "input_violation": r.input_violation,
            "complementarity": r.complementarity,
        },
    });
    match sol.status {
        Status::Solved | Status::Clipped => {}
        Status::Infeasible => {
            v["error"] = json!("the input bounds make the terminal equality unreachable");
        }
        Status::MaxIterations => v["error"] = json!("iteration limit reached"),
        Status::NumericalError => v["error"] = json!("the interior-point method stalled"),
    }
    v
}

/// The default memory budget of the solver, bytes (2 GiB).
pub const DEFAULT_BUDGET: usize = 2 << 30;

/// Bytes per GiB.
const GIB: f64 = (1_u64 << 30) as f64;

/// Refuses a problem whose solver would need more than `budget` bytes.
///
/// # Errors
/// A message with the estimate, the budget and the flag that raises it.
fn check_budget(problem: &Problem<Dyn, Dyn>, budget: usize) -> Result<(), String> {
    let nc = problem
        .terminal
        .equality
        .as_ref()
        .map_or(0, |e| e.c.nrows());
    let (nx, nu) = (problem.nx(), problem.nu());
    let need = Solver::workspace_bytes(Dyn(nx), Dyn(nu), problem.horizon, nc);
    if need <= budget {
        return Ok(());
    }
    Err(format!(
        "horizon {} with nx = {nx}, nu = {nu} needs about {:.2} GiB of solver memory \
         (Solver::workspace_bytes), more than the budget of {:.2} GiB; \
         raise it with --memory-budget GIB",
        problem.horizon,
        need as f64 / GIB,
        budget as f64 / GIB,
    ))
}

fn invalid(msg: &str) -> (serde_json::Value, u8) {
    (json!({ "status": "invalid", "error": msg }), 2)
}

/// Reads the problem file at `path`: the problem and the settings its `input_mode` asks for.
///
/// # Errors
/// A message naming the file and what is wrong with it.
pub fn load(path: &str) -> Result<(Problem<Dyn, Dyn>, Settings), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let file: ProblemFile = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let problem = build(&file).map_err(|e| format!("{path}: {e}"))?;
    let settings = Settings {
        input_mode: match file.input_mode.unwrap_or(Mode::Optimal) {
            Mode::Optimal => InputMode::Optimal,
            Mode::Clip => InputMode::Clip,
        },
        ..Settings::default()
    };
    Ok((problem, settings))
}

/// Solves the problem file at `path` within [`DEFAULT_BUDGET`]: the answer JSON and the exit
/// code (0 solved or clipped, 1 another status, 2 invalid input or beyond the budget).
pub fn run(path: &str) -> (serde_json::Value, u8) {
    run_within(path, DEFAULT_BUDGET)
}

/// [`run`] with a memory budget of `budget` bytes for the solver.
pub fn run_within(path: &str, budget: usize) -> (serde_json::Value, u8) {
    let (problem, settings) = match load(path) {
        Ok(v) => v,
        Err(e) => return invalid(&e),
    };
    if let Err(e) = check_budget(&problem, budget) {
        return invalid(&format!("{path}: {e}"));
    }
    let mut solver = match Solver::for_problem(&problem, settings) {
        Ok(s) => s,
        Err(e) => return invalid(&format!("{path}: {e}")),
    };
    match solver.solve(&problem) {
        Ok(sol) => {
            let code = u8::from(!reports_cost(sol.status));
            (answer(sol), code)
        }
        Err(e) => invalid(&format!("{path}: {e}")),
    }
}

/// The problem path and the memory budget in bytes from `[--memory-budget GIB] PROBLEM.json`.
///
/// # Errors
/// The usage, or what is wrong with the budget.
fn parse_args(args: &[String]) -> Result<(&str, usize), String> {
    const USAGE: &str = "usage: ocp-lq-solve [--memory-budget GIB] PROBLEM.json";
    match args {
        [path] if !path.starts_with("--") => Ok((path, DEFAULT_BUDGET)),
        [flag, gib, path] | [path, flag, gib] if flag == "--memory-budget" => {
            let gib: f64 = gib
                .parse()
                .map_err(|e| format!("--memory-budget {gib}: {e}; {USAGE}"))?;
            if !(gib.is_finite() && gib > 0.0) {
                return Err(format!(
                    "--memory-budget {gib}: not a positive size; {USAGE}"
                ));
            }
            // Saturating float-to-integer conversion: a budget beyond usize::MAX is no limit.
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "positive, saturating"
            )]
            let bytes = (gib * GIB) as usize;
            Ok((path, bytes))
        }
        _ => Err(USAGE.to_owned()),
    }
}

/// Prints the answer on stdout; `false` if stdout is closed (no panic on a broken pipe).
fn emit(v: &serde_json::Value) -> bool {
    use std::io::Write;
    writeln!(std::io::stdout().lock(), "{v}").is_ok()
}

#[allow(
    dead_code,
    reason = "the tests include this file as a module and call `run`"
)]
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (v, code) = match parse_args(&args) {
        Ok((path, budget)) => run_within(path, budget),
        Err(e) => invalid(&e),
    };
    if emit(&v) {
        ExitCode::from(code)
    } else {
        ExitCode::from(1)
    }
}
