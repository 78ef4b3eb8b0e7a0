//! Legends: plotters' series labels, and a legend box drawn beside a chart.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{Chart2, FONT, Res};

/// Draws plotters' series labels of `chart` at `position`.
pub(super) fn legend<'a, 'b: 'a>(
    chart: &mut Chart2<'a, 'b>,
    position: SeriesLabelPosition,
) -> Res<()> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
}

/// Width of a legend drawn beside a chart, px.
pub(super) const LEGEND_WIDTH: u32 = 360;

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
pub(super) enum Swatch {
    /// A line of this colour and width, dashed or not.
    Line(RGBAColor, u32, bool),
    /// A filled box.
    Fill(RGBAColor),
    /// A filled dot.
    Dot(RGBColor),
    /// A cross.
    Cross(RGBColor),
    /// A filled triangle.
    Triangle(RGBColor),
}

/// One line of a legend drawn beside a chart.
pub(super) type Entry = (String, Swatch);

/// Draws a legend box with its top-left corner at `(x, y)` (pixels of `area`).
pub(super) fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    (x, y): (i32, i32),
    entries: &[Entry],
) -> Res<()> {
    let row = 22;
    let n = i32::try_from(entries.len()).unwrap_or(0);
    let w = i32::try_from(LEGEND_WIDTH).unwrap_or(360) - 20;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + n * row + 10)],
        WHITE.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + n * row + 10)],
        BLACK.stroke_width(1),
    ))?;
    let mut cy = y + 5 + row / 2;
    for (label, swatch) in entries {
        let (sx, ex) = (x + 10, x + 34);
        match *swatch {
            Swatch::Line(c, width, false) => area.draw(&PathElement::new(
                vec![(sx, cy), (ex, cy)],
                c.stroke_width(width),
            )),
            Swatch::Line(c, width, true) => {
                area.draw(&PathElement::new(
                    vec![(sx, cy), (sx + 8, cy)],
                    c.stroke_width(width),
                ))?;
                area.draw(&PathElement::new(
                    vec![(sx + 14, cy), (ex, cy)],
                    c.stroke_width(width),
                ))
            }
            Swatch::Fill(c) => area.draw(&Rectangle::new([(sx, cy - 6), (ex, cy + 6)], c.filled())),
            Swatch::Dot(c) => area.draw(&Circle::new((sx + 12, cy), 5, c.filled())),
            Swatch::Cross(c) => area.draw(&Cross::new((sx + 12, cy), 6, c.stroke_width(3))),
            Swatch::Triangle(c) => area.draw(&TriangleMarker::new((sx + 12, cy), 6, c.filled())),
        }?;
        let style = (FONT, 14)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(label.clone(), (ex + 8, cy), style))?;
        cy += row;
    }
    Ok(())
}

/// Draws a legend box on `root` (the whole figure) in the margin right of `chart`'s plotting
/// area, near its top.
pub(super) fn draw_legend_right(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    chart: &Chart2<'_, '_>,
    entries: &[Entry],
) -> Res<()> {
    let (w, _) = chart.plotting_area().dim_in_pixel();
    let (x_off, y_off) = chart.plotting_area().get_base_pixel();
    let x = x_off + i32::try_from(w).unwrap_or(0) + 15;
    draw_legend(root, (x, y_off), entries)
}
