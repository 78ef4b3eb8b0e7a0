//! Many UAVs in one airspace: the exact closest approach of piecewise-linear trajectories,
//! deadlock detection and priority planning (docs/method.md, "Many UAVs").
//!
//! * A [`Track`] is a UAV's centre over world time: piecewise linear through its samples,
//!   holding at its first point before its first time and at its last point after its last
//!   time (a UAV waits at its start until it starts, and stays where its plan ends).
//! * [`closest_approach`] is exact in continuous time: on every interval between two
//!   consecutive breakpoints of either track both move linearly, so their difference
//!   `r(s) = r0 + s d` (`s` in `[0, 1]`) is linear and `|r(s)|^2` a quadratic, least at
//!   `s* = clamp(-(r0 . d) / (d . d), 0, 1)`. The minimum over the intervals (and the two
//!   holds, which are the ends of the first and last interval) is the minimum over all time.
//! * [`plan_priority`] plans the UAVs one after the other, each against the scene plus the
//!   earlier UAVs' tracks as known moving obstacles: a ball of radius `separation` keyframed
//!   through the earlier track ([`Track::motion`]). The planner keeps the UAV's centre out of
//!   the ball, so the centres stay `separation` apart; every plan is then checked by
//!   [`closest_approach`] against every earlier track, the ball grown and the UAV replanned
//!   if the sampled check missed a graze. A UAV that does not arrive, or cannot keep the
//!   separation, is checked for a deadlock ([`deadlock`]); the rule that breaks it is
//!   deterministic: the blocked UAV is planned again just before the UAV that blocks it
//!   (each UAV moved up at most once), and every plan from there on that no longer keeps
//!   the separation from the tracks before it is planned again. A head-on meeting is broken
//!   by the right-hand rule (`side.rs`). A UAV that still does not arrive is reported as not
//!   arrived, never as arrived.

pub mod decentralized;
mod priority;
mod side;
mod track;

pub use priority::{
    Agent, AgentOutcome, SwarmPlan, SwarmSettings, agent_field, plan_priority, priority_order,
};
pub use track::{
    Approach, Deadlock, PairApproach, SwarmError, Track, closest_approach, deadlock,
    min_separation, pair_approaches,
};
