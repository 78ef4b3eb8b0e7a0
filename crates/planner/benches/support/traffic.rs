//! The online benches' traffic scene, shared by `benches/online.rs` and
//! `examples/replan_instructions.rs`: a UAV cruising through seeded balls moving at constant
//! velocity in open space.

use apf_field::{Field, FieldParams, Motion, Obstacle, Repulsion};
use nalgebra::Vector3;
use planner::Settings;

/// A deterministic pseudo-random sequence in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// The UAV's position at the first replan, m.
pub const START: Vector3<f64> = Vector3::new(0.0, 0.0, 30.0);
/// Its velocity then, m/s.
pub const CRUISE: Vector3<f64> = Vector3::new(5.0, 0.0, 0.0);

/// `count` balls moving at constant velocity through `[0, 400] x [-200, 200] x [5, 60]`, none
/// within 25 m of the start; target 500 m ahead.
pub fn traffic(count: usize) -> Field {
    let mut rng = Lcg(42);
    let mut obstacles = Vec::with_capacity(count);
    let mut motions = Vec::with_capacity(count);
    let repulsion = Repulsion::new(10.0, 0.2, 15.0).expect("valid repulsion");
    while obstacles.len() < count {
        let c = Vector3::new(
            rng.range(0.0, 400.0),
            rng.range(-200.0, 200.0),
            rng.range(5.0, 60.0),
        );
        let r = rng.range(3.0, 8.0);
        let w = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * 4.0 / 2f64.sqrt();
        if (c - START).norm() < 25.0 + r {
            continue;
        }
        obstacles.push(
            Obstacle::ball(c, r)
                .expect("valid ball")
                .with_repulsion(repulsion),
        );
        motions.push(Motion::constant_velocity(w).expect("finite velocity"));
    }
    Field::new(
        FieldParams::default(),
        Vector3::new(500.0, 0.0, 30.0),
        obstacles,
        None,
    )
    .expect("valid field")
    .with_motions(motions)
    .expect("one motion per obstacle")
}

/// The replanner's settings: `dt` = 0.1 s, one thread.
pub fn settings() -> Settings {
    Settings {
        dt: 0.1,
        parallel: false,
        ..Settings::default()
    }
}
