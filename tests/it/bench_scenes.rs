//! The guide bench of the planner crate cannot load `scenarios/` (the loader is in `cli`),
//! so it builds the paper scenes in code (`crates/planner/tests/it/paper_scenes.rs`). Here
//! those fields are checked against the shipped files, so the bench cannot drift from them:
//! the same constants, target, start and obstacles, and the same force and clearance at every
//! point of a lattice over the scene.

use apf_field::Field;
use approx::assert_relative_eq;
use nalgebra::Vector3;

use crate::paper_scenes::{paper_example1_b, paper_example2};
use crate::scenes::load;

/// Relative agreement of forces and clearances: both fields are built from the same numbers,
/// so they agree to rounding.
const EPS: f64 = 1e-9;

/// Asserts `coded` is the field of `scenarios/<name>` from the same start, on a lattice of
/// `steps^3` points over the scenario's space.
fn assert_same_scene(name: &str, coded: &Field, start: Vector3<f64>, steps: usize) {
    let sc = load(name);
    let shipped = sc.field();
    assert_eq!(start, sc.mission.start, "{name}: start");
    assert_eq!(coded.target(), shipped.target(), "{name}: target");
    assert_eq!(coded.params(), shipped.params(), "{name}: constants");
    assert_eq!(
        coded.obstacles().len(),
        shipped.obstacles().len(),
        "{name}: obstacles"
    );
    assert_eq!(
        coded.ground().is_some(),
        shipped.ground().is_some(),
        "{name}: ground"
    );
    assert_relative_eq!(
        coded.repulsion_sum(),
        shipped.repulsion_sum(),
        max_relative = EPS
    );
    let (lo, hi) = (sc.space.min, sc.space.max);
    for i in 0..steps {
        for j in 0..steps {
            for k in 0..steps {
                let t = |n: usize| (n as f64 + 0.5) / steps as f64;
                let p = lo + (hi - lo).component_mul(&Vector3::new(t(i), t(j), t(k)));
                let (a, b) = (coded.field_force(&p), shipped.field_force(&p));
                assert_relative_eq!(a, b, epsilon = EPS, max_relative = EPS);
                let (a, b) = (coded.clearance(&p), shipped.clearance(&p));
                assert_eq!(a.is_some(), b.is_some(), "{name}: clearance at {p}");
                if let (Some(a), Some(b)) = (a, b) {
                    assert_relative_eq!(a.distance, b.distance, epsilon = EPS, max_relative = EPS);
                }
            }
        }
    }
}

#[test]
fn the_bench_scenes_are_the_shipped_scenarios() {
    let (field, start) = paper_example1_b();
    assert_same_scene("paper-example1-b.toml", &field, start, 12);
    let (field, start) = paper_example2();
    assert_same_scene("paper-example2.toml", &field, start, 12);
}
