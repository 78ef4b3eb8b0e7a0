//! Reference interpolation.

use nalgebra::Vector3;
use proptest::prelude::*;
use quadrotor::{Interpolation, Reference, ReferenceSample};

fn planner_samples(accels: &[Vector3<f64>], dt: f64) -> Vec<ReferenceSample> {
    let mut p = Vector3::new(1.0, 2.0, 3.0);
    let mut v = Vector3::new(4.0, -1.0, 0.5);
    let mut out = Vec::new();
    for (k, a) in accels.iter().enumerate() {
        out.push(ReferenceSample {
            t: k as f64 * dt,
            position: p,
            velocity: v,
            acceleration: *a,
        });
        p += v * dt + a * (0.5 * dt * dt);
        v += a * dt;
    }
    out
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    (-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On the planner's samples (`p(k+1) = p + dt v + dt^2/2 a`, `v(k+1) = v + dt a`) the
    /// cubic Hermite is the constant-acceleration motion between samples: at `t_k + s`,
    /// `p = p_k + v_k s + a_k s^2 / 2`, `v = v_k + a_k s`, `a = a_k` (1e-9).
    #[test]
    fn cubic_hermite_is_exact_on_planner_samples(
        accels in proptest::collection::vec(vec3(), 3..8),
        dt in 0.2f64..2.0,
        frac in 0.0f64..1.0,
    ) {
        let samples = planner_samples(&accels, dt);
        let reference = Reference::cubic(samples.clone()).unwrap();
        for w in samples.windows(2) {
            let s = frac * dt;
            let r = reference.eval(w[0].t + s);
            let a = w[0].acceleration;
            let p = w[0].position + w[0].velocity * s + a * (0.5 * s * s);
            prop_assert!((r.position - p).norm() < 1e-9);
            prop_assert!((r.velocity - (w[0].velocity + a * s)).norm() < 1e-9);
            prop_assert!((r.acceleration - a).norm() < 1e-9);
        }
    }

    /// Both interpolants are consistent: velocity is the time derivative of position and
    /// acceleration that of velocity (central differences, step 1e-5 s, tolerance 1e-5), and
    /// they pass through every sample's position and velocity (1e-9); the quintic also
    /// matches every sample's acceleration and is continuous in acceleration.
    #[test]
    fn interpolants_are_consistent(
        pts in proptest::collection::vec((vec3(), vec3(), vec3()), 3..7),
        dt in 0.5f64..2.0,
        frac in 0.05f64..0.95,
    ) {
        let samples: Vec<_> = pts
            .iter()
            .enumerate()
            .map(|(k, (p, v, a))| ReferenceSample {
                t: k as f64 * dt,
                position: p * 10.0,
                velocity: *v,
                acceleration: *a,
            })
            .collect();
        for interp in [Interpolation::CubicHermite, Interpolation::QuinticHermite] {
            let r = Reference::new(samples.clone(), interp).unwrap();
            for s in &samples {
                let e = r.eval(s.t);
                prop_assert!((e.position - s.position).norm() < 1e-9);
                prop_assert!((e.velocity - s.velocity).norm() < 1e-9);
                if interp == Interpolation::QuinticHermite {
                    prop_assert!((e.acceleration - s.acceleration).norm() < 1e-8);
                    if s.t > 0.0 && s.t < r.end_time() {
                        let before = r.eval(s.t - 1e-12).acceleration;
                        prop_assert!((before - s.acceleration).norm() < 1e-6);
                    }
                }
            }
            for k in 0..samples.len() - 1 {
                let t = (k as f64 + frac) * dt;
                let h = 1e-5;
                let (lo, mid, hi) = (r.eval(t - h), r.eval(t), r.eval(t + h));
                let dp = (hi.position - lo.position) / (2.0 * h);
                let dv = (hi.velocity - lo.velocity) / (2.0 * h);
                prop_assert!((dp - mid.velocity).norm() < 1e-5);
                prop_assert!((dv - mid.acceleration).norm() < 1e-5);
            }
        }
    }
}

/// Outside its time span a reference holds the end position at rest.
#[test]
fn outside_the_span_the_reference_holds_its_ends() {
    let samples = planner_samples(&[Vector3::new(1.0, 0.0, 0.0); 3], 1.0);
    let r = Reference::cubic(samples.clone()).unwrap();
    let before = r.eval(-1.0);
    let after = r.eval(10.0);
    assert_eq!(before.position, samples[0].position);
    assert_eq!(after.position, samples[2].position);
    assert_eq!(after.velocity, Vector3::zeros());
    assert_eq!(after.acceleration, Vector3::zeros());
    assert_eq!(r.start_time(), 0.0);
    assert_eq!(r.end_time(), 2.0);
}
