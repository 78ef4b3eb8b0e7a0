//! With no obstacles and no attraction the field is linear (`r = -(mu/m) v`), so the improved
//! plan must equal the direct solution of the same linear problem: a dense KKT solve here.

use apf_field::{Field, FieldParams};
use approx::{assert_abs_diff_eq, assert_relative_eq};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};
use planner::{Horizon, Settings, Status, improved};

use crate::common::v3;

/// The dense KKT solution of
/// `min sum alpha/2 |p(k+1) - p(k)|^2 + beta/2 |a(k)|^2`, `a = -(mu/m) v + u`, `p(n) = p_t`:
/// the positions `p(0..=n)` and the cost.
/// The linear problem: horizon, step, damping per mass `c = mu/m`, weights.
#[derive(Clone, Copy)]
struct Problem {
    n: usize,
    dt: f64,
    c: f64,
    alpha: f64,
    beta: f64,
}

fn dense_solution(
    pr: &Problem,
    p0: Vector3<f64>,
    v0: Vector3<f64>,
    target: Vector3<f64>,
) -> (Vec<Vector3<f64>>, f64) {
    let Problem {
        n,
        dt,
        c,
        alpha,
        beta,
    } = *pr;
    let i3 = Matrix3::identity();
    let mut phi = Matrix6::zeros();
    phi.fixed_view_mut::<3, 3>(0, 0).copy_from(&i3);
    phi.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(i3 * (dt - 0.5 * dt * dt * c)));
    phi.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(i3 * (1.0 - dt * c)));
    let mut gamma = DMatrix::zeros(6, 3);
    gamma
        .view_mut((0, 0), (3, 3))
        .copy_from(&(i3 * (0.5 * dt * dt)));
    gamma.view_mut((3, 0), (3, 3)).copy_from(&(i3 * dt));
    let phi = DMatrix::from_iterator(6, 6, phi.iter().copied());
    let m = 3 * n;
    // x(k) = x0s[k] + t[k] U
    let mut x0 = DVector::zeros(6);
    x0.rows_mut(0, 3).copy_from(&p0);
    x0.rows_mut(3, 3).copy_from(&v0);
    let mut x0s = vec![x0];
    let mut ts = vec![DMatrix::zeros(6, m)];
    for k in 0..n {
        let xn = &phi * &x0s[k];
        let mut tn = &phi * &ts[k];
        tn.view_mut((0, 3 * k), (6, 3)).copy_from(&gamma);
        x0s.push(xn);
        ts.push(tn);
    }
    // Residuals: sqrt(alpha) (p(k+1) - p(k)) and sqrt(beta) (-c v(k) + u(k)).
    let mut f = DMatrix::zeros(6 * n, m);
    let mut g = DVector::zeros(6 * n);
    let (sa, sb) = (alpha.sqrt(), beta.sqrt());
    for k in 0..n {
        let dp_t = ts[k + 1].rows(0, 3) - ts[k].rows(0, 3);
        let dp_0 = x0s[k + 1].rows(0, 3) - x0s[k].rows(0, 3);
        f.view_mut((3 * k, 0), (3, m)).copy_from(&(dp_t * sa));
        g.rows_mut(3 * k, 3).copy_from(&(dp_0 * sa));
        let mut a_t = ts[k].rows(3, 3) * (-c);
        for i in 0..3 {
            a_t[(i, 3 * k + i)] += 1.0;
        }
        f.view_mut((3 * n + 3 * k, 0), (3, m))
            .copy_from(&(a_t * sb));
        g.rows_mut(3 * n + 3 * k, 3)
            .copy_from(&(x0s[k].rows(3, 3) * (-c * sb)));
    }
    let cmat = ts[n].rows(0, 3).into_owned();
    let h = x0s[n].rows(0, 3) - DVector::from_column_slice(target.as_slice());
    let mut kkt = DMatrix::zeros(m + 3, m + 3);
    kkt.view_mut((0, 0), (m, m))
        .copy_from(&(f.transpose() * &f));
    kkt.view_mut((0, m), (m, 3)).copy_from(&cmat.transpose());
    kkt.view_mut((m, 0), (3, m)).copy_from(&cmat);
    let mut rhs = DVector::zeros(m + 3);
    rhs.rows_mut(0, m).copy_from(&(-(f.transpose() * &g)));
    rhs.rows_mut(m, 3).copy_from(&(-h));
    let sol = kkt.lu().solve(&rhs).expect("the KKT matrix is regular");
    let u = sol.rows(0, m).into_owned();
    let positions = (0..=n)
        .map(|k| {
            let x = &x0s[k] + &ts[k] * &u;
            v3(x[0], x[1], x[2])
        })
        .collect();
    let r = &f * &u + &g;
    (positions, 0.5 * r.norm_squared())
}

#[test]
fn improved_plan_equals_the_dense_lq_solution_without_obstacles() {
    let params = FieldParams {
        attraction_gain: 0.0,
        damping: 0.2,
        mass: 1.0,
    };
    let target = v3(100.0, 50.0, 20.0);
    let field = Field::new(params, target, Vec::new(), None).expect("valid field");
    let n = 30;
    let settings = Settings {
        horizon: Horizon::Fixed(n),
        u_max: 100.0,
        arrive_tolerance: 1e-6,
        start_velocity: v3(1.0, 0.5, 0.0),
        alpha: 1.0,
        beta: 2.0,
        ..Settings::default()
    };
    let start = v3(0.0, 0.0, 5.0);
    let plan = improved::plan(&field, start, &settings).expect("valid input");
    assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
    let (dense, cost) = dense_solution(
        &Problem {
            n,
            dt: settings.dt,
            c: 0.2,
            alpha: settings.alpha,
            beta: settings.beta,
        },
        start,
        settings.start_velocity,
        target,
    );
    // Every sample but the last (which ends at the arrival, tau ~ 1) lies on the dense
    // optimum to 5e-7 m per coordinate (under 1e-6 m apart); the cost agrees to 1e-6 relative.
    assert_eq!(plan.samples.len(), n + 1);
    for (s, p) in plan.samples.iter().zip(&dense).take(n) {
        assert_abs_diff_eq!(s.p, *p, epsilon = 5e-7);
    }
    assert_abs_diff_eq!(plan.samples[n].p, target, epsilon = 5e-7);
    let j = plan.metrics.cost.total();
    assert_relative_eq!(j, cost, max_relative = 1e-6);
}
