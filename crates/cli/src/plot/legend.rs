//! Legends: plotters' series labels, a legend box drawn beside a chart, and the emptiest corner
//! of a map for a legend drawn inside it.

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

/// True if `p` is inside the polygon (even-odd rule).
pub(super) fn in_polygon(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut inside = false;
    let mut j = poly.len().wrapping_sub(1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The corner of the plot area (45% wide, 35% high) that the paths and obstacle footprints
/// cover least (cells holding a path point or a polygon vertex, or whose centre lies in a
/// footprint), measured on a 12 x 12 grid of cells per corner; the upper left on ties.
pub(super) fn emptiest_corner(
    paths: &[&[(f64, f64)]],
    polygons: &[Vec<(f64, f64)>],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> SeriesLabelPosition {
    const N: usize = 12;
    let (w, h) = (0.45 * (x1 - x0), 0.35 * (y1 - y0));
    let corners = [
        (SeriesLabelPosition::UpperLeft, x0, y1 - h),
        (SeriesLabelPosition::UpperRight, x1 - w, y1 - h),
        (SeriesLabelPosition::LowerLeft, x0, y0),
        (SeriesLabelPosition::LowerRight, x1 - w, y0),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperLeft);
    for (pos, cx, cy) in corners {
        let mut busy = [[false; N]; N];
        let vertices = polygons.iter().flat_map(|p| p.iter());
        for &(x, y) in paths.iter().flat_map(|p| p.iter()).chain(vertices) {
            let (u, v) = ((x - cx) / w, (y - cy) / h);
            if (0.0..1.0).contains(&u) && (0.0..1.0).contains(&v) {
                #[allow(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "in 0..N"
                )]
                let (i, j) = ((u * N as f64) as usize, (v * N as f64) as usize);
                busy[i][j] = true;
            }
        }
        let mut n = 0;
        for (i, col) in busy.iter().enumerate() {
            for (j, &b) in col.iter().enumerate() {
                let c = (
                    cx + (i as f64 + 0.5) * w / N as f64,
                    cy + (j as f64 + 0.5) * h / N as f64,
                );
                if b || polygons.iter().any(|p| in_polygon(p, c)) {
                    n += 1;
                }
            }
        }
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}
