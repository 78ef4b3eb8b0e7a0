//! The plots of a swarm (in `OUT/swarm/`): `plan-top.svg`, every UAV's path from above in a
//! colour of its own over the scene, its start a dot, the closest approach of any pair
//! marked; `profiles.svg`, the distance between the centres against time for the closest
//! pairs, with the separation.

use planner::swarm::{PairApproach, Track};
use plotters::prelude::*;

use super::common::{FONT, Res, Series, equal_aspect, time_panel, top_chart, xy_extent};
use super::legend::{LEGEND_WIDTH, Swatch, draw_legend_right};
use super::scene::draw_scene_top;
use crate::scenario::Scenario;

/// How many UAVs get a legend line of their own (beyond, one line says how many).
const NAMED_IN_LEGEND: usize = 12;

/// How many of the closest pairs `profiles.svg` shows.
const PAIRS_SHOWN: usize = 5;

/// The colour of UAV `i` of `n`: hues evenly round the circle.
fn uav_color(i: usize, n: usize) -> RGBColor {
    #[allow(clippy::cast_precision_loss, reason = "small counts")]
    let h = i as f64 / n.max(1) as f64;
    let c = HSLColor(h, 0.75, 0.42).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

/// The x-y points of a track.
fn xy(t: &Track) -> Vec<(f64, f64)> {
    t.points().iter().map(|p| (p.x, p.y)).collect()
}

/// `plan-top.svg` of a swarm.
pub(super) fn swarm_top(
    sc: &Scenario,
    names: &[String],
    tracks: &[Track],
    closest: Option<&PairApproach>,
) -> Res<String> {
    let paths: Vec<Vec<(f64, f64)>> = tracks.iter().map(xy).collect();
    let refs: Vec<&[(f64, f64)]> = paths.iter().map(Vec::as_slice).collect();
    let extent = xy_extent(sc, &refs);
    let (x0, x1, y0, y1) = extent;
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 760);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (pw + 105 + LEGEND_WIDTH, ph + 140))
            .into_drawing_area();
        root.fill(&WHITE)?;
        let map = root.titled(
            &format!("{}: {} UAVs seen from above", sc.name, tracks.len()),
            (FONT, 22),
        )?;
        let mut chart = top_chart(&map, extent, LEGEND_WIDTH, 14)?;
        let mut entries = Vec::new();
        draw_scene_top(&mut chart, sc, &refs, &mut entries)?;
        let t_end = tracks.iter().map(Track::end_time).fold(0.0, f64::max);
        let marks = super::movers::draw_scene_movers(&mut chart, sc, t_end, &mut entries)?;
        let n = tracks.len();
        for (i, path) in paths.iter().enumerate() {
            let c = uav_color(i, n);
            chart.draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))?;
            if let Some(&s) = path.first() {
                chart.draw_series([Circle::new(s, 4, c.filled())])?;
            }
            if n <= NAMED_IN_LEGEND {
                let label = names.get(i).cloned().unwrap_or_else(|| format!("uav {i}"));
                entries.push((label, Swatch::Line(c.to_rgba(), 2, false)));
            }
        }
        if n > NAMED_IN_LEGEND {
            entries.push((
                format!("{n} UAVs, one colour each, a dot at each start"),
                Swatch::Dot(uav_color(0, n)),
            ));
        }
        if let Some(c) = closest {
            let (i, j) = c.pair;
            let (a, b) = (tracks[i].at(c.approach.t), tracks[j].at(c.approach.t));
            chart.draw_series(LineSeries::new(
                [(a.x, a.y), (b.x, b.y)],
                BLACK.stroke_width(2),
            ))?;
            chart.draw_series([
                Cross::new((a.x, a.y), 7, BLACK.stroke_width(2)),
                Cross::new((b.x, b.y), 7, BLACK.stroke_width(2)),
            ])?;
            let name = |k: usize| names.get(k).cloned().unwrap_or_else(|| format!("uav {k}"));
            entries.push((
                format!(
                    "closest: {} and {}, {:.2} m at t = {:.1} s",
                    name(i),
                    name(j),
                    c.approach.distance,
                    c.approach.t
                ),
                Swatch::Cross(BLACK),
            ));
        }
        // Every UAV where it is at the movers' marked times.
        let at = |t: f64| -> Vec<(f64, f64)> {
            tracks
                .iter()
                .map(|tr| {
                    let p = tr.at(t);
                    (p.x, p.y)
                })
                .collect()
        };
        super::movers::draw_marks(&mut chart, &marks, &at, &mut entries)?;
        draw_legend_right(&root, &chart, &entries)?;
        root.present()?;
    }
    Ok(buf)
}

/// `profiles.svg` of a swarm: the distance of the closest pairs against time, sampled at 600
/// times and at each pair's exact closest approach, with the separation dashed.
pub(super) fn separation_profiles(
    sc: &Scenario,
    names: &[String],
    tracks: &[Track],
    approaches: &[PairApproach],
    separation: f64,
) -> Res<String> {
    let mut pairs: Vec<&PairApproach> = approaches.iter().collect();
    pairs.sort_by(|a, b| a.approach.distance.total_cmp(&b.approach.distance));
    pairs.truncate(PAIRS_SHOWN);
    let t0 = tracks
        .iter()
        .map(Track::start_time)
        .fold(f64::INFINITY, f64::min);
    let t1 = tracks.iter().map(Track::end_time).fold(0.0, f64::max);
    let (t0, t1) = if t0.is_finite() && t1 > t0 {
        (t0, t1)
    } else {
        (0.0, 1.0)
    };
    let name = |k: usize| names.get(k).cloned().unwrap_or_else(|| format!("uav {k}"));
    let mut series: Vec<Series> = pairs
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (a, b) = (&tracks[p.pair.0], &tracks[p.pair.1]);
            let mut pts: Vec<(f64, f64)> = (0..=600)
                .map(|s| t0 + (t1 - t0) * f64::from(s) / 600.0)
                .chain([p.approach.t])
                .map(|t| (t - t0, (a.at(t) - b.at(t)).norm()))
                .collect();
            pts.sort_by(|x, y| x.0.total_cmp(&y.0));
            (
                format!(
                    "{} - {} (min {:.2} m)",
                    name(p.pair.0),
                    name(p.pair.1),
                    p.approach.distance
                ),
                uav_color(k, PAIRS_SHOWN),
                false,
                pts,
            )
        })
        .collect();
    series.push((
        format!("separation {separation} m"),
        BLACK,
        true,
        vec![(0.0, separation), (t1 - t0, separation)],
    ));
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (900, 520)).into_drawing_area();
        root.fill(&WHITE)?;
        time_panel(
            &root,
            &format!(
                "{}: the closest pairs' distance (t from {t0:.1} s)",
                sc.name
            ),
            "distance between centres (m)",
            &series,
            t1 - t0,
            1.25,
        )?;
        root.present()?;
    }
    Ok(buf)
}
