//! Guided planning on the seeded trap scenes of `traps.rs`: guided planning must arrive in
//! each, within the control bound and the appendix theorem's bounds, with a positive clearance
//! on every segment; the guide keeps its margin; enclosed starts and targets are named. (The
//! paper scenes, loaded from `scenarios/`, are tested in the workspace `tests` crate.)

use apf_field::{Bounds, Field, Obstacle, Part, rotation_from_rpy_degrees};
use approx::assert_relative_eq;
use nalgebra::Vector3;
use planner::guide::{self, GuideSettings, Search};
use planner::{Method, Settings, Status, guided, improved, traditional};

use crate::common::v3;
use crate::traps::{
    Kind, PAPER, SEED, check_guided, guide_settings, plane_ground, repulsion, trap_scenes,
};

#[test]
fn guided_arrives_in_every_trap_scene() {
    let settings = Settings::default();
    let scenes = trap_scenes(SEED);
    assert!(scenes.len() >= 50);
    for kind in [Kind::UBuilding, Kind::WallGap, Kind::Bowl] {
        assert!(scenes.iter().any(|s| s.kind == kind), "no {kind:?} scene");
    }
    for scene in &scenes {
        let plan =
            guided::plan(&scene.field, scene.start, &settings, &scene.guide).expect("valid input");
        assert_eq!(plan.method, Method::Guided);
        check_guided(scene, &plan, &settings);
    }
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
    assert_relative_eq!(g.length_m, (field.target() - start).norm(), epsilon = 1e-9);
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

/// Guided planning on 416 more scenes (8 further seeds), every acceptance bound on each. Run
/// in release by `.ci/run`:
/// `cargo test --release -p planner --test it -- --ignored --exact guided::trap_sweep`.
#[test]
#[ignore = "416 scenes, run in release by .ci/run"]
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
