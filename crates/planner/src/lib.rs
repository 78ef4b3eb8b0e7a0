//! Traditional APF and the improved APF method with the optimal additional control force.
//!
//! Placeholder: this crate is filled by issue 4. It exports nothing yet.
