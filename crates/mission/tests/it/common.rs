//! Helpers shared by the test modules.

use apf_field::{Field, FieldParams, Obstacle};
use nalgebra::Vector3;

/// The distance from `p` to the closed segment `[a, b]`, written out independently of the
/// crate's own helper.
pub fn dist_to_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let l2 = ab.dot(&ab);
    if l2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / l2).clamp(0.0, 1.0);
    (a + ab * t - p).norm()
}

/// The distance from `p` to the polyline `path`.
pub fn dist_to_polyline(p: &Vector3<f64>, path: &[Vector3<f64>]) -> f64 {
    path.windows(2)
        .map(|w| dist_to_segment(p, &w[0], &w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// A field without obstacles and ground.
pub fn empty_field(target: Vector3<f64>) -> Field {
    Field::new(FieldParams::default(), target, vec![], None).unwrap()
}

/// A plan bending around a ball: `n + 1` points from (0, 0, 20) to (400, 0, 20) along the
/// curve `y = 60 sin(pi x / 400)`, which bulges to +y over the ball of [`arc_ball`].
pub fn arc_plan(n: usize) -> Vec<Vector3<f64>> {
    (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            let x = 400.0 * t;
            let y = 60.0 * (std::f64::consts::PI * t).sin();
            Vector3::new(x, y, 20.0)
        })
        .collect()
}

/// The ball the arc plan bends around: centre (200, 20, 20), radius 25, so the chord y = 0
/// cuts through it while the arc (y = 60 at x = 200) passes 15 m from its surface.
pub fn arc_ball() -> Obstacle {
    Obstacle::ball(Vector3::new(200.0, 20.0, 20.0), 25.0).unwrap()
}
