//! The artificial potential field of Chen, Luo, Mei, Yu & Su (2016) over real obstacle
//! geometry (parry3d), method.md section 1:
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
//! Every query is deterministic and, for finite input, finite. Constructors validate their
//! input and answer [`FieldError`]; the hot-path queries ([`Field::acceleration`],
//! [`Field::field_and_jacobian`], [`Field::clearance`], ...) take finite positions as a
//! precondition and never panic (a non-finite position gives a meaningless but non-panicking
//! answer); [`Field::breakdown`] and the segment queries check their input.

mod convert;
mod convex;
mod error;
mod field;
mod grid;
mod mesh;
mod obstacle;
mod params;
mod terrain;

pub use convex::{Bounds, Part, PartKind, rotation_from_rpy, rotation_from_rpy_degrees};
pub use error::FieldError;
pub use field::{Breakdown, BroadPhase, Clearance, Field, SegmentClearance, Source, Term};
pub use obstacle::{Ground, Obstacle, ShapeKind};
pub use params::{FieldParams, Proximity, Repulsion};
pub use terrain::HeightGrid;
