//! Finishing the chosen plan: the last iterations at the tight LQ tolerance, the samples of
//! the plan, and the reason of one that does not arrive.

use nalgebra::{Vector3, Vector6};

use super::LQ_TOLERANCE;
use super::engine::Engine;
use super::iterate::{Budget, Trial, better};
use crate::metrics;
use crate::model::step;
use crate::result::{Method, Plan, Sample, Status};
use crate::traditional::final_sample;

impl Engine<'_, '_> {
    /// Finishes a trial with the full number of re-linearisations, keeping it if nothing
    /// better comes of it.
    pub(super) fn polish(&mut self, best: Trial) -> Trial {
        self.set_lq_tolerance(LQ_TOLERANCE);
        let (x, u, n) = (best.x.clone(), best.u.clone(), best.u.len());
        let warm = best.lq.clone();
        let start = best.clone();
        let max = self.settings.max_iterations;
        match self.iterate(&x, Some(&u), n, Some(start), warm, Budget::Converge(max)) {
            Some(trial) if better(&trial, Some(&best)) => trial,
            _ => best,
        }
    }

    /// Turns the trial into samples (ending at the first arrival) and a plan.
    pub(super) fn finish(&mut self, trial: &Trial, status: Status, reason: String) -> Plan {
        let settings = self.settings;
        let target = self.model.target();
        let dt = settings.dt;
        let split = |x: &Vector6<f64>| -> (Vector3<f64>, Vector3<f64>) {
            (x.fixed_rows::<3>(0) + target, x.fixed_rows::<3>(3).into())
        };
        // Applied steps 0..last, then the final state: at the arrival's closest approach, or
        // at the end of the horizon.
        let arrival = trial.arrival.filter(|_| status == Status::Arrived);
        let mut status = status;
        let mut tail_reason = None;
        let stop = arrival.filter(|&(k, tau)| {
            let (p, v) = split(&trial.x[k]);
            !self.settings.stops_at(&step(p, v, trial.a[k], tau * dt).1)
        });
        let (last, end, tail) = if let Some((k, _)) = stop {
            // Arrived at speed with `v(n) = 0` asked: the whole arriving step (clear, as the
            // rollout checked every step), then the braking tail (`settle.rs`).
            let (p, v) = split(&trial.x[k + 1]);
            let t = super::settle::brake(self.model, settings, k + 1, p, v);
            status = t.status;
            tail_reason = Some(t.reason);
            let mut samples = t.samples;
            let end = samples.pop().expect("a tail ends in a final sample");
            (k + 1, end, samples)
        } else if let Some((k, tau)) = arrival {
            let (p, v) = split(&trial.x[k]);
            let (pe, ve) = step(p, v, trial.a[k], tau * dt);
            (
                k + 1,
                final_sample(k + 1, (k as f64 + tau) * dt, pe, ve),
                Vec::new(),
            )
        } else {
            let n = trial.u.len();
            let (p, v) = split(&trial.x[n]);
            (n, final_sample(n, n as f64 * dt, p, v), Vec::new())
        };
        let mut samples: Vec<Sample> = (0..last)
            .map(|k| {
                let (p, v) = split(&trial.x[k]);
                Sample {
                    k,
                    t: k as f64 * dt,
                    p,
                    v,
                    a: trial.a[k],
                    u: trial.u[k],
                }
            })
            .collect();
        samples.extend(tail);
        samples.push(end);
        let reason = if let Some(r) = tail_reason {
            r
        } else if status == Status::Arrived {
            format!("reached the target within {} m", settings.arrive_tolerance)
        } else {
            reason
        };
        self.stats.horizon = trial.u.len();
        self.stats.relinearisations = trial.relinearisations;
        let metrics = metrics::compute(&samples, self.model, settings, status);
        Plan {
            method: Method::Improved,
            status,
            reason,
            samples,
            metrics,
            plan_time_ms: 0.0,
            iterations: None,
        }
    }

    /// The evidence for a plan that does not arrive (docs/method.md section 10.3).
    pub(super) fn no_arrival_reason(&self, trial: &Trial) -> String {
        let m = self.model.mass();
        let ka = self.model.attraction_gain();
        let um = self.settings.u_max;
        let turn = if ka > 0.0 {
            (m * um / ka).min(1.0).asin().to_degrees()
        } else {
            90.0
        };
        let hit = trial
            .collision
            .as_ref()
            .map_or(String::new(), |c| format!(" (it {c})"));
        let n = trial.u.len();
        let stop = if self.settings.terminal_velocity == crate::TerminalVelocity::Zero {
            format!(
                " and stops there (terminal_velocity = zero: |v| <= {} m/s within {} m; the \
                 best ends at {:.2} m/s)",
                self.settings.stop_tolerance,
                self.settings.arrive_tolerance,
                trial.x[n].fixed_rows::<3>(3).norm()
            )
        } else {
            String::new()
        };
        format!(
            "no plan found with |u| <= {um} m/s^2 that reaches the target{stop}: the best ends \
             {:.1} m away{hit}; outside the repulsion zones the heading can turn from the target bearing \
             by at most asin(m u_m / k_a) = {turn:.1} deg, which bounds how wide a detour any plan \
             can make",
            trial.terminal_error
        )
    }
}
