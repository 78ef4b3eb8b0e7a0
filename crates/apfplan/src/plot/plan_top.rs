//! `plan-top.svg`: the plans over the scene seen from above, the legend beside the map.

use plotters::prelude::*;

use super::common::{
    FONT, Res, equal_aspect, method_color, method_label, top_chart, xy, xy_extent,
};
use super::legend::{LEGEND_WIDTH, Swatch, draw_legend_right};
use super::movers;
use super::scene::{draw_scene_top, draw_start_target};
use crate::scenario::Scenario;

/// True if at least half of `path`'s points lie within `tol` (or one step of `other`) of a
/// point of `other`, an earlier drawn path: `path` would vanish under it.
fn coincides(path: &[(f64, f64)], other: &[(f64, f64)], tol: f64) -> bool {
    let step = other
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .fold(0.0, f64::max);
    let cell = tol.max(step);
    if path.is_empty() || !(cell > 0.0 && cell.is_finite()) {
        return false;
    }
    #[allow(clippy::cast_possible_truncation, reason = "cells of a bounded plot")]
    let key = |p: &(f64, f64)| ((p.0 / cell).floor() as i64, (p.1 / cell).floor() as i64);
    let cells: std::collections::HashSet<(i64, i64)> = other.iter().map(key).collect();
    let on = path
        .iter()
        .filter(|p| {
            let (i, j) = key(p);
            (-1..=1).any(|di| (-1..=1).any(|dj| cells.contains(&(i + di, j + dj))))
        })
        .count();
    2 * on >= path.len()
}

/// The plan's position (x, y) at `t`, linear between its samples (in time order); its first
/// before them and its last after them.
fn position_at(samples: &[planner::Sample], t: f64) -> Option<(f64, f64)> {
    let i = samples.partition_point(|s| s.t <= t);
    match (
        i.checked_sub(1).and_then(|j| samples.get(j)),
        samples.get(i),
    ) {
        (Some(a), Some(b)) if b.t > a.t => {
            let w = (t - a.t) / (b.t - a.t);
            Some((a.p.x + w * (b.p.x - a.p.x), a.p.y + w * (b.p.y - a.p.y)))
        }
        (Some(s), _) | (None, Some(s)) => Some((s.p.x, s.p.y)),
        (None, None) => None,
    }
}

/// `plan-top.svg`: a plan drawn on an identical earlier one is dashed, so that both show; the
/// markers of plans that stop short are drawn last, over every path.
pub(super) fn plan_top(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let paths: Vec<Vec<(f64, f64)>> = plans.iter().map(xy).collect();
    let refs: Vec<&[(f64, f64)]> = paths.iter().map(Vec::as_slice).collect();
    let extent = xy_extent(sc, &refs);
    let (x0, x1, y0, y1) = extent;
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 760);
    let mut buf = String::new();
    {
        // The legend stands right of the map, so that it hides nothing.
        let root = SVGBackend::with_string(&mut buf, (pw + 105 + LEGEND_WIDTH, ph + 140))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let map = root.titled(&format!("{}: plans seen from above", sc.name), (FONT, 22))?;
        let mut chart = top_chart(&map, extent, LEGEND_WIDTH, 14)?;
        let mut entries = Vec::new();
        draw_scene_top(&mut chart, sc, &refs, &mut entries)?;
        let t_end = plans
            .iter()
            .filter_map(|p| p.samples.last().map(|s| s.t))
            .fold(0.0, f64::max);
        let marks = movers::draw_scene_movers(&mut chart, sc, t_end, &mut entries)?;
        let tol = 3e-3 * (x1 - x0).max(y1 - y0);
        let mut stops = Vec::new();
        for (i, (plan, path)) in plans.iter().zip(&paths).enumerate() {
            let c = method_color(plan.method);
            let dashed = paths[..i].iter().any(|o| coincides(path, o, tol));
            if dashed {
                chart.draw_series(DashedLineSeries::new(
                    path.iter().copied(),
                    8,
                    6,
                    c.stroke_width(2),
                ))?;
            } else {
                chart.draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))?;
            }
            entries.push((method_label(plan), Swatch::Line(c.to_rgba(), 2, dashed)));
            if plan.status != planner::Status::Arrived
                && let Some(&end) = path.last()
            {
                stops.push((end, c));
                entries.push((
                    format!("{} stops here ({})", plan.method, plan.status),
                    Swatch::Triangle(c),
                ));
            }
        }
        // Each plan where it is at the movers' marked times.
        let at = |t: f64| -> Vec<(f64, f64)> {
            plans
                .iter()
                .filter_map(|p| position_at(&p.samples, t))
                .collect()
        };
        movers::draw_marks(&mut chart, &marks, &at, &mut entries)?;
        draw_start_target(&mut chart, sc, &mut entries)?;
        // Earlier markers larger, so that markers on one point nest.
        for (k, (end, c)) in stops.into_iter().enumerate() {
            let size = 13_i32
                .saturating_sub(4 * i32::try_from(k).unwrap_or(2))
                .max(5);
            chart.draw_series([
                TriangleMarker::new(end, size + 3, WHITE.filled()),
                TriangleMarker::new(end, size, c.filled()),
            ])?;
        }
        // The legend stands in the margin right of the plotting area.
        draw_legend_right(&root, &chart, &entries)?;
        root.present()?;
    }
    Ok(buf)
}
