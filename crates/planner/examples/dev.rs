//! Development scratch: paper example 1 built in code.
#![allow(missing_docs, clippy::pedantic)]
use apf_field::{Field, FieldParams, Ground, Obstacle, Part, Repulsion, rotation_from_rpy_degrees};
use nalgebra::Vector3;
use planner::{Settings, improved, traditional};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn main() {
    let rep = Repulsion::new(30.0, 0.1, 30.0).unwrap();
    let yaw = rotation_from_rpy_degrees(0.0, 0.0, 30.256).unwrap();
    let cub = |c: Vector3<f64>, h: Vector3<f64>| Part::cuboid(c, h, yaw).unwrap();
    let obstacles = vec![
        Obstacle::compound(vec![
            cub(v(359.32, 459.56, 50.0), v(4.0, 20.0, 50.0)),
            cub(v(333.98, 463.30, 50.0), v(16.0, 4.0, 50.0)),
            cub(v(350.11, 435.66, 50.0), v(16.0, 4.0, 50.0)),
        ])
        .unwrap()
        .with_name("u"),
        Obstacle::cuboid(
            v(200.0, 220.0, 40.0),
            v(20.0, 20.0, 40.0),
            rotation_from_rpy_degrees(0., 0., 0.).unwrap(),
        )
        .unwrap()
        .with_name("tower-west"),
        Obstacle::cylinder(v(60.0, 215.0, 30.0), 10.0, 30.0)
            .unwrap()
            .with_name("mast"),
        Obstacle::cuboid(
            v(420.0, 160.0, 30.0),
            v(40.0, 30.0, 30.0),
            rotation_from_rpy_degrees(0., 0., 20.).unwrap(),
        )
        .unwrap(),
        Obstacle::cuboid(
            v(120.0, 520.0, 50.0),
            v(30.0, 30.0, 50.0),
            rotation_from_rpy_degrees(0., 0., 0.).unwrap(),
        )
        .unwrap(),
        Obstacle::cylinder(v(280.0, 120.0, 35.0), 15.0, 35.0).unwrap(),
        Obstacle::ball(v(470.0, 470.0, 35.0), 15.0)
            .unwrap()
            .with_name("threat-east"),
        Obstacle::ball(v(250.0, 560.0, 60.0), 20.0).unwrap(),
    ]
    .into_iter()
    .map(|o| o.with_repulsion(rep))
    .collect::<Vec<_>>();
    let ground = Ground::plane(0.0)
        .unwrap()
        .with_repulsion(Repulsion::new(10.0, 0.2, 15.0).unwrap());
    let field = Field::new(
        FieldParams {
            attraction_gain: 1.0,
            damping: 0.2,
            mass: 1.0,
        },
        v(600.0, 600.0, 40.0),
        obstacles,
        Some(ground),
    )
    .unwrap();
    let mut settings = Settings::default();
    if let Ok(b) = std::env::var("BOUND") {
        settings.control_bound = match b.as_str() {
            "box" => planner::ControlBound::Box,
            "clip" => planner::ControlBound::PaperClip,
            _ => planner::ControlBound::Ball,
        };
    }
    if let Ok(u) = std::env::var("UMAX") {
        settings.u_max = u.parse().unwrap();
    }
    for (name, start) in [("A", v(0.0, 150.0, 0.0)), ("B", v(0.0, 250.0, 0.0))] {
        let t = traditional::plan(&field, start, &settings).unwrap();
        if name == "B" {
            dump(&t, 250);
        }
        println!(
            "{name} trad: {} {} steps={} len={:.2} J={:.1} final={:.2} clr={:.2} vmax={:.2} {:.1}ms",
            t.status,
            t.reason,
            t.metrics.steps,
            t.metrics.path_length_m,
            t.metrics.cost.total(),
            t.metrics.final_distance_m,
            t.metrics.min_clearance_m,
            t.metrics.max_speed_mps,
            t.plan_time_ms
        );
        let i = improved::plan(&field, start, &settings).unwrap();
        println!(
            "{name} impr: {} {} steps={} len={:.2} J={:.1} final={:.2} clr={:.2} umax={:.3} {:.1}ms",
            i.status,
            i.reason,
            i.metrics.steps,
            i.metrics.path_length_m,
            i.metrics.cost.total(),
            i.metrics.final_distance_m,
            i.metrics.min_clearance_m,
            i.metrics.max_control_mps2,
            i.plan_time_ms
        );
        println!("   {:?}", i.iterations);
    }
}
#[allow(dead_code)]
fn dump(p: &planner::Plan, every: usize) {
    for s in p.samples.iter().step_by(every) {
        println!(
            "{:5} {:8.2} {:8.2} {:8.2}  v={:6.3} a={:6.3}",
            s.k,
            s.p.x,
            s.p.y,
            s.p.z,
            s.v.norm(),
            s.a.norm()
        );
    }
}
