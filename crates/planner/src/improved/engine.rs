//! The engine of one improved plan: the model, the settings, an LQ solver and the statistics,
//! and the map of independent work over two threads.

use nalgebra::{Vector3, Vector6};
use ocp_lq::{InputMode, Solver};

use super::{LQ_MAX_ITERATIONS, SEARCH_LQ_TOLERANCE};
use crate::linearise::{Nu, Nx, state};
use crate::model::Model;
use crate::result::IterationStats;
use crate::runaway::Reach;
use crate::{ControlBound, PlanError, Settings};

/// The state every part of an improved plan shares; each thread has its own (see
/// [`Engine::map_parallel`]).
pub(super) struct Engine<'m, 'f> {
    /// The field and the target.
    pub(super) model: &'m Model<'f>,
    /// The planner's settings.
    pub(super) settings: &'m Settings,
    /// This thread's LQ solver.
    pub(super) solver: Solver<Nx, Nu>,
    /// The start in error coordinates.
    pub(super) x0: Vector6<f64>,
    /// What this engine did.
    pub(super) stats: IterationStats,
    /// Where a rollout runs away (`runaway.rs`).
    pub(super) reach: Reach,
}

impl<'m, 'f> Engine<'m, 'f> {
    /// An engine planning from `start` (velocity `settings.start_velocity`).
    pub(super) fn new(
        model: &'m Model<'f>,
        settings: &'m Settings,
        start: Vector3<f64>,
    ) -> Result<Self, PlanError> {
        let mut lq = ocp_lq::Settings::default();
        if settings.control_bound == ControlBound::PaperClip {
            lq.input_mode = InputMode::Clip;
        }
        lq.tolerance = SEARCH_LQ_TOLERANCE;
        lq.max_iterations = LQ_MAX_ITERATIONS;
        let solver = Solver::new(nalgebra::Const::<6>, nalgebra::Const::<3>, 256, lq)
            .map_err(PlanError::Lq)?;
        Ok(Engine {
            model,
            settings,
            solver,
            x0: state(start, settings.start_velocity, model.target()),
            stats: IterationStats::default(),
            reach: Reach::new(model, settings, start),
        })
    }

    /// Sets the interior point's tolerance.
    pub(super) fn set_lq_tolerance(&mut self, tolerance: f64) {
        self.set_lq_settings(ocp_lq::Settings {
            tolerance,
            ..*self.solver.settings()
        });
    }

    /// Sets the interior point's iteration limit.
    pub(super) fn set_lq_max_iterations(&mut self, max_iterations: usize) {
        self.set_lq_settings(ocp_lq::Settings {
            max_iterations,
            ..*self.solver.settings()
        });
    }

    /// Replaces the LQ solver's settings (valid: every tolerance and limit the planner sets
    /// is in `ocp-lq`'s range).
    fn set_lq_settings(&mut self, settings: ocp_lq::Settings) {
        let valid = self.solver.set_settings(settings).is_ok();
        debug_assert!(valid, "LQ settings out of ocp-lq's range: {settings:?}");
    }

    /// A second engine for another thread: the same model, settings and start, its own LQ
    /// solver, zero statistics.
    pub(super) fn fork(&self) -> Self {
        Engine {
            model: self.model,
            settings: self.settings,
            solver: self.solver.clone(),
            x0: self.x0,
            stats: IterationStats::default(),
            reach: self.reach,
        }
    }

    /// `f` over `jobs`, on two threads when the settings allow it (jobs of even index here,
    /// odd on a fork); the results in job order. Every job is independent of the others and
    /// of the order they run in, so the results are the same on one thread or two.
    pub(super) fn map_parallel<J: Send, R: Send>(
        &mut self,
        jobs: Vec<J>,
        f: impl Fn(&mut Self, J) -> R + Sync,
    ) -> Vec<R> {
        if !self.settings.parallel || jobs.len() < 2 {
            return jobs.into_iter().map(|j| f(self, j)).collect();
        }
        let mut other = self.fork();
        let (mut here, mut there) = (Vec::new(), Vec::new());
        for (i, j) in jobs.into_iter().enumerate() {
            if i % 2 == 0 {
                here.push(j);
            } else {
                there.push(j);
            }
        }
        let f = &f;
        let (mine, theirs) = std::thread::scope(|scope| {
            let worker = scope.spawn(|| {
                there
                    .into_iter()
                    .map(|j| f(&mut other, j))
                    .collect::<Vec<_>>()
            });
            let mine: Vec<R> = here.into_iter().map(|j| f(self, j)).collect();
            let theirs = worker
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            (mine, theirs)
        });
        self.stats.absorb(&other.stats);
        let mut out = Vec::with_capacity(mine.len() + theirs.len());
        let mut theirs = theirs.into_iter();
        for r in mine {
            out.push(r);
            out.extend(theirs.next());
        }
        out
    }
}
