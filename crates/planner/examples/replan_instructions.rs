//! One replan of the online bench (`benches/online.rs`, `replan/improved-{count}-movers`), run
//! a fixed number of times from copies of the same replanner, for instruction counts that the
//! machine's load does not change:
//!
//! ```sh
//! cargo build --release -p planner --example replan_instructions
//! valgrind --tool=callgrind --toggle-collect='*replan_instructions*timed*' \
//!     target/release/examples/replan_instructions 100 50
//! ```
//!
//! then the program total over the runs (50) is the count of one replan. Arguments: the number
//! of movers (default 100) and of runs (default 50). It prints a digest of the last plan's
//! samples, so that two builds can be shown to plan the same bit for bit, and the mean wall
//! time (with every copy made beforehand, so the copies' caches are cold).

use std::hash::{DefaultHasher, Hash, Hasher};
use std::time::Instant;

use apf_field::Field;
use nalgebra::Vector3;
use planner::Method;
use planner::online::{BoundSolve, Replanner, WindowPlan, known_world};

#[path = "../benches/support/traffic.rs"]
mod traffic;

use traffic::{CRUISE, START, settings, traffic};

/// The timed replan, a function of its own so that a profiler can collect it alone.
#[inline(never)]
fn timed(r: &mut Replanner, known: &Field, p: Vector3<f64>, v: Vector3<f64>) -> WindowPlan {
    r.replan(known, 0.5, p, v).expect("valid")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let count: usize = args
        .next()
        .map_or(100, |s| s.parse().expect("a mover count"));
    let runs: usize = args.next().map_or(50, |s| s.parse().expect("a run count"));
    let world = traffic(count);
    let window = 100;
    #[allow(clippy::cast_precision_loss, reason = "a window of 100 steps")]
    let span = window as f64 * settings().dt;
    // The replanner after a plan from 0.5 s before, as in the bench.
    let mut warm = Replanner::new(settings(), window)
        .expect("valid settings")
        .with_method(Method::Improved)
        .expect("an online method")
        .with_bound(BoundSolve::Exact);
    let before = known_world(&world, 0.0, &START, None, span).expect("valid");
    let first = warm.replan(&before, 0.0, START, CRUISE).expect("valid");
    let (p, v, _) = first.reference(0.5);
    let known = known_world(&world, 0.5, &p, None, span).expect("valid");
    let mut copies: Vec<Replanner> = (0..runs).map(|_| warm.clone()).collect();
    let clock = Instant::now();
    let plans: Vec<WindowPlan> = copies.iter_mut().map(|r| timed(r, &known, p, v)).collect();
    let elapsed = clock.elapsed();
    let last = plans.last().expect("at least one run");
    let mut h = DefaultHasher::new();
    format!("{:?}", last.samples).hash(&mut h);
    #[allow(clippy::cast_precision_loss, reason = "a handful of runs")]
    let mean_us = elapsed.as_secs_f64() * 1e6 / runs.max(1) as f64;
    println!(
        "{count} movers, {runs} runs: digest {:016x}, {mean_us:.1} us a replan, {} \
         re-linearisation(s), {:?}",
        h.finish(),
        last.relinearisations,
        last.lq_outcomes
    );
}
