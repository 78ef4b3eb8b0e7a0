//! Acceptance tests of `ocp-lq`: one integration-test binary.

mod clarabel_ref;
mod common;
mod constrained;
mod dare;
mod errors;
mod exact;
mod example;
mod warm;
