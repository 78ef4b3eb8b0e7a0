//! Generated scenes (`scenes`) through the loader: every scene of every family loads, its
//! start and target are valid, and its certificate is proven clear at its stated clearance
//! on the loaded field by conservative advancement.

use std::path::PathBuf;

use apfplan::scenario::{self, Source};
use nalgebra::Vector3;
use scenes::{Family, GeneratedScene, generate};

/// Scenes per family.
const PER_FAMILY: u64 = 12;

fn load(g: &GeneratedScene) -> scenario::Scenario {
    scenario::from_source(Source {
        file: format!("{}.toml", g.name),
        dir: PathBuf::from("."),
        text: g.toml.clone(),
    })
    .unwrap_or_else(|e| panic!("{}: {e}\n{}", g.name, g.toml))
}

/// Whether `a -> b` is proven clear at `margin`, splitting it in halves (to depth 8) where a
/// proof does not fit `segment_is_clear`'s query budget.
pub(crate) fn proven(
    field: &apf_field::Field,
    a: Vector3<f64>,
    b: Vector3<f64>,
    margin: f64,
    depth: u32,
) -> bool {
    if field
        .segment_is_clear(&a, &b, margin, 0.05)
        .expect("finite segment")
    {
        return true;
    }
    let m = (a + b) / 2.0;
    depth > 0 && proven(field, a, m, margin, depth - 1) && proven(field, m, b, margin, depth - 1)
}

#[test]
fn every_generated_scene_loads_and_its_certificate_is_proven_clear() {
    for family in Family::ALL {
        for index in 0..PER_FAMILY {
            let g = generate(family, 2026, index);
            let sc = load(&g);
            sc.settings().validate().expect("settings validate");
            let pts: Vec<Vector3<f64>> = g
                .certificate
                .points
                .iter()
                .map(|p| Vector3::new(p[0], p[1], p[2]))
                .collect();
            assert_eq!(pts[0], sc.mission.start, "{}", g.name);
            assert_eq!(pts[pts.len() - 1], sc.mission.target, "{}", g.name);
            let field = sc.field();
            for p in &pts {
                assert!(sc.space.contains(p), "{}: {p:?} outside the space", g.name);
                let c = field.clearance(p).expect("a scene has obstacles or ground");
                assert!(
                    c.distance >= g.certificate.clearance,
                    "{}: {p:?} at {}",
                    g.name,
                    c.distance
                );
            }
            for w in pts.windows(2) {
                assert!(
                    proven(field, w[0], w[1], g.certificate.clearance, 8),
                    "{}: certificate segment {:?} -> {:?} not proven clear",
                    g.name,
                    w[0],
                    w[1]
                );
            }
        }
    }
}

/// The guided plans whose last leg ended 1.5-2.3 m short of the target while it was planned
/// with the automatic horizon alone (BENCHMARKS.md, "Generated scene families": the leg starts
/// at the last subgoal with the velocity of the leg before) arrive, inside the space, now that
/// such a leg is planned again with longer horizons.
#[test]
fn guided_last_legs_that_stopped_short_arrive() {
    for (family, index) in [(Family::Trap, 6), (Family::Mixed, 3)] {
        let g = generate(family, 2026, index);
        let sc = load(&g);
        let settings = sc.settings();
        let guide = planner::guide::GuideSettings {
            bounds: Some(apf_field::Bounds {
                min: sc.space.min,
                max: sc.space.max,
            }),
            ..planner::guide::GuideSettings::default()
        };
        let plan =
            planner::guided::plan(sc.field(), sc.mission.start, &settings, &guide).expect("valid");
        assert_eq!(
            plan.status,
            planner::Status::Arrived,
            "{}: {}",
            g.name,
            plan.reason
        );
        assert!(plan.metrics.final_distance_m <= settings.arrive_tolerance);
        assert!(plan.metrics.space_excursion_m <= 0.0, "{}", g.name);
        assert!(plan.metrics.min_clearance_m > 0.0, "{}", g.name);
    }
}
