//! The true world of a flight and what the planner knows of it.
//!
//! The obstacles are the scenario's, at rest, each with its [`Motion`]: the obstacle at time
//! `t` is its shape moved by `motion.displacement(t)`, present while `motion.present(t)`. That
//! one function is all the simulation, the sensor and every clearance check use.
//!
//! The planner knows the map (every obstacle that never moves and always exists, unless
//! `[sensor] map = false`) and what the
//! sensor saw at its latest look: each present moving obstacle whose surface lay within the
//! sensor's range of the vehicle, with its displacement and velocity at that time. It predicts
//! a seen obstacle at constant velocity from the look; it knows nothing of its future path.

use anyhow::{Context as _, Result};
use apf_field::{Field, Motion, Obstacle};
use nalgebra::Vector3;

use apfplan::scenario::Scenario;

/// One obstacle as the planner last saw it.
#[derive(Clone, Debug, PartialEq)]
pub struct Seen {
    /// Its index in the scenario.
    pub index: usize,
    /// The time of the look, s.
    pub t: f64,
    /// Its displacement from its shape at rest then, m.
    pub displacement: Vector3<f64>,
    /// Its velocity then, m/s.
    pub velocity: Vector3<f64>,
}

impl Seen {
    /// The constant-velocity prediction of its displacement at `t`.
    pub fn predicted(&self, t: f64) -> Vector3<f64> {
        self.displacement + self.velocity * (t - self.t)
    }
}

/// The scenario's obstacles at rest with their motions, and the ground.
pub struct World<'s> {
    /// The scenario.
    pub sc: &'s Scenario,
    /// The obstacles at rest (the scenario's field's, in file order).
    pub rest: &'s [Obstacle],
    /// Their motions, in the same order.
    pub motions: Vec<&'s Motion>,
    /// Whether each is part of the map (never moves, always exists, and the sensor's `map`
    /// is on).
    pub mapped: Vec<bool>,
    /// Whether each moves, appears or vanishes.
    pub moving: Vec<bool>,
}

impl<'s> World<'s> {
    /// The world of `sc`.
    pub fn new(sc: &'s Scenario) -> Self {
        let motions: Vec<&Motion> = sc.obstacles.iter().map(|o| &o.motion).collect();
        let map = sc.sensor.is_none_or(|s| s.map);
        let moving: Vec<bool> = motions
            .iter()
            .map(|m| !(m.is_still() && m.is_permanent()))
            .collect();
        World {
            sc,
            rest: sc.field().obstacles(),
            motions,
            mapped: moving.iter().map(|m| map && !m).collect(),
            moving,
        }
    }

    /// The signed distance (m) from `p` to obstacle `i` at its true pose at `t`; `None` while
    /// it does not exist.
    pub fn distance(&self, i: usize, t: f64, p: &Vector3<f64>) -> Option<f64> {
        let m = self.motions[i];
        m.present(t).then(|| {
            self.rest[i]
                .proximity(&(p - m.displacement(t)))
                .signed_distance
        })
    }

    /// What the sensor sees at `t` from `p`: every present moving obstacle whose surface lies
    /// within `range` (every one for `None`), in index order.
    pub fn look(&self, t: f64, p: &Vector3<f64>, range: Option<f64>) -> Vec<Seen> {
        (0..self.rest.len())
            .filter(|&i| !self.mapped[i])
            .filter_map(|i| {
                let d = self.distance(i, t, p)?;
                range.is_none_or(|r| d <= r).then(|| Seen {
                    index: i,
                    t,
                    displacement: self.motions[i].displacement(t),
                    velocity: self.motions[i].velocity(t),
                })
            })
            .collect()
    }

    /// The static field the planner of a frozen world plans on at `t`: the map, and every
    /// seen obstacle moved to its predicted pose at `t`, in index order; the scenario's
    /// gains, target and ground.
    ///
    /// # Errors
    /// A field that cannot be built (a translated obstacle out of range).
    pub fn frozen_field(&self, t: f64, seen: &[Seen]) -> Result<Field> {
        let f = self.sc.field();
        let mut obstacles = Vec::with_capacity(self.rest.len());
        let mut next = seen.iter().peekable();
        for (i, o) in self.rest.iter().enumerate() {
            if self.mapped[i] {
                let d = self.motions[i].displacement(t);
                obstacles.push(if d == Vector3::zeros() {
                    o.clone()
                } else {
                    o.translated(&d)?
                });
            } else if let Some(s) = next.next_if(|s| s.index == i) {
                obstacles.push(o.translated(&s.predicted(t))?);
            }
        }
        Field::new(*f.params(), f.target(), obstacles, f.ground().cloned())
            .and_then(|g| g.with_repulsion_law(f.repulsion_law()))
            .and_then(|g| g.with_velocity_repulsion(f.velocity_repulsion()))
            .context("the planner's field of the moving world")
    }

    /// Obstacle `i`'s name.
    pub fn name(&self, i: usize) -> &str {
        &self.sc.obstacles[i].name
    }

    /// The centre of obstacle `i` at `t` (its written centre moved by its displacement).
    pub fn centre(&self, i: usize, t: f64) -> Vector3<f64> {
        apfplan::scenario::shape_centre(&self.sc.obstacles[i].shape)
            + self.motions[i].displacement(t)
    }
}
