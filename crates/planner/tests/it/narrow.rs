//! The guide's margin schedule: a gap narrower than twice the default margin is found at a
//! smaller margin (never below the floor), every segment keeps the margin the guide reports,
//! and a gap narrower than the floor is no path, with every margin tried named.

use apf_field::{Bounds, Field, Obstacle, Part, rotation_from_rpy_degrees};
use planner::guide::{self, GuideSettings, Search, margin_schedule};

use crate::common::v3;
use crate::traps::{PAPER, repulsion};

/// A wall 10 m thick across `x = 50` spanning the guide's box, with a gap of `width` centred
/// at `y = centre`, the full height of the box.
fn wall_with_gap(width: f64, centre: f64) -> Obstacle {
    let rot = rotation_from_rpy_degrees(0.0, 0.0, 0.0).expect("valid angles");
    let half = 0.5 * width;
    let side = |lo: f64, hi: f64| {
        Part::cuboid(
            v3(50.0, 0.5 * (lo + hi), 30.0),
            v3(5.0, 0.5 * (hi - lo), 50.0),
            rot,
        )
        .expect("valid cuboid")
    };
    Obstacle::compound(vec![side(-80.0, centre - half), side(centre + half, 80.0)])
        .expect("valid compound")
        .with_repulsion(repulsion())
}

fn settings() -> GuideSettings {
    GuideSettings {
        bounds: Some(Bounds {
            min: v3(-20.0, -60.0, 0.0),
            max: v3(120.0, 60.0, 60.0),
        }),
        ..GuideSettings::default()
    }
}

#[test]
fn the_schedule_halves_from_the_margin_down_to_the_floor() {
    assert_eq!(
        margin_schedule(15.0, 0.5),
        vec![15.0, 7.5, 3.75, 1.875, 0.9375, 0.5]
    );
    assert_eq!(margin_schedule(2.0, 2.0), vec![2.0]);
    assert_eq!(margin_schedule(4.0, 1.0), vec![4.0, 2.0, 1.0]);
    let bad = GuideSettings {
        min_margin: 20.0,
        ..GuideSettings::default()
    };
    assert!(bad.validate().is_err());
}

#[test]
fn a_narrow_gap_is_found_at_a_smaller_margin() {
    let gs = settings();
    // A few gaps, each narrower than twice the default margin, at a few offsets from the
    // lattice's rows.
    for (width, centre) in [
        (14.0, 0.0),
        (14.0, 3.3),
        (10.0, -7.1),
        (6.0, 3.3),
        (6.0, 0.0),
    ] {
        let field = Field::new(
            PAPER,
            v3(100.0, 0.0, 30.0),
            vec![wall_with_gap(width, centre)],
            None,
        )
        .expect("valid field");
        let start = v3(0.0, 0.0, 30.0);
        let g = match guide::build(&field, start, &gs).expect("valid input") {
            Search::Found(g) => g,
            Search::NoPath(np) => panic!("gap {width} m at {centre}: {}", np.reason),
        };
        assert!(
            g.margin < 0.5 * width && g.margin >= gs.min_margin,
            "gap {width} m: margin {}",
            g.margin
        );
        assert_eq!(g.failed_margins.first(), Some(&gs.margin), "gap {width} m");
        assert!(g.failed_margins.iter().all(|&m| m > g.margin));
        // Every segment keeps the clearance recorded for it, at most the guide's margin.
        for (w, &m) in g.points.windows(2).zip(&g.segment_margins) {
            assert!(m <= g.margin + 1e-12);
            assert!(
                field
                    .segment_is_clear(&w[0], &w[1], m, 0.05)
                    .expect("finite"),
                "gap {width} m: a segment does not keep {m} m"
            );
        }
        // The guide goes through the gap.
        let through = g
            .points
            .windows(2)
            .any(|w| w[0].x < 45.0 && w[1].x > 55.0 || (w[0].x - 50.0).abs() <= 5.0);
        assert!(through, "{:?}", g.points);
    }
}

#[test]
fn a_gap_below_the_floor_is_no_path_naming_every_margin() {
    let field = Field::new(
        PAPER,
        v3(100.0, 0.0, 30.0),
        vec![wall_with_gap(0.8, 0.0)],
        None,
    )
    .expect("valid field");
    let Search::NoPath(np) =
        guide::build(&field, v3(0.0, 0.0, 30.0), &settings()).expect("valid input")
    else {
        panic!("a 0.8 m gap is narrower than twice the 0.5 m floor");
    };
    assert!(
        np.reason.contains("no path at margin 15 m")
            && np.reason.contains("nor at 7.5, 3.75, 1.875, 0.9375, 0.5 m"),
        "{}",
        np.reason
    );
}
