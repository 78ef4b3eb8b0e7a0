//! `plan-top.svg`: the plans over the scene seen from above, the legend beside the map.

use plotters::prelude::*;

use super::common::{FONT, Res, equal_aspect, method_color, method_label, xy, xy_extent};
use super::legend::{LEGEND_WIDTH, Swatch, draw_legend};
use super::scene::{draw_scene_top, draw_start_target};
use crate::scenario::Scenario;

/// `plan-top.svg`.
pub(super) fn plan_top(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let paths: Vec<Vec<(f64, f64)>> = plans.iter().map(xy).collect();
    let refs: Vec<&[(f64, f64)]> = paths.iter().map(Vec::as_slice).collect();
    let (x0, x1, y0, y1) = xy_extent(sc, &refs);
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 760);
    let mut buf = String::new();
    {
        // The legend stands right of the map, so that it hides nothing.
        let root = SVGBackend::with_string(&mut buf, (pw + 105 + LEGEND_WIDTH, ph + 115))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{}: plans seen from above", sc.name), (FONT, 22))
            .margin(15)
            .margin_right(15 + LEGEND_WIDTH)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(RGBColor(238, 238, 238))
            .label_style((FONT, 14))
            .draw()?;
        let mut entries = Vec::new();
        draw_scene_top(&mut chart, sc, &mut entries)?;
        for (plan, path) in plans.iter().zip(&paths) {
            let c = method_color(plan.method);
            chart.draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))?;
            entries.push((method_label(plan), Swatch::Line(c.to_rgba(), 2, false)));
            if plan.status != planner::Status::Arrived
                && let Some(&end) = path.last()
            {
                chart.draw_series([TriangleMarker::new(end, 8, c.filled())])?;
                entries.push((
                    format!("{} stops here ({})", plan.method, plan.status),
                    Swatch::Triangle(c),
                ));
            }
        }
        draw_start_target(&mut chart, sc, &mut entries)?;
        // The legend stands in the margin right of the plotting area.
        let (w, _) = chart.plotting_area().dim_in_pixel();
        let (x_off, _) = chart.plotting_area().get_base_pixel();
        let x = x_off + i32::try_from(w).unwrap_or(0) + 15;
        draw_legend(&root, (x, 60), &entries)?;
        root.present()?;
    }
    Ok(buf)
}
