//! The LQ problem of one re-linearisation (docs/method.md section 4), built for `ocp-lq`.
//!
//! Error coordinates `x = [e; v]`, `e = p - p_t`. Along a trajectory `x̄(k)` the field's
//! acceleration is written `r(x) ~ H(k) x + w(k)` with `H = [G_p, -(mu/m) I]`:
//!
//! * [`Linearisation::Sdc`] (the paper's eq. 19): `G_p = f(p̄) ē'/(ē'ē)`, `w = 0`;
//! * [`Linearisation::Jacobian`]: `G_p = df/dp(p̄)`, `w = f(p̄) - G_p ē` (exact to first order).
//!
//! With `a = H x + w + u`, `A = [[I, dt I], [0, I]]`, `B = [[dt^2/2 I], [dt I]]`,
//! `M = dt [0, I] + dt^2/2 H` and `N = dt^2/2 I` the step is
//! `x(k+1) = (A + B H) x + B u + B w` and `p(k+1) - p(k) = M x + N u + N w`, so the stage cost
//! `alpha/2 |p(k+1) - p(k)|^2 + beta/2 |a|^2` is, up to a constant,
//!
//! ```text
//! 1/2 x'Q x + x'S u + 1/2 u'R u + q'x + r'u
//! Q = alpha M'M + beta H'H        S = alpha M'N + beta H'      R = (alpha dt^4/4 + beta) I
//! q = (alpha M'N + beta H') w     r = (alpha N'N + beta I) w
//! ```
//!
//! (the corrected eq. 28: the paper drops the cross term `beta H'` of `|H x + u|^2`).
//!
//! Stage `k` is linearised at the world time of step `k` (`Model::time`), against the
//! obstacles' poses then. With the velocity-aware repulsion `g(p, v)` (docs/method.md, "A world
//! that moves") the acceleration depends on `v` beyond the damping: the Jacobian form takes its
//! derivatives into `H = [G_p + dg/dp, -(mu/m) I + dg/dv]` and
//! `w = f(p̄) + g(p̄, v̄) - (G_p + dg/dp) ē - (dg/dv) v̄`; the SDC form freezes it at the
//! linearisation point, `w = g(p̄, v̄)`.

use apf_field::MoverCache;
use nalgebra::{Matrix3, Matrix3x6, Matrix6, Matrix6x3, Vector3, Vector6};
use ocp_lq::{InputConstraint, Stage, Terminal, TerminalEquality};

use crate::model::Model;
use crate::{ControlBound, Linearisation, Settings};

/// The static sizes of the planner's LQ problems.
pub(crate) type Nx = nalgebra::Const<6>;
/// The input dimension.
pub(crate) type Nu = nalgebra::Const<3>;

/// The error-coordinate state `[p - p_t; v]`.
pub(crate) fn state(p: Vector3<f64>, v: Vector3<f64>, target: Vector3<f64>) -> Vector6<f64> {
    let e = p - target;
    Vector6::new(e.x, e.y, e.z, v.x, v.y, v.z)
}

/// The field's acceleration along the trajectory as `r(x) ~ H x + w`.
pub(crate) struct Linear {
    pub h: Matrix3x6<f64>,
    pub w: Vector3<f64>,
}

/// Linearises the field at `x̄ = [ē; v̄]` (position `p̄ = ē + p_t`, velocity `v̄`) at the
/// world time `t`.
pub(crate) fn linearise(
    model: &Model<'_>,
    p: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
    kind: Linearisation,
) -> Linear {
    linearise_with(model, p, v, t, kind, None)
}

/// [`linearise`] bit for bit, the moving obstacles found through `cache` if given (kept
/// between the points of one trajectory, [`apf_field::MoverCache`]).
fn linearise_with(
    model: &Model<'_>,
    p: Vector3<f64>,
    v: Vector3<f64>,
    t: f64,
    kind: Linearisation,
    cache: Option<&mut MoverCache>,
) -> Linear {
    let e = p - model.target();
    let (gp, w) = match kind {
        Linearisation::Jacobian => {
            let (f, j) = model.field_accel_and_jacobian(p, t, cache);
            (j, f - j * e)
        }
        Linearisation::Sdc => {
            let f = model.field_accel(p, t);
            let ee = e.norm_squared();
            let gp = if ee > 0.0 {
                f * e.transpose() / ee
            } else {
                Matrix3::zeros()
            };
            (gp, Vector3::zeros())
        }
    };
    let mut h = Matrix3x6::zeros();
    h.fixed_view_mut::<3, 3>(0, 0).copy_from(&gp);
    let gv = -(model.damping() / model.mass());
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(Matrix3::identity() * gv));
    let mut w = w;
    if let Some(term) = model.velocity_term(p, v, t) {
        match kind {
            Linearisation::Jacobian => {
                let dp = h.fixed_view::<3, 3>(0, 0) + term.d_position;
                let dv = h.fixed_view::<3, 3>(0, 3) + term.d_velocity;
                h.fixed_view_mut::<3, 3>(0, 0).copy_from(&dp);
                h.fixed_view_mut::<3, 3>(0, 3).copy_from(&dv);
                w += term.acceleration - term.d_position * e - term.d_velocity * v;
            }
            Linearisation::Sdc => w += term.acceleration,
        }
    }
    Linear { h, w }
}

/// The stage of the LQ problem for one linearisation (formulas in the module doc).
pub(crate) fn stage(lin: &Linear, dt: f64, alpha: f64, beta: f64) -> Stage<Nx, Nu> {
    let i3 = Matrix3::identity();
    let mut a = Matrix6::identity();
    a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(i3 * dt));
    let mut b = Matrix6x3::zeros();
    b.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(i3 * (0.5 * dt * dt)));
    b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(i3 * dt));
    let h = &lin.h;
    let mut m = Matrix3x6::zeros();
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(i3 * dt));
    let m = m + h * (0.5 * dt * dt);
    let n = 0.5 * dt * dt;
    let q = alpha * m.transpose() * m + beta * h.transpose() * h;
    let s: Matrix6x3<f64> = alpha * n * m.transpose() + beta * h.transpose();
    let r = i3 * (alpha * n * n + beta);
    let q_lin = s * lin.w;
    let r_lin = r * lin.w;
    Stage {
        a: a + b * h,
        c: b * lin.w,
        b,
        q: 0.5 * (q + q.transpose()),
        s,
        r,
        q_lin,
        r_lin,
    }
}

/// The LQ stages along `xbar` (one per state): stage `k` linearised at `x̄(k)` at the world
/// time of step `k`, with the settings' linearisation, `dt`, `alpha` and `beta`.
pub(crate) fn stages_along(
    model: &Model<'_>,
    xbar: &[Vector6<f64>],
    settings: &Settings,
) -> Vec<Stage<Nx, Nu>> {
    let target = model.target();
    // Consecutive states lie close together: the movers near one are near the next.
    let mut cache = MoverCache::default();
    xbar.iter()
        .enumerate()
        .map(|(k, x)| {
            let p = x.fixed_rows::<3>(0) + target;
            let v = x.fixed_rows::<3>(3).into();
            let lin = linearise_with(
                model,
                p,
                v,
                model.time(k),
                settings.linearisation,
                Some(&mut cache),
            );
            stage(&lin, settings.dt, settings.alpha, settings.beta)
        })
        .collect()
}

/// The bound `|u| <= u_m` as the LQ's input constraint: the ball, or the box (the paper's
/// clip is the box, solved unconstrained and clipped by `ocp_lq::InputMode::Clip`); none for
/// `u_m = 0`.
pub(crate) fn input_constraint(settings: &Settings) -> InputConstraint<Nu> {
    let um = settings.u_max;
    match settings.control_bound {
        _ if um <= 0.0 => InputConstraint::None,
        ControlBound::Ball => InputConstraint::Ball { radius: um },
        ControlBound::Box | ControlBound::PaperClip => InputConstraint::Box {
            lower: Vector3::repeat(-um),
            upper: Vector3::repeat(um),
        },
    }
}

/// The terminal part: no terminal cost, and `e(n) = 0` (3 rows) or `x(n) = 0` (6 rows).
pub(crate) fn terminal_equality(zero_velocity: bool) -> Terminal<Nx> {
    let rows = if zero_velocity { 6 } else { 3 };
    let mut c = nalgebra::OMatrix::<f64, nalgebra::Dyn, Nx>::zeros(rows);
    for i in 0..rows {
        c[(i, i)] = 1.0;
    }
    Terminal {
        q: Matrix6::zeros(),
        q_lin: Vector6::zeros(),
        equality: Some(TerminalEquality {
            c,
            d: nalgebra::DVector::zeros(rows),
        }),
    }
}

/// The elastic fallback: no equality, a heavy terminal weight on the same rows instead.
pub(crate) fn terminal_penalty(zero_velocity: bool, weight: f64) -> Terminal<Nx> {
    let mut q = Matrix6::zeros();
    let rows = if zero_velocity { 6 } else { 3 };
    for i in 0..rows {
        q[(i, i)] = weight;
    }
    Terminal {
        q,
        q_lin: Vector6::zeros(),
        equality: None,
    }
}

#[cfg(test)]
mod tests {
    use apf_field::{Field, FieldParams, Motion, Obstacle, Repulsion, VelocityRepulsion};

    use super::*;

    /// `r(x̄ + delta) - (H (x̄ + delta) + w)` for the Jacobian form at `x̄`: zero at
    /// `delta = 0` and second order in `delta` (the field is smooth there), the
    /// velocity-aware term and the mover's motion included.
    #[test]
    fn the_jacobian_form_is_first_order_exact_with_the_velocity_term() {
        let ball = Obstacle::ball(Vector3::new(40.0, 6.0, 20.0), 5.0)
            .unwrap()
            .with_repulsion(Repulsion::new(30.0, 0.1, 30.0).unwrap());
        let field = Field::new(
            FieldParams::default(),
            Vector3::new(100.0, 0.0, 20.0),
            vec![ball],
            None,
        )
        .unwrap()
        .with_motions(vec![
            Motion::constant_velocity(Vector3::new(-1.0, -2.0, 0.5)).unwrap(),
        ])
        .unwrap()
        .with_velocity_repulsion(Some(VelocityRepulsion::new(0.4).unwrap()))
        .unwrap();
        let settings = Settings {
            start_time: 2.0,
            dt: 0.1,
            ..Settings::default()
        };
        let model = Model::new(&field, &settings).unwrap();
        let (p, v, t) = (
            Vector3::new(20.0, 1.0, 21.0),
            Vector3::new(4.0, 0.5, 0.0),
            model.time(3),
        );
        assert!(model.velocity_term(p, v, t).unwrap().acceleration.norm() > 1e-3);
        let lin = linearise(&model, p, v, t, Linearisation::Jacobian);
        let target = model.target();
        let gap = |dp: Vector3<f64>, dv: Vector3<f64>| {
            let x = state(p + dp, v + dv, target);
            (model.acceleration(p + dp, v + dv, t) - (lin.h * x + lin.w)).norm()
        };
        assert!(gap(Vector3::zeros(), Vector3::zeros()) < 1e-12);
        let dirs = [
            (Vector3::new(1.0, -0.5, 0.3), Vector3::zeros()),
            (Vector3::zeros(), Vector3::new(-0.4, 1.0, 0.2)),
            (Vector3::new(0.3, 0.2, -0.1), Vector3::new(0.5, -0.5, 0.5)),
        ];
        for (dp, dv) in dirs {
            let (e1, e2) = (gap(dp * 1e-3, dv * 1e-3), gap(dp * 5e-4, dv * 5e-4));
            // Halving the step quarters a second-order error.
            assert!(e1 < 1e-6 && e2 < 0.3 * e1 + 1e-12, "{e1} {e2}");
        }
        // The SDC form freezes the term: exact at the point.
        let sdc = linearise(&model, p, v, t, Linearisation::Sdc);
        let x = state(p, v, target);
        assert!((model.acceleration(p, v, t) - (sdc.h * x + sdc.w)).norm() < 1e-12);
    }
}
