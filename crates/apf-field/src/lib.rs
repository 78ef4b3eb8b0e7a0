//! The artificial potential field of Chen, Luo, Mei, Yu & Su (2016) over real obstacle
//! geometry (parry3d), docs/method.md section 1:
//!
//! * attraction `F_y = k_a (p_t - p)/|p_t - p|` (eq. 1-2), potential `k_a |p_t - p|`;
//! * repulsion per obstacle `F_c,i = eps_i l_i exp(-l_i d_i) n_i` for `d_i <= d0_i`, with
//!   `d_i` the distance to the obstacle's nearest point and `n_i` the unit vector from that
//!   point to the UAV (eq. 3-4 with the sign of the gradient); inside an obstacle
//!   `eps_i l_i` towards the nearest boundary point;
//! * damping `F_z = -mu v`;
//! * `r(p, v) = (F_y + sum_i F_c,i + F_z)/m`.
//!
//! Obstacles are balls, rotated cuboids, vertical cylinders, convex hulls, compounds of those
//! (one force per compound) and closed triangle meshes; the ground is a plane or a terrain
//! height field. The world frame is z-up, units SI. This crate does no I/O.
//!
//! A field evaluation finds the obstacles within their `d0` through a broad phase
//! ([`BroadPhase::Grid`] by default; [`BroadPhase::Bvh`] and [`BroadPhase::LinearScan`] give
//! the same terms); the terrain's nearest point is searched best-first over a min/max pyramid.
//!
//! ```
//! use apf_field::{Field, FieldParams, Ground, Obstacle, Repulsion, rotation_from_rpy_degrees};
//! use nalgebra::Vector3;
//!
//! let building = Obstacle::cuboid(
//!     Vector3::new(300.0, 300.0, 50.0),
//!     Vector3::new(40.0, 60.0, 50.0),
//!     rotation_from_rpy_degrees(0.0, 0.0, 30.0)?,
//! )?
//! .with_name("building")
//! .with_repulsion(Repulsion::new(30.0, 0.1, 30.0)?);
//! let field = Field::new(
//!     FieldParams { attraction_gain: 1.0, damping: 0.2, mass: 1.0 },
//!     Vector3::new(600.0, 600.0, 40.0),
//!     vec![building],
//!     Some(Ground::plane(0.0)?),
//! )?;
//! let p = Vector3::new(250.0, 220.0, 30.0);
//! let r = field.acceleration(&p, &Vector3::zeros());
//! let (f, jac) = field.field_and_jacobian(&p);
//! assert!((r - f).norm() < 1e-12); // no damping at rest
//! assert!(jac.iter().all(|x| x.is_finite()));
//! let c = field.clearance(&p).expect("there is an obstacle");
//! assert!(c.distance > 0.0);
//! # Ok::<(), apf_field::FieldError>(())
//! ```
//!
//! In a world that moves ([`Field::with_motions`], docs/method.md section 13) each obstacle
//! has a [`Motion`]: the time-aware queries (`*_at(.., t)`) see it moved by its displacement at
//! `t` and absent outside its window, the moving segment queries prove clearance along a
//! flight in time, [`Field::sensed`] is what a vehicle knows (the map and the movers in range,
//! predicted at constant velocity), and [`VelocityRepulsion`] is the optional velocity-aware
//! term. The time-free queries mean `t = 0`, bit for bit the static field without motions.
//!
//! Every query is deterministic and, for finite input, finite. Constructors validate their
//! input and answer [`FieldError`]; the hot-path queries ([`Field::acceleration`],
//! [`Field::field_and_jacobian`], [`Field::clearance`], ...) take finite positions as a
//! precondition and never panic (a non-finite position gives a meaningless but non-panicking
//! answer); [`Field::breakdown`] and the segment queries check their input.

mod bounds;
mod convert;
mod error;
mod field;
mod goal;
mod grid;
mod ground;
mod motion;
mod obstacle;
mod params;
mod part;
mod rotation;
mod shape;
mod terrain;
mod velocity;

pub use bounds::Bounds;
pub use error::FieldError;
pub use field::{
    Breakdown, BroadPhase, Clearance, ClearanceBound, Field, MoverCache, SegmentClearance, Source,
    Term,
};
pub use goal::RepulsionLaw;
pub use ground::Ground;
pub use motion::{Motion, Repeat};
pub use obstacle::{Obstacle, ShapeKind};
pub use params::{FieldParams, Proximity, Repulsion};
pub use part::{Part, PartKind};
pub use rotation::{rotation_from_rpy, rotation_from_rpy_degrees};
pub use terrain::HeightGrid;
pub use velocity::{VelocityRepulsion, VelocityTerm};
