//! Benchmarks that span the workspace's crates live beside this library (`benches/*.rs`, run
//! with `cargo bench -p benches`); this library holds the helpers they share (none yet).
