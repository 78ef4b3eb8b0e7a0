//! Acceptance tests of `apf-field`: closed-form geometry, field identities, typed errors and
//! property tests.

// Exact comparisons are deliberate here: a force beyond d0 is exactly zero, a parameter read
// back is the value given.
#![allow(clippy::float_cmp)]

mod common;
mod errors;
mod field;
mod goal;
mod hostile;
mod moving;
mod props;
mod shapes;
mod terrain;
