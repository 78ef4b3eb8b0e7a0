//! Seeded swarm scenes for `apfplan plan`: 4 to 64 UAVs with random starts and targets in a
//! city or over terrain (`[[uav]]` tables, docs/formats.md section 2.13).
//!
//! * [`SwarmKind::City`]: cuboid buildings 20 to 60 m tall on a street grid of 3 to 5 blocks
//!   a side; every start and target lies in the free ring round the grid (no building there),
//!   at 10 to 50 m height, the starts on one side of the grid and the targets on the other
//!   sides, so every UAV crosses the city;
//! * [`SwarmKind::Terrain`]: a `peaks` ground of 2 to 6 hills at most 120 m high each; every
//!   start and target at random over the whole area, 40 to 60 m above the ground there.
//!
//! Every two starts, and every two targets, lie at least [`SEPARATION`] `+ 8` m apart, so the
//! loader accepts them; every start and target is free of every building by construction.
//! Every scene carries a certificate that a joint collision-free flight exists, a sequential
//! schedule ([`crate::schedule`]; a draw without one is drawn again).
//! Like every family, the same `(kind, seed, index)` gives the same bytes.

use std::fmt::Write as _;

use crate::common::regenerate;
use crate::emit::num;
use crate::model::{Ground, Peak, STATED_CLEARANCE, Shape};
use crate::options::{OptionError, Options};
use crate::rng::Rng;
use crate::schedule::{self, Schedule, WAIT_CLEARANCE, World};

/// The `resolution` of a swarm's terrain, m (written `20.0`).
const RESOLUTION: f64 = 20.0;

/// The separation of every generated swarm, m.
pub const SEPARATION: f64 = 2.0;

/// The least distance between two starts (or two targets) of a generated swarm, m.
const SPREAD: f64 = SEPARATION + 8.0;

/// Where a swarm flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SwarmKind {
    /// Buildings on a street grid, the UAVs crossing it.
    City,
    /// Hills of a `peaks` ground, the UAVs above them.
    Terrain,
}

impl SwarmKind {
    /// Both kinds, in a fixed order.
    pub const ALL: [SwarmKind; 2] = [SwarmKind::City, SwarmKind::Terrain];

    /// `swarm-city` or `swarm-terrain`.
    pub fn name(self) -> &'static str {
        match self {
            SwarmKind::City => "swarm-city",
            SwarmKind::Terrain => "swarm-terrain",
        }
    }
}

/// One generated swarm scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SwarmScene {
    /// Its kind.
    pub kind: SwarmKind,
    /// Its `name`: `{kind}-s{seed}-i{index}`.
    pub name: String,
    /// The TOML text.
    pub toml: String,
    /// How many UAVs it holds (4 to 64).
    pub uavs: usize,
    /// The certificate: the order the UAVs fly in one at a time and each one's path.
    pub schedule: Schedule,
}

/// The scene of `kind` for `(seed, index)` with the default options.
///
/// # Panics
/// Never for a correct generator: the default options always give a certified draw.
pub fn generate(kind: SwarmKind, seed: u64, index: u64) -> SwarmScene {
    generate_with(kind, seed, index, &Options::of(kind.name()))
        .unwrap_or_else(|e| panic!("the default options fit: {e}"))
}

/// The draws a swarm may take before its options are found not to fit.
const DRAWS: usize = 100;

/// The scene of `kind` for `(seed, index)` with the options `o` (`uavs`; `blocks` and `height`
/// in a city, `size`, `hills` and `hill-height` over terrain; from
/// [`Options::of`]`(kind.name())`). A draw without a sequential schedule (`schedule`) is
/// drawn again from the same stream.
///
/// # Errors
/// [`OptionError::NoFit`] when no draw of 100 has a schedule.
///
/// # Panics
/// For options of another kind (a caller's defect).
pub fn generate_with(
    kind: SwarmKind,
    seed: u64,
    index: u64,
    o: &Options,
) -> Result<SwarmScene, OptionError> {
    assert_eq!(o.family(), kind.name(), "options of another kind");
    let family = match kind {
        SwarmKind::City => 101,
        SwarmKind::Terrain => 102,
    };
    let mut rng = Rng::new(family, seed, index);
    let name = format!("{}-s{seed}-i{index}", kind.name());
    for draw in 0..DRAWS {
        let n = rng.int_in(o.counts("uavs"));
        let mut body = String::new();
        let d = match kind {
            SwarmKind::City => city(&mut rng, n, o, &mut body),
            SwarmKind::Terrain => terrain(&mut rng, n, o, &mut body),
        };
        let Some(schedule) = schedule::certify(&d.starts, &d.targets, &d.world, d.ceiling) else {
            continue;
        };
        let named = Named {
            name: &name,
            id: (seed, index),
            options: o,
        };
        return Ok(text(kind, &named, draw, &d, &body, schedule));
    }
    Err(OptionError::NoFit {
        family: kind.name().into(),
        draws: DRAWS,
        flags: o.flags().unwrap_or_default(),
    })
}

/// A drawn swarm: starts, targets (as many), the world and the highest the cruise may be.
struct Drawn {
    starts: Vec<[f64; 3]>,
    targets: Vec<[f64; 3]>,
    world: World,
    ceiling: f64,
}

/// The scene's text: the certificate in comments, name, description, the drawn `body`
/// (space, ground, buildings), `[swarm]` and the UAVs.
fn text(
    kind: SwarmKind,
    named: &Named<'_>,
    draw: usize,
    d: &Drawn,
    body: &str,
    schedule: Schedule,
) -> SwarmScene {
    let mut toml = String::new();
    let flags = named.options.flags();
    if let Some(f) = &flags {
        let _ = writeln!(
            toml,
            "# {}",
            regenerate(named.options.family(), named.id, f)
        );
    }
    let proof = format!(
        "a sequential schedule: the UAVs fly one at a time in the order of `# schedule`, each \
         along its path of `# certificate` (up from its start to {} m, across, down to its \
         target) while the others wait at their starts (those yet to fly) or their targets \
         (those flown); every path keeps at least {} m from every building and the ground and \
         at least {} m (more than the separation) from every waiting UAV, and every waiting \
         start that from every occupied target{}",
        num(schedule.cruise),
        num(STATED_CLEARANCE),
        num(WAIT_CLEARANCE),
        if draw > 0 {
            format!(
                "; draw {} of the stream, the first {draw} had none",
                draw + 1
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(toml, "# Certificate: {proof}.");
    let names: Vec<String> = schedule
        .order
        .iter()
        .map(|i| format!("\"u{i:02}\""))
        .collect();
    let _ = writeln!(toml, "# schedule = [{}]", names.join(", "));
    for (i, p) in schedule.paths.iter().enumerate() {
        let pts: Vec<String> = p.iter().map(|q| v3(*q)).collect();
        let _ = writeln!(toml, "# certificate u{i:02} = [{}]", pts.join(", "));
    }
    let _ = writeln!(
        toml,
        "name = \"{}\"\ndescription = \"a generated swarm{}: every two starts and every two \
         targets at least {spread} m apart, every start and target free of every building by \
         construction; certificate: {proof}\"\n",
        named.name,
        flags.map_or(String::new(), |f| format!(" (options {f})")),
        spread = num(SPREAD),
    );
    toml.push_str(body);
    let _ = writeln!(toml, "\n[swarm]\nseparation = {}", num(SEPARATION));
    for (i, (s, t)) in d.starts.iter().zip(&d.targets).enumerate() {
        let _ = writeln!(
            toml,
            "\n[[uav]]\nname = \"u{i:02}\"\nstart = {}\ntarget = {}",
            v3(*s),
            v3(*t)
        );
    }
    SwarmScene {
        kind,
        name: named.name.to_owned(),
        toml,
        uavs: d.starts.len(),
        schedule,
    }
}

/// What names a scene: its `name`, `(seed, index)` and options.
struct Named<'a> {
    name: &'a str,
    id: (u64, u64),
    options: &'a Options,
}

fn v3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

fn r3(x: f64) -> f64 {
    crate::model::r3(x)
}

/// `n` points drawn by `draw`, each at least [`SPREAD`] from the others (drawn again when
/// not; after 1000 tries the point is left out, so a crowded side holds fewer).
fn spread(rng: &mut Rng, n: usize, mut draw: impl FnMut(&mut Rng) -> [f64; 3]) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(n);
    for _ in 0..n {
        for _ in 0..1000 {
            let p = draw(rng);
            let p = [r3(p[0]), r3(p[1]), r3(p[2])];
            let far = out.iter().all(|q| {
                let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() >= SPREAD
            });
            if far {
                out.push(p);
                break;
            }
        }
    }
    out
}

/// The space.
fn header(toml: &mut String, half: f64, top: f64) {
    let _ = writeln!(
        toml,
        "[space]\nmin = [{m}, {m}, 0.0]\nmax = [{p}, {p}, {}]",
        num(top),
        m = num(-half),
        p = num(half)
    );
}

/// A street grid; starts west or south of it, targets across it.
fn city(rng: &mut Rng, n: usize, o: &Options, toml: &mut String) -> Drawn {
    let blocks = rng.int_in(o.counts("blocks"));
    let block = rng.uniform(30.0, 50.0);
    let street = rng.uniform(20.0, 30.0);
    let pitch = block + street;
    #[allow(clippy::cast_precision_loss, reason = "a few blocks")]
    let grid = blocks as f64 * pitch - street;
    let ring = 40.0;
    let half = r3(grid / 2.0 + ring + 20.0);
    // 100 m, or 30 m above the tallest building the options allow.
    let top = 100.0_f64.max(r3(o.range("height").1 + 30.0));
    header(toml, half, top);
    let mut buildings = Vec::new();
    let _ = writeln!(
        toml,
        "\n[ground]\nkind = \"plane\"\nheight = 0.0\nepsilon = 10.0\ndecay = 0.2\nsafety_distance = 15.0"
    );
    for i in 0..blocks {
        for j in 0..blocks {
            #[allow(clippy::cast_precision_loss, reason = "a few blocks")]
            let (x, y) = (
                -grid / 2.0 + block / 2.0 + i as f64 * pitch,
                -grid / 2.0 + block / 2.0 + j as f64 * pitch,
            );
            let h = r3(rng.uniform_in(o.range("height")) / 2.0);
            let (center, half) = ([r3(x), r3(y), h], [r3(block / 2.0), r3(block / 2.0), h]);
            let _ = writeln!(
                toml,
                "\n[[obstacle]]\nname = \"b{i}{j}\"\nkind = \"cuboid\"\ncenter = {}\nhalf_extents = {}",
                v3(center),
                v3(half)
            );
            buildings.push(Shape::Cuboid {
                center,
                half,
                yaw: 0.0,
            });
        }
    }
    // A point in the ring beyond the grid's `side` edge: 0 west, 1 south, 2 east, 3 north.
    let edge = grid / 2.0 + ring / 2.0;
    let on = |rng: &mut Rng, side: usize| {
        let along = rng.uniform(-grid / 2.0, grid / 2.0);
        let across = edge + rng.uniform(-ring / 3.0, ring / 3.0);
        let z = rng.uniform(10.0, 50.0);
        match side {
            0 => [-across, along, z],
            1 => [along, -across, z],
            2 => [across, along, z],
            _ => [along, across, z],
        }
    };
    let starts = spread(rng, n, |r| {
        let side = r.int(0, 1);
        on(r, side)
    });
    let targets = spread(rng, starts.len(), |r| {
        let side = r.int(2, 3);
        on(r, side)
    });
    let k = starts.len().min(targets.len());
    Drawn {
        starts: starts[..k].to_vec(),
        targets: targets[..k].to_vec(),
        world: World {
            buildings,
            ground: Ground::Plane(0.0),
        },
        ceiling: top - 5.0,
    }
}

/// Hills; starts and targets anywhere above them.
fn terrain(rng: &mut Rng, n: usize, o: &Options, toml: &mut String) -> Drawn {
    let (side_lo, side_hi) = o.range("size");
    let half = r3(rng.uniform(side_lo / 2.0, side_hi / 2.0));
    let (fewest, most) = o.counts("hills");
    let hills = rng.int(fewest, most);
    let tallest = o.range("hill-height");
    // The hills sum to at most `most` x the tallest (6 x 120 m by default); the space holds
    // that and the flight above it.
    #[allow(clippy::cast_precision_loss, reason = "a few hills")]
    let top = most as f64 * tallest.1 + 120.0;
    header(toml, half, top);
    let mut model_peaks = Vec::new();
    let mut peaks = Vec::new();
    let mut centres = Vec::new();
    for _ in 0..hills {
        let h = r3(rng.uniform_in(tallest));
        let c = [r3(rng.uniform(-half, half)), r3(rng.uniform(-half, half))];
        let s = r3(rng.uniform(60.0, 150.0));
        centres.push((c, h, s));
        model_peaks.push(Peak {
            center: c,
            height: h,
            sigma: [s, s],
        });
        peaks.push(format!(
            "  {{ center = [{}, {}], height = {}, sigma = [{}, {}] }},",
            num(c[0]),
            num(c[1]),
            num(h),
            num(s),
            num(s)
        ));
    }
    let _ = writeln!(
        toml,
        "\n[ground]\nkind = \"peaks\"\nbase = 0.0\nresolution = 20.0\nepsilon = 30.0\n\
         decay = 0.1\nsafety_distance = 30.0\npeaks = [\n{}\n]",
        peaks.join("\n")
    );
    let hill = |x: f64, y: f64| -> f64 { hills_at(&centres, x, y) };
    let inner = half - 20.0;
    let draw = |r: &mut Rng| {
        let (x, y) = (r.uniform(-inner, inner), r.uniform(-inner, inner));
        [x, y, hill(x, y) + r.uniform(40.0, 60.0)]
    };
    let starts = spread(rng, n, draw);
    let targets = spread(rng, starts.len(), draw);
    let k = starts.len().min(targets.len());
    let ground = Ground::peaks(0.0, model_peaks, [-half, -half], [half, half], RESOLUTION);
    Drawn {
        starts: starts[..k].to_vec(),
        targets: targets[..k].to_vec(),
        world: World {
            buildings: Vec::new(),
            ground,
        },
        ceiling: top - 5.0,
    }
}

/// The height of the `peaks` ground at `(x, y)`: the sum of the Gaussian hills
/// `(centre, height, sigma)`.
fn hills_at(hills: &[([f64; 2], f64, f64)], x: f64, y: f64) -> f64 {
    hills
        .iter()
        .map(|(c, h, s)| {
            let d2 = (x - c[0]).powi(2) + (y - c[1]).powi(2);
            h * (-0.5 * d2 / (s * s)).exp()
        })
        .sum()
}
