//! What `plan`, `track` and `check` report of a world that moves (docs/method.md section
//! 13.8): the plans' closest approach to the moving obstacles in the runs table, and the
//! appendix theorem with each mover's zone swept over the plans' times.

use std::fmt::Write as _;

use anyhow::{Context as _, Result};
use serde::Serialize;

use apfplan::scenario::Scenario;

use crate::summary::Summary;

/// `moving` of `apfplan check`: what the theorem covers when obstacles move.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovingCheck {
    /// How many obstacles move, appear or vanish.
    pub obstacles: usize,
    /// The plans' time span the theorem covers, `[0, max_steps dt]`, s.
    pub horizon_s: f64,
    /// `C1` of the obstacles where their shapes are written (at rest), N: the reported `C1`
    /// is at least this.
    pub c1_at_rest_n: f64,
    /// What the figures cover, for a person.
    pub covers: String,
}

/// The appendix theorem of a scenario with moving obstacles: `C1` of the field in which each
/// mover is the box its shape sweeps over the plans' times `[0, max_steps dt]`
/// ([`apfplan::timed::swept_field`]): at every time of a plan each obstacle lies in its box,
/// so the zones that contain a point at that time are among the swept zones that contain it,
/// and their bound bounds `|sum F_c|` at every time. `None` when nothing moves.
///
/// # Errors
/// The swept field cannot be built.
pub fn theorem(sc: &Scenario) -> Result<Option<(planner::theorem::TheoremReport, MovingCheck)>> {
    let movers = apfplan::timed::movers(sc);
    if movers.is_empty() {
        return Ok(None);
    }
    let settings = sc.settings();
    #[allow(clippy::cast_precision_loss, reason = "a step count far below 2^52")]
    let horizon = settings.max_steps as f64 * settings.dt;
    let swept = apfplan::timed::swept_field(sc, 0.0, horizon, None)
        .context("the zones swept by the moving obstacles")?;
    let report = planner::theorem::theorem_for(&swept.field, &settings);
    let check = MovingCheck {
        obstacles: movers.len(),
        horizon_s: horizon,
        c1_at_rest_n: planner::theorem::repulsion_bound(sc.field()),
        covers: format!(
            "C1 counts each moving obstacle's zone swept over the plans' times [0, {horizon}] s \
             (max_steps dt): the bounds hold for the plans of plan, track and export at the \
             obstacles' true poses; fly's replans from later times are planned beyond it"
        ),
    };
    Ok(Some((report, check)))
}

/// The lines of `apfplan check`'s text for moving obstacles.
pub fn check_lines(m: &MovingCheck) -> String {
    format!(
        "moving obstacles: {}; {} (C1 at rest {:.4} N)",
        m.obstacles, m.covers, m.c1_at_rest_n
    )
}

/// The runs table's lines of the runs' and the tracked flight's closest approach to the
/// moving obstacles (empty when nothing moves).
pub fn runs_lines(summary: &Summary) -> String {
    let mut s = String::new();
    for r in &summary.runs {
        let Some(m) = &r.moving else {
            continue;
        };
        let _ = match (m.min_clearance_m, &m.obstacle, m.t_s) {
            (Some(c), Some(o), Some(t)) => writeln!(
                s,
                "{}: closest to a moving obstacle {c:.2} m (`{o}` at t = {t:.1} s, proven >= \
                 {:.2} m)",
                r.method,
                m.min_clearance_bound_m.unwrap_or(c)
            ),
            _ => writeln!(s, "{}: no moving obstacle exists during the plan", r.method),
        };
    }
    if let Some(m) = summary.tracking.as_ref().and_then(|t| t.moving.as_ref()) {
        let _ = match (&m.collision, m.min_clearance_m, &m.min_clearance_obstacle) {
            (Some(c), _, _) => writeln!(
                s,
                "tracking: hit `{}` at t = {:.2} s, {:.3} m deep",
                c.obstacle, c.t_s, c.depth_m
            ),
            (None, Some(c), Some(o)) => writeln!(
                s,
                "tracking: clearance to every obstacle at its true pose >= {c:.2} m (`{o}`)"
            ),
            _ => writeln!(s, "tracking: no obstacle"),
        };
    }
    s.trim_end().to_owned()
}
