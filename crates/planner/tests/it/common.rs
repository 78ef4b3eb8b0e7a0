//! Scenes built in code for the tests, and checks more than one file makes. (Also compiled
//! into the workspace `tests` crate, for the same checks on the shipped scenarios.)

use apf_field::{Field, FieldParams, Ground, Obstacle, Part, Repulsion, rotation_from_rpy_degrees};
use nalgebra::Vector3;
use planner::{Plan, Settings, improved};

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

/// A U-shaped compound opening towards -x, its cavity centred on the x axis at `x0`: walls 8 m
/// thick and 120 m tall, a cavity 24 m wide, the paper's repulsion (`eps` 30, `l` 0.1, `d0` 30 m).
pub fn u_trap(x0: f64) -> Obstacle {
    let rot = rotation_from_rpy_degrees(0.0, 0.0, 0.0).expect("valid angles");
    let part = |c: Vector3<f64>, h: Vector3<f64>| Part::cuboid(c, h, rot).expect("valid cuboid");
    Obstacle::compound(vec![
        part(v3(x0 + 16.0, 0.0, 0.0), v3(4.0, 20.0, 60.0)),
        part(v3(x0 - 4.0, 16.0, 0.0), v3(16.0, 4.0, 60.0)),
        part(v3(x0 - 4.0, -16.0, 0.0), v3(16.0, 4.0, 60.0)),
    ])
    .expect("valid compound")
    .with_repulsion(Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion"))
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

/// The cost `J = alpha/2 sum |p(k+1) - p(k)|^2 + beta/2 sum |a(k)|^2` of a plan, recomputed
/// here from its samples (every sample but the last applies its `a`).
pub fn cost_of(plan: &Plan, settings: &Settings) -> f64 {
    plan.samples
        .windows(2)
        .map(|w| {
            0.5 * settings.alpha * (w[1].p - w[0].p).norm_squared()
                + 0.5 * settings.beta * w[0].a.norm_squared()
        })
        .sum()
}
