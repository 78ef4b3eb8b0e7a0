//! Integration tests over the whole apfplan stack live in `tests/it/`; this library holds the
//! helpers they share (none yet).
