//! Acceptance tests of the planner: the identities it must meet, with stated tolerances.

mod common;
mod cost;
mod goal_aware;
mod guided;
mod lq_identity;
mod methods;
mod sdc;
mod theorem;
mod traps;
