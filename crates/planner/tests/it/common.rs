//! Scenes built in code for the tests.

use apf_field::{Field, FieldParams, Ground, Obstacle, Repulsion};
use nalgebra::Vector3;

/// `Vector3::new` for short.
pub fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// A field of balls `(center, radius)` with one repulsion, optional plane ground at 0.
pub fn ball_field(
    params: FieldParams,
    target: Vector3<f64>,
    balls: &[(Vector3<f64>, f64)],
    repulsion: Repulsion,
    ground: bool,
) -> Field {
    let obstacles = balls
        .iter()
        .map(|&(c, r)| {
            Obstacle::ball(c, r)
                .expect("valid ball")
                .with_repulsion(repulsion)
        })
        .collect();
    let ground = ground.then(|| {
        Ground::plane(0.0)
            .expect("valid plane")
            .with_repulsion(Repulsion::new(10.0, 0.2, 15.0).expect("valid repulsion"))
    });
    Field::new(params, target, obstacles, ground).expect("valid field")
}
