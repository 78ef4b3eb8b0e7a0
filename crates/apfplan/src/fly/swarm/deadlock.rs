//! Deadlocks in a decentralized flight: found on the flown trails by `planner::swarm::
//! deadlock` and broken by the right-hand rule (docs/method.md 14.4).

use nalgebra::Vector3;
use planner::swarm::decentralized::DecentralizedSettings;
use planner::swarm::{Deadlock, Track, deadlock};

use super::Flyer;

/// How long a deadlocked UAV steers to the right of its way, s.
const DETOUR_S: f64 = 15.0;

/// The deadlock test's window, s, and the progress it asks for, m.
const DEADLOCK_WINDOW_S: f64 = 20.0;
/// See [`DEADLOCK_WINDOW_S`].
const DEADLOCK_PROGRESS_M: f64 = 1.0;

/// A deadlock found in flight and what became of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadlockEvent {
    /// The blocked UAV, its blocker and when.
    pub deadlock: Deadlock,
    /// Whether the blocked UAV arrived afterwards.
    pub broken: bool,
}

/// The deadlock test at `t` on every UAV underway and not detouring (`planner::swarm::
/// deadlock` over the positions at the periods of the last window); a deadlocked UAV steers
/// to a point to the right of its way for [`DETOUR_S`].
pub(super) fn detect_deadlocks(
    flyers: &mut [Flyer],
    t: f64,
    ds: &DecentralizedSettings,
    found: &mut Vec<DeadlockEvent>,
) {
    let from = t - DEADLOCK_WINDOW_S;
    let tracks: Vec<Track> = flyers
        .iter()
        .map(|f| {
            let recent: Vec<&(f64, Vector3<f64>)> =
                f.trail.iter().filter(|(tk, _)| *tk >= from).collect();
            let (times, points) = if recent.is_empty() {
                (vec![t], vec![f.state.position])
            } else {
                (
                    recent.iter().map(|(tk, _)| *tk).collect(),
                    recent.iter().map(|(_, p)| *p).collect(),
                )
            };
            Track::new(times, points).unwrap_or_else(|_| Track::still(f.state.position))
        })
        .collect();
    let near = ds.threshold(0.0, 0.0) + ds.repulsion.safety_distance;
    for (i, f) in flyers.iter_mut().enumerate() {
        let underway = f
            .out
            .first_commit
            .is_some_and(|t0| t - t0 >= DEADLOCK_WINDOW_S)
            && f.out.arrived_at.is_none()
            && !f.collided
            && f.detour.is_none();
        if !underway {
            continue;
        }
        let Some(d) = deadlock(
            &tracks,
            i,
            &f.target,
            DEADLOCK_WINDOW_S,
            DEADLOCK_PROGRESS_M,
            near,
        ) else {
            continue;
        };
        // The right-hand rule: a point beside the way, to its right seen from above.
        let p = f.state.position;
        let way = (f.target - p)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::x);
        let right = way
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::y);
        let reach = (4.0 * ds.threshold(0.0, 0.0)).max(10.0);
        f.detour = Some((t + DETOUR_S, p + right * reach + way * (0.5 * reach)));
        f.online.reset();
        found.push(DeadlockEvent {
            deadlock: Deadlock {
                uav: i,
                blocker: d.blocker,
                t,
            },
            broken: false,
        });
    }
}
