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

impl Footprint {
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

    /// The footprint of an obstacle's bounding box, named after the obstacle.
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
