//! `mixed`: rolling terrain, buildings standing on it and threat balls at the cruise
//! altitude; the certificate cruises above every terrain sample through waypoints.

use crate::common::{Parts, keeps_clear, scatter, single};
use crate::model::{Obstacle, Shape, r3};
use crate::options::Options;
use crate::rng::Rng;
use crate::terrain::{Relief, terrain_parts};

/// Rolling terrain of 0.5 to 3 km with 20 to 200 buildings and 3 to 15 threat balls (the
/// defaults of `options`: `size`, `hills`, `buildings`, `threats`).
pub fn parts(rng: &mut Rng, id: (u64, u64), o: &Options) -> Parts {
    let mut p = terrain_parts(rng, id, o, Relief::Rolling, "mixed");
    let cruise = p.certificate[1][2];
    let ends = (
        p.certificate[0],
        p.certificate[p.certificate.len() - 1],
        [p.space.1[0], p.space.1[1]],
    );
    let (certificate, ground, floor) = (&p.certificate, &p.ground, p.space.0[2]);
    let mut obstacles = Vec::new();
    let building = |rng: &mut Rng, [x, y]: [f64; 2], k: usize| {
        let half = [rng.uniform(5.0, 30.0), rng.uniform(5.0, 30.0)];
        let top = ground.upper(x, y, half[0].hypot(half[1])) + rng.uniform(15.0, 120.0);
        let shape = Shape::building([x, y], half, floor, top, rng.uniform(-90.0, 90.0));
        keeps_clear(certificate, &shape).then(|| single(format!("building-{k}"), shape))
    };
    let want = rng.int_in(o.counts("buildings"));
    let buildings = scatter(rng, (want, want * 20, 10), ends, building, &mut obstacles);
    let threat = |rng: &mut Rng, [x, y]: [f64; 2], k: usize| {
        let radius = r3(rng.uniform(20.0, 80.0));
        let shape = Shape::Ball {
            center: [r3(x), r3(y), r3(cruise + rng.uniform(-40.0, 40.0))],
            radius,
        };
        keeps_clear(certificate, &shape).then(|| Obstacle {
            epsilon: Some(40.0),
            ..single(format!("threat-{k}"), shape)
        })
    };
    let want = rng.int_in(o.counts("threats"));
    let threats = scatter(rng, (want, want * 50, 3), ends, threat, &mut obstacles);
    p.obstacles = obstacles;
    let top = p.obstacles.iter().flat_map(|o| &o.parts).map(Shape::top);
    p.space.1[2] = r3(top.fold(p.space.1[2], f64::max) + 20.0);
    p.layout = format!(
        "{}, {buildings} buildings and {threats} threat balls",
        p.layout
    );
    p
}
