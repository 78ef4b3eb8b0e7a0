//! `forest`: 50 to 500 vertical cylinders (trunks, masts) and balls (canopies, threats); the
//! certificate zigzags through waypoints across the stand.

use crate::common::{Parts, flat_ground, keeps_clear, lift, scatter, single};
use crate::model::{Shape, r3};
use crate::options::Options;
use crate::rng::Rng;

/// A stand of 0.3 to 1.5 km with 50 to 500 trees; the first few are aimed at the straight line
/// from the start to the target, so that it is blocked (the defaults of `options`: `size`,
/// `trees`, `turns`, `ground`).
pub fn parts(rng: &mut Rng, id: (u64, u64), o: &Options) -> Parts {
    let (low, high) = o.range("size");
    let lx = r3(rng.uniform(low, high));
    let ly = r3(rng.uniform(low, lx));
    let mut plan = vec![[0.05 * lx, rng.uniform(0.1, 0.9) * ly]];
    let turns = rng.int_in(o.counts("turns"));
    for k in 1..=turns {
        let x = lx * (0.05 + 0.9 * k as f64 / (turns + 1) as f64);
        plan.push([x, rng.uniform(0.1, 0.9) * ly]);
    }
    plan.push([0.95 * lx, rng.uniform(0.1, 0.9) * ly]);
    let (start_z, target_z) = (rng.uniform(10.0, 40.0), rng.uniform(10.0, 40.0));
    let certificate = lift(&plan, start_z, target_z, rng.uniform(15.0, 50.0));
    let ends = (certificate[0], certificate[certificate.len() - 1], [lx, ly]);

    let want = rng.int_in(o.counts("trees"));
    let mut obstacles = Vec::new();
    let tree = |rng: &mut Rng, [x, y]: [f64; 2], k: usize| {
        let shape = if rng.chance(0.7) {
            let hh = r3(rng.uniform(5.0, 35.0));
            Shape::Cylinder {
                center: [r3(x), r3(y), hh],
                radius: r3(rng.uniform(2.0, 12.0)),
                half_height: hh,
            }
        } else {
            let radius = r3(rng.uniform(4.0, 30.0));
            Shape::Ball {
                center: [r3(x), r3(y), r3(rng.uniform(radius, 80.0))],
                radius,
            }
        };
        keeps_clear(&certificate, &shape).then(|| single(format!("tree-{k}"), shape))
    };
    let n = scatter(rng, (want, want * 20, 10), ends, tree, &mut obstacles);
    Parts {
        family: "forest",
        id,
        layout: format!(
            "{n} trunks and canopies over {lx:.0} x {ly:.0} m; the certificate zigzags through \
             {turns} waypoints"
        ),
        space: ([0.0, 0.0, 0.0], [lx, ly, r3(rng.uniform(120.0, 200.0))]),
        ground: flat_ground(rng, o.value("ground")),
        obstacles,
        certificate,
    }
}
