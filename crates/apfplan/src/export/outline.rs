//! What the files show of the scenario beyond the path: each obstacle's true top view for
//! GeoJSON ([`footprints_of`]) and the space as the `.plan`'s geofence ([`space_fence`],
//! module doc of [`super`], "The space as the geofence").

use mission::MissionError;
use mission::geojson::{CIRCLE_SIDES, Footprint};
use nalgebra::Vector3;

use crate::scenario::{Geo, Scenario, Shape};

/// The true top views of a scenario shape, named `name`, appended to `out`: a cuboid's
/// rotated outline and a convex hull's or a mesh's hull outline ([`Footprint::hull`]), a
/// ball's or a vertical cylinder's circle as the polygon of [`CIRCLE_SIDES`] sides around it
/// ([`Footprint::circle`]), a compound's parts one by one.
///
/// # Errors
/// [`MissionError`] for a shape without area seen from above (the loader does not make one).
pub fn footprints_of(
    name: &str,
    shape: &Shape,
    out: &mut Vec<Footprint>,
) -> Result<(), MissionError> {
    let named = || Some(name.to_owned());
    match shape {
        Shape::Cuboid {
            center,
            half_extents: h,
            rotation_deg: r,
        } => {
            let rot = apf_field::rotation_from_rpy_degrees(r.x, r.y, r.z)?;
            let corners: Vec<Vector3<f64>> = (0..8)
                .map(|i| {
                    let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                    center + rot * Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                })
                .collect();
            out.push(Footprint::hull(named(), &corners)?);
        }
        Shape::Ball { center, radius } => out.push(Footprint::circle(
            named(),
            center.xy(),
            *radius,
            CIRCLE_SIDES,
            center.z - radius,
            center.z + radius,
        )?),
        Shape::Cylinder {
            center,
            radius,
            half_height,
        } => out.push(Footprint::circle(
            named(),
            center.xy(),
            *radius,
            CIRCLE_SIDES,
            center.z - half_height,
            center.z + half_height,
        )?),
        Shape::Convex { points } => out.push(Footprint::hull(named(), points)?),
        Shape::Mesh { vertices, .. } => out.push(Footprint::hull(named(), vertices)?),
        Shape::Compound { parts } => {
            for part in parts {
                footprints_of(name, part, out)?;
            }
        }
    }
    Ok(())
}

/// The scenario's `[space]` as a `.plan` geofence polygon: its x-y rectangle, counter-clockwise
/// from `(min.x, min.y)`, at the origin's height, as an inclusion polygon (see the module
/// documentation; the ceiling is not part of it).
///
/// # Errors
/// [`MissionError`] if a corner has no geodetic position.
pub fn space_fence(
    sc: &Scenario,
    geo: &Geo,
) -> Result<mission::qgc_plan::FencePolygon, MissionError> {
    let (lo, hi) = (sc.space.min, sc.space.max);
    let vertices = [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)]
        .into_iter()
        .map(|(x, y)| {
            let g = geo.frame.to_geodetic(&Vector3::new(x, y, 0.0))?;
            Ok([g.lat_deg, g.lon_deg])
        })
        .collect::<Result<Vec<_>, MissionError>>()?;
    Ok(mission::qgc_plan::FencePolygon {
        inclusion: true,
        vertices,
    })
}
