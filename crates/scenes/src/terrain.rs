//! `terrain`: a `peaks` ground of Gaussian ridges across the way, valleys and basins; the
//! certificate climbs from the start to a cruise altitude above every terrain sample, crosses,
//! and descends to the target.

use crate::common::{Parts, lift};
use crate::model::{CONSTRUCTION_CLEARANCE, Ground, Peak, r3};
use crate::options::Options;
use crate::rng::Rng;

/// Gaussian ridges, valleys and basins over 0.5 to 3 km (the defaults of `options`: `size`,
/// `ridges`, `ridge-height`, `hills`).
pub fn parts(rng: &mut Rng, id: (u64, u64), o: &Options) -> Parts {
    terrain_parts(rng, id, o, Relief::Rugged, "terrain")
}

/// How rough a terrain is.
#[derive(Clone, Copy, PartialEq)]
pub enum Relief {
    /// Ridges of 100 to 600 m across the way, valleys and basins.
    Rugged,
    /// Hills of 40 to 250 m (the ground of `mixed`).
    Rolling,
}

/// A terrain with its start, target and certificate; `mixed` adds obstacles to it. `o` holds
/// `size` and `hills`, and for [`Relief::Rugged`] `ridges` and `ridge-height`.
pub fn terrain_parts(
    rng: &mut Rng,
    id: (u64, u64),
    o: &Options,
    relief: Relief,
    family: &'static str,
) -> Parts {
    // Built along u (the way from the start to the target) and v; u is x or y.
    let lu = r3(rng.uniform_in(o.range("size")));
    let lv = r3(rng.uniform(0.7, 1.0) * lu);
    let swap = rng.chance(0.5);
    let base = r3(rng.uniform(0.0, 100.0));
    let mut peaks = Vec::new();
    let peak = |u: f64, v: f64, height: f64, su: f64, sv: f64| Peak {
        center: if swap { [r3(v), r3(u)] } else { [r3(u), r3(v)] },
        height: r3(height),
        sigma: if swap {
            [r3(sv), r3(su)]
        } else {
            [r3(su), r3(sv)]
        },
    };
    if relief == Relief::Rugged {
        let ridges = rng.int_in(o.counts("ridges"));
        let ridge_height = o.range("ridge-height");
        for k in 0..ridges {
            let u = lu * (0.3 + 0.4 * (k as f64 + rng.unit()) / ridges as f64);
            let (v, h) = (rng.uniform(0.2, 0.8) * lv, rng.uniform_in(ridge_height));
            let (su, sv) = (rng.uniform(0.04, 0.1) * lu, rng.uniform(0.3, 0.8) * lv);
            peaks.push(peak(u, v, h, su, sv));
        }
        for _ in 0..rng.int(0, 2) {
            let (u, v) = (rng.uniform(0.2, 0.8) * lu, rng.uniform(0.0, 1.0) * lv);
            let (su, sv) = (rng.uniform(0.2, 0.5) * lu, rng.uniform(0.03, 0.08) * lv);
            peaks.push(peak(u, v, -rng.uniform(20.0, 80.0), su, sv));
        }
        for _ in 0..rng.int(0, 2) {
            let u = rng.pick(&[0.1, 0.9]) * lu;
            let (v, s) = (rng.uniform(0.2, 0.8) * lv, rng.uniform(0.05, 0.1) * lu);
            peaks.push(peak(u, v, -rng.uniform(20.0, 60.0), s, s));
        }
    }
    let hills = rng.int_in(o.counts("hills"));
    for _ in 0..hills {
        let (u, v) = (rng.uniform(0.0, 1.0) * lu, rng.uniform(0.0, 1.0) * lv);
        let h = if relief == Relief::Rugged {
            rng.uniform(30.0, 150.0)
        } else {
            rng.uniform(40.0, 250.0)
        };
        let (su, sv) = (rng.uniform(0.05, 0.2) * lu, rng.uniform(0.05, 0.2) * lv);
        peaks.push(peak(u, v, h, su, sv));
    }
    let (lx, ly) = if swap { (lv, lu) } else { (lu, lv) };
    let resolution = r3(lu.max(lv) / 100.0);
    let ground = Ground::peaks(base, peaks, [0.0, 0.0], [lx, ly], resolution);

    let at = |u: f64, v: f64| if swap { [v, u] } else { [u, v] };
    let s = at(0.08 * lu, rng.uniform(0.15, 0.85) * lv);
    let t = at(0.92 * lu, rng.uniform(0.15, 0.85) * lv);
    let (s, t) = ([r3(s[0]), r3(s[1])], [r3(t[0]), r3(t[1])]);
    let c = CONSTRUCTION_CLEARANCE;
    let local = |p: [f64; 2]| ground.upper(p[0], p[1], c);
    let start_z = local(s) + c + rng.uniform(5.0, 30.0);
    let target_z = local(t) + c + rng.uniform(5.0, 30.0);
    let highest = ground.upper(0.0, 0.0, f64::INFINITY);
    let cruise = highest + c + rng.uniform(10.0, 60.0);
    let mut plan = vec![s];
    if relief == Relief::Rolling {
        for k in 1..=rng.int(1, 3) {
            let f = k as f64 / 4.0;
            let p = at(lu * (0.08 + 0.84 * f), rng.uniform(0.1, 0.9) * lv);
            plan.push(p);
        }
    }
    plan.push(t);
    let certificate = lift(&plan, start_z, target_z, cruise);
    // The space reaches below the lowest the terrain can be (base plus every negative peak).
    let (n, floor) = match &ground {
        Ground::Peaks { peaks, .. } => (
            peaks.len(),
            r3((base + peaks.iter().map(|p| p.height.min(0.0)).sum::<f64>()).min(0.0) - 10.0),
        ),
        _ => (0, 0.0),
    };
    Parts {
        family,
        id,
        layout: format!(
            "{n} Gaussian peaks over {lx:.0} x {ly:.0} m, highest sample {highest:.0} m; the \
             certificate cruises at {cruise:.0} m"
        ),
        space: (
            [0.0, 0.0, floor],
            [lx, ly, r3(cruise + rng.uniform(50.0, 200.0))],
        ),
        ground,
        obstacles: Vec::new(),
        certificate,
    }
}
