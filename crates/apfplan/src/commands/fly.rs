//! `apfplan fly`: the quadrotor flown in closed loop through a world that moves, replanning
//! from its measured state.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::{Args, ValueEnum};

use apfplan::output::{self, OutputFile};
use apfplan::plot::{FlyPoint, FlyTrace};
use apfplan::scenario::{Coordination, Scenario, steps_of};

use super::console::{say, spinner, warn, wrote};
use super::{Common, InputError, load, out_dir};
use crate::engine::Run;
use crate::fly::replan::Mode;
use crate::fly::{self, FlyOptions, Outcome};
use crate::folder;
use crate::summary::{
    CollisionSummary, FirstWindow, FlyReport, FlySummary, Percentiles, RunSummary,
};

/// The flags of `apfplan fly`.
#[derive(Debug, Args)]
pub struct FlyArgs {
    /// Scenario file (TOML); without it, the built-in paper example 1 from start B.
    scenario: Option<PathBuf>,
    /// The planner of every replan (traditional: the reactive APF).
    #[arg(long, value_enum, default_value_t = FlyMethod::Improved)]
    method: FlyMethod,
    /// Output folder [default: out/<scenario name>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Replan period, s [default: the scenario's `[fly] replan_period`, else its `dt`]; a
    /// whole multiple of the physics step.
    #[arg(long, value_name = "S")]
    replan_period: Option<f64>,
    /// Fly the first plan blind: no replan after the start.
    #[arg(long)]
    offline: bool,
    /// Also write view.html: the flight, the moving obstacles and the sensor range in 3-D and
    /// in time, one page that opens from disk.
    #[arg(long)]
    view: bool,
    /// How each replan plans: `window` (the improved method, or the reactive APF, over a
    /// window in the predicted world), `whole` (the method all the way to the target over
    /// the world frozen at the replan), `auto` (whole when nothing moves and no sensor
    /// limits what is known, and for guided and auto; window otherwise).
    #[arg(long, value_enum, default_value_t = ReplannerArg::Auto)]
    replanner: ReplannerArg,
    /// For a swarm: how its UAVs deconflict in flight [default: the scenario's `[swarm]
    /// coordination`]; `fly` flies `decentralized` (a priority swarm is planned with `plan`).
    #[arg(long, value_enum, value_name = "HOW")]
    coordination: Option<CoordinationArg>,
    #[command(flatten)]
    pub(super) common: Common,
}

/// `--method` of `fly`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FlyMethod {
    /// The improved method (optimal additional control).
    Improved,
    /// The traditional APF (u = 0): the reactive field.
    Traditional,
    /// The improved method along a global guide through free space.
    Guided,
    /// The improved method, falling back to guided when it does not arrive.
    Auto,
}

/// `--coordination`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CoordinationArg {
    /// One UAV after the other, offline (`apfplan plan`).
    Priority,
    /// Every UAV replans each period against the others' broadcasts.
    Decentralized,
}

/// `--replanner`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ReplannerArg {
    /// Whole plans in a still, wholly known world; windows otherwise.
    Auto,
    /// The window replanner.
    Window,
    /// Whole plans over the frozen world.
    Whole,
}

impl FlyMethod {
    fn run(self) -> Run {
        match self {
            FlyMethod::Improved => Run::Improved,
            FlyMethod::Traditional => Run::Traditional,
            FlyMethod::Guided => Run::Guided,
            FlyMethod::Auto => Run::Auto,
        }
    }
}

/// What `fly` refuses before it flies: a swarm that is not flown decentralized (its
/// coordination, or `coordination` overriding it), and a replan period that is not a whole
/// multiple of the physics step.
fn check_input(
    sc: &Scenario,
    replan_period: Option<f64>,
    coordination: Option<CoordinationArg>,
) -> Result<()> {
    if let Some(s) = &sc.swarm {
        let decentralized = match coordination {
            Some(c) => c == CoordinationArg::Decentralized,
            None => s.coordination == Coordination::Decentralized,
        };
        if !decentralized {
            return Err(InputError(
                "a swarm with priority coordination is planned with `apfplan plan`; `fly` \
                 flies a swarm with decentralized coordination (`[swarm] coordination = \
                 \"decentralized\"`, or `--coordination decentralized`)"
                    .into(),
            )
            .into());
        }
    } else if coordination.is_some() {
        return Err(
            InputError("--coordination needs a swarm scenario ([[uav]] tables)".into()).into(),
        );
    }
    if let Some(p) = replan_period
        && (!p.is_finite() || p <= 0.0 || steps_of(p, sc.fly.physics_rate).is_none())
    {
        return Err(InputError(format!(
            "--replan-period {p}: must be a whole multiple of the physics step 1/{} s",
            sc.fly.physics_rate
        ))
        .into());
    }
    Ok(())
}

/// Flies, then writes `fly.csv`, `obstacles.csv`, `summary.json`, the first plan's CSV and
/// the flight's plots.
pub fn run(args: FlyArgs) -> Result<()> {
    let FlyArgs {
        scenario,
        method,
        out,
        replan_period,
        offline,
        view,
        replanner,
        coordination,
        common,
    } = args;
    let sc = load(scenario.as_deref())?;
    check_input(&sc, replan_period, coordination)?;
    let dir = out_dir(out, &sc);
    if sc.swarm.is_some() {
        if offline || view || replan_period.is_some() || replanner != ReplannerArg::Auto {
            return Err(InputError(
                "a swarm flies online with the window replanner every `[swarm] period`: \
                 --offline, --view, --replan-period and --replanner are for one UAV"
                    .into(),
            )
            .into());
        }
        return run_swarm(&sc, &dir, method, common);
    }
    let opts = FlyOptions {
        run: method.run(),
        replan_period,
        offline,
        memory_budget: common.memory_budget_bytes(),
        mode: match replanner {
            ReplannerArg::Auto => Mode::Auto,
            ReplannerArg::Window => Mode::Window,
            ReplannerArg::Whole => Mode::Whole,
        },
    };
    let pb = spinner(common, &format!("flying ({})", opts.run));
    let flown = fly::fly(&sc, &opts);
    pb.finish_and_clear();
    let flown = flown.with_context(|| format!("the {} flight failed", opts.run))?;
    let world = fly::world::World::new(&sc);
    let report = FlyReport {
        scenario: sc.name.clone(),
        runs: flown.first.plan.iter().map(RunSummary::of).collect(),
        fly: summary_of(&world, &sc, &opts, &flown),
        warnings: crate::report::warnings(&sc),
    };
    let json = report.to_json();
    let mut files = vec![
        OutputFile::text("fly.csv", fly::csv::fly_csv(&world, &flown.rows)),
        OutputFile::text(
            "obstacles.csv",
            fly::csv::obstacles_csv(&world, &flown.rows),
        ),
        OutputFile::text("summary.json", json.clone()),
    ];
    files.push(match &flown.first.plan {
        Some(plan) => OutputFile::text(format!("{}.csv", plan.method), output::plan_csv(plan)),
        None => OutputFile::text(
            "first-window.csv",
            output::samples_csv(&flown.first.samples),
        ),
    });
    let points: Vec<FlyPoint> = flown
        .rows
        .iter()
        .map(|r| FlyPoint {
            t: r.t,
            p: r.p,
            v: r.v,
            v_ref: r.v_ref,
            a_cmd: r.a_cmd,
            clearance: r.nearest.map(|(_, c)| c),
        })
        .collect();
    let displacement = |i: usize, t: f64| {
        let m = world.motions[i];
        m.present(t).then(|| m.displacement(t))
    };
    let trace = FlyTrace {
        points: &points,
        plan: &flown.first.samples,
        moving: &world.moving,
        displacement: &displacement,
        label: format!(
            "{} {}",
            if offline { "offline" } else { "online" },
            opts.run
        ),
    };
    files.extend(apfplan::plot::fly_plots(&sc, &trace)?);
    if view {
        files.push(apfplan::view::view_file(&sc, &files)?);
    }
    folder::write_run(&dir, &files)?;
    warn(common, &report.warnings);
    say(common, &table(&report.fly));
    wrote(common, files.len(), &dir, &json)
}

/// A swarm flown decentralized: every UAV's folder and the swarm's (docs/formats.md
/// section 8).
fn run_swarm(
    sc: &Scenario,
    dir: &std::path::Path,
    method: FlyMethod,
    common: Common,
) -> Result<()> {
    let planner_method = match method {
        FlyMethod::Traditional => planner::Method::Traditional,
        FlyMethod::Improved => planner::Method::Improved,
        FlyMethod::Guided | FlyMethod::Auto => {
            return Err(InputError(
                "a swarm flies its replans with the improved method or the traditional APF; \
                 guided and auto need a whole-map guide per replan"
                    .into(),
            )
            .into());
        }
    };
    let pb = spinner(common, "flying the swarm (decentralized)");
    let flown = fly::swarm::fly(sc, planner_method, common.memory_budget_bytes());
    pb.finish_and_clear();
    let flown = flown.context("the decentralized flight failed")?;
    let report = fly::swarm_report::report(sc, &flown);
    let count = fly::swarm_report::write(dir, sc, &flown, &report)?;
    let s = &report.swarm;
    let warnings = crate::report::warnings(sc);
    warn(common, &warnings);
    say(
        common,
        &format!(
            "fly (decentralized, every {} s): {} of {} arrived; min separation {} (required {} \
             m); makespan {:.1} s; replan median {:.2} ms, p99 {:.2} ms",
            report.decentralized.period_s,
            s.arrived,
            s.of,
            s.min_separation_m
                .map_or_else(|| "-".to_owned(), |d| format!("{d:.2} m")),
            s.separation_m,
            s.makespan_s,
            s.replan_ms_per_uav.median,
            s.replan_ms_per_uav.p99,
        ),
    );
    wrote(common, count, dir, &report.to_json())
}

/// The flight's figures for `summary.json`.
fn summary_of(
    world: &fly::world::World<'_>,
    sc: &Scenario,
    opts: &FlyOptions,
    f: &Outcome,
) -> FlySummary {
    let name = |i: usize| world.name(i).to_owned();
    let last = f.rows.last().map_or(sc.mission.start, |r| r.p);
    FlySummary {
        status: f.status.as_str().into(),
        reason: f.reason.clone(),
        method: opts.run.to_string(),
        mode: if opts.offline { "offline" } else { "online" }.into(),
        replanner: f.replanner.into(),
        first_window: FirstWindow {
            status: f.first.status.clone(),
            reason: f.first.reason.clone(),
            steps: f.first.samples.len().saturating_sub(1),
        },
        replan_period_s: f.replan_period,
        physics_rate_hz: sc.fly.physics_rate,
        flight_time_s: f.duration,
        final_distance_m: (sc.mission.target - last).norm(),
        min_clearance_m: f.min_clearance.map(|(c, _)| c),
        min_clearance_obstacle: f.min_clearance.and_then(|(_, i)| i).map(name),
        min_clearance_sampled_m: f.min_sampled,
        clearance_check: "lipschitz".into(),
        clearance_queries: f.queries,
        collided_with: f.contact.as_ref().map(|c| name(c.index)),
        collision: f.contact.as_ref().map(|c| CollisionSummary::of(c, name)),
        replans: f.replans,
        replan_failures: f.replan_failures,
        replans_kept: f.replans_kept,
        replan_ms: Percentiles::of(&f.replan_ms),
        real_time_factor: if f.wall_s > 0.0 {
            f.duration / f.wall_s
        } else {
            f64::INFINITY
        },
    }
}

/// The flight for a person.
fn table(s: &FlySummary) -> String {
    let clearance = s
        .min_clearance_m
        .map_or_else(|| "-".to_owned(), |c| format!("{c:.2} m"));
    format!(
        "fly ({} {}, replan every {} s): {} after {:.1} s, {}; min clearance {clearance}; {} \
         replans, median {:.2} ms, max {:.2} ms; {:.0}x real time",
        s.mode,
        s.method,
        s.replan_period_s,
        s.status,
        s.flight_time_s,
        s.reason,
        s.replans,
        s.replan_ms.median,
        s.replan_ms.max,
        s.real_time_factor
    )
}
