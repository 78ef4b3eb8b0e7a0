//! Guided planning in the paper scenes, loaded from `scenarios/`: it arrives where the
//! traditional APF (and, in example 2, the improved method) is held, within every acceptance
//! bound of `traps::check_guided`.

use apf_field::Bounds;
use planner::guide::GuideSettings;
use planner::{Method, Settings, Status, guided, traditional};

use crate::scenes::load;
use crate::traps::{Kind, Scene, check_guided};

#[test]
fn guided_arrives_in_the_paper_examples() {
    let sc = load("paper-example1-b.toml");
    let settings = sc.settings();
    let (field, start) = (sc.field().clone(), sc.mission.start);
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
        min: sc.space.min,
        max: sc.space.max,
    };
    let gs = GuideSettings {
        bounds: Some(space),
        ..GuideSettings::default()
    };
    let plan = guided::plan(&scene.field, start, &settings, &gs).expect("valid");
    check_guided(&scene, &plan, &settings);
    assert!(
        plan.samples.iter().all(|s| sc.space.contains(&s.p)),
        "highest point {} m",
        plan.samples.iter().map(|s| s.p.z).fold(0.0, f64::max)
    );
    // Example 2: the ridge before the target holds the traditional APF and the improved
    // method with u_m = 0.1; the guide finds the way (automatic lattice spacing).
    let sc = load("paper-example2.toml");
    let in_space = sc.settings();
    let (field, start) = (sc.field().clone(), sc.mission.start);
    let scene = Scene {
        name: "paper example 2".into(),
        kind: Kind::Bowl,
        field,
        start,
        guide: GuideSettings::default(),
    };
    // The target lies in a corner of the space (x and y at their maxima). With the space
    // unbounded the guided traditional APF arrives; within it the paper's dynamics overshoot
    // the corner on the approach, and the plan is reported as leaving the space, not arrived.
    let unbounded = Settings {
        space: None,
        ..in_space.clone()
    };
    let plan = guided::traditional(&scene.field, start, &unbounded, &GuideSettings::default())
        .expect("valid");
    assert_eq!(plan.method, Method::Traditional);
    assert!(
        plan.reason.starts_with("guided traditional APF"),
        "{}",
        plan.reason
    );
    check_guided(&scene, &plan, &unbounded);
    let plan = guided::traditional(&scene.field, start, &in_space, &GuideSettings::default())
        .expect("valid");
    assert_eq!(plan.status, Status::Collided, "{}", plan.reason);
    assert!(plan.reason.contains("left the space"), "{}", plan.reason);
    let (last, flown) = plan.samples.split_last().expect("samples");
    assert!(!sc.space.contains(&last.p), "{:?}", last.p);
    assert!(flown.iter().all(|s| sc.space.contains(&s.p)));
    // The guided improved method stays in the space and arrives.
    let plan =
        guided::plan(&scene.field, start, &in_space, &GuideSettings::default()).expect("valid");
    check_guided(&scene, &plan, &in_space);
    assert!(plan.samples.iter().all(|s| sc.space.contains(&s.p)));
}
