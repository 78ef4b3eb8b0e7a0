//! apfplan: TOML scenarios, the command line, output files and plots; the only crate doing I/O.
//!
//! Placeholder: this crate is filled by issue 6. It exports nothing yet.
