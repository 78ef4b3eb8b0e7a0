//! Generated swarms (`scenes::swarm`): every scene loads, and over 50 of them priority
//! planning keeps the separation between every two UAVs that arrived (zero violations over
//! continuous time); the arrival rate and the makespan against the single flights are
//! printed for BENCHMARKS.md:
//!
//! ```sh
//! cargo test --release -p apfplan --test it swarm_scenes -- --ignored --nocapture
//! ```

use apfplan::scenario::{Scenario, Source, from_source};
use planner::swarm::{Agent, SwarmSettings, plan_priority};
use scenes::swarm::{SwarmKind, generate};

fn load(toml: &str, name: &str) -> Scenario {
    from_source(Source {
        file: format!("{name}.toml"),
        dir: ".".into(),
        text: toml.into(),
    })
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The agents of a loaded swarm (as `apfplan plan` maps them).
fn agents(sc: &Scenario) -> Vec<Agent> {
    let swarm = sc.swarm.as_ref().expect("a swarm");
    swarm
        .uavs
        .iter()
        .enumerate()
        .map(|(i, u)| Agent {
            start: u.mission.start,
            target: u.mission.target,
            settings: sc.uav_settings(i).expect("a uav"),
            mass: u.vehicle.mass,
        })
        .collect()
}

#[test]
fn generated_swarms_load_and_are_the_same_bytes_each_time() {
    for kind in SwarmKind::ALL {
        for index in 0..6 {
            let g = generate(kind, 7, index);
            assert_eq!(g, generate(kind, 7, index));
            assert!((4..=64).contains(&g.uavs), "{}: {}", g.name, g.uavs);
            let sc = load(&g.toml, &g.name);
            assert_eq!(sc.swarm.expect("a swarm").uavs.len(), g.uavs);
        }
    }
}

/// What one scene gave.
struct Outcome {
    uavs: usize,
    arrived: usize,
    violations: usize,
    makespan: f64,
    single_sum: f64,
    single_max: f64,
    plan_ms: f64,
}

fn plan_scene(kind: SwarmKind, index: u64) -> Outcome {
    let g = generate(kind, 2026, index);
    let sc = load(&g.toml, &g.name);
    let swarm = sc.swarm.as_ref().expect("a swarm");
    let agents = agents(&sc);
    let settings = SwarmSettings {
        repulsion: apf_field::Repulsion {
            epsilon: swarm.repulsion.epsilon,
            decay: swarm.repulsion.decay,
            safety_distance: swarm.repulsion.safety_distance,
        },
        ..SwarmSettings::new(swarm.separation)
    };
    let plan = plan_priority(sc.field(), &agents, &settings).expect("plans");
    let violations = plan
        .approaches
        .iter()
        .filter(|p| {
            plan.outcomes[p.pair.0].arrived
                && plan.outcomes[p.pair.1].arrived
                && p.approach.distance < swarm.separation
        })
        .count();
    let singles: Vec<f64> = agents
        .iter()
        .map(|a| {
            let alone =
                plan_priority(sc.field(), std::slice::from_ref(a), &settings).expect("plans");
            alone.outcomes[0].track.end_time() - a.settings.start_time
        })
        .collect();
    let start = agents
        .iter()
        .map(|a| a.settings.start_time)
        .fold(f64::INFINITY, f64::min);
    let end = plan
        .outcomes
        .iter()
        .map(|o| o.track.end_time())
        .fold(0.0, f64::max);
    Outcome {
        uavs: agents.len(),
        arrived: plan.arrived(),
        violations,
        makespan: end - start,
        single_sum: singles.iter().sum(),
        single_max: singles.iter().copied().fold(0.0, f64::max),
        plan_ms: plan.plan_ms,
    }
}

#[test]
#[ignore = "fifty swarms of 4 to 64 UAVs: run on the release build (module doc)"]
fn fifty_generated_swarms_keep_the_separation() {
    for kind in SwarmKind::ALL {
        let outcomes: Vec<Outcome> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..25u64)
                .map(|i| s.spawn(move || plan_scene(kind, i)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("no panic"))
                .collect()
        });
        let uavs: usize = outcomes.iter().map(|o| o.uavs).sum();
        let arrived: usize = outcomes.iter().map(|o| o.arrived).sum();
        let violations: usize = outcomes.iter().map(|o| o.violations).sum();
        let ratio_sum: f64 = outcomes
            .iter()
            .map(|o| o.makespan / o.single_sum)
            .sum::<f64>()
            / outcomes.len() as f64;
        let ratio_max: f64 = outcomes
            .iter()
            .map(|o| o.makespan / o.single_max)
            .sum::<f64>()
            / outcomes.len() as f64;
        let ms: f64 = outcomes.iter().map(|o| o.plan_ms).sum::<f64>() / uavs as f64;
        println!(
            "| {} | 25 | {uavs} | {arrived} ({:.1} %) | {violations} | {ratio_max:.2} | \
             {ratio_sum:.3} | {ms:.0} |",
            kind.name(),
            100.0 * arrived as f64 / uavs as f64
        );
        assert_eq!(violations, 0, "{}", kind.name());
    }
}
