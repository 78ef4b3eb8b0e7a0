//! Seeded families of scenario files, to measure a planner on scenes it was not tuned on.
//!
//! [`generate`]`(family, seed, index)` returns the TOML text of a scenario in the project's
//! format (README.md, "Scenario files"; `docs/formats.md` section 2) and a **certificate**: a
//! polyline from the start to the target that is free by construction. Every family builds the
//! certificate first and then places obstacles only where they keep
//! [`CONSTRUCTION_CLEARANCE`] (10 m) from it in plan view, and keeps the certificate that far
//! above the ground; the certificate then states [`STATED_CLEARANCE`] (5 m), so that a proof by
//! conservative advancement along it advances at least 5 m per query.
//!
//! The families:
//! * `city`: turned cuboid buildings on a street grid, 0.3 to 3 km, up to 500 buildings;
//! * `forest`: 50 to 500 vertical cylinders and balls;
//! * `terrain`: a `peaks` ground of Gaussian ridges, valleys and basins;
//! * `trap`: U-, C- and L-shaped compound buildings opening away from the target with the
//!   start inside, and walls with a gap;
//! * `mixed`: rolling terrain, buildings on it and threat balls.
//!
//! [`traffic`] generates moving scenes for `apfplan fly` (10 to 200 movers in a city or in open
//! space), a family of its own beside these, each certified by a space-time path clear of
//! every mover at its true pose (`spacetime`); [`swarm`] generates swarms for `apfplan plan`
//! (4 to 64 UAVs crossing a city or flying over hills), each certified by a sequential
//! schedule ([`schedule`]).
//!
//! Every family takes [`Options`] (the area's size, the obstacle counts, the movers' speeds,
//! the UAVs: `options::FAMILIES` lists them with their defaults and ranges);
//! [`generate_with`] draws from them, and [`generate`] from the defaults, which give the bytes
//! the generators wrote before they took options.
//!
//! About half the scenes vary `[vehicle]` (`mass`, `u_max`, `control_bound`, `v_max`,
//! `a_max`), `[field]` (`attraction_gain`, `damping`) and `[planner]` (`dt`) within ranges a
//! user would write.
//!
//! The crate knows nothing of the planner or the loader; it writes text. The same
//! `(family, seed, index)` always gives the same bytes: the only randomness is a splitmix64
//! stream seeded by the three numbers, and every number is rounded to the millimetre before it
//! is checked and written.

mod city;
mod common;
mod emit;
mod forest;
mod mixed;
mod model;
pub mod options;
mod rng;
pub mod schedule;
mod spacetime;
pub mod swarm;
mod terrain;
pub mod traffic;
mod trap;

pub use model::{CONSTRUCTION_CLEARANCE, STATED_CLEARANCE};
pub use options::{OptionError, Options};

/// A family of scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// Turned cuboid buildings on a street grid.
    City,
    /// Vertical cylinders and balls.
    Forest,
    /// Gaussian ridges, valleys and basins.
    Terrain,
    /// Compound buildings opening away from the target, walls with a gap.
    Trap,
    /// Terrain, buildings and threat balls.
    Mixed,
}

impl Family {
    /// Every family, in a fixed order.
    pub const ALL: [Family; 5] = [
        Family::City,
        Family::Forest,
        Family::Terrain,
        Family::Trap,
        Family::Mixed,
    ];

    /// The family's name: `city`, `forest`, `terrain`, `trap`, `mixed`.
    pub fn name(self) -> &'static str {
        match self {
            Family::City => "city",
            Family::Forest => "forest",
            Family::Terrain => "terrain",
            Family::Trap => "trap",
            Family::Mixed => "mixed",
        }
    }
}

impl std::str::FromStr for Family {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown family {s:?}: city, forest, terrain, trap or mixed"))
    }
}

/// A polyline from the start to the target, free by construction.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// The vertices, m, as written in the text (first the start, last the target).
    pub points: Vec<[f64; 3]>,
    /// The clearance it states from every obstacle and the ground, m
    /// ([`STATED_CLEARANCE`]).
    pub clearance: f64,
}

impl Certificate {
    /// Its length, m.
    pub fn length(&self) -> f64 {
        model::length(&self.points)
    }
}

/// One generated scene.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedScene {
    /// Its family.
    pub family: Family,
    /// Its `name`: `{family}-s{seed}-i{index}`.
    pub name: String,
    /// The TOML text of the scenario, the certificate in its comments.
    pub toml: String,
    /// The certificate.
    pub certificate: Certificate,
}

/// The scene `index` of `family` under `seed` with the default options: the same three
/// numbers, the same bytes.
///
/// # Panics
/// Never for a correct generator: it asserts the construction's invariant (the certificate
/// keeps [`CONSTRUCTION_CLEARANCE`] by the conservative bounds), a failure being a defect;
/// the default options always fit.
pub fn generate(family: Family, seed: u64, index: u64) -> GeneratedScene {
    generate_with(family, seed, index, &Options::of(family.name()))
        .unwrap_or_else(|e| panic!("the default options fit: {e}"))
}

/// The scene `index` of `family` under `seed` with the options `o` (from
/// [`Options::of`]`(family.name())`); with the defaults, [`generate`].
///
/// # Errors
/// [`OptionError::NoFit`] when no draw fits the space with these options (a trap only).
///
/// # Panics
/// As [`generate`]; also for options of another family (a caller's defect).
pub fn generate_with(
    family: Family,
    seed: u64,
    index: u64,
    o: &Options,
) -> Result<GeneratedScene, OptionError> {
    assert_eq!(o.family(), family.name(), "options of another family");
    let mut rng = rng::Rng::new(family as u64, seed, index);
    let id = (seed, index);
    let parts = match family {
        Family::City => city::parts(&mut rng, id, o),
        Family::Forest => forest::parts(&mut rng, id, o),
        Family::Terrain => terrain::parts(&mut rng, id, o),
        Family::Trap => trap::parts(&mut rng, id, o)?,
        Family::Mixed => mixed::parts(&mut rng, id, o),
    };
    let scene = common::assemble(&mut rng, parts, o);
    let bound = model::certificate_bound(&scene);
    assert!(
        bound >= CONSTRUCTION_CLEARANCE,
        "{}: the certificate keeps only {bound} m",
        scene.name
    );
    Ok(GeneratedScene {
        family,
        name: scene.name.clone(),
        toml: emit::toml(&scene),
        certificate: Certificate {
            points: scene.certificate.clone(),
            clearance: STATED_CLEARANCE,
        },
    })
}

#[cfg(test)]
mod pinned;
#[cfg(test)]
mod tests;
