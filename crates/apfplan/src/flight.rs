//! The quadrotor that flies a plan: the reference built from a plan's samples and the default
//! vehicle's tracker, shared by `apfplan track` and the tests.

use quadrotor::{
    ControllerSettings, Flight, QuadError, Reference, ReferenceSample, SimSettings, TrackSample,
    Tracker, VehicleParams,
};

/// The plan's samples as a cubic Hermite reference through `p`, `v` (`a` carried along).
///
/// # Errors
/// [`QuadError`] if the samples are not a valid reference (too few, times not increasing).
pub fn reference(plan: &planner::Plan) -> Result<Reference, QuadError> {
    let samples = plan
        .samples
        .iter()
        .map(|s| ReferenceSample {
            t: s.t,
            position: s.p,
            velocity: s.v,
            acceleration: s.a,
        })
        .collect();
    Reference::cubic(samples)
}

/// The default quadrotor ([`VehicleParams::default`], the 1 kg class) with its default
/// controller and simulation settings.
///
/// # Errors
/// [`QuadError`] if those settings do not validate.
pub fn default_tracker() -> Result<Tracker, QuadError> {
    tracker_with(SimSettings::default())
}

/// The default vehicle and controller with the simulation settings `sim`.
fn tracker_with(sim: SimSettings) -> Result<Tracker, QuadError> {
    let vehicle = VehicleParams::default();
    let controller = ControllerSettings::for_vehicle(&vehicle);
    Tracker::new(vehicle, controller, sim)
}

/// The default quadrotor of [`default_tracker`] recording at every physics step.
///
/// # Errors
/// As [`default_tracker`].
pub fn every_step_tracker() -> Result<Tracker, QuadError> {
    let sim = SimSettings::default();
    tracker_with(SimSettings {
        output_interval: sim.physics_step,
        ..sim
    })
}

/// A flight of [`every_step_tracker`] with its samples thinned to those the
/// [`default_tracker`] records (the start, every `output_interval`, the last): the same
/// simulation, so the same samples bit for bit. Returns the thinned flight and every step's
/// samples.
pub fn thin_to_default(every_step: Flight) -> (Flight, Vec<TrackSample>) {
    let sim = SimSettings::default();
    // The output interval is a whole multiple of the physics step (the trackers validate it).
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let every = (sim.output_interval / sim.physics_step).round().max(1.0) as usize;
    let all = every_step.samples;
    let last = all.len().saturating_sub(1);
    let samples = all
        .iter()
        .enumerate()
        .filter(|(i, _)| i % every == 0 || *i == last)
        .map(|(_, s)| *s)
        .collect();
    (
        Flight {
            samples,
            ..every_step
        },
        all,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A 3 s straight plan at 2 m/s flown by both trackers: the thinned physics-rate flight
    /// is the default flight, samples, metrics and final state bit for bit.
    #[test]
    fn the_thinned_every_step_flight_is_the_default_flight() {
        let samples = (0..=3)
            .map(|k| {
                let t = f64::from(k);
                ReferenceSample {
                    t,
                    position: Vector3::new(2.0 * t, 0.0, 10.0),
                    velocity: Vector3::new(2.0, 0.0, 0.0),
                    acceleration: Vector3::zeros(),
                }
            })
            .collect();
        let reference = Reference::cubic(samples).expect("a reference");
        let default = default_tracker()
            .expect("a tracker")
            .fly(&reference, None, None)
            .expect("flies");
        let every = every_step_tracker()
            .expect("a tracker")
            .fly(&reference, None, None)
            .expect("flies");
        let (thinned, all) = thin_to_default(every);
        assert!(all.len() > 10 * thinned.samples.len());
        assert_eq!(thinned.samples, default.samples);
        assert_eq!(thinned.metrics, default.metrics);
        assert_eq!(thinned.final_state, default.final_state);
    }
}
