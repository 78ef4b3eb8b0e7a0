//! Criterion benches of the LQ solver on the planner's sizes (nx = 6, nu = 3), N in
//! {100, 1000, 10000}: the bare backward pass, the unconstrained and terminal-equality exact
//! solves, the box- and ball-constrained interior-point solves with a terminal equality, and
//! clarabel on the same constrained QPs as the baseline.
//!
//! Every benchmark runs twice: in wall time (criterion's default, group `lq_6x3`) and in the
//! CPU time of the benchmarking thread (`/proc/thread-self/schedstat`, group `lq_6x3_cpu`),
//! which does not count the time the thread waits for a core on a shared machine.
//!
//! `cargo bench -p ocp-lq --bench lq`

use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, Dyn, OMatrix, SMatrix, SVector, U3, U6};
use ocp_lq::{
    InputConstraint, Problem, Settings, Solver, Stage, Status, Terminal, TerminalEquality,
};

#[allow(dead_code, reason = "shared with the tests, which read more of it")]
#[path = "../tests/it/clarabel_ref.rs"]
mod clarabel_ref;

type M6 = SMatrix<f64, 6, 6>;
type M63 = SMatrix<f64, 6, 3>;

/// A deterministic generator (SplitMix64).
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The planner's LQ problem (docs/method.md section 4) with a random small field linearisation
/// `H(k)` (3 x 6, entries in +-0.01) at every stage: dt = 1 s, damping mu/m = 0.2,
/// alpha = beta = 1, `x0` = position error (-100, 50, -20) m at rest, terminal equality
/// `e(N) = 0` (3 rows).
fn planner_problem(n: usize) -> Problem<U6, U3> {
    let dt = 1.0;
    let mut rng = Rng(42);
    let i3 = SMatrix::<f64, 3, 3>::identity();
    let mut a = M6::identity();
    a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(i3 * dt));
    a.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(i3 * (1.0 - 0.2 * dt)));
    let mut b = M63::zeros();
    b.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(i3 * (0.5 * dt * dt)));
    b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(i3 * dt));
    let stages = (0..n)
        .map(|_| {
            let h = SMatrix::<f64, 3, 6>::from_fn(|_, _| 0.01 * rng.unit());
            let mut m = SMatrix::<f64, 3, 6>::zeros();
            m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(i3 * dt));
            m += h * (0.5 * dt * dt);
            let nn = i3 * (0.5 * dt * dt);
            let q = m.transpose() * m + h.transpose() * h;
            let s = m.transpose() * nn + h.transpose();
            let r = i3 * (dt.powi(4) / 4.0 + 1.0);
            Stage {
                a: a + b * h,
                b,
                c: SVector::zeros(),
                q: (q + q.transpose()) * 0.5,
                s,
                r,
                q_lin: SVector::zeros(),
                r_lin: SVector::zeros(),
            }
        })
        .collect();
    let mut c = OMatrix::<f64, Dyn, U6>::zeros(3);
    for i in 0..3 {
        c[(i, i)] = 1.0;
    }
    Problem {
        horizon: n,
        x0: SVector::<f64, 6>::from_column_slice(&[-100.0, 50.0, -20.0, 0.0, 0.0, 0.0]),
        stages,
        terminal: Terminal {
            q: M6::zeros(),
            q_lin: SVector::zeros(),
            equality: Some(TerminalEquality {
                c,
                d: DVector::zeros(3),
            }),
        },
        input_constraint: InputConstraint::None,
    }
}

/// The same problem with runtime sizes, for clarabel.
fn to_dyn(p: &Problem<U6, U3>) -> Problem<Dyn, Dyn> {
    let dm = |r: usize, c: usize, s: &[f64]| DMatrix::from_column_slice(r, c, s);
    Problem {
        horizon: p.horizon,
        x0: DVector::from_column_slice(p.x0.as_slice()),
        stages: p
            .stages
            .iter()
            .map(|s| Stage {
                a: dm(6, 6, s.a.as_slice()),
                b: dm(6, 3, s.b.as_slice()),
                c: DVector::from_column_slice(s.c.as_slice()),
                q: dm(6, 6, s.q.as_slice()),
                s: dm(6, 3, s.s.as_slice()),
                r: dm(3, 3, s.r.as_slice()),
                q_lin: DVector::from_column_slice(s.q_lin.as_slice()),
                r_lin: DVector::from_column_slice(s.r_lin.as_slice()),
            })
            .collect(),
        terminal: Terminal {
            q: dm(6, 6, p.terminal.q.as_slice()),
            q_lin: DVector::from_column_slice(p.terminal.q_lin.as_slice()),
            equality: p.terminal.equality.as_ref().map(|e| TerminalEquality {
                c: DMatrix::from_fn(e.c.nrows(), 6, |i, j| e.c[(i, j)]),
                d: e.d.clone(),
            }),
        },
        input_constraint: match &p.input_constraint {
            InputConstraint::None => InputConstraint::None,
            InputConstraint::Box { lower, upper } => InputConstraint::Box {
                lower: DVector::from_column_slice(lower.as_slice()),
                upper: DVector::from_column_slice(upper.as_slice()),
            },
            InputConstraint::Ball { radius } => InputConstraint::Ball { radius: *radius },
        },
    }
}

/// CPU time of the calling thread in nanoseconds, from `/proc/thread-self/schedstat` (its
/// first field); 0 where that file does not exist.
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0)
}

/// Criterion measurement: CPU time of the benchmarking thread.
struct CpuTime {
    wall: WallTime,
}

impl Measurement for CpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns().saturating_sub(i)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Values are nanoseconds, as for wall time.
        self.wall.formatter()
    }
}

fn wall(c: &mut Criterion) {
    benches(c, "lq_6x3");
}

fn cpu(c: &mut Criterion<CpuTime>) {
    benches(c, "lq_6x3_cpu");
}

fn benches<M: Measurement>(c: &mut Criterion<M>, name: &str) {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for n in [100, 1000, 10000] {
        let free = planner_problem(n);
        let mut no_eq = free.clone();
        no_eq.terminal.equality = None;
        no_eq.terminal.q = M6::identity();
        let mut solver = Solver::new(U6, U3, n, Settings::default()).expect("settings");
        // The bound: 60 % of the largest input of the unconstrained optimum, so it is active.
        let peak = solver
            .solve(&free)
            .expect("free solve")
            .u
            .iter()
            .fold(0.0_f64, |m, u| m.max(u.norm()));
        let bound = 0.6 * peak;
        let mut boxed = free.clone();
        boxed.input_constraint = InputConstraint::Box {
            lower: SVector::repeat(-bound / 3f64.sqrt()),
            upper: SVector::repeat(bound / 3f64.sqrt()),
        };
        let mut ball = free.clone();
        ball.input_constraint = InputConstraint::Ball { radius: bound };
        for p in [&boxed, &ball] {
            let sol = solver.solve(p).expect("constrained solve");
            assert_eq!(sol.status, Status::Solved, "N = {n}");
            eprintln!("N = {n}: {} interior-point iterations", sol.iterations);
        }

        g.bench_with_input(BenchmarkId::new("backward_pass", n), &no_eq, |b, p| {
            b.iter(|| solver.factorize(black_box(p)).expect("factorize"));
        });
        g.bench_with_input(BenchmarkId::new("validate", n), &no_eq, |b, p| {
            b.iter(|| black_box(p).validate().expect("valid"));
        });
        g.bench_with_input(BenchmarkId::new("unconstrained", n), &no_eq, |b, p| {
            b.iter(|| solver.solve(black_box(p)).map(|s| s.cost).expect("solve"));
        });
        g.bench_with_input(BenchmarkId::new("terminal_equality", n), &free, |b, p| {
            b.iter(|| solver.solve(black_box(p)).map(|s| s.cost).expect("solve"));
        });
        g.bench_with_input(BenchmarkId::new("box", n), &boxed, |b, p| {
            b.iter(|| solver.solve(black_box(p)).map(|s| s.cost).expect("solve"));
        });
        g.bench_with_input(BenchmarkId::new("ball", n), &ball, |b, p| {
            b.iter(|| solver.solve(black_box(p)).map(|s| s.cost).expect("solve"));
        });
        for (name, p) in [("clarabel_box", &boxed), ("clarabel_ball", &ball)] {
            let qp = clarabel_ref::sparse_qp(&to_dyn(p));
            g.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter_batched(
                    || clarabel_ref::clarabel_solver(&qp),
                    |mut s| {
                        clarabel::solver::IPSolver::solve(&mut s);
                        s.solution.obj_val
                    },
                    criterion::BatchSize::LargeInput,
                );
            });
        }
    }
    g.finish();
}

criterion_group!(lq, wall);
criterion_group! {
    name = lq_cpu;
    config = Criterion::default().with_measurement(CpuTime { wall: WallTime });
    targets = cpu
}
criterion_main!(lq, lq_cpu);
