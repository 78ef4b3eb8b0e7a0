//! `city`: turned cuboid buildings on the blocks of a street grid; the certificate follows
//! the streets in a staircase from one corner to the other.

use crate::common::{Parts, flat_ground, keeps_clear, lift, single};
use crate::model::{Shape, count, r3};
use crate::options::Options;
use crate::rng::Rng;

/// The most buildings of a city by default.
pub const MAX_BUILDINGS: usize = 500;

/// A city of 0.3 to 3 km on a side, up to [`MAX_BUILDINGS`] buildings of 8 to 200 m (the
/// defaults of `options`: `size`, `block`, `street`, `buildings`, `height`, `ground`).
pub fn parts(rng: &mut Rng, id: (u64, u64), o: &Options) -> Parts {
    let block = rng.uniform_in(o.range("block"));
    let street = rng.uniform_in(o.range("street"));
    let pitch = block + street;
    let side = o.range("size");
    let cells = |rng: &mut Rng| count((rng.uniform_in(side) / pitch).floor()).max(2);
    let (nx, ny) = (cells(rng), cells(rng));
    let size = |n: usize| r3(n as f64 * pitch + street);
    let (lx, ly) = (size(nx), size(ny));
    let road = |k: usize| k as f64 * pitch + street / 2.0;

    // A monotone staircase along the streets from a corner crossing to the opposite one.
    let (mut i, mut j) = (rng.int(0, 1), rng.int(0, 1));
    let (ti, tj) = (nx - rng.int(0, 1), ny - rng.int(0, 1));
    let mut plan = vec![[road(i), road(j)]];
    let mut along_x = rng.chance(0.5);
    while (i, j) != (ti, tj) {
        if i == ti {
            along_x = false;
        } else if j == tj {
            along_x = true;
        }
        let steps = rng.int(1, 3);
        if along_x {
            i = (i + steps).min(ti);
        } else {
            j = (j + steps).min(tj);
        }
        plan.push([road(i), road(j)]);
        along_x = !along_x;
    }
    let start_z = rng.uniform(15.0, 40.0);
    let target_z = rng.uniform(15.0, 60.0);
    let cruise = rng.uniform(20.0, 80.0);
    let certificate = lift(&plan, start_z, target_z, cruise);

    let blocks = nx * ny;
    let most = count(o.value("buildings"));
    let keep = (most as f64 / blocks as f64).min(1.0);
    let (low, high) = o.range("height");
    let mut obstacles = Vec::new();
    'blocks: for bx in 0..nx {
        for by in 0..ny {
            if !rng.chance(keep) {
                continue;
            }
            let (sx, sy) = (rng.int(1, 2), rng.int(1, 2));
            let (wx, wy) = (block / sx as f64, block / sy as f64);
            for cx in 0..sx {
                for cy in 0..sy {
                    if obstacles.len() == most {
                        break 'blocks;
                    }
                    let x0 = bx as f64 * pitch + street + cx as f64 * wx;
                    let y0 = by as f64 * pitch + street + cy as f64 * wy;
                    let hx = rng.uniform(0.25, 0.45) * wx;
                    let hy = rng.uniform(0.25, 0.45) * wy;
                    let u = rng.unit();
                    let height = low + (high - low) * u * u * u;
                    let shape = Shape::building(
                        [x0 + wx / 2.0, y0 + wy / 2.0],
                        [hx, hy],
                        0.0,
                        height,
                        rng.uniform(-20.0, 20.0),
                    );
                    if keeps_clear(&certificate, &shape) {
                        obstacles.push(single(format!("building-{}", obstacles.len()), shape));
                    }
                }
            }
        }
    }
    let top = obstacles
        .iter()
        .flat_map(|o| &o.parts)
        .map(Shape::top)
        .fold(cruise, f64::max);
    let ground = flat_ground(rng, o.value("ground"));
    Parts {
        family: "city",
        id,
        layout: format!(
            "{} buildings on a {nx} x {ny} block grid of {lx:.0} x {ly:.0} m; the certificate \
             follows the streets",
            obstacles.len()
        ),
        space: (
            [0.0, 0.0, 0.0],
            [lx, ly, r3(top + rng.uniform(50.0, 150.0))],
        ),
        ground,
        obstacles,
        certificate,
    }
}
