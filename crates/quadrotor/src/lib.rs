//! A 6-DOF quadrotor model and a cascaded PID tracker that flies a time-stamped reference.
//!
//! Placeholder: this crate is filled by issue 5. It exports nothing yet.
