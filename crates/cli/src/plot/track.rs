//! `track.svg`: the flown path against the plan from above, altitude and error against time.

use plotters::prelude::*;

use super::common::{FLOWN, FONT, IMPROVED, Res, equal_aspect, time_panel, xy, xy_extent};
use super::legend::{emptiest_corner, legend};
use super::scene::{draw_scene_top, draw_start_target, scene_polygons};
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
    let (x0, x1, y0, y1) = xy_extent(sc, &[&plan_xy, &flown_xy]);
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 560);
    let t_end = rows
        .last()
        .map_or(0.0, |r| r.t)
        .max(plan.samples.last().map_or(0.0, |s| s.t));
    let max_err = rows.iter().map(|r| r.error).fold(0.0, f64::max);
    let mut buf = String::new();
    {
        let width = pw + 105 + 560;
        let height = (ph + 115).max(700);
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("{}: quadrotor flight along the improved plan", sc.name),
            (FONT, 22),
        )?;
        let (left, right) = root.split_horizontally(pw + 105);
        {
            let mut chart = ChartBuilder::on(&left)
                .caption("seen from above", (FONT, 18))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .light_line_style(RGBColor(238, 238, 238))
                .label_style((FONT, 13))
                .draw()?;
            let mut entries = Vec::new();
            draw_scene_top(&mut chart, sc, &mut entries)?;
            chart
                .draw_series(LineSeries::new(
                    plan_xy.iter().copied(),
                    IMPROVED.stroke_width(3),
                ))?
                .label("plan (improved method)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], IMPROVED.stroke_width(3))
                });
            chart
                .draw_series(DashedLineSeries::new(
                    flown_xy.iter().copied(),
                    6,
                    4,
                    FLOWN.stroke_width(2),
                ))?
                .label("flown by the quadrotor")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], FLOWN.stroke_width(2)));
            draw_start_target(&mut chart, sc, &mut entries)?;
            let markers = [
                (sc.mission.start.x, sc.mission.start.y),
                (sc.mission.target.x, sc.mission.target.y),
            ];
            let crowd: [&[(f64, f64)]; 3] = [&plan_xy, &flown_xy, &markers];
            let corner = emptiest_corner(&crowd, &scene_polygons(sc), (x0, x1, y0, y1));
            legend(&mut chart, corner)?;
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
        root.present()?;
    }
    Ok(buf)
}
