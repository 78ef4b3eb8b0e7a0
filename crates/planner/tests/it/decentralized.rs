//! Decentralized coordination's pieces (docs/method.md section 14.4): the drops are a
//! deterministic draw at the asked rate, every intent ends at rest (at the target when it
//! comes near it) with the reference's slack bounded, and the check before commit breaks a
//! tie by index and never adopts without hearing every other UAV.

use nalgebra::Vector3;
use planner::online::{WindowPlan, WindowStatus};
use planner::swarm::decentralized::{
    Broadcast, DecentralizedSettings, Intent, Verdict, commit, delivered,
};
use planner::{LqOutcomes, Method, Sample};

/// A window plan flying at constant velocity `v` from `p0` at world time `t0` for `n` steps
/// of 1 s.
fn cruise(t0: f64, p0: Vector3<f64>, v: Vector3<f64>, n: usize) -> WindowPlan {
    WindowPlan {
        t0,
        dt: 1.0,
        method: Method::Improved,
        samples: (0..=n)
            .map(|k| Sample {
                k,
                t: k as f64,
                p: p0 + v * k as f64,
                v,
                a: Vector3::zeros(),
                u: Vector3::zeros(),
            })
            .collect(),
        status: WindowStatus::Underway,
        reason: String::new(),
        compute_ns: 0,
        lq_outcomes: LqOutcomes::default(),
        relinearisations: 0,
    }
}

#[test]
fn drops_are_the_same_each_time_and_at_the_asked_rate() {
    let mut dropped = 0;
    for period in 0..200 {
        for (s, r) in [(0, 1), (1, 0), (2, 5), (7, 3)] {
            let d = delivered(9, 0.25, period, s, r);
            assert_eq!(d, delivered(9, 0.25, period, s, r));
            assert!(delivered(9, 0.0, period, s, r));
            dropped += usize::from(!d);
        }
    }
    // 800 draws at 0.25: 200 expected, a binomial standard deviation of 12.
    assert!((140..=260).contains(&dropped), "{dropped} of 800 dropped");
}

#[test]
fn an_intent_ends_at_rest_and_at_its_target_when_near() {
    let v = Vector3::new(5.0, 0.0, 0.0);
    let far = Intent::of_window(&cruise(2.0, Vector3::zeros(), v, 10), 5.0, 2.0, None)
        .expect("an intent");
    let last = far.samples.last().expect("samples");
    assert_eq!(last.v, Vector3::zeros());
    // 5 s at 5 m/s, then 5^2 / (2 * 2) = 6.25 m of braking.
    assert!((last.p.x - 31.25).abs() < 1e-9, "{}", last.p.x);
    assert!((far.track.end_time() - (2.0 + 5.0 + 2.5)).abs() < 1e-9);
    assert!((far.slack - 2.0 / 8.0).abs() < 1e-12, "{}", far.slack);
    let target = Vector3::new(18.0, 1.0, 0.0);
    let near = Intent::of_window(
        &cruise(0.0, Vector3::zeros(), v, 10),
        5.0,
        2.0,
        Some((target, 10.0)),
    )
    .expect("an intent");
    let last = near.samples.last().expect("samples");
    assert_eq!((last.p, last.v), (target, Vector3::zeros()));
    // Cut at the first sample within 10 m of the target (x = 10), the cubic from there.
    assert!(near.samples.iter().all(|s| s.a.norm() <= 2.0 + 1e-9));
    assert_eq!(near.track.at(1e6), target);
}

#[test]
fn the_check_breaks_a_tie_by_index_and_needs_every_broadcast() {
    let ds = DecentralizedSettings::new(2.0);
    // UAV 0 and 1 meet head-on at x = 10 at t = 2; UAV 2 holds far away.
    let p0 = Intent::of_window(
        &cruise(0.0, Vector3::zeros(), Vector3::new(5.0, 0.0, 0.0), 4),
        5.0,
        2.0,
        None,
    )
    .expect("an intent");
    let p1 = Intent::of_window(
        &cruise(
            0.0,
            Vector3::new(20.0, 0.0, 0.0),
            Vector3::new(-5.0, 0.0, 0.0),
            4,
        ),
        5.0,
        2.0,
        None,
    )
    .expect("an intent");
    let hold = |p: Vector3<f64>| Intent::hold(p, 0.0);
    let b = |i: usize, committed: Intent, proposal: Option<Intent>| Broadcast {
        sender: i,
        period: 0,
        committed,
        proposal,
    };
    let b0 = b(0, hold(Vector3::new(-50.0, 0.0, 0.0)), Some(p0.clone()));
    let b1 = b(1, hold(Vector3::new(70.0, 0.0, 0.0)), Some(p1.clone()));
    let b2 = b(2, hold(Vector3::new(0.0, 500.0, 0.0)), None);
    let heard = [Some(&b0), Some(&b1), Some(&b2)];
    let floors = [f64::INFINITY; 3];
    // UAV 0 checks against the others' committed intents only: it adopts.
    assert_eq!(commit(0, &p0, 0.0, &heard, &floors, &ds), Verdict::Adopt);
    // UAV 1 checks against UAV 0's proposal too: a conflict, it keeps its intent.
    match commit(1, &p1, 0.0, &heard, &floors, &ds) {
        Verdict::Conflict {
            other, distance, ..
        } => {
            assert_eq!(other, 0);
            assert!(distance < 1e-9, "{distance}");
        }
        v => panic!("{v:?}"),
    }
    // Without UAV 2's broadcast, UAV 0 adopts nothing.
    let missed = [Some(&b0), Some(&b1), None];
    assert_eq!(
        commit(0, &p0, 0.0, &missed, &floors, &ds),
        Verdict::Unheard { other: 2 }
    );
}

#[test]
fn a_pair_that_starts_near_keeps_half_its_room_and_may_leave() {
    let ds = DecentralizedSettings::new(2.0);
    // Far apart at both ends: the whole threshold s + 2 m_t.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(
        ds.pair_threshold(f64::INFINITY, 0.1, 0.2),
        ds.threshold(0.1, 0.2)
    ));
    assert!(close(ds.pair_threshold(10.0, 0.0, 0.0), 6.0));
    // 4.9 m apart at the start: half of the 2.9 m above the separation for tracking.
    assert!((ds.pair_margin(4.9) - 0.725).abs() < 1e-12);
    assert!((ds.pair_threshold(4.9, 0.0, 0.0) - 3.45).abs() < 1e-12);
    assert!(close(ds.pair_margin(2.0), 0.0));
    assert!(close(ds.pair_margin(f64::NAN), 0.0));

    // A ring of radius 100 m with neighbours 4.9 m apart: UAV 0 leaves towards the centre
    // while its neighbours hold. Its way first comes nearer to them (by 2.5 mm, past the
    // line through them), so a check asking the starting distance would freeze the ring.
    let angle = 2.0 * (4.9f64 / 200.0).asin();
    let at = |k: f64| Vector3::new(100.0 * (k * angle).cos(), 100.0 * (k * angle).sin(), 50.0);
    let hold = |p: Vector3<f64>| Intent::hold(p, 0.0);
    let inward = Intent::of_window(
        &cruise(0.0, at(0.0), Vector3::new(-2.0, 0.0, 0.0), 10),
        5.0,
        2.0,
        None,
    )
    .expect("an intent");
    let b = |i: usize, committed: Intent| Broadcast {
        sender: i,
        period: 0,
        committed,
        proposal: None,
    };
    let (b1, b2) = (b(1, hold(at(1.0))), b(2, hold(at(-1.0))));
    let heard = [None, Some(&b1), Some(&b2)];
    let floors = [f64::INFINITY, 4.9, 4.9];
    assert_eq!(
        commit(0, &inward, 0.0, &heard, &floors, &ds),
        Verdict::Adopt
    );
    // Towards a neighbour, past its half room: refused, the pair's threshold named.
    let sideways = Intent::of_window(
        &cruise(0.0, at(0.0), (at(1.0) - at(0.0)) * 0.15, 10),
        5.0,
        2.0,
        None,
    )
    .expect("an intent");
    match commit(0, &sideways, 0.0, &heard, &floors, &ds) {
        Verdict::Conflict {
            other, threshold, ..
        } => {
            assert_eq!(other, 1);
            assert!(
                (threshold - 3.45 - sideways.slack).abs() < 1e-12,
                "{threshold}"
            );
        }
        v => panic!("{v:?}"),
    }
    // The same way checked with the starting distance as the pair's threshold is refused.
    let strict = DecentralizedSettings {
        tracking_margin: (4.9 - 2.0) / 2.0,
        ..ds.clone()
    };
    assert!(matches!(
        commit(0, &inward, 0.0, &heard, &[f64::INFINITY; 3], &strict),
        Verdict::Conflict { .. }
    ));
}

#[test]
fn an_intent_pushed_harder_than_the_vehicle_follows_is_not_trackable() {
    let ds = DecentralizedSettings::new(2.0);
    let mut plan = cruise(0.0, Vector3::zeros(), Vector3::new(3.0, 0.0, 0.0), 6);
    let calm = Intent::of_window(&plan, 5.0, 2.0, None).expect("an intent");
    assert!(ds.trackable(&calm));
    plan.samples[2].a = Vector3::new(0.0, 4.5, 0.0);
    let pushed = Intent::of_window(&plan, 5.0, 2.0, None).expect("an intent");
    assert!(!ds.trackable(&pushed));
    let bad = DecentralizedSettings {
        max_accel: 0.0,
        ..ds
    };
    assert!(bad.validate().is_err());
}
