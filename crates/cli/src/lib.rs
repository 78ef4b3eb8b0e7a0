//! apfplan: TOML scenarios, the command line's library part, output files and plots; the only
//! crate of the workspace doing I/O.
//!
//! * [`scenario`]: the scenario loader (interfaces.md section 2), shared by the binary and the
//!   tests.
//! * [`output`]: `<method>.csv`, `track.csv`, `summary.json` (sections 3-4), written
//!   atomically.
//! * [`plot`]: the SVG plots.
//! * [`report`]: the tables and JSON reports of `plan`, `check`, `probe` and `table`.
//! * [`flight`]: the reference and the default quadrotor that fly a plan.
//! * [`export`]: `apfplan export`, a plan as a QGroundControl `.plan`, `QGC WPL 110` or
//!   GeoJSON file.

pub mod export;
pub mod flight;
pub mod output;
pub mod plot;
pub mod report;
pub mod scenario;
