//! `terminal_velocity = Zero`: a plan is `arrived` only where it is within the arrival
//! tolerance at a speed within the stop tolerance; a plan that passes the target at speed is
//! continued with the braking control and, if it cannot stop, is not `arrived` and says why.

use apf_field::Field;
use planner::receding::{self, Window};
use planner::{Plan, Settings, Status, TerminalVelocity, improved};

use crate::common::v3;
use crate::traps::PAPER;

fn zero(dt: f64) -> Settings {
    Settings {
        dt,
        terminal_velocity: TerminalVelocity::Zero,
        ..Settings::default()
    }
}

/// The plan's end speed and distance to `target`.
fn end(plan: &Plan, target: nalgebra::Vector3<f64>) -> (f64, f64) {
    let e = plan.samples.last().expect("samples");
    (e.v.norm(), (e.p - target).norm())
}

#[test]
fn a_plan_that_stops_is_arrived_and_one_that_cannot_says_why() {
    let target = v3(60.0, 20.0, 30.0);
    let field = Field::new(PAPER, target, vec![], None).expect("valid field");
    let start = v3(0.0, 0.0, 30.0);
    for dt in [0.1, 0.25, 1.0] {
        let s = zero(dt);
        for (name, plan) in [
            ("improved", improved::plan(&field, start, &s)),
            (
                "receding",
                receding::plan(&field, start, &s, Window::Shrinking),
            ),
        ] {
            let plan = plan.expect("valid input");
            let (speed, miss) = end(&plan, target);
            if plan.status == Status::Arrived {
                assert!(speed <= s.stop_tolerance, "dt {dt} {name}: {speed} m/s");
                assert!(
                    miss <= s.arrive_tolerance + 1e-9,
                    "dt {dt} {name}: {miss} m"
                );
            } else if miss <= s.arrive_tolerance {
                // Within the sphere but not stopped: the reason names the condition.
                assert!(
                    plan.reason.contains("zero"),
                    "dt {dt} {name}: {}",
                    plan.reason
                );
            }
            if name == "improved" && dt < 0.2 {
                // At a short step the swing about the target dies out: the plan stops.
                assert_eq!(plan.status, Status::Arrived, "dt {dt}: {}", plan.reason);
            }
        }
    }
}
