//! `profiles.svg`: speed, acceleration and control norm against time.

use plotters::prelude::*;

use super::common::{FONT, Res, Series, method_color, time_panel};
use crate::scenario::Scenario;

/// `profiles.svg`: speed, acceleration and control norm against time.
pub(super) fn profiles(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let t_end = plans
        .iter()
        .filter_map(|p| p.samples.last().map(|s| s.t))
        .fold(0.0, f64::max);
    // The last sample carries no applied a and u: draw a and u over the steps only.
    let steps = |p: &planner::Plan| p.samples.len().saturating_sub(1).max(1);
    let mk = |f: &dyn Fn(&planner::Sample) -> f64, all: bool| -> Vec<Series> {
        plans
            .iter()
            .map(|p| {
                let n = if all { p.samples.len() } else { steps(p) };
                (
                    match p.method {
                        planner::Method::Traditional => "traditional APF".to_owned(),
                        planner::Method::Improved => "improved method".to_owned(),
                        planner::Method::Guided => "guided improved method".to_owned(),
                    },
                    method_color(p.method),
                    false,
                    p.samples.iter().take(n).map(|s| (s.t, f(s))).collect(),
                )
            })
            .collect()
    };
    let speed = mk(&|s| s.v.norm(), true);
    let accel = mk(&|s| s.a.norm(), false);
    let mut control = mk(&|s| s.u.norm(), false);
    let bound = match sc.vehicle.control_bound {
        planner::ControlBound::Ball => sc.vehicle.u_max,
        // A box of half-width u_max bounds |u| by sqrt(3) u_max.
        planner::ControlBound::Box | planner::ControlBound::PaperClip => {
            sc.vehicle.u_max * 3f64.sqrt()
        }
    };
    // The bound first, so that a plan riding on it is drawn on top.
    control.insert(
        0,
        (
            format!("bound on |u|: {bound:.3} m/s²"),
            RGBColor(110, 110, 110),
            true,
            vec![(0.0, bound), (t_end, bound)],
        ),
    );
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (900, 900)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("{}: speed, acceleration and control against time", sc.name),
            (FONT, 22),
        )?;
        let panels = root.split_evenly((3, 1));
        time_panel(&panels[0], "speed |v|", "|v| (m/s)", &speed, t_end, 1.45)?;
        time_panel(
            &panels[1],
            "total acceleration |a| = |r + u| (r: field acceleration)",
            "|a| (m/s²)",
            &accel,
            t_end,
            1.45,
        )?;
        time_panel(
            &panels[2],
            "additional control |u|",
            "|u| (m/s²)",
            &control,
            t_end,
            1.9,
        )?;
        root.present()?;
    }
    Ok(buf)
}
