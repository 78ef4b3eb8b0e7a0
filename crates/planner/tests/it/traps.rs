//! Guided planning on seeded trap scenes: U-buildings of random depth and orientation, walls
//! with a gap at a random far end, bowls in terrain. Every scene has a path by construction
//! (stated per kind below); guided planning must arrive in each, within the control bound and
//! the appendix theorem's bounds, with a positive clearance on every segment.

use apf_field::{
    Bounds, Field, FieldParams, Ground, HeightGrid, Obstacle, Part, Repulsion,
    rotation_from_rpy_degrees,
};
use nalgebra::{Vector2, Vector3};
use planner::guide::{self, GuideSettings, Search};
use planner::theorem::theorem_for;
use planner::{Method, Plan, Settings, Status, guided, improved, traditional};

/// `Vector3::new` for short (this file is also compiled into the guide bench).
fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

const PAPER: FieldParams = FieldParams {
    attraction_gain: 1.0,
    damping: 0.2,
    mass: 1.0,
};

fn repulsion() -> Repulsion {
    Repulsion::new(30.0, 0.1, 30.0).expect("valid repulsion")
}

fn plane_ground() -> Ground {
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
fn guide_settings(bounds: Option<Bounds>) -> GuideSettings {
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

/// Paper example 1 as `scenarios/paper-example1-b.toml` builds it (600 x 600 x 100 m, the
/// U-building open towards start B, eight obstacles, the plane ground at 0), and start B.
pub fn paper_example1_b() -> (Field, Vector3<f64>) {
    let yaw = |deg: f64| rotation_from_rpy_degrees(0.0, 0.0, deg).expect("valid angles");
    let u = yaw(30.256);
    let part = |c: Vector3<f64>, h: Vector3<f64>| Part::cuboid(c, h, u).expect("valid cuboid");
    let named = |o: Obstacle, name: &str| o.with_repulsion(repulsion()).with_name(name);
    let obstacles = vec![
        named(
            Obstacle::compound(vec![
                part(v3(359.32, 459.56, 50.0), v3(4.0, 20.0, 50.0)),
                part(v3(333.98, 463.30, 50.0), v3(16.0, 4.0, 50.0)),
                part(v3(350.11, 435.66, 50.0), v3(16.0, 4.0, 50.0)),
            ])
            .expect("valid compound"),
            "u-building",
        ),
        named(
            Obstacle::cuboid(v3(200.0, 220.0, 40.0), v3(20.0, 20.0, 40.0), yaw(0.0))
                .expect("valid"),
            "tower-west",
        ),
        named(
            Obstacle::cylinder(v3(60.0, 215.0, 30.0), 10.0, 30.0).expect("valid"),
            "mast",
        ),
        named(
            Obstacle::cuboid(v3(420.0, 160.0, 30.0), v3(40.0, 30.0, 30.0), yaw(20.0))
                .expect("valid"),
            "block-south",
        ),
        named(
            Obstacle::cuboid(v3(120.0, 520.0, 50.0), v3(30.0, 30.0, 50.0), yaw(0.0))
                .expect("valid"),
            "block-north",
        ),
        named(
            Obstacle::cylinder(v3(280.0, 120.0, 35.0), 15.0, 35.0).expect("valid"),
            "chimney",
        ),
        named(
            Obstacle::ball(v3(470.0, 470.0, 35.0), 15.0).expect("valid"),
            "threat-east",
        ),
        named(
            Obstacle::ball(v3(250.0, 560.0, 60.0), 20.0).expect("valid"),
            "threat-north",
        ),
    ];
    let field = Field::new(
        PAPER,
        v3(600.0, 600.0, 40.0),
        obstacles,
        Some(plane_ground()),
    )
    .expect("valid field");
    (field, v3(0.0, 250.0, 0.0))
}

/// The terrain of `scenarios/paper-example2.toml` (5000 x 6000 m of Gaussian peaks sampled at
/// 25 m, repulsion eps 30, l 0.1, d0 30 m), its start and target.
pub fn paper_example2() -> (Field, Vector3<f64>) {
    let peaks = [
        (5834.0, 6211.3, 700.0, 300.0, 300.0),
        (5535.0, 6477.0, 700.0, 300.0, 300.0),
        (5236.0, 6742.7, 700.0, 300.0, 300.0),
        (2500.0, 5500.0, 450.0, 500.0, 500.0),
        (4500.0, 2500.0, 350.0, 600.0, 600.0),
        (3200.0, 4200.0, 250.0, 300.0, 300.0),
    ];
    let cell = 25.0;
    let (cols, rows) = (201, 241);
    let mut heights = Vec::with_capacity(rows * cols);
    for row in 0..rows {
        for col in 0..cols {
            let (x, y) = (1000.0 + col as f64 * cell, 1000.0 + row as f64 * cell);
            heights.push(
                peaks
                    .iter()
                    .map(|&(cx, cy, h, sx, sy)| {
                        h * (-((x - cx) / sx).powi(2) - ((y - cy) / sy).powi(2)).exp()
                    })
                    .sum(),
            );
        }
    }
    let grid = HeightGrid {
        rows,
        cols,
        origin: Vector2::new(1000.0, 1000.0),
        cell_size: cell,
        heights,
    };
    let ground = Ground::height_field(&grid)
        .expect("valid grid")
        .with_repulsion(repulsion());
    let field =
        Field::new(PAPER, v3(6000.0, 7000.0, 50.0), vec![], Some(ground)).expect("valid field");
    (field, v3(2000.0, 2500.0, 500.0))
}

/// The least clearance along the plan's segments, checked with the field's segment clearance
/// (a proven lower bound to 1 mm). A take-off from the ground (clearance 0 at the start,
/// method.md section 10.9) is checked from 1 % along its first segment.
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

fn check_guided(scene: &Scene, plan: &Plan, settings: &Settings) {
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
    // p(k+1) = p + dt v + dt^2/2 a, v(k+1) = v + dt a, to 1e-9 relative.
    let dt = settings.dt;
    let n = plan.samples.len();
    for (i, w) in plan.samples.windows(2).enumerate() {
        assert_eq!(w[1].k, w[0].k + 1, "{}", scene.name);
        assert!(w[1].t > w[0].t, "{}", scene.name);
        let h = w[1].t - w[0].t;
        if i + 2 < n {
            assert!(
                (h - dt).abs() < 1e-9,
                "{}: step {i} lasts {h} s",
                scene.name
            );
        }
        let p1 = w[0].p + w[0].v * h + w[0].a * (0.5 * h * h);
        let v1 = w[0].v + w[0].a * h;
        let scale = 1.0 + w[1].p.norm();
        assert!(
            (p1 - w[1].p).norm() <= 1e-9 * scale,
            "{}: step {i}",
            scene.name
        );
        assert!(
            (v1 - w[1].v).norm() <= 1e-9 * (1.0 + w[1].v.norm()),
            "{}: step {i}",
            scene.name
        );
    }
}

#[test]
fn guided_arrives_in_every_trap_scene() {
    let settings = Settings::default();
    let scenes = trap_scenes(SEED);
    assert!(scenes.len() >= 50);
    for scene in &scenes {
        let plan =
            guided::plan(&scene.field, scene.start, &settings, &scene.guide).expect("valid input");
        assert_eq!(plan.method, Method::Guided);
        check_guided(scene, &plan, &settings);
    }
}

#[test]
fn guided_arrives_in_the_paper_examples() {
    let settings = Settings::default();
    let (field, start) = paper_example1_b();
    let trad = traditional::plan(&field, start, &settings).expect("valid");
    assert_eq!(trad.status, Status::Stuck, "{}", trad.reason);
    let gs = GuideSettings {
        resolution: Some(10.0),
        ..GuideSettings::default()
    };
    let plan = guided::plan(&field, start, &settings, &gs).expect("valid");
    let scene = Scene {
        name: "paper example 1 B".into(),
        kind: Kind::UBuilding,
        field,
        start,
        guide: gs,
    };
    check_guided(&scene, &plan, &settings);
    // Within the scenario's space (z <= 100 m, the buildings' height) the guide cannot pass
    // over the U-building: it goes round, and the plan stays in the space.
    let space = Bounds {
        min: v3(0.0, 0.0, 0.0),
        max: v3(600.0, 600.0, 100.0),
    };
    let gs = GuideSettings {
        bounds: Some(space),
        ..GuideSettings::default()
    };
    let plan = guided::plan(&scene.field, start, &settings, &gs).expect("valid");
    check_guided(&scene, &plan, &settings);
    assert!(
        plan.samples.iter().all(|s| s.p.z <= 100.0),
        "{}",
        plan.samples.iter().map(|s| s.p.z).fold(0.0, f64::max)
    );
    // Example 2: the ridge before the target holds the traditional APF and the improved
    // method with u_m = 0.1; the guide finds the way (automatic lattice spacing).
    let (field, start) = paper_example2();
    let plan =
        guided::traditional(&field, start, &settings, &GuideSettings::default()).expect("valid");
    let scene = Scene {
        name: "paper example 2".into(),
        kind: Kind::Bowl,
        field,
        start,
        guide: GuideSettings::default(),
    };
    assert_eq!(plan.method, Method::Traditional);
    assert!(
        plan.reason.starts_with("guided traditional APF"),
        "{}",
        plan.reason
    );
    check_guided(&scene, &plan, &settings);
}

#[test]
fn every_guide_segment_keeps_the_margin() {
    for scene in trap_scenes(SEED).iter().step_by(3) {
        let Search::Found(g) =
            guide::build(&scene.field, scene.start, &scene.guide).expect("valid")
        else {
            panic!("{}: no guide", scene.name);
        };
        assert_eq!(g.points.first(), Some(&scene.start));
        assert_eq!(g.points.last(), Some(&scene.field.target()));
        // Each segment keeps what the guide records for it (to the sphere-tracing tolerance):
        // the margin, min(margin, clearance of the end) for the joins, half of that at a
        // merged kink.
        let n = g.points.len();
        assert_eq!(g.segment_margins.len(), n - 1);
        let own = |p: &Vector3<f64>| {
            scene
                .field
                .clearance(p)
                .map_or(f64::INFINITY, |c| c.distance)
        };
        for (i, (w, &need)) in g.points.windows(2).zip(&g.segment_margins).enumerate() {
            let mut floor = 0.5 * g.margin;
            if i == 0 {
                floor = floor.min(0.5 * own(&w[0]));
            }
            if i + 2 == n {
                floor = floor.min(0.5 * own(&w[1]));
            }
            assert!(
                need >= floor - 1e-12,
                "{}: segment {i} keeps only {need}",
                scene.name
            );
            let c = scene
                .field
                .segment_clearance(&w[0], &w[1], 1e-3, 4096)
                .expect("finite")
                .expect("ground");
            assert!(
                c.clearance.distance >= need - 0.25,
                "{}: segment {i} clearance {} < {need}",
                scene.name,
                c.clearance.distance
            );
        }
    }
}

/// The traditional APF is trapped in most of these scenes: the generator makes real traps.
#[test]
fn the_traps_hold_the_traditional_apf() {
    let settings = Settings::default();
    let scenes = trap_scenes(SEED);
    let stuck = scenes
        .iter()
        .filter(|s| {
            traditional::plan(&s.field, s.start, &settings)
                .expect("valid")
                .status
                == Status::Stuck
        })
        .count();
    assert!(
        stuck * 2 > scenes.len(),
        "only {stuck} of {} scenes trap it",
        scenes.len()
    );
}

/// A closed box of walls 10 m thick, 60 m across inside, centred on `c`: one obstacle.
fn cage(c: Vector3<f64>) -> Obstacle {
    let rot = rotation_from_rpy_degrees(0.0, 0.0, 0.0).expect("valid angles");
    let part =
        |o: Vector3<f64>, h: Vector3<f64>| Part::cuboid(c + o, h, rot).expect("valid cuboid");
    Obstacle::compound(vec![
        part(v3(35.0, 0.0, 0.0), v3(5.0, 40.0, 40.0)),
        part(v3(-35.0, 0.0, 0.0), v3(5.0, 40.0, 40.0)),
        part(v3(0.0, 35.0, 0.0), v3(30.0, 5.0, 40.0)),
        part(v3(0.0, -35.0, 0.0), v3(30.0, 5.0, 40.0)),
        part(v3(0.0, 0.0, 35.0), v3(30.0, 30.0, 5.0)),
        part(v3(0.0, 0.0, -35.0), v3(30.0, 30.0, 5.0)),
    ])
    .expect("valid compound")
    .with_repulsion(repulsion())
}

#[test]
fn an_enclosed_target_is_reported_with_the_margin() {
    // The target inside a closed box of walls 10 m thick, 60 m across inside.
    let c = v3(300.0, 0.0, 40.0);
    let cage = cage(c);
    let field = Field::new(PAPER, c, vec![cage], None).expect("valid field");
    let gs = guide_settings(None);
    let start = v3(0.0, 0.0, 40.0);
    let plan = guided::plan(&field, start, &Settings::default(), &gs).expect("valid input");
    assert_eq!(plan.status, Status::Stuck, "{}", plan.reason);
    assert!(
        plan.reason.contains("no path at margin 15 m")
            && plan.reason.contains("target is enclosed"),
        "{}",
        plan.reason
    );
    assert_eq!(plan.samples.len(), 1);
    // auto says the improved method ran first and did not arrive.
    let auto = guided::auto(&field, start, &Settings::default(), &gs).expect("valid input");
    assert_eq!(auto.status, Status::Stuck);
    assert!(
        auto.reason.starts_with("improved did not arrive"),
        "{}",
        auto.reason
    );
    assert!(
        auto.reason.contains("target is enclosed"),
        "{}",
        auto.reason
    );
}

#[test]
fn a_guide_in_free_space_is_the_straight_line_and_an_enclosed_start_is_named() {
    let field = Field::new(PAPER, v3(200.0, 80.0, 60.0), vec![], None).expect("valid");
    let start = v3(0.0, 0.0, 20.0);
    let Search::Found(g) = guide::build(&field, start, &guide_settings(None)).expect("valid")
    else {
        panic!("free space has a guide");
    };
    assert_eq!(g.points, vec![start, field.target()]);
    assert!((g.length_m - (field.target() - start).norm()).abs() < 1e-9);
    // The start inside a closed cage (walls 10 m thick, 60 m across inside), the target out.
    let c = v3(0.0, 0.0, 40.0);
    let cage = cage(c);
    let field = Field::new(PAPER, v3(300.0, 0.0, 40.0), vec![cage], None).expect("valid field");
    let Search::NoPath(np) = guide::build(&field, c, &guide_settings(None)).expect("valid") else {
        panic!("the start is enclosed");
    };
    assert!(
        np.reason.contains("no path at margin 15 m") && np.reason.contains("start is enclosed"),
        "{}",
        np.reason
    );
}

#[test]
fn auto_keeps_an_arriving_improved_plan_and_falls_back_otherwise() {
    let settings = Settings::default();
    // Free space: the improved method arrives and auto returns it.
    let free =
        Field::new(PAPER, v3(200.0, 50.0, 30.0), vec![], Some(plane_ground())).expect("valid");
    let gs = guide_settings(None);
    let p = guided::auto(&free, v3(0.0, 0.0, 30.0), &settings, &gs).expect("valid");
    assert_eq!(p.method, Method::Improved);
    assert!(p.reason.starts_with("improved arrived"), "{}", p.reason);
    // A trap the improved method cannot leave: auto falls back to the guide and arrives.
    let scene = trap_scenes(SEED)
        .into_iter()
        .find(|s| {
            improved::plan(&s.field, s.start, &settings)
                .expect("valid")
                .status
                != Status::Arrived
        })
        .expect("some trap holds the improved method");
    let p = guided::auto(&scene.field, scene.start, &settings, &scene.guide).expect("valid");
    assert_eq!(p.method, Method::Guided, "{}", scene.name);
    assert_eq!(p.status, Status::Arrived, "{}: {}", scene.name, p.reason);
    assert!(
        p.reason.starts_with("improved did not arrive"),
        "{}",
        p.reason
    );
}

#[test]
fn bad_guide_settings_are_errors() {
    let field = Field::new(PAPER, v3(100.0, 0.0, 30.0), vec![], None).expect("valid");
    let start = v3(0.0, 0.0, 30.0);
    let s = Settings::default();
    for gs in [
        GuideSettings {
            margin: f64::NAN,
            ..GuideSettings::default()
        },
        GuideSettings {
            margin: 0.0,
            ..GuideSettings::default()
        },
        GuideSettings {
            resolution: Some(-1.0),
            ..GuideSettings::default()
        },
        GuideSettings {
            switch_radius: f64::INFINITY,
            ..GuideSettings::default()
        },
        GuideSettings {
            min_leg: -1.0,
            ..GuideSettings::default()
        },
        GuideSettings {
            max_cells: 2,
            ..GuideSettings::default()
        },
        GuideSettings {
            bounds: Some(Bounds {
                min: v3(0.0, 0.0, 0.0),
                max: v3(10.0, -1.0, 5.0),
            }),
            ..GuideSettings::default()
        },
        // A 0.01 m lattice over 100 m has far more points than max_cells.
        GuideSettings {
            resolution: Some(0.01),
            ..GuideSettings::default()
        },
    ] {
        assert!(guided::plan(&field, start, &s, &gs).is_err(), "{gs:?}");
        assert!(guide::build(&field, start, &gs).is_err(), "{gs:?}");
    }
    let nan = v3(f64::NAN, 0.0, 0.0);
    assert!(guided::plan(&field, nan, &s, &GuideSettings::default()).is_err());
}

/// Prints the comparison table of BENCHMARKS.md, "guided planning":
/// `cargo test --release -p planner --test it -- --ignored --nocapture trap_table`.
#[test]
#[ignore = "prints the comparison table; run in release"]
fn trap_table() {
    type Run = fn(&Scene, &Settings) -> Plan;
    let settings = Settings::default();
    let scenes = trap_scenes(SEED);
    let kinds = [
        ("U-buildings", Some(Kind::UBuilding)),
        ("walls with a far gap", Some(Kind::WallGap)),
        ("terrain bowls", Some(Kind::Bowl)),
        ("all", None),
    ];
    let methods: [(&str, Run); 4] = [
        ("traditional", |s, st| {
            traditional::plan(&s.field, s.start, st).expect("valid")
        }),
        ("improved", |s, st| {
            improved::plan(&s.field, s.start, st).expect("valid")
        }),
        ("guided traditional", |s, st| {
            guided::traditional(&s.field, s.start, st, &s.guide).expect("valid")
        }),
        ("guided", |s, st| {
            guided::plan(&s.field, s.start, st, &s.guide).expect("valid")
        }),
    ];
    let results: Vec<Vec<Plan>> = methods
        .iter()
        .map(|(_, run)| scenes.iter().map(|s| run(s, &settings)).collect())
        .collect();
    println!(
        "| scenes | n | method | arrived | mean path length of its arrivals (m) | \
         mean path length where all four arrive (m) | mean plan time (ms) |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|");
    let mean = |v: &[f64]| {
        if v.is_empty() {
            "–".to_string()
        } else {
            format!("{:.1}", v.iter().sum::<f64>() / v.len() as f64)
        }
    };
    for (kname, kind) in kinds {
        let idx: Vec<usize> = (0..scenes.len())
            .filter(|&i| kind.is_none_or(|k| scenes[i].kind == k))
            .collect();
        let common: Vec<usize> = idx
            .iter()
            .copied()
            .filter(|&i| results.iter().all(|r| r[i].status == Status::Arrived))
            .collect();
        for (m, (mname, _)) in methods.iter().enumerate() {
            let arrived: Vec<f64> = idx
                .iter()
                .map(|&i| &results[m][i])
                .filter(|p| p.status == Status::Arrived)
                .map(|p| p.metrics.path_length_m)
                .collect();
            let mean_len = mean(&arrived);
            let common_len = mean(
                &common
                    .iter()
                    .map(|&i| results[m][i].metrics.path_length_m)
                    .collect::<Vec<_>>(),
            );
            let time =
                idx.iter().map(|&i| results[m][i].plan_time_ms).sum::<f64>() / idx.len() as f64;
            println!(
                "| {kname} | {} | {mname} | {} ({:.0} %) | {mean_len} | {common_len} ({} scenes) | \
                 {time:.1} |",
                idx.len(),
                arrived.len(),
                100.0 * arrived.len() as f64 / idx.len() as f64,
                common.len()
            );
        }
    }
}

/// Guided planning on 416 more scenes (8 further seeds), in release:
/// `cargo test --release -p planner --test it -- --ignored trap_sweep`.
#[test]
#[ignore = "416 scenes; run in release"]
fn trap_sweep() {
    let settings = Settings::default();
    for seed in 1..9u64 {
        for scene in trap_scenes(seed * 7919) {
            let plan = guided::plan(&scene.field, scene.start, &settings, &scene.guide)
                .expect("valid input");
            check_guided(&scene, &plan, &settings);
        }
    }
}
