//! The operating space (`[space]`, docs/method.md 11.1): no plan returned as arrived leaves it,
//! the traditional APF reports when it leaves, and `auto` falls back to a guided plan inside it.

use std::path::PathBuf;

use apf_field::Bounds;
use apfplan::scenario::{self, Scenario, Source};
use planner::guide::GuideSettings;
use planner::space::{SLACK, distance_outside};
use planner::{Method, Plan, Settings, Status, guided, improved, traditional};

/// A target 20 m behind a slab 60 m wide that blocks the straight line, with the space's side
/// walls `y = ±38` 8 m beyond the slab's edges: the improved plan goes round an edge and
/// swings 1.4 m past the wall there, while a path inside the space exists (the guide keeps
/// 1.9 m from the slab and the wall).
const WALL: &str = r#"
name = "slab-by-the-wall"
[space]
min = [0.0, -38.0, 0.0]
max = [320.0, 38.0, 100.0]
[vehicle]
u_max = 0.5
[mission]
start = [20.0, 0.0, 50.0]
target = [290.0, 0.0, 50.0]
[[obstacle]]
kind = "cuboid"
name = "slab"
center = [265.0, 0.0, 50.0]
half_extents = [5.0, 30.0, 70.0]
"#;

/// A start 10 m inside the west wall `x = 0` at 12 m/s towards it, the target ahead the other
/// way: the traditional APF brakes and turns only beyond the wall.
const FAST_START: &str = r#"
name = "fast-start-by-the-wall"
[space]
min = [0.0, -50.0, 0.0]
max = [200.0, 50.0, 100.0]
[mission]
start = [10.0, 0.0, 50.0]
target = [150.0, 0.0, 50.0]
start_velocity = [-12.0, 0.0, 0.0]
"#;

fn scene(text: &str) -> Scenario {
    scenario::from_source(Source {
        file: "space.toml".into(),
        dir: PathBuf::from("."),
        text: text.into(),
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

fn space(sc: &Scenario) -> Bounds {
    Bounds {
        min: sc.space.min,
        max: sc.space.max,
    }
}

/// The largest distance from the space of a sample but the arrival point of a plan that
/// reached the target (arrived or left the space on its way), m.
fn farthest(sc: &Scenario, plan: &Plan) -> f64 {
    let reached = matches!(plan.status, Status::Arrived | Status::LeftSpace);
    let n = plan.samples.len() - usize::from(reached);
    plan.samples[..n]
        .iter()
        .map(|s| distance_outside(&space(sc), &s.p))
        .fold(0.0, f64::max)
}

fn guide(sc: &Scenario) -> GuideSettings {
    GuideSettings {
        bounds: Some(space(sc)),
        ..GuideSettings::default()
    }
}

/// An arrived plan lies in the space; one that left it reports so in its excursion.
fn check_honest(sc: &Scenario, plan: &Plan) {
    let far = farthest(sc, plan);
    let expected = if far > SLACK { far } else { 0.0 };
    assert!(
        (plan.metrics.space_excursion_m - expected).abs() <= 1e-12,
        "{}: excursion {} vs {far}",
        plan.method,
        plan.metrics.space_excursion_m
    );
    if plan.status == Status::Arrived {
        assert!(far <= SLACK, "{} arrived {far} m outside", plan.method);
    }
}

#[test]
fn a_plan_that_swings_past_the_wall_is_left_space_and_auto_flies_inside() {
    let sc = scene(WALL);
    let settings = sc.settings();
    let (field, start) = (sc.field(), sc.mission.start);
    let imp = improved::plan(field, start, &settings).expect("valid");
    check_honest(&sc, &imp);
    assert_eq!(imp.status, Status::LeftSpace, "{}", imp.reason);
    assert!(imp.metrics.final_distance_m <= settings.arrive_tolerance);
    assert!(imp.metrics.space_excursion_m > 1.0, "{:?}", imp.metrics);
    assert!(
        imp.reason.contains("left the space") && imp.reason.contains("y max 38"),
        "{}",
        imp.reason
    );
    // Nothing in the planning steers by the space: without it the same plan arrives.
    let free = Settings {
        space: None,
        ..settings.clone()
    };
    let unbounded = improved::plan(field, start, &free).expect("valid");
    assert_eq!(unbounded.status, Status::Arrived, "{}", unbounded.reason);
    assert_eq!(unbounded.samples, imp.samples);
    assert!(unbounded.metrics.space_excursion_m <= 0.0);

    let trad = traditional::plan(field, start, &settings).expect("valid");
    check_honest(&sc, &trad);
    assert_eq!(trad.status, Status::Stuck, "{}", trad.reason);

    for plan in [
        guided::plan(field, start, &settings, &guide(&sc)).expect("valid"),
        // The guide's own bounds default to the scene's; the space bounds them all the same.
        guided::plan(field, start, &settings, &GuideSettings::default()).expect("valid"),
    ] {
        check_honest(&sc, &plan);
        assert_eq!(plan.status, Status::Arrived, "{}", plan.reason);
        assert!(plan.metrics.space_excursion_m <= 0.0);
    }
    let auto = guided::auto(field, start, &settings, &guide(&sc)).expect("valid");
    check_honest(&sc, &auto);
    assert_eq!(auto.method, Method::Guided);
    assert_eq!(auto.status, Status::Arrived, "{}", auto.reason);
    assert!(
        auto.reason
            .starts_with("improved did not arrive (left_space: it left the space"),
        "{}",
        auto.reason
    );
}

#[test]
fn the_traditional_apf_reports_when_it_leaves() {
    let sc = scene(FAST_START);
    let settings = sc.settings();
    let trad = traditional::plan(sc.field(), sc.mission.start, &settings).expect("valid");
    check_honest(&sc, &trad);
    // Braking from v = 12 m/s by the damping and the attraction (`mu = 0.2`, `k_a = 1`) takes
    // `m/mu (v - k_a/mu ln(1 + mu v/k_a)) = 29 m`: 19 m past the wall.
    assert_eq!(trad.status, Status::LeftSpace, "{}", trad.reason);
    assert!(trad.metrics.final_distance_m <= settings.arrive_tolerance);
    assert!(
        trad.metrics.space_excursion_m > 10.0,
        "{}",
        trad.metrics.space_excursion_m
    );
    assert!(trad.reason.contains("x min 0"), "{}", trad.reason);
    // A plan that does not arrive keeps its status and says where it left.
    let short = Settings {
        max_steps: 20,
        ..settings
    };
    let cut = traditional::plan(sc.field(), sc.mission.start, &short).expect("valid");
    check_honest(&sc, &cut);
    assert_eq!(cut.status, Status::MaxSteps, "{}", cut.reason);
    assert!(cut.metrics.space_excursion_m > 10.0);
    assert!(cut.reason.contains("left the space"), "{}", cut.reason);
}

#[test]
fn the_paper_scenes_stay_in_their_space_but_the_escape_round_the_ridge() {
    for name in [
        "paper-example1-a.toml",
        "paper-example1-b.toml",
        "paper-example2.toml",
    ] {
        let sc = crate::scenes::load(name);
        let settings = sc.settings();
        for plan in [
            traditional::plan(sc.field(), sc.mission.start, &settings).expect("valid"),
            improved::plan(sc.field(), sc.mission.start, &settings).expect("valid"),
        ] {
            check_honest(&sc, &plan);
            assert!(
                plan.metrics.space_excursion_m <= 0.0,
                "{name} {}",
                plan.method
            );
        }
    }
}
