//! Acceptance tests of the mission crate: geodetic conversions against closed-form values,
//! simplification bounds and clearance, golden mission files and round trips, SRTM tiles,
//! and parsers that never panic.

// Golden and exact-value tests compare floats on purpose; small grid indices become floats
// and synthetic tile samples; coordinates are written as the files print them.
#![allow(
    clippy::float_cmp,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_possible_wrap,
    clippy::cast_lossless,
    clippy::unreadable_literal
)]

mod build;
mod common;
mod fence;
mod files;
mod fuzz;
mod geo;
mod readers;
mod simplify;
mod srtm;
