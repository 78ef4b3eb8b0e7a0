//! Pieces shared by the figures: colours, the result type of drawing, extents, the time panel.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::legend::legend;
use crate::scenario::Scenario;

/// Colour of the traditional APF's plan.
pub const TRADITIONAL: RGBColor = RGBColor(214, 39, 40);
/// Colour of the improved method's plan.
pub const IMPROVED: RGBColor = RGBColor(31, 119, 180);
/// Colour of the flown path.
pub const FLOWN: RGBColor = RGBColor(44, 160, 44);
/// Outline of a building.
pub(super) const BUILDING: RGBColor = RGBColor(105, 105, 105);
/// Fill of a building's footprint.
pub(super) const BUILDING_FILL: RGBColor = RGBColor(178, 178, 178);
/// Colour of a floating ball (a threat zone).
pub(super) const THREAT: RGBColor = RGBColor(255, 127, 14);
/// Colour of the guided improved method's plan.
pub(super) const GUIDED: RGBColor = RGBColor(44, 160, 44);
/// The font family of every text.
pub(super) const FONT: &str = "sans-serif";

/// The colour of a method's plan.
pub(super) fn method_color(m: planner::Method) -> RGBColor {
    match m {
        planner::Method::Traditional => TRADITIONAL,
        planner::Method::Improved => IMPROVED,
        planner::Method::Guided => GUIDED,
    }
}

/// The legend line of a plan: method, status, length and steps.
pub(super) fn method_label(p: &planner::Plan) -> String {
    let name = match p.method {
        planner::Method::Traditional => "traditional APF",
        planner::Method::Improved => "improved method",
        planner::Method::Guided => "guided improved method",
    };
    format!(
        "{name}: {}, {:.1} m, {} steps",
        p.status, p.metrics.path_length_m, p.metrics.steps
    )
}

/// The result of drawing on the SVG backend (it writes into a string).
pub(super) type Res<T> = Result<T, DrawingAreaErrorKind<std::io::Error>>;

/// A 2-D chart on the SVG backend.
pub(super) type Chart2<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The x-y extent drawn: the space, grown to hold every planned point.
pub(super) fn xy_extent(sc: &Scenario, plans: &[&[(f64, f64)]]) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        sc.space.min.x,
        sc.space.max.x,
        sc.space.min.y,
        sc.space.max.y,
    );
    for path in plans {
        for &(x, y) in *path {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0);
    (x0 - pad, x1 + pad, y0 - pad, y1 + pad)
}

/// Plot-area size with (nearly) equal scales on x and y.
pub(super) fn equal_aspect(x0: f64, x1: f64, y0: f64, y1: f64, width: u32) -> (u32, u32) {
    let ratio = ((y1 - y0) / (x1 - x0)).clamp(0.3, 1.6);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped ratio"
    )]
    let h = (f64::from(width) * ratio) as u32;
    (width, h)
}

/// A tick label: an integer where the tick is integral (`600`, not `600.0`), plotters' own
/// label otherwise.
#[allow(
    clippy::trivially_copy_pass_by_ref,
    reason = "plotters' label formatter signature"
)]
pub(super) fn tick(v: &f64) -> String {
    if (v - v.round()).abs() <= 1e-9 * (1.0 + v.abs()) {
        format!("{v:.0}")
    } else {
        <RangedCoordf64 as plotters::coord::ranged1d::ValueFormatter<f64>>::format(v)
    }
}

/// Margin around a top view, px.
const TOP_MARGIN: u32 = 15;
/// Width of a top view's y labels, px.
const TOP_Y_LABELS: u32 = 75;
/// Height of a top view's x labels, px.
const TOP_X_LABELS: u32 = 45;

/// A top view filling `area` but for `right` px kept free on its right (for a legend), its
/// mesh drawn, with equal scales on x and y: `extent` grows on its short side to the plotting
/// area's aspect, about its centre.
pub(super) fn top_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    right: u32,
    label_size: u32,
) -> Res<Chart2<'a, 'b>> {
    let (w, h) = area.dim_in_pixel();
    let pw = f64::from(
        w.saturating_sub(2 * TOP_MARGIN + right + TOP_Y_LABELS)
            .max(1),
    );
    let ph = f64::from(h.saturating_sub(2 * TOP_MARGIN + TOP_X_LABELS).max(1));
    let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * scale * pw, 0.5 * scale * ph);
    let mut chart = ChartBuilder::on(area)
        .margin(TOP_MARGIN)
        .margin_right(TOP_MARGIN + right)
        .x_label_area_size(TOP_X_LABELS)
        .y_label_area_size(TOP_Y_LABELS)
        .build_cartesian_2d(cx - hx..cx + hx, cy - hy..cy + hy)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(RGBColor(238, 238, 238))
        .label_style((FONT, label_size))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    Ok(chart)
}

/// The x-y points of a plan.
pub(super) fn xy(plan: &planner::Plan) -> Vec<(f64, f64)> {
    plan.samples.iter().map(|s| (s.p.x, s.p.y)).collect()
}

/// One series of a time panel: `(label, colour, dashed, points)`.
pub(super) type Series = (String, RGBColor, bool, Vec<(f64, f64)>);

/// A panel of time series against `t` in `[0, t_end]`; the y range runs from 0 to the data's
/// maximum times `headroom`, which leaves room for the legend in the upper right.
pub(super) fn time_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    y_desc: &str,
    series: &[Series],
    t_end: f64,
    headroom: f64,
) -> Res<()> {
    let y_max = series
        .iter()
        .flat_map(|s| s.3.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    // Head room above the data for the legend in the upper right.
    let y_top = if y_max > 0.0 { y_max * headroom } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 18))
        .margin(12)
        // Room for the right-most time tick label.
        .margin_right(28)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end.max(1e-9), 0.0..y_top)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .light_line_style(RGBColor(238, 238, 238))
        .label_style((FONT, 13))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()?;
    for (label, c, dashed, pts) in series {
        let c = *c;
        if *dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    8,
                    5,
                    c.stroke_width(2),
                ))?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(2))
                });
        } else {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}
