//! `apfplan fly`: the closed-loop flight of the quadrotor through a world that moves
//! (docs/formats.md section 1).
//!
//! Physics at the scenario's `[fly] physics_rate` (RK4 of the 6-DOF model, attitude loop at
//! 500 Hz, position loop at 100 Hz, as `track` flies); every replan period the planner
//! replans from the MEASURED position and velocity with what the sensor sees ([`world`]),
//! and the tracker follows the newest plan from the next position-loop tick after the
//! measurement (one tick of latency); the obstacles move on their true motions. `--offline`
//! flies the first plan blind. The clearance to every obstacle at its true pose is checked at
//! every physics step and bounded on the segments between steps ([`clearance`]).
//!
//! * [`world`]: the true obstacles, the sensor, the field the planner knows;
//! * [`clearance`]: the certified clearance and the contacts;
//! * [`replan`]: one replan;
//! * [`escape`]: the window flight's memory and its way out of a trap;
//! * [`sim`]: the loop and its outcome;
//! * [`csv`]: `fly.csv` and `obstacles.csv`;
//! * [`swarm`]: a swarm flown with decentralized coordination, [`swarm_report`] its files.

pub mod clearance;
pub mod csv;
pub mod escape;
pub mod replan;
pub mod sim;
pub mod swarm;
pub mod swarm_report;
pub mod world;

pub use sim::{FlyOptions, Outcome, fly};
