//! The swarm module: the exact closest approach against its closed form and against dense
//! sampling, the deadlock test, and priority planning of the antipodal swap.

use apf_field::{Field, FieldParams};
use nalgebra::Vector3;
use planner::Settings;
use planner::swarm::{
    Agent, SwarmSettings, Track, agent_field, closest_approach, deadlock, min_separation,
    pair_approaches, plan_priority, priority_order,
};

use crate::common::v3;

fn track(points: &[(f64, Vector3<f64>)]) -> Track {
    Track::new(
        points.iter().map(|p| p.0).collect(),
        points.iter().map(|p| p.1).collect(),
    )
    .expect("valid track")
}

/// Two straight crossings, the second one second later: `|r(t)|^2 = (10 t - 10)^2 +
/// (10 t - 20)^2 + 1`, least at `t = 1.5` with `|r| = sqrt(51)`.
#[test]
fn crossing_lines_meet_the_closed_form() {
    let a = track(&[(0.0, v3(-10.0, 0.0, 0.0)), (2.0, v3(10.0, 0.0, 0.0))]);
    let b = track(&[(1.0, v3(0.0, -10.0, 1.0)), (3.0, v3(0.0, 10.0, 1.0))]);
    let c = closest_approach(&a, &b);
    assert!((c.distance - 51f64.sqrt()).abs() < 1e-12, "{c:?}");
    assert!((c.t - 1.5).abs() < 1e-12, "{c:?}");
    // Symmetric in its arguments.
    let d = closest_approach(&b, &a);
    assert!((d.distance - c.distance).abs() < 1e-12);
}

/// A UAV holding at its start is met by one passing over it before it starts.
#[test]
fn holds_count_before_the_start_and_after_the_end() {
    let waiting = track(&[(10.0, v3(0.0, 0.0, 0.0)), (20.0, v3(100.0, 0.0, 0.0))]);
    let passing = track(&[(0.0, v3(-5.0, 3.0, 0.0)), (2.0, v3(5.0, 3.0, 0.0))]);
    let c = closest_approach(&waiting, &passing);
    assert!((c.distance - 3.0).abs() < 1e-12, "{c:?}");
    assert!((c.t - 1.0).abs() < 1e-12, "{c:?}");
    // And one that arrived stays at its end for ever.
    let parked = track(&[(0.0, v3(50.0, 0.0, 0.0)), (1.0, v3(60.0, 0.0, 0.0))]);
    let later = track(&[(30.0, v3(60.0, -10.0, 2.0)), (40.0, v3(60.0, 10.0, 2.0))]);
    let c = closest_approach(&parked, &later);
    assert!((c.distance - 2.0).abs() < 1e-12, "{c:?}");
    assert!((c.t - 35.0).abs() < 1e-12, "{c:?}");
}

/// On seeded random tracks the exact minimum is never above the minimum sampled every 1 ms,
/// and no more than the relative speed times half a millisecond below it; the distance at
/// the reported time is the reported distance.
#[test]
fn exact_minimum_brackets_dense_sampling() {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..40 {
        let mut make = |t0: f64| {
            let mut t = t0;
            let mut pts = Vec::new();
            for _ in 0..6 {
                pts.push((
                    t,
                    v3(40.0 * next() - 20.0, 40.0 * next() - 20.0, 10.0 * next()),
                ));
                t += 0.5 + 2.0 * next();
            }
            pts
        };
        let (pa, pb) = (make(0.0), make(1.0));
        let (a, b) = (track(&pa), track(&pb));
        let c = closest_approach(&a, &b);
        let speed = |p: &[(f64, Vector3<f64>)]| {
            p.windows(2)
                .map(|w| (w[1].1 - w[0].1).norm() / (w[1].0 - w[0].0))
                .fold(0.0, f64::max)
        };
        let bound = (speed(&pa) + speed(&pb)) * 0.5e-3;
        let mut sampled = f64::INFINITY;
        let mut t = -1.0;
        while t < 20.0 {
            sampled = sampled.min((a.at(t) - b.at(t)).norm());
            t += 1e-3;
        }
        assert!(c.distance <= sampled + 1e-9, "{} > {sampled}", c.distance);
        assert!(
            c.distance >= sampled - bound - 1e-9,
            "{} < {sampled} - {bound}",
            c.distance
        );
        assert!(((a.at(c.t) - b.at(c.t)).norm() - c.distance).abs() < 1e-9);
    }
}

/// A UAV that stops short of its target next to another is in a deadlock with it; one that
/// keeps going, or one stopped far from every other, is not.
#[test]
fn deadlock_names_the_blocker() {
    let target = v3(100.0, 0.0, 0.0);
    let stuck = track(&[
        (0.0, v3(0.0, 0.0, 0.0)),
        (20.0, v3(40.0, 0.0, 0.0)),
        (60.0, v3(40.2, 0.0, 0.0)),
    ]);
    let far = Track::still(v3(-500.0, 0.0, 0.0));
    let blocker = Track::still(v3(45.0, 0.0, 0.0));
    let d = deadlock(
        &[far.clone(), stuck.clone(), blocker],
        1,
        &target,
        30.0,
        1.0,
        10.0,
    )
    .expect("a deadlock");
    assert_eq!((d.uav, d.blocker), (1, 2));
    assert!((d.t - 60.0).abs() < 1e-12);
    assert!(deadlock(&[far.clone(), stuck], 1, &target, 30.0, 1.0, 10.0).is_none());
    let going = track(&[(0.0, v3(0.0, 0.0, 0.0)), (60.0, v3(99.5, 0.0, 0.0))]);
    let near = Track::still(v3(50.0, 3.0, 0.0));
    assert!(deadlock(&[going, near], 0, &target, 30.0, 1.0, 10.0).is_none());
}

/// `n` UAVs on a circle of radius 100 m at 50 m height, each flying to the opposite point.
fn antipodal(n: usize) -> Vec<Agent> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let p = v3(100.0 * a.cos(), 100.0 * a.sin(), 50.0);
            Agent {
                start: p,
                target: v3(-p.x, -p.y, 50.0),
                settings: Settings::default(),
                mass: 1.0,
            }
        })
        .collect()
}

fn open_field() -> Field {
    Field::new(FieldParams::default(), v3(0.0, 0.0, 50.0), Vec::new(), None).expect("field")
}

/// The antipodal swap of 8: every UAV arrives, the exact minimum separation over continuous
/// time is at least the separation, and the plan is the same with 1 or 4 checking threads.
#[test]
fn antipodal_swap_of_8_keeps_the_separation() {
    let agents = antipodal(8);
    let settings = SwarmSettings::new(2.0);
    let plan = plan_priority(&open_field(), &agents, &settings).expect("plans");
    for (i, o) in plan.outcomes.iter().enumerate() {
        assert!(o.arrived, "uav {i}: {} ({})", o.plan.status, o.plan.reason);
    }
    let closest = plan.closest.expect("pairs");
    assert!(closest.approach.distance >= 2.0, "{closest:?}");
    let again = plan_priority(
        &open_field(),
        &agents,
        &SwarmSettings {
            threads: 4,
            ..settings
        },
    )
    .expect("plans");
    let tracks = |p: &planner::swarm::SwarmPlan| -> Vec<Track> {
        p.outcomes.iter().map(|o| o.track.clone()).collect()
    };
    assert_eq!(tracks(&plan), tracks(&again));
    assert_eq!(plan.approaches, again.approaches);
    let recomputed = min_separation(&pair_approaches(&tracks(&plan), 3)).expect("pairs");
    assert_eq!(recomputed, closest);
}

/// The antipodal swaps of 16 and 32: every UAV arrives and the exact minimum separation is at
/// least the separation.
#[test]
fn antipodal_swaps_of_16_and_32_keep_the_separation() {
    for n in [16, 32] {
        let plan =
            plan_priority(&open_field(), &antipodal(n), &SwarmSettings::new(2.0)).expect("plans");
        let late: Vec<f64> = plan.outcomes.iter().map(|o| o.delay_s).collect();
        eprintln!(
            "{n}: arrived {} in {:.0} ms, closest {:?}, delays {late:?}, reorders {}",
            plan.arrived(),
            plan.plan_ms,
            plan.closest,
            plan.reorders.len()
        );
        for (i, o) in plan.outcomes.iter().enumerate() {
            assert!(
                o.arrived,
                "{n}: uav {i}: {} ({})",
                o.plan.status, o.plan.reason
            );
        }
        let closest = plan.closest.expect("pairs");
        assert!(closest.approach.distance >= 2.0, "{n}: {closest:?}");
    }
}

/// Two UAVs swapping places head-on on one line (the swap of 2): the earlier one's ball
/// repels the later one along the line itself, so no hold and no detour clears it; the
/// right-hand rule plans it by the right of the line. Both arrive, apart, the later one to the
/// right of its heading at the middle of the swap.
#[test]
fn a_head_on_swap_is_broken_by_the_right_hand_rule() {
    let agents = antipodal(2);
    let plan = plan_priority(&open_field(), &agents, &SwarmSettings::new(2.0)).expect("plans");
    for (i, o) in plan.outcomes.iter().enumerate() {
        assert!(o.arrived, "uav {i}: {} ({})", o.plan.status, o.plan.reason);
    }
    let closest = plan.closest.expect("a pair");
    assert!(closest.approach.distance >= 2.0, "{closest:?}");
    let later = plan.order[1];
    let o = &plan.outcomes[later];
    assert!(
        o.plan.reason.starts_with("by the right"),
        "{}",
        o.plan.reason
    );
    // The heading of the later UAV, and the side of it its path takes half-way.
    let a = &agents[later];
    let heading = a.target - a.start;
    let right = heading.cross(&Vector3::z()).normalize();
    let middle = (a.start + a.target) / 2.0;
    let widest = o
        .plan
        .samples
        .iter()
        .map(|s| (s.p - middle).dot(&right))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(widest > 5.0, "it passed {widest} m to the right");
}

/// The default order: longest first, and a UAV whose start lies on the target of the UAV just
/// placed right after it (the antipodal swap is planned pair by pair).
#[test]
fn the_order_puts_the_uav_landed_on_right_after_the_one_landing() {
    let mut agents = antipodal(8);
    // UAV 3 starts farther out and flies farthest: it comes first, then 7, whose start is its
    // target.
    agents[3].start.x *= 1.2;
    agents[3].start.y *= 1.2;
    let order = priority_order(&agents, &[], 2.0);
    assert_eq!(order[..2], [3, 7]);
    for pair in order.chunks(2) {
        let (i, j) = (pair[0], pair[1]);
        assert_eq!((i + 4) % 8, j, "{order:?}");
    }
    // A given order comes first, as given.
    assert_eq!(priority_order(&agents, &[5, 1], 2.0)[..2], [5, 1]);
}

/// Holding first ([`SwarmSettings::hold_first`], the default): a UAV planned with a later
/// start is one whose traditional rollout at its own start does not arrive clear of the
/// earlier UAVs, and at its delayed start that rollout does (both checked here against the
/// balls of the earlier tracks, exactly as the planner builds them); every UAV arrives
/// apart, and without holding first the same swap needs no delay at all but detours.
#[test]
fn a_uav_holds_at_its_start_only_where_its_traditional_rollout_is_blocked() {
    let agents = antipodal(16);
    let settings = SwarmSettings::new(2.0);
    let plan = plan_priority(&open_field(), &agents, &settings).expect("plans");
    assert_eq!(plan.arrived(), 16);
    assert!(plan.closest.expect("pairs").approach.distance >= 2.0);
    let clear = |i: usize, earlier: &[usize], delay: f64| {
        let others: Vec<&Track> = earlier.iter().map(|&o| &plan.outcomes[o].track).collect();
        let field = agent_field(
            &open_field(),
            &agents[i],
            &others,
            settings.separation,
            settings.repulsion,
        )
        .expect("field");
        let mut s = agents[i].settings.clone();
        s.start_time += delay;
        let p = planner::traditional::plan(&field, agents[i].start, &s).expect("plans");
        let track = Track::from_plan(&p, s.start_time, agents[i].start);
        p.status == planner::Status::Arrived
            && others
                .iter()
                .all(|o| closest_approach(&track, o).distance >= 2.0)
    };
    let mut held = 0;
    for (k, &i) in plan.order.iter().enumerate() {
        let delay = plan.outcomes[i].delay_s;
        if delay > 0.0 {
            held += 1;
            assert!(!clear(i, &plan.order[..k], 0.0), "uav {i} held for nothing");
            assert!(
                clear(i, &plan.order[..k], delay),
                "uav {i} held to no avail"
            );
        }
    }
    assert!(held > 0, "the swap of 16 holds some UAV");
    let off = plan_priority(
        &open_field(),
        &agents,
        &SwarmSettings {
            hold_first: false,
            ..settings
        },
    )
    .expect("plans");
    assert_eq!(off.arrived(), 16);
    assert!(off.outcomes.iter().all(|o| o.delay_s == 0.0));
}

/// Priority planning of the antipodal swap of 8, 32 and 128 UAVs, against the baseline of the
/// same UAVs each planned alone, in the same run; in every swap the UAVs that arrived must
/// keep the separation.
/// (BENCHMARKS.md's figures, "Many UAVs", come from `benches/swarm.rs`, which times the same
/// swaps.)
///
/// ```sh
/// cargo test --release -p planner --test it swarm::antipodal_benchmark -- --ignored --nocapture
/// ```
#[test]
#[ignore = "minutes at 128 UAVs: run on the release build"]
fn antipodal_benchmark() {
    println!(
        "| UAVs | arrived | least separation (m) | priority, all (ms) | per UAV (ms) | alone, all (ms) |"
    );
    println!("|---|---|---|---|---|---|");
    for n in [8, 32, 128] {
        let agents = antipodal(n);
        let settings = SwarmSettings::new(2.0);
        let clock = std::time::Instant::now();
        for a in &agents {
            plan_priority(&open_field(), std::slice::from_ref(a), &settings).expect("plans");
        }
        let alone = clock.elapsed().as_secs_f64() * 1e3;
        let plan = plan_priority(&open_field(), &agents, &settings).expect("plans");
        let least = plan.closest.expect("pairs").approach.distance;
        // Between UAVs that both arrived (one that did not is reported so, and may sit where
        // another passes: the swap of 128 leaves 8 so).
        let apart = plan.least_between_arrived();
        println!(
            "| {n} | {} | {least:.3} | {:.0} | {:.1} | {alone:.0} |",
            plan.arrived(),
            plan.plan_ms,
            plan.plan_ms / n as f64
        );
        assert!(apart >= 2.0, "{n}: {apart}");
    }
}
