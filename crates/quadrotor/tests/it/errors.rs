//! Typed errors for bad input.

use nalgebra::{Matrix3, Vector3};
use quadrotor::{
    ControllerSettings, Interpolation, Model, QuadError, Reference, ReferenceSample, SimSettings,
    State, Tracker, VehicleParams,
};

fn build(v: VehicleParams) -> Result<Tracker, QuadError> {
    let c = ControllerSettings::default();
    Tracker::new(v, c, SimSettings::default())
}

#[test]
fn non_positive_or_non_finite_mass() {
    for m in [0.0, -1.0] {
        let v = VehicleParams {
            mass: m,
            ..VehicleParams::default()
        };
        assert_eq!(v.validate(), Err(QuadError::NonPositiveMass(m)));
        assert!(matches!(build(v), Err(QuadError::NonPositiveMass(_))));
    }
    let v = VehicleParams {
        mass: f64::NAN,
        ..VehicleParams::default()
    };
    assert!(matches!(
        Model::new(v),
        Err(QuadError::NonFinite { name: "mass", .. })
    ));
}

#[test]
fn inertia_must_be_symmetric_positive_definite() {
    let bad = [
        Matrix3::from_diagonal(&Vector3::new(0.025, 0.025, -0.03)),
        Matrix3::zeros(),
        // Symmetric but indefinite.
        Matrix3::new(0.01, 0.02, 0.0, 0.02, 0.01, 0.0, 0.0, 0.0, 0.03),
        // Not symmetric.
        Matrix3::new(0.025, 0.001, 0.0, 0.0, 0.025, 0.0, 0.0, 0.0, 0.03),
    ];
    for inertia in bad {
        let v = VehicleParams {
            inertia,
            ..VehicleParams::default()
        };
        assert_eq!(v.validate(), Err(QuadError::InertiaNotPositiveDefinite));
    }
    let mut inertia = Matrix3::identity();
    inertia[(1, 1)] = f64::INFINITY;
    let v = VehicleParams {
        inertia,
        ..VehicleParams::default()
    };
    assert!(matches!(v.validate(), Err(QuadError::NonFinite { .. })));
}

#[test]
fn thrust_coefficient_must_be_positive() {
    for k_f in [0.0, -5e-6] {
        let v = VehicleParams {
            k_f,
            ..VehicleParams::default()
        };
        assert_eq!(
            v.validate(),
            Err(QuadError::NonPositiveThrustCoefficient(k_f))
        );
    }
}

#[test]
fn other_bad_parameters() {
    let d = VehicleParams::default;
    let cases = [
        VehicleParams { k_m: 0.0, ..d() },
        VehicleParams {
            arm_length: -0.1,
            ..d()
        },
        VehicleParams {
            motor_time_constant: 0.0,
            ..d()
        },
        VehicleParams {
            rotor_speed_max: 500.0,
            ..d()
        }, // below the 700 rad/s hover speed
        VehicleParams {
            rotor_speed_min: 900.0,
            ..d()
        }, // above it
        VehicleParams {
            drag_linear: Vector3::new(1.0, -1.0, 1.0),
            ..d()
        },
        VehicleParams {
            gravity: 0.0,
            ..d()
        },
    ];
    for v in cases {
        assert!(
            matches!(v.validate(), Err(QuadError::InvalidParameter { .. })),
            "{v:?} accepted"
        );
    }
    for s in [
        ControllerSettings {
            kp_xy: -1.0,
            ..ControllerSettings::default()
        },
        ControllerSettings {
            tilt_max: 90f64.to_radians(),
            ..ControllerSettings::default()
        },
        ControllerSettings {
            ki_z: -0.1,
            ..ControllerSettings::default()
        },
    ] {
        assert!(matches!(
            s.validate(),
            Err(QuadError::InvalidParameter { .. })
        ));
    }
    let s = ControllerSettings {
        kd_z: f64::NAN,
        ..ControllerSettings::default()
    };
    assert!(matches!(
        s.validate(),
        Err(QuadError::NonFinite { name: "kd_z", .. })
    ));
}

#[test]
fn physics_step_limits() {
    let sim = SimSettings {
        physics_step: 0.005,
        ..SimSettings::default()
    };
    let r = Tracker::new(VehicleParams::default(), ControllerSettings::default(), sim);
    assert_eq!(
        r.unwrap_err(),
        QuadError::StepTooLarge {
            step: 0.005,
            max: 0.002
        }
    );

    // A step longer than the motor time constant is refused as well.
    let v = VehicleParams {
        motor_time_constant: 0.001,
        ..VehicleParams::hummingbird()
    };
    let r = Tracker::new(v, ControllerSettings::default(), SimSettings::default());
    assert_eq!(
        r.unwrap_err(),
        QuadError::StepTooLarge {
            step: 0.002,
            max: 0.001
        }
    );

    let sim = SimSettings {
        physics_step: 0.0,
        ..SimSettings::default()
    };
    let r = Tracker::new(VehicleParams::default(), ControllerSettings::default(), sim);
    assert!(matches!(
        r,
        Err(QuadError::InvalidParameter {
            name: "physics_step",
            ..
        })
    ));
}

#[test]
fn periods_must_be_whole_multiples_of_the_step() {
    let c = ControllerSettings {
        position_period: 0.0105,
        ..ControllerSettings::default()
    };
    let r = Tracker::new(VehicleParams::default(), c, SimSettings::default());
    assert!(matches!(
        r,
        Err(QuadError::PeriodNotMultiple {
            name: "position_period",
            ..
        })
    ));
    let c = ControllerSettings {
        attitude_period: 0.001,
        ..ControllerSettings::default()
    };
    let r = Tracker::new(VehicleParams::default(), c, SimSettings::default());
    assert!(matches!(
        r,
        Err(QuadError::PeriodNotMultiple {
            name: "attitude_period",
            ..
        })
    ));
    let sim = SimSettings {
        output_interval: 0.0501,
        ..SimSettings::default()
    };
    let r = Tracker::new(VehicleParams::default(), ControllerSettings::default(), sim);
    assert!(matches!(
        r,
        Err(QuadError::PeriodNotMultiple {
            name: "output_interval",
            ..
        })
    ));
    // A 1 s output interval (the planner's dt) is fine.
    let sim = SimSettings {
        output_interval: 1.0,
        ..SimSettings::default()
    };
    assert!(Tracker::new(VehicleParams::default(), ControllerSettings::default(), sim).is_ok());
}

fn sample(t: f64) -> ReferenceSample {
    ReferenceSample {
        t,
        position: Vector3::zeros(),
        velocity: Vector3::zeros(),
        acceleration: Vector3::zeros(),
    }
}

#[test]
fn bad_reference_samples() {
    assert_eq!(
        Reference::cubic(vec![sample(0.0)]).unwrap_err(),
        QuadError::TooFewSamples(1)
    );
    assert_eq!(
        Reference::cubic(vec![sample(0.0), sample(1.0), sample(1.0)]).unwrap_err(),
        QuadError::TimesNotIncreasing { index: 2, t: 1.0 }
    );
    let mut s = sample(1.0);
    s.velocity.y = f64::NAN;
    assert_eq!(
        Reference::new(vec![sample(0.0), s], Interpolation::QuinticHermite).unwrap_err(),
        QuadError::NonFiniteSample {
            index: 1,
            name: "velocity"
        }
    );
    assert!(Reference::constant(Vector3::zeros(), 0.0).is_err());
}

#[test]
fn non_finite_initial_state() {
    let v = VehicleParams::default();
    let t = build(v.clone()).unwrap();
    let mut s = State::hover(&v, Vector3::zeros(), 0.0);
    s.velocity.x = f64::INFINITY;
    let r = Reference::constant(Vector3::zeros(), 1.0).unwrap();
    assert!(matches!(
        t.fly(&r, Some(s), None),
        Err(QuadError::InvalidInitialState(_))
    ));
}

#[test]
fn shipped_sets_are_valid() {
    for v in [
        VehicleParams::px4_sih(),
        VehicleParams::hummingbird(),
        VehicleParams::crazyflie2(),
    ] {
        v.validate().unwrap();
        ControllerSettings::for_vehicle(&v).validate().unwrap();
    }
    for name in quadrotor::PRESET_NAMES {
        assert!(VehicleParams::preset(name).is_some(), "{name}");
    }
    assert_eq!(
        VehicleParams::preset("hummingbird"),
        Some(VehicleParams::hummingbird())
    );
    assert_eq!(VehicleParams::preset("Hummingbird"), None);
    let v = VehicleParams::default();
    assert!((v.hover_rotor_speed() - (v.mass * v.gravity / (4.0 * v.k_f)).sqrt()).abs() < 1e-12);
    assert!((v.max_total_thrust() - 20.0).abs() < 1e-9);
}
