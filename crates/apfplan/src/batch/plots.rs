//! The plots of a batch (docs/formats.md section 7.4): `arrival.svg`, the arrival rate of
//! each method against the value of the first sweep key, and `j-ratio.svg`, the distribution
//! (empirical CDF) of J improved/traditional, one curve per value of the first sweep key.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::row::Row;
use super::study::{methods, ratios, values};

/// The result of drawing into a string.
type Res<T> = Result<T, DrawingAreaErrorKind<std::io::Error>>;

/// A plot could not be drawn (an internal failure: the backend writes to memory).
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the plot `{file}`: {message}")]
pub struct PlotError {
    file: &'static str,
    message: String,
}

const FONT: &str = "sans-serif";

/// A method's colour: the colours of `plan`'s plots for its methods, another for `auto`.
fn color(method: &str) -> RGBColor {
    match method {
        "traditional" => apfplan::plot::TRADITIONAL,
        "improved" => apfplan::plot::IMPROVED,
        "guided" => apfplan::plot::FLOWN,
        _ => RGBColor(148, 103, 189),
    }
}

/// The `i`-th curve's colour.
fn nth(i: usize) -> RGBColor {
    let c = Palette99::pick(i).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

/// Both plots, named, as SVG text.
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn plots(keys: &[String], rows: &[Row]) -> Result<Vec<(&'static str, String)>, PlotError> {
    let named = |file: &'static str, r: Res<String>| {
        r.map(|s| (file, s)).map_err(|e| PlotError {
            file,
            message: e.to_string(),
        })
    };
    Ok(vec![
        named("arrival.svg", arrival(keys, rows))?,
        named("j-ratio.svg", j_ratio(keys, rows))?,
    ])
}

/// The labels of the x axis of `arrival.svg` and the index of each row's label.
fn groups(keys: &[String], rows: &[Row]) -> (String, Vec<String>) {
    match keys.first() {
        Some(k) => (k.clone(), values(rows, 0)),
        None => ("(no sweep)".into(), vec!["all".into()]),
    }
}

fn arrival(keys: &[String], rows: &[Row]) -> Res<String> {
    let (axis, labels) = groups(keys, rows);
    let n = labels.len();
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption("arrival rate per method", (FONT, 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..105.0)?;
        let label = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                // A whole, non-negative tick within the labels' count.
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let i = i as usize;
                labels.get(i).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc(axis)
            .y_desc("arrived (% of the rows that ran)")
            .x_labels(n.max(2) * 2 + 1)
            .x_label_formatter(&label)
            .light_line_style(RGBColor(238, 238, 238))
            .label_style((FONT, 13))
            .draw()?;
        for m in methods(rows) {
            let pts: Vec<(f64, f64)> = labels
                .iter()
                .enumerate()
                .filter_map(|(i, v)| {
                    let of: Vec<&Row> = rows
                        .iter()
                        .filter(|r| r.method == m && !r.failed())
                        .filter(|r| keys.is_empty() || &r.point[0] == v)
                        .collect();
                    let arrived = of.iter().filter(|r| r.status == "arrived").count();
                    (!of.is_empty()).then(|| (i as f64, 100.0 * arrived as f64 / of.len() as f64))
                })
                .collect();
            let c = color(&m);
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(m.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
        }
        legend(&mut chart)?;
        root.present()?;
    }
    Ok(buf)
}

fn j_ratio(keys: &[String], rows: &[Row]) -> Res<String> {
    let ratios = ratios(rows);
    let (axis, labels) = groups(keys, rows);
    let curves: Vec<(String, Vec<f64>)> = labels
        .iter()
        .map(|v| {
            let mut xs: Vec<f64> = ratios
                .iter()
                .filter(|(p, _)| keys.is_empty() || &p[0] == v)
                .map(|r| r.1)
                .collect();
            xs.sort_by(f64::total_cmp);
            let name = if keys.is_empty() {
                format!("all ({} pairs)", xs.len())
            } else {
                format!("{axis} = {v} ({} pairs)", xs.len())
            };
            (name, xs)
        })
        .filter(|c| !c.1.is_empty())
        .collect();
    let (lo, hi) = curves
        .iter()
        .flat_map(|c| c.1.iter().copied())
        .fold((1.0f64, 1.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let pad = 0.05 * (hi - lo).max(0.1);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 500)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "J improved / traditional where both arrived (empirical CDF)",
                (FONT, 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(lo - pad..hi + pad, 0.0..1.0)?;
        chart
            .configure_mesh()
            .x_desc("J improved / J traditional")
            .y_desc("share of the pairs at or below")
            .light_line_style(RGBColor(238, 238, 238))
            .label_style((FONT, 13))
            .draw()?;
        chart.draw_series(DashedLineSeries::new(
            [(1.0, 0.0), (1.0, 1.0)],
            6,
            4,
            RGBColor(110, 110, 110).stroke_width(1),
        ))?;
        for (i, (name, xs)) in curves.iter().enumerate() {
            let n = xs.len() as f64;
            let mut pts = vec![(lo - pad, 0.0)];
            for (k, &x) in xs.iter().enumerate() {
                pts.push((x, k as f64 / n));
                pts.push((x, (k + 1) as f64 / n));
            }
            pts.push((hi + pad, 1.0));
            let c = nth(i);
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                .label(name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        if curves.is_empty() {
            chart.draw_series(std::iter::once(Text::new(
                "no scene where both methods arrived",
                (lo - pad * 0.5, 0.5),
                (FONT, 16),
            )))?;
        } else {
            legend(&mut chart)?;
        }
        root.present()?;
    }
    Ok(buf)
}

/// A chart of either plot.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The legend in the lower right.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> Res<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((FONT, 13))
        .draw()
}
