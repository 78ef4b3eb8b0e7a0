//! SRTM tiles made in the test: names, corner values, bilinear interpolation, voids, sizes,
//! and the local height grid.

use apf_field::Ground;
use mission::MissionError;
use mission::geo::{Geodetic, LocalFrame};
use mission::srtm::{
    SAMPLES_1_ARC_SECOND, SAMPLES_3_ARC_SECOND, SrtmTile, VOID, VoidPolicy, height_at, height_grid,
    parse_tile_name,
};
use nalgebra::Vector2;
use proptest::prelude::*;

/// The bytes of an `n x n` tile with sample `(row, col)` = `f(row, col)`, big-endian.
fn tile_bytes(n: usize, f: impl Fn(usize, usize) -> i16) -> Vec<u8> {
    let mut out = Vec::with_capacity(2 * n * n);
    for r in 0..n {
        for c in 0..n {
            out.extend_from_slice(&f(r, c).to_be_bytes());
        }
    }
    out
}

/// The plane `100 + 2 row - 3 col` (m): 100 at the north-west corner.
fn plane(r: usize, c: usize) -> i16 {
    (100 + 2 * r as i64 - 3 * c as i64) as i16
}

fn plane_tile() -> SrtmTile {
    SrtmTile::from_bytes("N45E006.hgt", &tile_bytes(SAMPLES_3_ARC_SECOND, plane)).unwrap()
}

#[test]
fn tile_names_give_the_south_west_corner() {
    assert_eq!(parse_tile_name("N45E006.hgt").unwrap(), (45, 6));
    assert_eq!(parse_tile_name("s01w001.HGT").unwrap(), (-1, -1));
    assert_eq!(parse_tile_name("S90W180").unwrap(), (-90, -180));
    assert_eq!(parse_tile_name("N00E000.hgt").unwrap(), (0, 0));
    for bad in [
        "",
        "N45E06.hgt",
        "X45E006.hgt",
        "N45X006.hgt",
        "N4aE006.hgt",
        "N90E006.hgt",
        "N45E180.hgt",
        "N45E006.tif",
        "N+5E006",
        "N45E006.hgt.zip",
        "Ñ45E006",
    ] {
        assert!(
            matches!(parse_tile_name(bad), Err(MissionError::TileName { .. })),
            "{bad:?}"
        );
    }
}

#[test]
fn corners_are_the_file_samples() {
    let t = plane_tile();
    assert_eq!(t.south_west(), (45, 6));
    assert_eq!(t.samples_per_side(), 1201);
    assert_eq!(t.sample(0, 0), Some(100));
    assert_eq!(t.sample(1200, 1200), Some(100 + 2400 - 3600));
    assert_eq!(t.sample(1201, 0), None);
    let p = VoidPolicy::Error;
    // North-west, south-west, north-east, south-east.
    assert_eq!(t.height(46.0, 6.0, p).unwrap(), 100.0);
    assert_eq!(t.height(45.0, 6.0, p).unwrap(), 2500.0);
    assert_eq!(t.height(46.0, 7.0, p).unwrap(), -3500.0);
    assert_eq!(t.height(45.0, 7.0, p).unwrap(), -1100.0);
    // One sample in from the north-west corner, 3 arc-seconds each way.
    assert_eq!(
        t.height(46.0 - 1.0 / 1200.0, 6.0 + 1.0 / 1200.0, p)
            .unwrap(),
        99.0
    );
    assert!(matches!(
        t.height(44.999, 6.5, p),
        Err(MissionError::NoTile { .. })
    ));
    assert!(matches!(
        t.height(f64::NAN, 6.5, p),
        Err(MissionError::NonFinite { .. })
    ));
}

#[test]
fn bilinear_inside_one_cell() {
    // Cell (10, 20) .. (11, 21) with corners 0, 100, 200, 400: not a plane.
    let t = SrtmTile::from_bytes(
        "N10W020",
        &tile_bytes(SAMPLES_3_ARC_SECOND, |r, c| match (r, c) {
            (10, 20) => 0,
            (10, 21) => 100,
            (11, 20) => 200,
            (11, 21) => 400,
            _ => 7,
        }),
    )
    .unwrap();
    let lat = |r: f64| 11.0 - r / 1200.0;
    let lon = |c: f64| -20.0 + c / 1200.0;
    let h = |r: f64, c: f64| t.height(lat(r), lon(c), VoidPolicy::Error).unwrap();
    assert!((h(10.5, 20.5) - 175.0).abs() < 1e-9);
    assert!((h(10.0, 20.25) - 25.0).abs() < 1e-9);
    assert!((h(10.75, 21.0) - 325.0).abs() < 1e-9);
    // (1-a)(1-b) 0 + (1-a) b 100 + a (1-b) 200 + a b 400 at a = 0.3, b = 0.6.
    let expected = 0.7 * 0.6 * 100.0 + 0.3 * 0.4 * 200.0 + 0.3 * 0.6 * 400.0;
    assert!((h(10.3, 20.6) - expected).abs() < 1e-9);
}

#[test]
fn voids_are_errors_or_filled_as_asked() {
    let t = SrtmTile::from_bytes(
        "N45E006.hgt",
        &tile_bytes(SAMPLES_3_ARC_SECOND, |r, c| {
            if (r, c) == (600, 600) {
                VOID
            } else {
                plane(r, c)
            }
        }),
    )
    .unwrap();
    let lat = |r: f64| 46.0 - r / 1200.0;
    let lon = |c: f64| 6.0 + c / 1200.0;
    match t.height(lat(600.5), lon(599.5), VoidPolicy::Error) {
        Err(MissionError::Void { row, col, tile }) => {
            assert_eq!((row, col), (600, 600));
            assert_eq!(tile, "N45E006.hgt");
        }
        other => panic!("expected a void error, got {other:?}"),
    }
    // A sample beside the void, on a cell edge the void does not weigh on.
    assert_eq!(
        t.height(lat(600.0), lon(599.0), VoidPolicy::Error).unwrap(),
        f64::from(plane(600, 599))
    );
    // Filled: at the void's own position the height is the fill.
    assert_eq!(
        t.height(lat(600.0), lon(600.0), VoidPolicy::Fill(-5.0))
            .unwrap(),
        -5.0
    );
    let half = t
        .height(lat(600.0), lon(600.5), VoidPolicy::Fill(-5.0))
        .unwrap();
    assert!((half - 0.5 * (-5.0 + f64::from(plane(600, 601)))).abs() < 1e-9);
    assert!(
        t.height(lat(600.0), lon(600.0), VoidPolicy::Fill(f64::NAN))
            .is_err()
    );
}

#[test]
fn bad_sizes_are_typed_errors() {
    let n = SAMPLES_3_ARC_SECOND;
    for len in [
        0,
        1,
        2 * n * n - 2,
        2 * n * n - 1,
        2 * n * n + 2,
        2 * 1200 * 1200,
    ] {
        assert!(
            matches!(
                SrtmTile::from_bytes("N45E006.hgt", &vec![0u8; len]),
                Err(MissionError::TileSize { .. })
            ),
            "{len}"
        );
    }
    assert!(matches!(
        SrtmTile::from_bytes("tile.hgt", &vec![0u8; 2 * n * n]),
        Err(MissionError::TileName { .. })
    ));
}

#[test]
fn one_arc_second_tiles() {
    let n = SAMPLES_1_ARC_SECOND;
    let t = SrtmTile::from_bytes(
        "S34E151.hgt",
        &tile_bytes(n, |r, c| (r % 1000) as i16 - (c % 7) as i16),
    )
    .unwrap();
    assert_eq!(t.samples_per_side(), 3601);
    assert_eq!(t.south_west(), (-34, 151));
    assert_eq!(t.height(-33.0, 151.0, VoidPolicy::Error).unwrap(), 0.0);
    // Row 3600 (the south edge): 3600 % 1000 = 600; column 3600: 3600 % 7 = 2.
    assert_eq!(t.height(-34.0, 152.0, VoidPolicy::Error).unwrap(), 598.0);
    // One arc-second south of the north-west corner: row 1.
    assert!(
        (t.height(-33.0 - 1.0 / 3600.0, 151.0, VoidPolicy::Error)
            .unwrap()
            - 1.0)
            .abs()
            < 1e-9
    );
}

#[test]
fn local_grid_follows_the_terrain_and_the_earth() {
    // A flat tile at 500 m and an origin on it: the grid falls away from the tangent plane
    // by about d^2 / 2R, and every node's point lies at geodetic height 500.
    let flat =
        SrtmTile::from_bytes("N45E006.hgt", &tile_bytes(SAMPLES_3_ARC_SECOND, |_, _| 500)).unwrap();
    let frame = LocalFrame::new(Geodetic::new(45.5, 6.5, 500.0).unwrap()).unwrap();
    let g = height_grid(
        std::slice::from_ref(&flat),
        &frame,
        Vector2::new(-2000.0, -3000.0),
        Vector2::new(2000.0, 3000.0),
        250.0,
        VoidPolicy::Error,
    )
    .unwrap();
    assert_eq!((g.rows, g.cols), (25, 17));
    assert_eq!(g.origin, Vector2::new(-2000.0, -3000.0));
    assert_eq!(g.heights.len(), 25 * 17);
    let r = 6_371_000.0;
    for row in 0..g.rows {
        for col in 0..g.cols {
            let (x, y) = (-2000.0 + 250.0 * col as f64, -3000.0 + 250.0 * row as f64);
            let z = g.heights[row * g.cols + col];
            let geo = frame.to_geodetic(&nalgebra::Vector3::new(x, y, z)).unwrap();
            assert!(
                (geo.alt_m - 500.0).abs() < 1e-5,
                "node ({row}, {col}): {}",
                geo.alt_m
            );
            let drop = -(x * x + y * y) / (2.0 * r);
            assert!(
                (z - drop).abs() < 0.01,
                "node ({row}, {col}): {z} vs {drop}"
            );
        }
    }
    // Sloped terrain: heights rise to the south (rows of the file run north to south, the
    // grid's rows south to north), and each node matches the tile's height at its position.
    let sloped = plane_tile();
    let g = height_grid(
        std::slice::from_ref(&sloped),
        &frame,
        Vector2::new(-1000.0, -1000.0),
        Vector2::new(1000.0, 1000.0),
        100.0,
        VoidPolicy::Error,
    )
    .unwrap();
    assert!(g.heights[0] > g.heights[(g.rows - 1) * g.cols]);
    for row in 0..g.rows {
        for col in 0..g.cols {
            let (x, y) = (-1000.0 + 100.0 * col as f64, -1000.0 + 100.0 * row as f64);
            let z = g.heights[row * g.cols + col];
            let geo = frame.to_geodetic(&nalgebra::Vector3::new(x, y, z)).unwrap();
            let h = sloped
                .height(geo.lat_deg, geo.lon_deg, VoidPolicy::Error)
                .unwrap();
            assert!((geo.alt_m - h).abs() < 1e-5);
        }
    }
    // The grid is a valid apf-field terrain.
    let ground = Ground::height_field(&g).unwrap();
    assert!(ground.is_terrain());
}

#[test]
fn grid_errors_are_typed() {
    let t = plane_tile();
    let tiles = std::slice::from_ref(&t);
    let on = LocalFrame::new(Geodetic::new(45.5, 6.5, 0.0).unwrap()).unwrap();
    let off = LocalFrame::new(Geodetic::new(47.5, 6.5, 0.0).unwrap()).unwrap();
    let (a, b) = (Vector2::new(-100.0, -100.0), Vector2::new(100.0, 100.0));
    assert!(matches!(
        height_grid(tiles, &off, a, b, 50.0, VoidPolicy::Error),
        Err(MissionError::NoTile { .. })
    ));
    assert!(matches!(
        height_grid(tiles, &on, b, a, 50.0, VoidPolicy::Error),
        Err(MissionError::Grid { .. })
    ));
    assert!(height_grid(tiles, &on, a, b, 0.0, VoidPolicy::Error).is_err());
    assert!(height_grid(tiles, &on, a, b, f64::NAN, VoidPolicy::Error).is_err());
    assert!(matches!(
        height_grid(
            tiles,
            &on,
            a,
            Vector2::new(1e9, 1e9),
            0.01,
            VoidPolicy::Error
        ),
        Err(MissionError::Grid { .. })
    ));
    // A grid over a void.
    let v = SrtmTile::from_bytes(
        "N45E006.hgt",
        &tile_bytes(SAMPLES_3_ARC_SECOND, |r, c| {
            if r > 590 && r < 610 && c > 590 && c < 610 {
                VOID
            } else {
                10
            }
        }),
    )
    .unwrap();
    assert!(matches!(
        height_grid(std::slice::from_ref(&v), &on, a, b, 50.0, VoidPolicy::Error),
        Err(MissionError::Void { .. })
    ));
    let filled = height_grid(
        std::slice::from_ref(&v),
        &on,
        a,
        b,
        50.0,
        VoidPolicy::Fill(10.0),
    )
    .unwrap();
    assert!(filled.heights.iter().all(|h| (h - 10.0).abs() < 0.01));
}

#[test]
fn several_tiles_cover_their_union() {
    let west =
        SrtmTile::from_bytes("N45E005", &tile_bytes(SAMPLES_3_ARC_SECOND, |_, _| 1)).unwrap();
    let east =
        SrtmTile::from_bytes("N45E006", &tile_bytes(SAMPLES_3_ARC_SECOND, |_, _| 2)).unwrap();
    let tiles = [west, east];
    assert_eq!(
        height_at(&tiles, 45.5, 5.5, VoidPolicy::Error).unwrap(),
        1.0
    );
    assert_eq!(
        height_at(&tiles, 45.5, 6.5, VoidPolicy::Error).unwrap(),
        2.0
    );
    assert!(height_at(&tiles, 45.5, 7.5, VoidPolicy::Error).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn bilinear_is_exact_on_planes(lat in 45.0f64..=46.0, lon in 6.0f64..=7.0) {
        let t = plane_tile();
        let r = (46.0 - lat) * 1200.0;
        let c = (lon - 6.0) * 1200.0;
        let expected = 100.0 + 2.0 * r - 3.0 * c;
        let h = t.height(lat, lon, VoidPolicy::Error).unwrap();
        prop_assert!((h - expected).abs() < 1e-9, "{h} vs {expected}");
    }
}
