//! Acceptance tests of the planner: the identities it must meet, with stated tolerances.

mod common;
mod cost;
mod decentralized;
mod goal_aware;
mod guided;
mod hostile;
mod lq_identity;
mod methods;
mod narrow;
mod online;
mod sdc;
mod swarm;
mod terminal;
mod theorem;
mod traps;
