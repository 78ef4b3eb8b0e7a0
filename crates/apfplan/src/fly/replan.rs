//! One replan of a flight: from the measured state, on what the planner knows, to the
//! reference the tracker follows next.
//!
//! The frozen-world replanner plans with the chosen method (`--method`, as for `plan`) over
//! a static field: the map and every seen obstacle at its predicted pose at the replan time,
//! from the measured position and velocity to the target. In a world that stands still its
//! first replan is exactly `apfplan plan`'s plan; it is also the baseline a time-aware
//! replanner is measured against, as it avoids where the obstacles are, not where they will
//! be.

use std::time::Instant;

use anyhow::Result;
use nalgebra::Vector3;
use quadrotor::{Reference, ReferenceSample};

use super::world::{Seen, World};
use crate::engine::{self, Run};

/// What one replan produced.
pub struct Replanned {
    /// The reference from `t0` (the plan's samples in flight time).
    pub reference: Reference,
    /// Its wall-clock compute time, ms (the one measurement that is not deterministic).
    pub compute_ms: f64,
    /// The whole plan (its times from 0 at `t0`).
    pub plan: planner::Plan,
}

/// The replanner of a flight.
pub struct Replanner {
    run: Run,
    settings: planner::Settings,
    guide: planner::guide::GuideSettings,
}

impl Replanner {
    /// A replanner with `run` over `world`'s scenario, with a memory budget of
    /// `memory_budget` bytes.
    pub fn new(world: &World<'_>, run: Run, memory_budget: u64) -> Self {
        Replanner {
            run,
            settings: planner::Settings {
                memory_budget,
                ..world.sc.settings()
            },
            guide: engine::guide_settings(world.sc),
        }
    }

    /// Plans at `t0` from the measured `(p, v)` with what `seen` holds.
    ///
    /// # Errors
    /// The planner's error (a measured position inside a predicted obstacle is one: the
    /// caller keeps its previous reference).
    pub fn replan(
        &self,
        world: &World<'_>,
        t0: f64,
        p: Vector3<f64>,
        v: Vector3<f64>,
        seen: &[Seen],
    ) -> Result<Replanned> {
        let clock = Instant::now();
        let field = world.frozen_field(t0, seen)?;
        let settings = planner::Settings {
            start_velocity: v,
            ..self.settings.clone()
        };
        let plan = engine::plan_on(&field, p, &settings, self.run, &self.guide)?;
        let reference = reference_of(&plan, t0)?;
        Ok(Replanned {
            reference,
            compute_ms: clock.elapsed().as_secs_f64() * 1e3,
            plan,
        })
    }
}

/// The plan's samples as a cubic Hermite reference from `t0` (a plan of one sample holds it
/// for one planner step).
///
/// # Errors
/// Samples that are not a valid reference.
pub fn reference_of(plan: &planner::Plan, t0: f64) -> Result<Reference> {
    let mut samples: Vec<ReferenceSample> = plan
        .samples
        .iter()
        .map(|s| ReferenceSample {
            t: t0 + s.t,
            position: s.p,
            velocity: s.v,
            acceleration: s.a,
        })
        .collect();
    if samples.len() == 1 {
        let mut hold = samples[0];
        hold.t += 1.0;
        hold.velocity = Vector3::zeros();
        hold.acceleration = Vector3::zeros();
        samples.push(hold);
    }
    Ok(Reference::cubic(samples)?)
}
