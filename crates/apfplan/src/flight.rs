//! The quadrotor that flies a plan: the reference built from a plan's samples and the default
//! vehicle's tracker, shared by `apfplan track` and the tests.

use quadrotor::{
    ControllerSettings, QuadError, Reference, ReferenceSample, SimSettings, Tracker, VehicleParams,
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
    let vehicle = VehicleParams::default();
    let controller = ControllerSettings::for_vehicle(&vehicle);
    Tracker::new(vehicle, controller, SimSettings::default())
}
