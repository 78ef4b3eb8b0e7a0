//! srtm tests.
