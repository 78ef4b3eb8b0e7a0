//! The search over the horizon `n` (docs/method.md section 10.4), and resampling a trajectory to
//! another horizon.

use nalgebra::{Vector3, Vector6};

use super::engine::Engine;
use super::iterate::{Budget, Trial, better};
use super::{SEARCH_ITERATIONS, SEARCH_ROUNDS, WIDE_SEARCH_ROUNDS};

impl Engine<'_, '_> {
    /// Searches the horizon around the trial's `n` (see the module doc): rounds of two
    /// horizons (evaluated at once, on two threads), `n0 + delta` and `n0 + 2 delta` first
    /// from an arriving trial, then `n_b ± delta` around the best `n_b` so far, `delta` halved
    /// after a round that found nothing better. From an arriving trial `delta` goes from
    /// `n0/20` to `n0/40` in `SEARCH_ROUNDS` rounds; from one that does not arrive the search
    /// looks wider, from `n0/10` to `n0/80` in `WIDE_SEARCH_ROUNDS`.
    pub(super) fn search_horizon(&mut self, best: Trial) -> Trial {
        let n0 = best.u.len();
        let lo = (n0 * 3 / 4).max(1);
        let hi = (n0 * 5 / 4).min(self.settings.max_steps).max(n0);
        let arrived = best.arrived();
        let (first, last, rounds) = if arrived {
            (20, 40, SEARCH_ROUNDS)
        } else {
            (10, 80, WIDE_SEARCH_ROUNDS)
        };
        let mut best = best;
        let mut delta = (n0 / first).max(1);
        let min_delta = (n0 / last).max(1);
        let mut tried = vec![n0];
        let mut round = 0;
        while round < rounds {
            let nb = best.u.len();
            // From an arriving plan at its natural horizon (near cruise speed) only slower
            // plans can be cheaper: the first round looks up twice.
            let pattern = if round == 0 && arrived {
                [nb + delta, nb + 2 * delta]
            } else {
                [nb + delta, nb.saturating_sub(delta)]
            };
            let probes: Vec<usize> = pattern
                .into_iter()
                .filter(|n| (lo..=hi).contains(n) && !tried.contains(n))
                .collect();
            let mut moved = false;
            if !probes.is_empty() {
                round += 1;
                tried.extend(&probes);
                self.stats.horizons_tried += probes.len();
                let from = &best;
                let trials = self.map_parallel(probes, |engine, n| {
                    let xbar = resample(&from.x, n);
                    let ubar = resample3(&from.u, n);
                    let warm = from.lq.as_ref().map(|w| w.resampled(n));
                    let budget = Budget::Arrive(SEARCH_ITERATIONS);
                    engine.iterate(&xbar, Some(&ubar), n, None, warm, budget)
                });
                for trial in trials.into_iter().flatten() {
                    if trial.arrived() && better(&trial, Some(&best)) {
                        best = trial;
                        moved = true;
                    }
                }
            }
            // A step that helped is tried again; one that did not (or found every horizon
            // tried already) is halved.
            if !moved {
                if delta <= min_delta {
                    break;
                }
                delta = (delta / 2).max(min_delta);
            }
        }
        best
    }
}

/// Resamples `n0 + 1` states to `n + 1` by linear interpolation in time.
pub(super) fn resample(x: &[Vector6<f64>], n: usize) -> Vec<Vector6<f64>> {
    let n0 = x.len() - 1;
    (0..=n)
        .map(|k| {
            if n0 == 0 {
                return x[0];
            }
            // Integer division gives the sample at or before t = k n0 / n.
            let i = (k * n0 / n).min(n0 - 1);
            let f = (k * n0) as f64 / n as f64 - i as f64;
            x[i] * (1.0 - f) + x[i + 1] * f
        })
        .collect()
}

/// Resamples `n0` controls to `n` (nearest earlier sample).
pub(super) fn resample3(u: &[Vector3<f64>], n: usize) -> Vec<Vector3<f64>> {
    let n0 = u.len();
    (0..n).map(|k| u[(k * n0 / n).min(n0 - 1)]).collect()
}
