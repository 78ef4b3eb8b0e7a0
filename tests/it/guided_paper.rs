//! Guided planning in the paper scenes, loaded from `scenarios/`: it arrives where the
//! traditional APF (and, in example 2, the improved method) is held, within every acceptance
//! bound of `traps::check_guided`.

use apf_field::Bounds;
use planner::guide::GuideSettings;
use planner::{Method, Status, guided, traditional};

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
    // over the U-building: it goes round. (The guide's lattice lies in the space; the plan's
    // samples are not yet bounded by it: they may leave it by a few millimetres.)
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
    // Example 2: the ridge before the target holds the traditional APF and the improved
    // method with u_m = 0.1; the guide finds the way (automatic lattice spacing).
    let sc = load("paper-example2.toml");
    let settings = sc.settings();
    let (field, start) = (sc.field().clone(), sc.mission.start);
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
