//! Seeded trap scenes (U-buildings of random depth and orientation, walls with a gap at a
//! random far end, bowls in terrain) and the acceptance checks of a guided plan. Every scene
//! has a path by construction (stated per kind below). The tests are in `guided.rs`; this file
//! is also compiled into the guide bench, the `trap_table` example and the workspace `tests`
//! crate (for the paper scenes), so it holds no test itself.

use apf_field::{
    Bounds, Field, FieldParams, Ground, HeightGrid, Obstacle, Part, Repulsion,
    rotation_from_rpy_degrees,
};
use approx::{assert_abs_diff_eq, assert_relative_eq};
use nalgebra::{Vector2, Vector3};
use planner::guide::GuideSettings;
use planner::theorem::theorem_for;
use planner::{Plan, Settings, Status};

/// `Vector3::new` for short (this file is also compiled where `common.rs` is not).
fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// The field constants of the paper scenes: `k_a` = 1 N, `mu` = 0.2 N s/m, `m` = 1 kg.
pub const PAPER: FieldParams = FieldParams {
    attraction_gain: 1.0,
    damping: 0.2,
    mass: 1.0,
};

/// The buildings' repulsion of the paper scenes: `eps` 30, `l` 0.1 1/m, `d0` 30 m.
pub fn repulsion() -> Repulsion {
    Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion")
}

/// The plane ground at 0 of paper example 1: `eps` 10, `l` 0.2 1/m, `d0` 15 m.
pub fn plane_ground() -> Ground {
    Ground::plane(0.0)
        .expect("valid plane")
        .with_repulsion(Repulsion::new(10.0, 0.2, 15.0).expect("valid repulsion"))
}

/// SplitMix64: a small deterministic generator for the scene parameters.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    fn coin(&mut self) -> bool {
        self.next_u64() & 1 == 1
    }
}

/// What kind of trap a scene holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A U-shaped building open towards the start, on the straight line.
    UBuilding,
    /// A wall across the line, closed but for a gap near one of its far ends.
    WallGap,
    /// The start in a terrain bowl, the target outside its rim.
    Bowl,
}

/// One generated scene.
pub struct Scene {
    pub name: String,
    pub kind: Kind,
    pub field: Field,
    pub start: Vector3<f64>,
    pub guide: GuideSettings,
}

/// Coarse lattices keep the debug-build test quick.
pub fn guide_settings(bounds: Option<Bounds>) -> GuideSettings {
    GuideSettings {
        resolution: Some(10.0),
        bounds,
        ..GuideSettings::default()
    }
}

/// A U-building: cavity of width `w` (24-40 m) and depth `d` (30-80 m), walls 8 m thick and
/// 80 m tall, its cavity centred on the line 45-60 % of the way, its axis turned by up to 20
/// degrees from the line. A path exists by construction: the building is finite and stands
/// in open space, so the way round its side (or over it) is free by far more than the
/// margin.
fn u_building(rng: &mut Rng, i: usize) -> Scene {
    let theta = rng.uniform(0.0, 360.0);
    let dist = rng.uniform(300.0, 400.0);
    let dir = Vector3::new(theta.to_radians().cos(), theta.to_radians().sin(), 0.0);
    let start = v3(0.0, 0.0, 30.0);
    let target = start + dir * dist;
    let w = rng.uniform(24.0, 40.0);
    let d = rng.uniform(30.0, 80.0);
    let t = 8.0;
    let height = 80.0;
    let yaw = theta + rng.uniform(-20.0, 20.0);
    let rot = rotation_from_rpy_degrees(0.0, 0.0, yaw).expect("valid angles");
    // Local frame at `centre`: x' along the axis (away from the start), y' across; the
    // cavity spans x' in [-d/2 - t/2, d/2], y' in [-w/2, w/2], open towards -x'.
    let centre = start + dir * (dist * rng.uniform(0.45, 0.6));
    let local =
        |x: f64, y: f64| centre + rot * Vector3::new(x, y, 0.0) + v3(0.0, 0.0, height / 2.0 - 30.0);
    let part = |c: Vector3<f64>, h: Vector3<f64>| Part::cuboid(c, h, rot).expect("valid cuboid");
    let half_len = d / 2.0 + t / 2.0;
    let arm_y = w / 2.0 + t / 2.0;
    let obstacle = Obstacle::compound(vec![
        // back wall at x' = d/2 .. d/2 + t
        part(
            local(d / 2.0 + t / 2.0, 0.0),
            v3(t / 2.0, w / 2.0 + t, height / 2.0),
        ),
        part(local(0.0, arm_y), v3(half_len, t / 2.0, height / 2.0)),
        part(local(0.0, -arm_y), v3(half_len, t / 2.0, height / 2.0)),
    ])
    .expect("valid compound")
    .with_repulsion(repulsion())
    .with_name("u-building");
    let field =
        Field::new(PAPER, target, vec![obstacle], Some(plane_ground())).expect("valid field");
    Scene {
        name: format!("u-{i:02} (depth {d:.0} m, width {w:.0} m, yaw {yaw:.0} deg)"),
        kind: Kind::UBuilding,
        field,
        start,
        guide: guide_settings(None),
    }
}

/// A wall 10 m thick and 200 m tall across the line halfway, 1600 m long, with a gap 60-80 m
/// wide whose centre lies 120-170 m to one side of the line. The lattice covers the box of the
/// start, the target and the points 200 m to either side, from the ground to 120 m, which the
/// wall crosses from side to side. A path exists by construction: through the gap, which is
/// wider than twice the lattice's free clearance (`15 + 8.7` m) plus a lattice cell.
fn wall_gap(rng: &mut Rng, i: usize) -> Scene {
    let theta = rng.uniform(0.0, 360.0);
    let dist = rng.uniform(300.0, 400.0);
    let dir = Vector3::new(theta.to_radians().cos(), theta.to_radians().sin(), 0.0);
    let side = Vector3::new(-dir.y, dir.x, 0.0);
    let start = v3(0.0, 0.0, 30.0);
    let target = start + dir * dist;
    let gap = rng.uniform(60.0, 80.0);
    let offset = rng.uniform(120.0, 170.0) * if rng.coin() { 1.0 } else { -1.0 };
    let centre = start + dir * (dist * rng.uniform(0.4, 0.6));
    let rot = rotation_from_rpy_degrees(0.0, 0.0, theta).expect("valid angles");
    let half_height = 100.0;
    let reach = 800.0;
    // The two pieces along `side`: [-reach, offset - gap/2] and [offset + gap/2, reach].
    let piece = |a: f64, b: f64| {
        let c = centre + side * (0.5 * (a + b)) + v3(0.0, 0.0, half_height - centre.z);
        Part::cuboid(c, v3(5.0, 0.5 * (b - a), half_height), rot).expect("valid cuboid")
    };
    let wall = Obstacle::compound(vec![
        piece(-reach, offset - gap / 2.0),
        piece(offset + gap / 2.0, reach),
    ])
    .expect("valid compound")
    .with_repulsion(repulsion())
    .with_name("wall");
    let corners = [
        start + side * 200.0,
        start - side * 200.0,
        target + side * 200.0,
        target - side * 200.0,
    ];
    let mut bounds = Bounds {
        min: corners[0],
        max: corners[0],
    };
    for c in &corners {
        bounds = bounds.union(&Bounds { min: *c, max: *c });
    }
    bounds.min.z = 0.0;
    bounds.max.z = 120.0;
    let field = Field::new(PAPER, target, vec![wall], Some(plane_ground())).expect("valid field");
    Scene {
        name: format!("wall-{i:02} (gap {gap:.0} m at {offset:.0} m)"),
        kind: Kind::WallGap,
        field,
        start,
        guide: guide_settings(Some(bounds)),
    }
}

/// Terrain 400 x 400 m at 10 m cells: a ring ridge `H exp(-((r - R)/30)^2)` of height `H`
/// 60-100 m and radius `R` 80-110 m round the centre; the start 20 m above the bowl's floor at
/// the centre, the target 20 m above the ground 170-185 m from the centre in a random
/// direction. A path exists by construction: over the rim, whose crest lies more than the
/// lattice's free clearance below the lattice's top (`H + 45` m).
fn bowl(rng: &mut Rng, i: usize) -> Scene {
    let h_rim = rng.uniform(60.0, 100.0);
    let r_rim = rng.uniform(80.0, 110.0);
    let theta = rng.uniform(0.0, 360.0).to_radians();
    let n = 41;
    let cell = 10.0;
    let c = Vector2::new(200.0, 200.0);
    let height = |x: f64, y: f64| {
        let r = (Vector2::new(x, y) - c).norm();
        h_rim * (-((r - r_rim) / 30.0).powi(2)).exp()
    };
    let mut heights = Vec::with_capacity(n * n);
    for row in 0..n {
        for col in 0..n {
            heights.push(height(col as f64 * cell, row as f64 * cell));
        }
    }
    let grid = HeightGrid {
        rows: n,
        cols: n,
        origin: Vector2::zeros(),
        cell_size: cell,
        heights,
    };
    let ground = Ground::height_field(&grid)
        .expect("valid grid")
        .with_repulsion(repulsion());
    let rt = rng.uniform(170.0, 185.0);
    let txy = c + Vector2::new(theta.cos(), theta.sin()) * rt;
    let target = v3(txy.x, txy.y, height(txy.x, txy.y) + 20.0);
    let start = v3(c.x, c.y, height(c.x, c.y) + 20.0);
    let field = Field::new(PAPER, target, vec![], Some(ground)).expect("valid field");
    Scene {
        name: format!("bowl-{i:02} (rim {h_rim:.0} m high at {r_rim:.0} m)"),
        kind: Kind::Bowl,
        field,
        start,
        guide: guide_settings(None),
    }
}

/// The 52 trap scenes: 20 U-buildings, 20 walls, 12 bowls, from one seed.
pub fn trap_scenes(seed: u64) -> Vec<Scene> {
    let mut rng = Rng(seed);
    let mut scenes = Vec::new();
    for i in 0..20 {
        scenes.push(u_building(&mut rng, i));
    }
    for i in 0..20 {
        scenes.push(wall_gap(&mut rng, i));
    }
    for i in 0..12 {
        scenes.push(bowl(&mut rng, i));
    }
    scenes
}

/// The seed of the scenes of the tests, the table and the bench.
pub const SEED: u64 = 0x5EED_0008;

/// The least clearance along the plan's segments, checked with the field's segment clearance
/// (a proven lower bound to 1 mm). A take-off from the ground (clearance 0 at the start,
/// docs/method.md section 10.9) is checked from 1 % along its first segment.
fn min_segment_clearance(field: &Field, plan: &Plan) -> f64 {
    let on_ground = field
        .clearance(&plan.samples[0].p)
        .is_some_and(|c| c.distance <= 1e-9);
    plan.samples
        .windows(2)
        .enumerate()
        .map(|(i, w)| {
            let a = if i == 0 && on_ground {
                w[0].p + (w[1].p - w[0].p) * 0.01
            } else {
                w[0].p
            };
            let c = field
                .segment_clearance(&a, &w[1].p, 1e-3, 256)
                .expect("finite segment")
                .expect("the scene has a ground");
            c.lower_bound
        })
        .fold(f64::INFINITY, f64::min)
}

/// Asserts what a guided plan of a scene must meet: arrival within the tolerance, `|u| <= u_m`,
/// the appendix theorem's bounds, a positive clearance on every segment, eq. 5-6 on every step.
pub fn check_guided(scene: &Scene, plan: &Plan, settings: &Settings) {
    assert_eq!(
        plan.status,
        Status::Arrived,
        "{}: {}",
        scene.name,
        plan.reason
    );
    assert!(
        plan.metrics.final_distance_m <= settings.arrive_tolerance + 1e-9,
        "{}: ends {} m away",
        scene.name,
        plan.metrics.final_distance_m
    );
    // |u| <= u_m exactly (ball bound), to rounding.
    assert!(
        plan.metrics.max_control_mps2 <= settings.u_max * (1.0 + 1e-12),
        "{}: |u| = {}",
        scene.name,
        plan.metrics.max_control_mps2
    );
    // The appendix bounds: |v| <= V and |a| <= (C1 + C2 + mu V)/m + u_m on the real field
    // (each leg's field has the same C1 and C2).
    let th = theorem_for(&scene.field, settings);
    assert!(
        plan.metrics.max_speed_mps <= th.speed_bound + 1e-9,
        "{}: speed {} > {}",
        scene.name,
        plan.metrics.max_speed_mps,
        th.speed_bound
    );
    assert!(
        plan.metrics.max_accel_mps2 <= th.accel_bound + 1e-9,
        "{}: accel {} > {}",
        scene.name,
        plan.metrics.max_accel_mps2,
        th.accel_bound
    );
    let clearance = min_segment_clearance(&scene.field, plan);
    assert!(
        clearance > 0.0,
        "{}: segment clearance {clearance}",
        scene.name
    );
    // Consecutive samples are one step apart, and every whole step (the legs are joined on
    // whole steps; only the arrival is a fraction) is eq. 5-6 with the sample's acceleration:
    // p(k+1) = p + dt v + dt^2/2 a, v(k+1) = v + dt a, per coordinate to 1e-9 relative (1e-9
    // absolute near 0).
    let dt = settings.dt;
    let n = plan.samples.len();
    for (i, w) in plan.samples.windows(2).enumerate() {
        assert_eq!(w[1].k, w[0].k + 1, "{}", scene.name);
        assert!(w[1].t > w[0].t, "{}", scene.name);
        let h = w[1].t - w[0].t;
        if i + 2 < n {
            assert_abs_diff_eq!(h, dt, epsilon = 1e-9);
        }
        let p1 = w[0].p + w[0].v * h + w[0].a * (0.5 * h * h);
        let v1 = w[0].v + w[0].a * h;
        assert_relative_eq!(p1, w[1].p, epsilon = 1e-9, max_relative = 1e-9);
        assert_relative_eq!(v1, w[1].v, epsilon = 1e-9, max_relative = 1e-9);
    }
}
