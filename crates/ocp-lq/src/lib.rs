//! A generic discrete-time linear-quadratic optimal control solver (Riccati recursion).
//!
//! Placeholder: this crate is filled by issue 2. It exports nothing yet.
