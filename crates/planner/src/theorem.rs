//! The appendix theorem (docs/method.md section 7): bounded speed and acceleration, in discrete time.
//!
//! With `|sum_i F_c,i| <= C1`, `|F_y| <= C2`, `|u(k)| <= u_m` and
//! `v(k+1) = (1 - mu dt/m) v(k) + dt (F(k)/m + u(k))`:
//!
//! **Theorem.** If `mu dt <= m`, `|v(0)| <= V := (C1 + C2 + m u_m)/mu` and
//! `m u_m <= min(mu v_m - C1 - C2, m a_m - C1 - C2 - mu v_m)`, then for every `k`
//! `|v(k)| <= v_m` and `|a(k)| <= a_m`.
//!
//! The paper proves it in continuous time only; the discrete condition `mu dt <= m` is needed
//! (for `mu dt > m` the damping overshoots and the speed bound can fail).

use apf_field::{Bounds, Field, Repulsion, RepulsionLaw};

use crate::{ControlBound, Settings};

/// A bound `C1` of `|sum_i F_c,i|` over the whole space, tighter than `sum_i eps_i l_i`.
///
/// Obstacle `i` pushes only inside its bounding box grown by its `d0` (its *zone*); the ground
/// only below its highest point plus its `d0`. So `|sum F_c(p)|` is at most the sum of
/// `eps_i l_i` over the zones that contain `p`, and `C1` is the largest such sum over all
/// points: the maximum weighted depth of the zones, found exactly at any scene size. For
/// axis-aligned boxes that maximum is attained at a point whose every coordinate is some zone's
/// lower face (move any deepest point down each axis until it meets a lower face). So the
/// search runs zone by zone: at the lower x face of zone `i`, over the zones that hold that `x`
/// and meet zone `i`, clipped to zone `i`'s y-z rectangle, the deepest point of those
/// rectangles (again at lower faces). The ground's zone is one box among them, met only where
/// it meets a zone, not counted as meeting all. The work is `O(sum_i k_i^2 log k_i)` for
/// `k_i` zones meeting zone `i`: a few per zone in cities and forests. Without any obstacle
/// or ground it is 0.
///
/// Under the goal-aware law (docs/method.md 1.1) a zone's weight is
/// `eps l + n eps (1 + l (max(0, -d_t) + d0)) / d0`, `d_t` the signed distance of the target to
/// the obstacle: the scaled force `s F_c` is at most `eps l`, and the added term `U |grad s|`
/// acts only within `d0` of the target, where `|grad s| <= n / d0` and the depth is at most
/// the target's depth plus `d0` (the distance is 1-Lipschitz), so `U <= eps (1 + l depth)` is
/// bounded there too.
pub fn repulsion_bound(field: &Field) -> f64 {
    arrangement_depth(&zones(field))
}

/// Each obstacle's (and the ground's) zone and its largest force `eps l`.
fn zones(field: &Field) -> Vec<(Bounds, f64)> {
    let target = field.target();
    // The largest force of one repulsion under the field's law, the target at signed
    // distance `d_t` from its obstacle.
    let weight = |r: &Repulsion, d_t: f64| match field.repulsion_law() {
        RepulsionLaw::Paper => r.max_force(),
        RepulsionLaw::GoalAware { power } => {
            let d0 = r.safety_distance;
            let u_max = r.epsilon * (1.0 + r.decay * ((-d_t).max(0.0) + d0));
            r.max_force() + power * u_max / d0
        }
    };
    let mut zones: Vec<(Bounds, f64)> = field
        .obstacles()
        .iter()
        .map(|o| {
            let r = o.repulsion();
            let d_t = o.proximity(&target).signed_distance;
            (o.bounds().inflated(r.safety_distance), weight(r, d_t))
        })
        .collect();
    if let Some(g) = field.ground() {
        let r = g.repulsion();
        let d_t = g.proximity(&target).signed_distance;
        let top = match g.bounds() {
            Some(b) => b.max.z,
            None => field.ground_height(0.0, 0.0).unwrap_or(0.0),
        } + r.safety_distance;
        let big = f64::INFINITY;
        zones.push((
            Bounds {
                min: nalgebra::Vector3::new(-big, -big, -big),
                max: nalgebra::Vector3::new(big, big, top),
            },
            weight(r, d_t),
        ));
    }
    zones
}

/// A y-z rectangle `[y0, y1] x [z0, z1]` and its weight.
type Rect = (f64, f64, f64, f64, f64);

/// The largest total weight of the rectangles holding one point: at each candidate `y` (the
/// lower faces, and below every finite face for the rectangles unbounded below) a sweep along
/// `z`, `O(k^2 log k)` for `k` rectangles.
fn depth_2d(rects: &[Rect]) -> f64 {
    let faces = |lower: fn(&Rect) -> f64, upper: fn(&Rect) -> f64| -> Vec<f64> {
        let mut c: Vec<f64> = rects.iter().map(lower).filter(|x| x.is_finite()).collect();
        // Below every finite face, lower or upper: inside exactly the rectangles unbounded
        // below.
        let lowest = rects
            .iter()
            .map(upper)
            .chain(c.iter().copied())
            .filter(|x| x.is_finite())
            .fold(f64::INFINITY, f64::min);
        c.push(if lowest.is_finite() {
            lowest - 1.0
        } else {
            0.0
        });
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let mut best = 0.0_f64;
    let mut events: Vec<(f64, bool, f64)> = Vec::with_capacity(2 * rects.len());
    for y in faces(|r| r.0, |r| r.1) {
        // Along z at this y: the deepest point of closed intervals, by a sweep (an interval
        // opens before one closes at the same z; the weights are >= 0).
        events.clear();
        for r in rects.iter().filter(|r| r.0 <= y && y <= r.1 && r.2 <= r.3) {
            events.push((r.2, false, r.4));
            events.push((r.3, true, r.4));
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut depth = 0.0_f64;
        for &(_, closes, w) in &events {
            if closes {
                depth -= w;
            } else {
                depth += w;
                best = best.max(depth);
            }
        }
    }
    best
}

/// The exact maximum weighted depth of the zones (see [`repulsion_bound`]): a deepest point
/// moved down in x lies on the lower x face of a zone `i` holding it, so it is found among the
/// zones holding that face's `x` and meeting zone `i`, clipped to zone `i`'s rectangle. Points
/// below every finite lower x face lie only in zones unbounded below in x (the ground's):
/// their rectangles are searched together, unclipped (an upper bound of their depth there).
fn arrangement_depth(zones: &[(Bounds, f64)]) -> f64 {
    let unbounded: Vec<Rect> = zones
        .iter()
        .filter(|(b, _)| b.min.x == f64::NEG_INFINITY)
        .map(|(b, f)| (b.min.y, b.max.y, b.min.z, b.max.z, *f))
        .collect();
    let mut best = depth_2d(&unbounded);
    let mut rects: Vec<Rect> = Vec::new();
    for (bi, _) in zones.iter().filter(|(b, _)| b.min.x.is_finite()) {
        let x = bi.min.x;
        rects.clear();
        rects.extend(
            zones
                .iter()
                .filter(|(b, _)| {
                    b.min.x <= x
                        && x <= b.max.x
                        && b.min.y <= bi.max.y
                        && bi.min.y <= b.max.y
                        && b.min.z <= bi.max.z
                        && bi.min.z <= b.max.z
                })
                .map(|(b, f)| {
                    (
                        b.min.y.max(bi.min.y),
                        b.max.y.min(bi.max.y),
                        b.min.z.max(bi.min.z),
                        b.max.z.min(bi.max.z),
                        *f,
                    )
                }),
        );
        best = best.max(depth_2d(&rects));
    }
    best
}

/// The theorem for a field and the planner's settings: `C1` from [`repulsion_bound`],
/// `C2 = k_a`, `u_m` the bound on `|u|` that the settings enforce (`u_max` for the ball,
/// `sqrt(3) u_max` for the box and the paper's clip), `v_m`, `a_m`, `dt` and `|v(0)|` from
/// the settings. Its `largest_u_max` is in the units of `Settings::u_max` (per component for
/// the box readings), so it can be written into a scenario as it is. A field with the
/// velocity-aware repulsion is never `guaranteed`: `C1` bounds the paper's repulsion only.
pub fn theorem_for(field: &Field, settings: &Settings) -> TheoremReport {
    let params = field.params();
    let u_norm = match settings.control_bound {
        ControlBound::Ball => settings.u_max,
        ControlBound::Box | ControlBound::PaperClip => 3f64.sqrt() * settings.u_max,
    };
    let mut report = appendix_theorem(TheoremInput {
        mass: params.mass,
        damping: params.damping,
        c1: repulsion_bound(field),
        c2: params.attraction_gain,
        u_max: u_norm,
        v_max: settings.v_max,
        a_max: settings.a_max,
        dt: settings.dt,
        initial_speed: settings.start_velocity.norm(),
    });
    // Reported in the units of `Settings::u_max`: per component for the box readings.
    if settings.control_bound != ControlBound::Ball {
        report.largest_u_max /= 3f64.sqrt();
    }
    // The velocity-aware repulsion grows with the approach speed: `C1` does not bound it, so
    // nothing is guaranteed (docs/method.md 13.5).
    if field.velocity_repulsion().is_some() {
        report.guaranteed = false;
    }
    report
}

/// What the theorem is evaluated on. Units: kg, N s/m, N, m/s^2, m/s, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TheoremInput {
    /// Mass `m`, kg.
    pub mass: f64,
    /// Damping `mu`, N s/m.
    pub damping: f64,
    /// Bound `C1` on the total repulsion `|sum_i F_c,i|`, N.
    pub c1: f64,
    /// Bound `C2` on the attraction `|F_y|` (`= k_a`), N.
    pub c2: f64,
    /// Bound on the applied additional control `|u(k)|`, m/s^2 (for a box bound of half-width
    /// `b` per component this is `sqrt(3) b`).
    pub u_max: f64,
    /// Speed bound to guarantee, `v_m`, m/s.
    pub v_max: f64,
    /// Acceleration bound to guarantee, `a_m`, m/s^2.
    pub a_max: f64,
    /// Time step `dt`, s.
    pub dt: f64,
    /// Initial speed `|v(0)|`, m/s.
    pub initial_speed: f64,
}

/// The theorem's figures for one input.
#[allow(
    clippy::struct_excessive_bools,
    reason = "each flag is one hypothesis of the theorem, reported on its own"
)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TheoremReport {
    /// The input it was evaluated on.
    pub input: TheoremInput,
    /// The discrete-time condition `mu dt <= m` holds.
    pub discrete_condition: bool,
    /// `V = (C1 + C2 + m u_m)/mu`: the invariant speed bound, m/s.
    pub speed_bound: f64,
    /// `(C1 + C2 + mu V)/m + u_m`: the acceleration bound that follows from `V`, m/s^2.
    pub accel_bound: f64,
    /// `|v(0)| <= V`.
    pub initial_speed_ok: bool,
    /// `m u_m <= mu v_m - C1 - C2` (so `V <= v_m`).
    pub speed_condition: bool,
    /// `m u_m <= m a_m - C1 - C2 - mu v_m`.
    pub accel_condition: bool,
    /// The largest `u_m` meeting both inequalities,
    /// `min(mu v_m - C1 - C2, m a_m - C1 - C2 - mu v_m) / m`; negative when no `u_m >= 0` does.
    pub largest_u_max: f64,
    /// Every hypothesis holds, so `|v(k)| <= v_m` and `|a(k)| <= a_m` for every `k`.
    pub guaranteed: bool,
}

/// Evaluates the appendix theorem. Pure arithmetic: non-finite or non-positive mass or damping
/// give `guaranteed = false` (the caller validates its input).
pub fn appendix_theorem(input: TheoremInput) -> TheoremReport {
    let TheoremInput {
        mass: m,
        damping: mu,
        c1,
        c2,
        u_max,
        v_max,
        a_max,
        dt,
        initial_speed,
    } = input;
    let discrete_condition = mu > 0.0 && dt > 0.0 && mu * dt <= m;
    let speed_bound = (c1 + c2 + m * u_max) / mu;
    let accel_bound = (c1 + c2 + mu * speed_bound) / m + u_max;
    let speed_margin = mu * v_max - c1 - c2;
    let accel_margin = m * a_max - c1 - c2 - mu * v_max;
    let speed_condition = m * u_max <= speed_margin;
    let accel_condition = m * u_max <= accel_margin;
    let initial_speed_ok = initial_speed <= speed_bound;
    let largest_u_max = speed_margin.min(accel_margin) / m;
    let finite = [m, mu, c1, c2, u_max, v_max, a_max, dt, initial_speed]
        .iter()
        .all(|x| x.is_finite())
        && m > 0.0;
    TheoremReport {
        input,
        discrete_condition,
        speed_bound,
        accel_bound,
        initial_speed_ok,
        speed_condition,
        accel_condition,
        largest_u_max,
        guaranteed: finite
            && discrete_condition
            && speed_condition
            && accel_condition
            && initial_speed_ok
            && u_max >= 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brute-force reference: every candidate point whose coordinates are lower faces
    /// (`O(M^4)`).
    /// The largest total weight of the zones holding one point, over candidate points whose
    /// coordinates are zones' lower corners (an infinite lower corner stands for "anywhere below
    /// every other face").
    fn brute_force_depth(zones: &[(Bounds, f64)]) -> f64 {
        let axis = |i: usize| -> Vec<f64> {
            let mut c: Vec<f64> = zones
                .iter()
                .map(|(b, _)| b.min[i])
                .filter(|x| x.is_finite())
                .collect();
            // A point below every finite face (for the unbounded ground zone).
            let lowest = zones
                .iter()
                .map(|(b, _)| b.max[i])
                .chain(c.iter().copied())
                .filter(|x| x.is_finite())
                .fold(f64::INFINITY, f64::min);
            c.push(if lowest.is_finite() {
                lowest - 1.0
            } else {
                0.0
            });
            c.sort_by(f64::total_cmp);
            c.dedup();
            c
        };
        let (xs, ys, zs) = (axis(0), axis(1), axis(2));
        let mut best = 0.0_f64;
        for &x in &xs {
            for &y in &ys {
                for &z in &zs {
                    let depth: f64 = zones
                        .iter()
                        .filter(|(b, _)| {
                            b.min.x <= x
                                && x <= b.max.x
                                && b.min.y <= y
                                && y <= b.max.y
                                && b.min.z <= z
                                && z <= b.max.z
                        })
                        .map(|(_, f)| f)
                        .sum();
                    best = best.max(depth);
                }
            }
        }
        best
    }

    fn zone(min: [f64; 3], max: [f64; 3], f: f64) -> (Bounds, f64) {
        (
            Bounds {
                min: nalgebra::Vector3::from(min),
                max: nalgebra::Vector3::from(max),
            },
            f,
        )
    }

    /// The ground's zone: everything below `top`.
    fn ground(top: f64, f: f64) -> (Bounds, f64) {
        let big = f64::INFINITY;
        zone([-big, -big, -big], [big, big, top], f)
    }

    /// The weight of the zones holding `p`.
    fn depth_at(zones: &[(Bounds, f64)], p: &nalgebra::Vector3<f64>) -> f64 {
        zones
            .iter()
            .filter(|(b, _)| (0..3).all(|i| b.min[i] <= p[i] && p[i] <= b.max[i]))
            .map(|(_, f)| f)
            .sum()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// On small random scenes (with and without a ground) the sweep equals the brute force.
        #[test]
        fn arrangement_depth_equals_the_brute_force(
            boxes in proptest::collection::vec(
                ((0.0..100.0f64, 0.0..100.0f64, 0.0..60.0f64), (1.0..40.0f64, 1.0..40.0f64, 1.0..40.0f64), 0.1..5.0f64),
                0..12,
            ),
            top in proptest::option::of(0.0..50.0f64),
        ) {
            let mut zones: Vec<(Bounds, f64)> = boxes
                .iter()
                .map(|&((x, y, z), (w, d, h), f)| zone([x, y, z], [x + w, y + d, z + h], f))
                .collect();
            if let Some(top) = top {
                zones.push(ground(top, 2.0));
            }
            let exact = brute_force_depth(&zones);
            proptest::prop_assert!((arrangement_depth(&zones) - exact).abs() <= 1e-9 * (1.0 + exact));
        }
    }

    /// A deterministic generator for the large scenes.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// A lower bound of the deepest overlap: the depth at every zone's centre, every pairwise
    /// intersection's centre and random points, all real points.
    fn sampled_depth(zones: &[(Bounds, f64)], rng: &mut Lcg) -> f64 {
        let finite: Vec<&Bounds> = zones
            .iter()
            .map(|(b, _)| b)
            .filter(|b| b.min.x.is_finite())
            .collect();
        let clamp = |x: f64| x.clamp(-1e4, 1e4);
        let centre = |lo: &nalgebra::Vector3<f64>, hi: &nalgebra::Vector3<f64>| {
            nalgebra::Vector3::new(
                0.5 * (clamp(lo.x) + clamp(hi.x)),
                0.5 * (clamp(lo.y) + clamp(hi.y)),
                0.5 * (clamp(lo.z) + clamp(hi.z)),
            )
        };
        let mut best = 0.0_f64;
        for a in &finite {
            best = best.max(depth_at(zones, &centre(&a.min, &a.max)));
            for b in &finite {
                let lo = a.min.sup(&b.min);
                let hi = a.max.inf(&b.max);
                if (0..3).all(|i| lo[i] <= hi[i]) {
                    // The intersection's centre, and its bottom (where the ground reaches).
                    let c = centre(&lo, &hi);
                    best = best.max(depth_at(zones, &c));
                    best = best.max(depth_at(zones, &nalgebra::Vector3::new(c.x, c.y, lo.z)));
                }
            }
        }
        for _ in 0..20_000 {
            let p = nalgebra::Vector3::new(
                rng.range(-50.0, 1050.0),
                rng.range(-50.0, 1050.0),
                rng.range(0.0, 120.0),
            );
            best = best.max(depth_at(zones, &p));
        }
        best
    }

    /// 500 buildings (a city: blocks 8-40 m wide, 10-80 m tall) and 500 trees (a forest:
    /// 2-5 m wide, 5-25 m tall) on 1 km^2, each grown by d0 = 30 m, with a ground zone up to
    /// 15 m: the sweep is an upper bound of, and within 2x of, the sampled deepest overlap.
    #[test]
    fn c1_is_within_twice_the_deepest_overlap_on_500_obstacles() {
        let mut rng = Lcg(0x5EED);
        for (name, width, height) in [
            ("city", (8.0, 40.0), (10.0, 80.0)),
            ("forest", (2.0, 5.0), (5.0, 25.0)),
        ] {
            let mut zones: Vec<(Bounds, f64)> = (0..500)
                .map(|_| {
                    let (x, y) = (rng.range(0.0, 1000.0), rng.range(0.0, 1000.0));
                    let w = 0.5 * rng.range(width.0, width.1);
                    let h = rng.range(height.0, height.1);
                    zone(
                        [x - w - 30.0, y - w - 30.0, -30.0],
                        [x + w + 30.0, y + w + 30.0, h + 30.0],
                        3.0,
                    )
                })
                .collect();
            zones.push(ground(15.0, 2.0));
            let c1 = arrangement_depth(&zones);
            let sampled = sampled_depth(&zones, &mut rng);
            assert!(sampled <= c1 + 1e-9, "{name}: sampled {sampled} > C1 {c1}");
            assert!(c1 <= 2.0 * sampled, "{name}: C1 {c1} vs sampled {sampled}");
            // Far below the plain sum of every zone's weight.
            let total: f64 = zones.iter().map(|(_, f)| f).sum();
            assert!(c1 < 0.1 * total, "{name}: C1 {c1} of {total}");
        }
    }

    fn input() -> TheoremInput {
        TheoremInput {
            mass: 1.0,
            damping: 0.2,
            c1: 3.0,
            c2: 1.0,
            u_max: 0.1,
            v_max: 30.0,
            a_max: 12.0,
            dt: 1.0,
            initial_speed: 0.0,
        }
    }

    #[test]
    fn figures_match_the_formulas() {
        let r = appendix_theorem(input());
        // V = (3 + 1 + 0.1) / 0.2 = 20.5; a = (4 + 0.2 * 20.5)/1 + 0.1 = 8.2.
        assert!((r.speed_bound - 20.5).abs() < 1e-12);
        assert!((r.accel_bound - 8.2).abs() < 1e-12);
        // min(0.2*30 - 4, 12 - 4 - 6) = min(2, 2) = 2.
        assert!((r.largest_u_max - 2.0).abs() < 1e-12);
        assert!(r.guaranteed);
    }

    #[test]
    fn each_hypothesis_is_needed() {
        let mut i = input();
        i.dt = 6.0; // mu dt = 1.2 > m
        assert!(!appendix_theorem(i).guaranteed);
        let mut i = input();
        i.u_max = 2.5; // above the largest admissible 2.0
        assert!(!appendix_theorem(i).guaranteed);
        let mut i = input();
        i.initial_speed = 21.0; // above V = 20.5
        assert!(!appendix_theorem(i).guaranteed);
        let mut i = input();
        i.a_max = 9.0; // accel margin 9 - 4 - 6 < 0
        let r = appendix_theorem(i);
        assert!(!r.accel_condition && !r.guaranteed && r.largest_u_max < 0.0);
    }
}
