//! Taking a plan to the aircraft: the WGS-84 geodetic frame, waypoint simplification with a
//! clearance guarantee, QGroundControl `.plan`, `QGC WPL 110` and GeoJSON files, and SRTM
//! terrain tiles.
//!
//! The crate does no file I/O: writers return `String`s, readers take `&str` / `&[u8]`.
//! It takes plain local points (`nalgebra::Vector3<f64>`, x east, y north, z up, m), so it
//! works on any path, and checks clearance with [`apf_field::Field`].
//!
//! # From a plan to a mission file
//!
//! ```
//! use apf_field::{Field, FieldParams, Obstacle};
//! use mission::{geo, simplify, Mission, MissionSettings};
//! use nalgebra::Vector3;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! // The scenario's [geo] origin: local (0, 0, 0).
//! let frame = geo::LocalFrame::new(geo::Geodetic::new(47.397742, 8.545594, 488.0)?)?;
//! // A plan (local ENU, m): take off, climb, fly east past a ball, arrive.
//! let plan: Vec<Vector3<f64>> = (0..=100)
//!     .map(|k| {
//!         let t = f64::from(k) / 100.0;
//!         Vector3::new(600.0 * t, 40.0 * (1.0 - (1.0 - t).powi(8)), 10.0 + 30.0 * t)
//!     })
//!     .collect();
//! let ball = Obstacle::ball(Vector3::new(300.0, -30.0, 20.0), 15.0)?;
//! let field = Field::new(FieldParams::default(), plan[100], vec![ball], None)?;
//! // Waypoints within 1 m of the plan and at least 5 m from the ball.
//! let settings = simplify::SimplifySettings { tolerance: 1.0, margin: 5.0, ..Default::default() };
//! let simplified = simplify::simplify(&plan, &field, &settings)?;
//! assert!(simplified.all_clear());
//! assert!(simplified.points.len() < plan.len());
//! let home_z = Some(0.0); // the ground below the start
//! let mission = Mission::from_local(
//!     &frame,
//!     &simplified.points,
//!     &MissionSettings { home_z, ..Default::default() },
//! )?;
//! let plan_file = mission::qgc_plan::write_plan(&mission)?;   // QGroundControl
//! let wpl_file = mission::wpl::write_wpl(&mission)?;          // Mission Planner, MAVSDK
//! let back = mission::qgc_plan::parse_plan(&plan_file)?;
//! assert_eq!(back.items.len(), mission.items.len());
//! assert!(wpl_file.starts_with("QGC WPL 110\n"));
//! # Ok(())
//! # }
//! ```
//!
//! # Modules
//! * [`geo`]: [`geo::Geodetic`], [`geo::LocalFrame`] (ENU about an origin), WGS-84
//!   geodetic ⇄ ECEF, exact forward formulas and an iterative inverse;
//! * [`simplify`]: 3-D Douglas–Peucker where every segment is within a tolerance of the plan
//!   points it replaces and clear of obstacles by a margin;
//! * [`mission`]: the mission model (home, a vertical take-off 22 to the first waypoint's
//!   altitude, waypoints 16, land 21, frame 3, the yaw unset unless [`Yaw::FollowLeg`])
//!   shared by the writers;
//! * [`qgc_plan`], [`wpl`], [`geojson`]: writers, and readers for the two mission formats;
//!   GeoJSON footprints are true top views ([`geojson::Footprint::hull`],
//!   [`geojson::Footprint::circle`] around a circle);
//! * [`srtm`]: `.hgt` tiles and their heights on a local [`apf_field::HeightGrid`].

mod error;
pub mod geo;
pub mod geojson;
mod mission;
pub mod qgc_plan;
pub mod simplify;
pub mod srtm;
pub mod wpl;

pub use error::MissionError;
pub use mission::{
    Command, FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT, MIN_TAKEOFF_ALTITUDE, Mission, MissionItem,
    MissionSettings, Yaw, heading_deg,
};
