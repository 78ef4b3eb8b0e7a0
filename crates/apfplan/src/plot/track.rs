//! `track.svg`: the flown path against the plan from above, altitude and error against time.

use plotters::prelude::*;

use super::common::{
    FLOWN, FONT, IMPROVED, Res, equal_aspect, time_panel, top_chart, xy, xy_extent,
};
use super::legend::{LEGEND_WIDTH, Swatch, draw_legend_right};
use super::movers;
use super::scene::{draw_scene_top, draw_start_target};
use crate::output::TrackRow;
use crate::scenario::Scenario;

/// `track.svg`: flown path against the plan (from above), altitude and error against time.
#[allow(clippy::too_many_lines, reason = "three panels of one figure")]
pub(super) fn track_plot(sc: &Scenario, plan: &planner::Plan, rows: &[TrackRow]) -> Res<String> {
    let plan_xy = xy(plan);
    let flown_xy: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.position[0], r.position[1]))
        .collect();
    let extent = xy_extent(sc, &[&plan_xy, &flown_xy]);
    let (x0, x1, y0, y1) = extent;
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 560);
    let t_end = rows
        .last()
        .map_or(0.0, |r| r.t)
        .max(plan.samples.last().map_or(0.0, |s| s.t));
    let max_err = rows.iter().map(|r| r.error).fold(0.0, f64::max);
    let mut buf = String::new();
    {
        // The top view to scale with its legend beside it, the time panels right of both.
        let left_width = pw + 105 + LEGEND_WIDTH;
        let width = left_width + 560;
        let height = (ph + 165).max(700);
        let figure = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        figure.fill(&WHITE)?;
        let root = figure.titled(
            &format!("{}: quadrotor flight along the improved plan", sc.name),
            (FONT, 22),
        )?;
        let (left, right) = root.split_horizontally(left_width);
        {
            let map = left.titled("seen from above", (FONT, 18))?;
            let mut chart = top_chart(&map, extent, LEGEND_WIDTH, 13)?;
            let mut entries = Vec::new();
            draw_scene_top(&mut chart, sc, &[&plan_xy, &flown_xy], &mut entries)?;
            let marks = movers::draw_scene_movers(&mut chart, sc, t_end, &mut entries)?;
            // The plan a wide pale band, the flight a thin line on it: both show where they
            // coincide.
            let band = IMPROVED.mix(0.35);
            chart.draw_series(LineSeries::new(
                plan_xy.iter().copied(),
                band.stroke_width(7),
            ))?;
            entries.push((
                "plan (improved method)".into(),
                Swatch::Line(band, 7, false),
            ));
            chart.draw_series(LineSeries::new(
                flown_xy.iter().copied(),
                FLOWN.stroke_width(2),
            ))?;
            entries.push((
                "flown by the quadrotor".into(),
                Swatch::Line(FLOWN.to_rgba(), 2, false),
            ));
            // The flight where it is at the movers' marked times.
            let at = |t: f64| -> Vec<(f64, f64)> {
                let i = rows.partition_point(|r| r.t <= t);
                rows.get(i.saturating_sub(1))
                    .map(|r| (r.position[0], r.position[1]))
                    .into_iter()
                    .collect()
            };
            movers::draw_marks(&mut chart, &marks, &at, &mut entries)?;
            draw_start_target(&mut chart, sc, &mut entries)?;
            draw_legend_right(&figure, &chart, &entries)?;
        }
        let panels = right.split_evenly((2, 1));
        let mut alt = vec![
            (
                "plan z".to_owned(),
                IMPROVED,
                false,
                plan.samples.iter().map(|s| (s.t, s.p.z)).collect(),
            ),
            (
                "flown z".to_owned(),
                FLOWN,
                true,
                rows.iter().map(|r| (r.t, r.position[2])).collect(),
            ),
        ];
        let ground: Vec<(f64, f64)> = plan
            .samples
            .iter()
            .filter_map(|s| sc.field().ground_height(s.p.x, s.p.y).map(|h| (s.t, h)))
            .collect();
        if !ground.is_empty() {
            alt.push((
                "ground below the plan".to_owned(),
                RGBColor(150, 110, 70),
                false,
                ground,
            ));
        }
        time_panel(&panels[0], "altitude", "z (m)", &alt, t_end, 1.45)?;
        let err = vec![(
            format!("|flown - plan|, max {max_err:.2} m"),
            FLOWN,
            false,
            rows.iter().map(|r| (r.t, r.error)).collect(),
        )];
        time_panel(&panels[1], "tracking error", "error (m)", &err, t_end, 1.45)?;
        figure.present()?;
    }
    Ok(buf)
}
