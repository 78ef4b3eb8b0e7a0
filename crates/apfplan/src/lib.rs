//! apfplan: TOML scenarios, the command line's library part, output files and plots; the only
//! crate of the workspace doing I/O.
//!
//! * [`scenario`]: the scenario loader (docs/formats.md section 2), shared by the binary and the
//!   tests.
//! * [`output`]: `<method>.csv` and `track.csv` (section 4), rendered into memory.
//! * [`plot`]: the SVG plots.
//! * [`flight`]: the reference and the default quadrotor that fly a plan.
//! * [`timed`]: the world in time for the offline commands: the field with the obstacles'
//!   motions, a plan's clearance to the movers, the volumes they sweep.
//! * [`export`]: an arriving plan as a mission file, with the margin checked on every flown leg.
//! * [`view`]: `view.html`, the run in 3-D and in time in one self-contained page.
//!
//! The subcommands, their reports, `summary.json` and the writing of the output folder are the
//! `apfplan` binary's own modules.

pub mod export;
pub mod flight;
pub mod output;
pub mod plot;
pub mod scenario;
pub mod timed;
pub mod view;
