//! The paper scenes written out in code, for the guide bench only (the planner crate cannot
//! load `scenarios/*.toml`: the loader lives in the `cli` crate above it). No test of the
//! planner crate uses them; the workspace `tests` crate loads the shipped files and checks that
//! these fields equal theirs (`tests/it/bench_scenes.rs`), so the bench cannot drift from them.
//! Compiled next to `traps.rs`, whose constants it shares.

use apf_field::{Field, Ground, HeightGrid, Obstacle, Part, rotation_from_rpy_degrees};
use nalgebra::{Vector2, Vector3};

use crate::traps::{PAPER, plane_ground, repulsion};

/// `Vector3::new` for short.
fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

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
