//! What every family shares: the certificate's shape, the acceptance of an obstacle, the
//! varied settings and the final assembly.

use crate::emit::num;
use crate::model::{
    CONSTRUCTION_CLEARANCE, Ground, Obstacle, STATED_CLEARANCE, Scene, Shape, length,
    polyline_distance, r3,
};
use crate::options::Options;
use crate::rng::Rng;

/// The certificate from plan-view waypoints (start first, target last): a vertical leg from
/// the start up or down to the cruise altitude `cruise`, the waypoints at that altitude, a
/// vertical leg to the target. Legs of no length are left out.
pub fn lift(plan: &[[f64; 2]], start_z: f64, target_z: f64, cruise: f64) -> Vec<[f64; 3]> {
    let (first, last) = (plan[0], plan[plan.len() - 1]);
    let mut out = vec![[r3(first[0]), r3(first[1]), r3(start_z)]];
    for p in plan {
        out.push([r3(p[0]), r3(p[1]), r3(cruise)]);
    }
    out.push([r3(last[0]), r3(last[1]), r3(target_z)]);
    out.dedup();
    out
}

/// Whether the shape keeps the construction clearance from the certificate in plan view.
pub fn keeps_clear(certificate: &[[f64; 3]], shape: &Shape) -> bool {
    polyline_distance(certificate, shape) >= CONSTRUCTION_CLEARANCE
}

/// Settings a user might write: half the scenes (the share `varied`) keep every default; the
/// others vary the
/// vehicle (`mass`, `u_max`, `control_bound`, `v_max`, `a_max`), the field
/// (`attraction_gain`, `damping`) and the planner (`dt`). Every scene sets `max_steps` to four times the steps a
/// flight along the certificate at the cruise speed `k_a / mu` takes (at least 5000).
pub fn settings(
    rng: &mut Rng,
    varied: f64,
    certificate_m: f64,
) -> Vec<(&'static str, Vec<(&'static str, String)>)> {
    let (mut vehicle, mut field, mut planner) = (Vec::new(), Vec::new(), Vec::new());
    let (mut gain, mut damping, mut dt) = (1.0, 0.2, 1.0);
    if rng.chance(varied) {
        vehicle.push(("mass", num(rng.pick(&[0.8, 1.0, 1.5, 2.0, 2.5]))));
        vehicle.push(("u_max", num(rng.pick(&[0.05, 0.1, 0.2, 0.3, 0.5]))));
        vehicle.push((
            "control_bound",
            format!("\"{}\"", rng.pick(&["ball", "box"])),
        ));
        vehicle.push(("v_max", num(rng.pick(&[20.0, 30.0, 40.0]))));
        vehicle.push(("a_max", num(rng.pick(&[8.0, 10.0, 15.0, 20.0]))));
        gain = rng.pick(&[1.0, 1.5, 2.0]);
        damping = rng.pick(&[0.2, 0.25, 0.3, 0.4]);
        dt = rng.pick(&[0.5, 1.0]);
        field.push(("attraction_gain", num(gain)));
        field.push(("damping", num(damping)));
        planner.push(("dt", num(dt)));
    }
    let cruise = gain / damping;
    let steps = (4.0 * certificate_m / (cruise * dt)).ceil().max(5000.0);
    planner.push(("max_steps", format!("{steps:.0}")));
    vec![("vehicle", vehicle), ("field", field), ("planner", planner)]
}

/// What a family hands over to be assembled.
pub struct Parts {
    /// The family's name.
    pub family: &'static str,
    /// `(seed, index)`.
    pub id: (u64, u64),
    /// A sentence on the layout.
    pub layout: String,
    /// `[space]` min and max.
    pub space: ([f64; 3], [f64; 3]),
    /// The ground.
    pub ground: Ground,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The certificate, start to target.
    pub certificate: Vec<[f64; 3]>,
}

/// The scene: name, description (with the certificate's proof and any options set), comment
/// and settings.
pub fn assemble(rng: &mut Rng, p: Parts, o: &Options) -> Scene {
    let name = format!("{}-s{}-i{}", p.family, p.id.0, p.id.1);
    let proof = format!(
        "Certificate free by construction: every obstacle keeps at least {c} m in plan view \
         from the polyline (its footprint, a turned rectangle or a disc, bounds the shape), \
         and the ground lies at least {c} m below it (below each vertical leg: the highest \
         terrain sample within {c} m plus a cell; below the rest: the highest sample of all); \
         stated clearance {s} m.",
        c = num(CONSTRUCTION_CLEARANCE),
        s = num(STATED_CLEARANCE)
    );
    let flags = o.flags();
    let description = format!(
        "Generated {} scene (seed {}, index {}{}): {}. {proof}",
        p.family,
        p.id.0,
        p.id.1,
        flags
            .as_ref()
            .map_or(String::new(), |f| format!(", options {f}")),
        p.layout
    );
    let tables = settings(rng, o.value("varied"), length(&p.certificate));
    let (first, last) = (p.certificate[0], p.certificate[p.certificate.len() - 1]);
    let mut comment = vec![
        format!("A generated `{}` scene: {}.", p.family, p.layout),
        "The certificate below is not the shortest path; it is a path proven free.".into(),
    ];
    if let Some(f) = flags {
        comment.push(regenerate(p.family, p.id, &f));
    }
    Scene {
        comment,
        name,
        description,
        min: p.space.0,
        max: p.space.1,
        start: first,
        target: last,
        tables,
        ground: p.ground,
        obstacles: p.obstacles,
        certificate: p.certificate,
    }
}

/// The comment line that says how to regenerate a scene made with options: the command with
/// the seed, the index and the options `flags`.
pub fn regenerate(family: &str, (seed, index): (u64, u64), flags: &str) -> String {
    format!(
        "Options: {flags} (regenerate: apfplan generate {family} --seed {seed} --first {index} \
         --count 1 {flags})."
    )
}

/// A single-shape obstacle.
pub fn single(name: String, shape: Shape) -> Obstacle {
    Obstacle {
        name,
        parts: vec![shape],
        epsilon: None,
    }
}

/// A flat ground at 0 with probability `p`, else none.
pub fn flat_ground(rng: &mut Rng, p: f64) -> Ground {
    if rng.chance(p) {
        Ground::Plane(0.0)
    } else {
        Ground::None
    }
}

/// Places up to `want` obstacles in at most `tries` attempts: `make(rng, spot, placed)` draws
/// one at a plan-view spot and returns it if it keeps clear of the certificate. The first
/// `aimed` spots lie on the straight line from the start `s` to the target `t` (between 20 and
/// 80 % of the way), so that the line is blocked where the certificate allows; the others are
/// uniform over `[0, size]`. The number placed.
pub fn scatter(
    rng: &mut Rng,
    (want, tries, aimed): (usize, usize, usize),
    (s, t, size): ([f64; 3], [f64; 3], [f64; 2]),
    mut make: impl FnMut(&mut Rng, [f64; 2], usize) -> Option<Obstacle>,
    out: &mut Vec<Obstacle>,
) -> usize {
    let mut placed = 0;
    for attempt in 0..tries {
        if placed == want {
            break;
        }
        let spot = if attempt < aimed {
            let f = rng.uniform(0.2, 0.8);
            [s[0] + f * (t[0] - s[0]), s[1] + f * (t[1] - s[1])]
        } else {
            [rng.uniform(0.0, size[0]), rng.uniform(0.0, size[1])]
        };
        if let Some(o) = make(rng, spot, placed) {
            out.push(o);
            placed += 1;
        }
    }
    placed
}
