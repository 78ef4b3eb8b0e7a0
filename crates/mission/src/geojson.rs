//! GeoJSON (RFC 7946) for GIS tools: the path as a `LineString` of `[lon, lat, alt]`
//! positions and each obstacle as a `Polygon` of its footprint.
//!
//! The document is one `FeatureCollection`:
//!
//! * feature 0: `{"kind": "path"}`, a `LineString` of the given local points converted to
//!   `[longitude, latitude, altitude]` (degrees, degrees, m; see [`crate::geo`] for the
//!   height convention);
//! * then one feature per [`Footprint`]: `{"kind": "obstacle", "name": .., "min_alt_m": ..,
//!   "max_alt_m": ..}`, a `Polygon` with one exterior ring of `[lon, lat]` positions,
//!   counter-clockwise (the right-hand rule of RFC 7946 section 3.1.6) and closed (first
//!   position repeated last). The altitudes are those of the footprint's bottom and top
//!   above mean sea level at its centroid.
//!
//! # Footprints
//! A [`Footprint`] is the true top view of a convex solid where one is known:
//! [`Footprint::hull`] is the convex hull of the solid's vertices projected on the ground
//! (a rotated building is its rotated rectangle, a convex hull or a mesh its hull outline),
//! [`Footprint::circle`] a regular polygon of [`CIRCLE_SIDES`] sides circumscribing a ball's or
//! a vertical cylinder's circle (its vertices at `r / cos(pi / n)`, so the drawn area contains
//! the obstacle). A compound obstacle is one footprint per part.
//! [`Footprint::from_bounds`] is the axis-aligned bounding rectangle, for when nothing better
//! is known.
//!
//! Numbers are the shortest decimals that read back to the same `f64`; keys are in byte
//! order; the text is compact with a final newline.

use apf_field::{Bounds, Obstacle};
use nalgebra::{Vector2, Vector3};
use serde_json::{Map, Value};

use crate::error::{MissionError, finite, finite_vec};
use crate::geo::LocalFrame;

/// An obstacle as GIS tools draw it: a horizontal outline (local x east, y north, m) extruded
/// from `bottom_z` to `top_z` (local z, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Footprint {
    /// A name for the feature's properties (`null` when `None`).
    pub name: Option<String>,
    /// The outline's vertices, at least 3, in either orientation, closed or not.
    pub ring: Vec<Vector2<f64>>,
    /// Local z of the bottom (m).
    pub bottom_z: f64,
    /// Local z of the top (m), `>= bottom_z`.
    pub top_z: f64,
}

/// The number of sides of the polygon [`Footprint::circle`] draws around a circle: the
/// polygon's area exceeds the circle's by `n tan(pi/n) / pi - 1`, 0.3 % for 32 sides.
pub const CIRCLE_SIDES: usize = 32;

/// The convex hull of points of the plane, counter-clockwise, without repeated or collinear
/// vertices (Andrew's monotone chain).
fn convex_hull_2d(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    // The lower chain left to right, then the upper chain right to left.
    for pass in [p.clone(), p.iter().rev().copied().collect()] {
        let base = hull.len();
        for q in pass {
            while hull.len() >= base + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], &q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        // The last point of a chain is the first of the next.
        hull.pop();
    }
    hull
}

impl Footprint {
    /// The top view of the convex hull of `points` (local, m): the convex hull of their
    /// horizontal projections, from the lowest to the highest point.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite point, [`MissionError::TooFewPoints`]
    /// when the projections span no area (fewer than 3 hull vertices).
    pub fn hull(name: Option<String>, points: &[Vector3<f64>]) -> Result<Self, MissionError> {
        for p in points {
            finite_vec("footprint point", p)?;
        }
        let ring = convex_hull_2d(&points.iter().map(Vector3::xy).collect::<Vec<_>>());
        if ring.len() < 3 {
            return Err(MissionError::TooFewPoints {
                what: "a footprint hull",
                needed: 3,
                got: ring.len(),
            });
        }
        let (bottom_z, top_z) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.z), hi.max(p.z))
            });
        Ok(Self {
            name,
            ring,
            bottom_z,
            top_z,
        })
    }

    /// The regular polygon of `sides` sides (`>= 3`) circumscribing the circle of `radius`
    /// (m, `> 0`) about `center`: its vertices at `radius / cos(pi / sides)`, one of them due
    /// east of the centre, so every point of the circle lies inside it.
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for a non-finite value, [`MissionError::OutOfRange`] for a
    /// radius that is not `> 0`, [`MissionError::TooFewPoints`] for fewer than 3 sides.
    pub fn circle(
        name: Option<String>,
        center: Vector2<f64>,
        radius: f64,
        sides: usize,
        bottom_z: f64,
        top_z: f64,
    ) -> Result<Self, MissionError> {
        finite("footprint centre", center.x)?;
        finite("footprint centre", center.y)?;
        crate::error::positive("footprint radius", radius)?;
        if sides < 3 {
            return Err(MissionError::TooFewPoints {
                what: "a footprint circle's sides",
                needed: 3,
                got: sides,
            });
        }
        #[allow(clippy::cast_precision_loss)]
        let n = sides as f64;
        let r = radius / (std::f64::consts::PI / n).cos();
        let ring = (0..sides)
            .map(|k| {
                #[allow(clippy::cast_precision_loss)]
                let a = std::f64::consts::TAU * k as f64 / n;
                center + Vector2::new(a.cos(), a.sin()) * r
            })
            .collect();
        Ok(Self {
            name,
            ring,
            bottom_z,
            top_z,
        })
    }

    /// The footprint of an axis-aligned box (for instance [`apf_field::Obstacle::bounds`]):
    /// its rectangle from `min` to `max`. For a rotated or round obstacle this is the
    /// bounding rectangle, larger than the obstacle.
    pub fn from_bounds(name: Option<String>, b: &Bounds) -> Self {
        Self {
            name,
            ring: vec![
                Vector2::new(b.min.x, b.min.y),
                Vector2::new(b.max.x, b.min.y),
                Vector2::new(b.max.x, b.max.y),
                Vector2::new(b.min.x, b.max.y),
            ],
            bottom_z: b.min.z,
            top_z: b.max.z,
        }
    }

    /// The footprint of an obstacle's axis-aligned bounding box, named after the obstacle
    /// (larger than a rotated or round obstacle; see [`Footprint::hull`] and
    /// [`Footprint::circle`] for true outlines).
    pub fn from_obstacle(obstacle: &Obstacle) -> Self {
        Self::from_bounds(obstacle.name().map(str::to_owned), &obstacle.bounds())
    }

    /// The ring without a closing duplicate, counter-clockwise.
    fn normalised(&self) -> Result<Vec<Vector2<f64>>, MissionError> {
        let mut ring = self.ring.clone();
        for v in &ring {
            finite("footprint vertex", v.x)?;
            finite("footprint vertex", v.y)?;
        }
        finite("footprint bottom_z", self.bottom_z)?;
        finite("footprint top_z", self.top_z)?;
        if self.top_z < self.bottom_z {
            return Err(MissionError::OutOfRange {
                what: "footprint top_z - bottom_z (m)",
                value: self.top_z - self.bottom_z,
                range: ">= 0",
            });
        }
        if ring.len() > 1 && ring.first() == ring.last() {
            ring.pop();
        }
        if ring.len() < 3 {
            return Err(MissionError::TooFewPoints {
                what: "a footprint ring",
                needed: 3,
                got: ring.len(),
            });
        }
        // Shoelace formula: twice the signed area, > 0 when counter-clockwise. Taken about the
        // first vertex, so that a tiny ring far from the origin (a ball of radius 1e-11 at
        // x = 50 m) keeps its area instead of cancelling to zero in the products.
        let o = ring[0];
        let area2: f64 = (1..ring.len() - 1)
            .map(|k| {
                let (a, b) = (ring[k] - o, ring[k + 1] - o);
                a.x * b.y - b.x * a.y
            })
            .sum();
        if area2 == 0.0 {
            return Err(MissionError::OutOfRange {
                what: "footprint area (m^2)",
                value: 0.0,
                range: "non-zero",
            });
        }
        if area2 < 0.0 {
            ring.reverse();
        }
        Ok(ring)
    }
}

fn object(mut pairs: Vec<(&str, Value)>) -> Value {
    pairs.sort_by(|a, b| a.0.cmp(b.0));
    let mut m = Map::new();
    for (k, v) in pairs {
        m.insert(k.to_owned(), v);
    }
    Value::Object(m)
}

/// The GeoJSON text of a path and obstacle footprints, about `frame`.
///
/// # Errors
/// [`MissionError::TooFewPoints`] for a path of fewer than 2 points or a ring of fewer than 3,
/// [`MissionError::NonFinite`] for a non-finite coordinate, [`MissionError::OutOfRange`] for
/// a footprint of zero area or with its top below its bottom, and the conversion errors of
/// [`LocalFrame::to_geodetic`].
pub fn write_geojson(
    frame: &LocalFrame,
    path: &[Vector3<f64>],
    obstacles: &[Footprint],
) -> Result<String, MissionError> {
    if path.len() < 2 {
        return Err(MissionError::TooFewPoints {
            what: "a GeoJSON LineString",
            needed: 2,
            got: path.len(),
        });
    }
    let mut coords = Vec::with_capacity(path.len());
    for p in path {
        finite_vec("path point", p)?;
        let g = frame.to_geodetic(p)?;
        coords.push(Value::from(vec![g.lon_deg, g.lat_deg, g.alt_m]));
    }
    let mut features = vec![object(vec![
        ("type", Value::from("Feature")),
        (
            "geometry",
            object(vec![
                ("type", Value::from("LineString")),
                ("coordinates", Value::Array(coords)),
            ]),
        ),
        ("properties", object(vec![("kind", Value::from("path"))])),
    ])];
    for fp in obstacles {
        let ring = fp.normalised()?;
        let mut pos = Vec::with_capacity(ring.len() + 1);
        for v in ring.iter().chain(ring.first()) {
            let g = frame.to_geodetic(&Vector3::new(v.x, v.y, fp.bottom_z))?;
            pos.push(Value::from(vec![g.lon_deg, g.lat_deg]));
        }
        let c = ring.iter().sum::<Vector2<f64>>() / ring.len() as f64;
        let bottom = frame.to_geodetic(&Vector3::new(c.x, c.y, fp.bottom_z))?;
        let top = frame.to_geodetic(&Vector3::new(c.x, c.y, fp.top_z))?;
        features.push(object(vec![
            ("type", Value::from("Feature")),
            (
                "geometry",
                object(vec![
                    ("type", Value::from("Polygon")),
                    ("coordinates", Value::Array(vec![Value::Array(pos)])),
                ]),
            ),
            (
                "properties",
                object(vec![
                    ("kind", Value::from("obstacle")),
                    ("name", fp.name.clone().map_or(Value::Null, Value::from)),
                    ("min_alt_m", Value::from(bottom.alt_m)),
                    ("max_alt_m", Value::from(top.alt_m)),
                ]),
            ),
        ]));
    }
    let doc = object(vec![
        ("type", Value::from("FeatureCollection")),
        ("features", Value::Array(features)),
    ]);
    let mut s = doc.to_string();
    s.push('\n');
    Ok(s)
}
