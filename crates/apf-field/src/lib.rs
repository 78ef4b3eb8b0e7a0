//! The artificial potential field of Chen et al. (2016) over real obstacle geometry (parry3d).
//!
//! Placeholder: this crate is filled by issue 3. It exports nothing yet.
