//! Acceptance tests of the quadrotor crate: physics identities, closed-loop responses,
//! reference interpolation and typed errors.

// Tests compare exact values on purpose (interpolant end points, a final progress of 1.0),
// turn small whole step counts into floats and back, and index parallel arrays by rotor.
#![allow(
    clippy::float_cmp,
    clippy::cast_lossless,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::needless_range_loop
)]

mod closed_loop;
mod common;
mod errors;
mod physics;
mod reference;
