//! The shortest-path reference of the family table (`tests/examples/support/shortest.rs`)
//! against a shortest path known in closed form.

use apf_field::{Bounds, Field, FieldParams, Obstacle};
use nalgebra::{UnitQuaternion, Vector3};

#[path = "../examples/support/shortest.rs"]
mod shortest;

/// The length of the shortest path in the plane from `(0, 0)` round a slab `x in [95, 105]`,
/// `y in [-30, 30]` to `(200, 0)` at clearance `c`: a tangent to the circle of radius `c` about
/// the corner `(95, 30)`, the arc round it, 10 m along `y = 30 + c`, and the mirror image.
fn round_the_slab(c: f64) -> f64 {
    let d = (95f64 * 95.0 + 30.0 * 30.0).sqrt();
    let tangent = (d * d - c * c).sqrt();
    // The tangent's heading above the x axis; the arc turns it back to the x axis.
    let heading = 30f64.atan2(95.0) + (c / d).asin();
    2.0 * (tangent + c * heading) + 10.0
}

#[test]
fn the_reference_round_a_slab_is_within_half_a_permille_of_the_shortest_path() {
    let slab = Obstacle::cuboid(
        Vector3::new(100.0, 0.0, 50.0),
        Vector3::new(5.0, 30.0, 80.0),
        UnitQuaternion::identity(),
    )
    .expect("valid");
    let field = Field::new(
        FieldParams::default(),
        Vector3::new(200.0, 0.0, 50.0),
        vec![slab],
        None,
    )
    .expect("valid");
    let space = Bounds {
        min: Vector3::new(-20.0, -60.0, 0.0),
        max: Vector3::new(220.0, 60.0, 100.0),
    };
    let start = Vector3::new(0.0, 0.0, 50.0);
    let r = shortest::shortest(&field, start, &space, 1.0, 1_000_000)
        .expect("proven")
        .expect("a path");
    // The reference keeps 0.99 m (1 m less the proof's tolerance): no shorter than the
    // shortest path at 0.99 m, and the tautened polyline comes within 0.05 % of the one at 1 m
    // (measured: 0.0015 %, 209.8735 m against 209.8704 m).
    let (lower, exact) = (round_the_slab(0.99), round_the_slab(1.0));
    assert!(r.length_m >= lower, "{} < {lower}", r.length_m);
    assert!(r.length_m <= 1.0005 * exact, "{} vs {exact}", r.length_m);
    // The string-pulled lattice path alone is longer: the lattice points keep 1 + 0.87 h.
    assert!(r.lattice_length_m > r.length_m, "{}", r.lattice_length_m);
    assert!(r.resolution > 0.0);
    for w in r.points.windows(2) {
        assert!(
            field
                .segment_is_clear(&w[0], &w[1], 1.0, 0.01)
                .expect("finite"),
            "{w:?}"
        );
    }
}
