//! Scenes built in code for the tests, and checks more than one file makes. (Also compiled
//! into the workspace `tests` crate, for the same checks on the shipped scenarios.)

use apf_field::{Field, FieldParams, Ground, Obstacle, Repulsion};
use nalgebra::Vector3;
use planner::{Settings, improved};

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

/// The improved plan on one thread equals the plan on two, bit for bit, statistics included
/// (but for their times).
pub fn assert_threads_agree(field: &Field, start: Vector3<f64>) {
    let two = Settings::default();
    assert!(two.parallel, "two threads by default");
    let one = Settings {
        parallel: false,
        ..Settings::default()
    };
    let a = improved::plan(field, start, &two).expect("valid");
    let b = improved::plan(field, start, &one).expect("valid");
    assert_eq!(a.samples, b.samples);
    assert_eq!(a.metrics, b.metrics);
    assert_eq!((a.status, &a.reason), (b.status, &b.reason));
    // The statistics too, but for the times.
    let untimed = |p: &planner::Plan| {
        let mut it = p.iterations.clone().expect("stats");
        (it.field_time_ms, it.lq_time_ms, it.rollout_time_ms) = (0.0, 0.0, 0.0);
        it
    };
    assert_eq!(untimed(&a), untimed(&b));
}
