//! `terminal_velocity = "zero"` on the shipped scenes: a plan reported `arrived` ends within
//! the arrival tolerance of the target at a speed within the stop tolerance, for the improved
//! method, the guided and automatic forms and the receding-horizon form; a plan that does not
//! stop is not `arrived` and says why.

use apfplan::scenario::{Scenario, Source, from_source};
use planner::guide::GuideSettings;
use planner::receding::{self, Window};
use planner::{Plan, Status, guided, improved};

use crate::common::root;

/// A shipped scene with `terminal_velocity = "zero"` in place of `"free"`.
fn zero_scene(name: &str) -> Scenario {
    let dir = root().join("scenarios");
    let text = std::fs::read_to_string(dir.join(name)).expect("a shipped scene");
    let line = "terminal_velocity = \"free\"";
    assert_eq!(text.matches(line).count(), 1, "{name} sets the key once");
    let text = text.replace(line, "terminal_velocity = \"zero\"");
    let sc = from_source(Source {
        file: name.into(),
        dir,
        text,
    })
    .expect("a valid scene");
    assert_eq!(
        sc.mission.terminal_velocity,
        planner::TerminalVelocity::Zero
    );
    sc
}

/// Checks one plan; true if it arrived.
fn check(name: &str, method: &str, sc: &Scenario, plan: &Plan) -> bool {
    let settings = sc.settings();
    let end = plan.samples.last().expect("a plan has samples");
    if plan.status == Status::Arrived {
        let speed = end.v.norm();
        assert!(
            speed <= settings.stop_tolerance,
            "{name} {method}: arrived at {speed} m/s"
        );
        let miss = (end.p - sc.mission.target).norm();
        assert!(
            miss <= settings.arrive_tolerance + 1e-9,
            "{name} {method}: arrived {miss} m away"
        );
        true
    } else {
        assert!(!plan.reason.is_empty(), "{name} {method}: no reason");
        false
    }
}

#[test]
fn zero_terminal_velocity_plans_arrive_and_stop() {
    let mut arrived = Vec::new();
    for name in [
        "paper-example1-a.toml",
        "paper-example1-b.toml",
        "paper-example2.toml",
    ] {
        let sc = zero_scene(name);
        let settings = sc.settings();
        let (field, start) = (sc.field(), sc.mission.start);
        let gs = GuideSettings {
            bounds: Some(apf_field::Bounds {
                min: sc.space.min,
                max: sc.space.max,
            }),
            ..GuideSettings::default()
        };
        let plans = [
            ("improved", improved::plan(field, start, &settings)),
            ("guided", guided::plan(field, start, &settings, &gs)),
            ("auto", guided::auto(field, start, &settings, &gs)),
            (
                "receding",
                receding::plan(field, start, &settings, Window::Shrinking),
            ),
        ];
        for (method, plan) in plans {
            let plan = plan.expect("valid input");
            if check(name, method, &sc, &plan) {
                arrived.push(format!("{name} {method}"));
            }
        }
    }
    // Before the condition was honoured every improved, guided and auto plan here was
    // reported arrived at 4.5-4.75 m/s; at the paper's step dt = 1 s the constant-magnitude
    // attraction keeps the particle swinging about the target at 1-3 m/s, so they are not
    // arrived now (the planner's tests show a plan that stops at dt = 0.1 s).
    eprintln!("arrived and stopped: {arrived:?}");
}
