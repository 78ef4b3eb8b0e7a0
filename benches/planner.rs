//! Both planning methods on every shipped scenario, in one run: the traditional APF is the
//! baseline of the improved method. Also one receding-horizon step with a 100-step window,
//! against the bare exact LQ solve of the same 100-stage problem.
//!
//! `cargo bench -p benches --bench planner -- --warm-up-time 1 --measurement-time 3`
//!
//! Before timing, each improved plan's split of time (field evaluations for the
//! linearisations, LQ solves, rollouts on the true field) is printed from its statistics.

use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix6, Matrix6x3, Vector3};
use ocp_lq::{InputConstraint, Problem, Solver, Stage, Terminal, TerminalEquality};
use planner::receding::Controller;
use planner::{improved, traditional};

fn scenarios() -> Vec<apfplan::scenario::Scenario> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("the scenarios folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| apfplan::scenario::load(p).expect("shipped scenarios are valid"))
        .collect()
}

fn methods(c: &mut Criterion) {
    for sc in scenarios() {
        let settings = sc.settings();
        let (field, start) = (sc.field(), sc.mission.start);
        let plan = improved::plan(field, start, &settings).expect("valid");
        if let Some(it) = &plan.iterations {
            println!(
                "{}: improved {} in {:.1} ms: field {:.1} ms, LQ {:.1} ms ({} solves), rollouts {:.1} ms",
                sc.name,
                plan.status,
                plan.plan_time_ms,
                it.field_time_ms,
                it.lq_time_ms,
                it.lq_solves,
                it.rollout_time_ms
            );
        }
        let mut group = c.benchmark_group(format!("plan/{}", sc.name));
        group.sample_size(10);
        group.bench_function("traditional (baseline)", |b| {
            b.iter(|| traditional::plan(field, start, &settings).expect("valid"));
        });
        group.bench_function("improved", |b| {
            b.iter(|| improved::plan(field, start, &settings).expect("valid"));
        });
        group.finish();
    }
}

/// The double-integrator-with-damping stage of the planner's linear model, for the baseline.
fn lti_stage(dt: f64, c: f64) -> Stage<nalgebra::Const<6>, nalgebra::Const<3>> {
    let mut a = Matrix6::identity();
    let mut b = Matrix6x3::zeros();
    for i in 0..3 {
        a[(i, i + 3)] = dt - 0.5 * dt * dt * c;
        a[(i + 3, i + 3)] = 1.0 - dt * c;
        b[(i, i)] = 0.5 * dt * dt;
        b[(i + 3, i)] = dt;
    }
    let q = Matrix6::identity() * 1e-3;
    let r = nalgebra::Matrix3::identity() * 1.25;
    Stage::new(a, b, q, r)
}

fn receding(c: &mut Criterion) {
    let sc = apfplan::scenario::builtin_default().expect("the built-in scenario");
    let settings = sc.settings();
    let mut ctl = Controller::new(sc.field(), &settings).expect("valid");
    // Where the traditional APF stalls in paper example 1 (start B): the field is active.
    let p = Vector3::new(340.0, 445.0, 40.0);
    let v = Vector3::new(1.0, 0.5, 0.0);
    let mut group = c.benchmark_group("receding step, 100-step window");
    group.bench_function("planner step (linearise + LQ + projection)", |b| {
        b.iter(|| ctl.control(p, v, 100, true).expect("solvable"));
    });
    let mut cm = nalgebra::OMatrix::<f64, nalgebra::Dyn, nalgebra::Const<6>>::zeros(3);
    for i in 0..3 {
        cm[(i, i)] = 1.0;
    }
    let problem = Problem {
        horizon: 100,
        x0: nalgebra::Vector6::new(-260.0, -155.0, 0.0, 1.0, 0.5, 0.0),
        stages: vec![lti_stage(settings.dt, 0.2)],
        terminal: Terminal {
            q: Matrix6::zeros(),
            q_lin: nalgebra::Vector6::zeros(),
            equality: Some(TerminalEquality {
                c: cm,
                d: nalgebra::DVector::zeros(3),
            }),
        },
        input_constraint: InputConstraint::None,
    };
    let mut solver = Solver::for_problem(&problem, ocp_lq::Settings::default()).expect("valid");
    group.bench_function("baseline: exact LQ solve of the same size", |b| {
        b.iter(|| solver.solve(&problem).expect("solvable").u[0]);
    });
    group.finish();
}

criterion_group!(benches, receding, methods);
criterion_main!(benches);
