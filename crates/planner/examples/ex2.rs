//! Development scratch: example 2 terrain built in code.
#![allow(missing_docs, clippy::pedantic)]
use apf_field::{Field, FieldParams, Ground, HeightGrid, Repulsion};
use nalgebra::{Vector2, Vector3};
use planner::{Settings, improved, traditional};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    // peaks: (x, y, h, sx, sy)
    let (rx, ry, h, sa, sl) = (args[0], args[1], args[2], args[3], args[4]);
    let tz = args[5];
    let (x0, y0, x1, y1, res) = (1000.0, 1000.0, 6000.0, 7000.0, 25.0);
    let cols = ((x1 - x0) / res) as usize + 1;
    let rows = ((y1 - y0) / res) as usize + 1;
    // ridge across the line from start to target: direction of line
    let dir = Vector2::new(4000.0f64, 4500.0).normalize();
    let mut heights = vec![0.0; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let x = x0 + c as f64 * res;
            let y = y0 + r as f64 * res;
            let perp = Vector2::new(-dir.y, dir.x);
            let mut z = 0.0;
            for k in [-1.0, 0.0, 1.0] {
                let cx = rx + k * sl * perp.x;
                let cy = ry + k * sl * perp.y;
                z += h * (-((x - cx) / sa).powi(2) - ((y - cy) / sa).powi(2)).exp();
            }
            for (px, py, ph, ps) in [
                (2500.0, 5500.0, 450.0, 500.0),
                (4500.0, 2500.0, 350.0, 600.0),
                (3200.0, 4200.0, 250.0, 300.0),
            ] {
                z += ph * (-((x - px) / ps).powi(2) - ((y - py) / ps).powi(2)).exp();
            }
            heights[r * cols + c] = z;
        }
    }
    let grid = HeightGrid {
        rows,
        cols,
        origin: Vector2::new(x0, y0),
        cell_size: res,
        heights,
    };
    let ground = Ground::height_field(&grid)
        .unwrap()
        .with_repulsion(Repulsion::new(30.0, 0.1, 30.0).unwrap());
    let target = Vector3::new(6000.0, 7000.0, tz);
    let field = Field::new(
        FieldParams {
            attraction_gain: 1.0,
            damping: 0.2,
            mass: 1.0,
        },
        target,
        vec![],
        Some(ground),
    )
    .unwrap();
    let u_max = std::env::var("UMAX").map_or(0.1, |u| u.parse().unwrap());
    let settings = Settings {
        max_steps: 5000,
        u_max,
        ..Settings::default()
    };
    let start = Vector3::new(2000.0, 2500.0, 500.0);
    let t = traditional::plan(&field, start, &settings).unwrap();
    println!(
        "trad: {} {} steps={} len={:.1} final={:.1} clr={:.2}",
        t.status,
        t.reason,
        t.metrics.steps,
        t.metrics.path_length_m,
        t.metrics.final_distance_m,
        t.metrics.min_clearance_m
    );
    for s in t.samples.iter().step_by(100) {
        println!(
            "  {:5} {:7.1} {:7.1} {:6.1} v={:.2}",
            s.k,
            s.p.x,
            s.p.y,
            s.p.z,
            s.v.norm()
        );
    }
    if args.len() > 6 {
        let i = improved::plan(&field, start, &settings).unwrap();
        println!(
            "impr: {} {} steps={} len={:.1} final={:.1} clr={:.2} {:.0}ms",
            i.status,
            i.reason,
            i.metrics.steps,
            i.metrics.path_length_m,
            i.metrics.final_distance_m,
            i.metrics.min_clearance_m,
            i.plan_time_ms
        );
        println!("{:?}", i.iterations);
    }
}
