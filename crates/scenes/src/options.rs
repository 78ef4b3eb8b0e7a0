//! The options of a family: what a study varies (the area's size, the obstacle counts, the
//! movers' speeds, the UAVs), each a range the generator draws from.
//!
//! Every option of a family has a default (the range the generator drew from before it took
//! options, so [`Options::of`] reproduces those bytes exactly) and the interval it may be set
//! within. A value is written `V` (that value for every scene) or `LO..HI` (drawn in that
//! range, uniformly; a count uniformly among the integers). A value outside the interval, an
//! option the family does not have, or text that is not a value is an [`OptionError`], never
//! clamped.

use std::fmt;

/// One option of a family.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Its name, as the flag `--NAME` spells it.
    pub name: &'static str,
    /// What it sets.
    pub help: &'static str,
    /// Its unit (`m`, `m/s`, or empty for a count or a share).
    pub unit: &'static str,
    /// The default range `(lo, hi)` (`lo == hi` for a single default value).
    pub default: (f64, f64),
    /// The interval every value must lie in, `(min, max)`.
    pub allowed: (f64, f64),
    /// Whether the values are whole numbers (a count).
    pub integer: bool,
    /// Whether a range `LO..HI` is accepted (else only a single value).
    pub range: bool,
}

const fn spec(
    name: &'static str,
    help: &'static str,
    unit: &'static str,
    default: (f64, f64),
    allowed: (f64, f64),
) -> Spec {
    Spec {
        name,
        help,
        unit,
        default,
        allowed,
        integer: false,
        range: true,
    }
}

const fn count(
    name: &'static str,
    help: &'static str,
    default: (f64, f64),
    allowed: (f64, f64),
) -> Spec {
    Spec {
        integer: true,
        ..spec(name, help, "", default, allowed)
    }
}

const fn single(
    name: &'static str,
    help: &'static str,
    unit: &'static str,
    default: f64,
    allowed: (f64, f64),
) -> Spec {
    Spec {
        range: false,
        ..spec(name, help, unit, (default, default), allowed)
    }
}

const VARIED: Spec = single(
    "varied",
    "share of the scenes that vary [vehicle], [field] and [planner] settings",
    "",
    0.5,
    (0.0, 1.0),
);

const fn ground(default: f64) -> Spec {
    single(
        "ground",
        "share of the scenes with a flat ground at 0 m",
        "",
        default,
        (0.0, 1.0),
    )
}

const CITY: &[Spec] = &[
    spec(
        "size",
        "side of the area, drawn per axis (the grid's whole blocks)",
        "m",
        (300.0, 3000.0),
        (200.0, 5000.0),
    ),
    spec(
        "block",
        "side of a block",
        "m",
        (60.0, 160.0),
        (20.0, 400.0),
    ),
    spec(
        "street",
        "width of a street",
        "m",
        (26.0, 44.0),
        (22.0, 100.0),
    ),
    single(
        "buildings",
        "most buildings (the blocks kept at random to this number)",
        "",
        crate::city::MAX_BUILDINGS as f64,
        (0.0, 2000.0),
    ),
    spec(
        "height",
        "building height (skewed towards the low end, u^3)",
        "m",
        (8.0, 200.0),
        (1.0, 1000.0),
    ),
    ground(0.6),
    VARIED,
];

const FOREST: &[Spec] = &[
    spec(
        "size",
        "side of the area along x; y is drawn from LO to the x side",
        "m",
        (300.0, 1500.0),
        (100.0, 5000.0),
    ),
    count("trees", "trunks and canopies", (50.0, 500.0), (0.0, 2000.0)),
    count(
        "turns",
        "waypoints the certificate zigzags through",
        (1.0, 3.0),
        (0.0, 8.0),
    ),
    ground(0.7),
    VARIED,
];

const TERRAIN: &[Spec] = &[
    spec(
        "size",
        "side of the area along the way (across: 0.7 to 1 of it)",
        "m",
        (500.0, 3000.0),
        (200.0, 10000.0),
    ),
    count("ridges", "ridges across the way", (1.0, 3.0), (0.0, 8.0)),
    spec(
        "ridge-height",
        "height of a ridge",
        "m",
        (100.0, 600.0),
        (0.0, 2000.0),
    ),
    count("hills", "hills anywhere", (0.0, 4.0), (0.0, 20.0)),
    VARIED,
];

const TRAP: &[Spec] = &[
    count(
        "kind",
        "the trap kinds, taken in turn by the scene's index (not drawn): 0 U-shaped courtyard, \
         1 C-shaped courtyard, 2 L-shaped corner, 3 wall with a gap",
        (0.0, 3.0),
        (0.0, 3.0),
    ),
    spec(
        "length",
        "side of the area along x",
        "m",
        (500.0, 1500.0),
        (500.0, 5000.0),
    ),
    spec(
        "width",
        "side of the area along y",
        "m",
        (400.0, 1200.0),
        (400.0, 5000.0),
    ),
    spec(
        "depth",
        "depth of a U or C courtyard, of an L's side wall",
        "m",
        (50.0, 110.0),
        (30.0, 150.0),
    ),
    spec(
        "wall-height",
        "height of the trap's walls",
        "m",
        (30.0, 120.0),
        (10.0, 500.0),
    ),
    count(
        "buildings",
        "plain buildings around the trap (drawn; those on the certificate left out)",
        (0.0, 40.0),
        (0.0, 500.0),
    ),
    ground(0.6),
    VARIED,
];

const MIXED: &[Spec] = &[
    spec(
        "size",
        "side of the area along the way (across: 0.7 to 1 of it)",
        "m",
        (500.0, 3000.0),
        (200.0, 10000.0),
    ),
    count("hills", "rolling hills", (2.0, 6.0), (0.0, 20.0)),
    count(
        "buildings",
        "buildings on the terrain",
        (20.0, 200.0),
        (0.0, 1000.0),
    ),
    count("threats", "threat balls", (3.0, 15.0), (0.0, 100.0)),
    VARIED,
];

const fn movers() -> Spec {
    count("movers", "moving balls", (10.0, 200.0), (1.0, 500.0))
}

const fn altitude(default: (f64, f64), allowed: (f64, f64)) -> Spec {
    spec(
        "altitude",
        "height of a mover's centre",
        "m",
        default,
        allowed,
    )
}

const TRAFFIC_CITY: &[Spec] = &[
    movers(),
    spec("speed", "speed of a mover", "m/s", (1.0, 8.0), (0.1, 20.0)),
    spec("radius", "radius of a mover", "m", (2.0, 5.0), (0.5, 8.0)),
    altitude((12.0, 50.0), (5.0, 90.0)),
];

const TRAFFIC_OPEN: &[Spec] = &[
    movers(),
    spec("speed", "speed of a mover", "m/s", (0.5, 8.0), (0.1, 20.0)),
    spec("radius", "radius of a mover", "m", (2.0, 6.0), (0.5, 20.0)),
    altitude((15.0, 70.0), (5.0, 95.0)),
];

const TRAFFIC_PLATOON: &[Spec] = &[
    movers(),
    single(
        "speed",
        "the common speed (the condition holds up to a quarter of the cruise speed)",
        "m/s",
        1.25,
        (0.0, 1.25),
    ),
    spec(
        "radius",
        "radius of a mover (the condition holds up to 6 m)",
        "m",
        (2.0, 6.0),
        (0.5, 6.0),
    ),
    altitude((15.0, 70.0), (5.0, 95.0)),
];

const fn uavs() -> Spec {
    count("uavs", "UAVs of the swarm", (4.0, 64.0), (2.0, 64.0))
}

const SWARM_CITY: &[Spec] = &[
    uavs(),
    count(
        "blocks",
        "blocks of the grid a side",
        (3.0, 5.0),
        (1.0, 8.0),
    ),
    spec("height", "building height", "m", (20.0, 60.0), (5.0, 95.0)),
];

const SWARM_TERRAIN: &[Spec] = &[
    uavs(),
    spec(
        "size",
        "side of the square area",
        "m",
        (600.0, 1200.0),
        (200.0, 4000.0),
    ),
    count("hills", "hills", (2.0, 6.0), (0.0, 10.0)),
    spec(
        "hill-height",
        "height of a hill",
        "m",
        (30.0, 120.0),
        (0.0, 300.0),
    ),
];

/// Every family and kind with its options, in the order `apfplan generate --help` lists them.
pub const FAMILIES: [(&str, &[Spec]); 10] = [
    ("city", CITY),
    ("forest", FOREST),
    ("terrain", TERRAIN),
    ("trap", TRAP),
    ("mixed", MIXED),
    ("traffic-city", TRAFFIC_CITY),
    ("traffic-open", TRAFFIC_OPEN),
    ("traffic-platoon", TRAFFIC_PLATOON),
    ("swarm-city", SWARM_CITY),
    ("swarm-terrain", SWARM_TERRAIN),
];

/// The options of the family or kind named `family`, or `None` for an unknown name.
pub fn specs(family: &str) -> Option<&'static [Spec]> {
    FAMILIES.iter().find(|(n, _)| *n == family).map(|(_, s)| *s)
}

/// A value as the text writes it: a whole number without decimals, else the shortest form.
fn show(x: f64) -> String {
    format!("{x}")
}

impl Spec {
    /// The range as text: `V` or `LO..HI`.
    // Exact: a single value is stored as two equal ends.
    #[allow(clippy::float_cmp)]
    fn show_range((lo, hi): (f64, f64)) -> String {
        if lo == hi {
            show(lo)
        } else {
            format!("{}..{}", show(lo), show(hi))
        }
    }

    /// The default as text.
    pub fn default_text(&self) -> String {
        Self::show_range(self.default)
    }

    /// The allowed interval as text, with the unit: `200..5000 m`.
    pub fn allowed_text(&self) -> String {
        let r = format!("{}..{}", show(self.allowed.0), show(self.allowed.1));
        if self.unit.is_empty() {
            r
        } else {
            format!("{r} {}", self.unit)
        }
    }

    /// Parses `text` as a value of this option.
    fn parse(&self, family: &str, text: &str) -> Result<(f64, f64), OptionError> {
        let bad = |why: String| OptionError::Invalid {
            option: self.name,
            family: family.to_owned(),
            text: text.to_owned(),
            why,
        };
        let number = |s: &str| -> Result<f64, OptionError> {
            let x: f64 = s
                .trim()
                .parse()
                .map_err(|_| bad(format!("{s:?} is not a number")))?;
            if !x.is_finite() {
                return Err(bad(format!("{s:?} is not finite")));
            }
            if self.integer && x.fract() != 0.0 {
                return Err(bad(format!("{s} is not a whole number (a count)")));
            }
            Ok(x)
        };
        let (lo, hi) = match text.split_once("..") {
            Some((a, b)) if self.range => (number(a)?, number(b)?),
            Some(_) => {
                return Err(bad(format!(
                    "a single value, not a range, sets --{}",
                    self.name
                )));
            }
            None => {
                let x = number(text)?;
                (x, x)
            }
        };
        if lo > hi {
            return Err(bad(format!(
                "the range's low end {lo} exceeds its high end {hi}"
            )));
        }
        for x in [lo, hi] {
            if x < self.allowed.0 || x > self.allowed.1 {
                return Err(OptionError::OutOfRange {
                    option: self.name,
                    family: family.to_owned(),
                    value: x,
                    allowed: self.allowed_text(),
                });
            }
        }
        Ok((lo, hi))
    }
}

/// An option the family does not have, a value outside its interval, or text that is not
/// a value.
#[derive(Clone, Debug, PartialEq)]
pub enum OptionError {
    /// The family has no such option.
    Unknown {
        /// The option's name.
        option: String,
        /// The family.
        family: String,
        /// The family's options, `--a, --b`.
        has: String,
    },
    /// A value outside the option's interval.
    OutOfRange {
        /// The option's name.
        option: &'static str,
        /// The family.
        family: String,
        /// The value.
        value: f64,
        /// The interval with its unit.
        allowed: String,
    },
    /// Text that is not a value of the option.
    Invalid {
        /// The option's name.
        option: &'static str,
        /// The family.
        family: String,
        /// The text given.
        text: String,
        /// Why it is not a value.
        why: String,
    },
    /// No draw fits the space with these options (a trap whose courtyard the area cannot
    /// hold, say).
    NoFit {
        /// The family.
        family: String,
        /// The draws taken.
        draws: usize,
        /// The options set, as flags.
        flags: String,
    },
}

impl fmt::Display for OptionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            OptionError::Unknown {
                option,
                family,
                has,
            } => write!(
                f,
                "--{option} is not an option of {family} (its options: {has})"
            ),
            OptionError::OutOfRange {
                option,
                family,
                value,
                allowed,
            } => write!(
                f,
                "--{option} {value} is outside the range of {family}'s --{option}: {allowed}"
            ),
            OptionError::Invalid {
                option,
                family,
                text,
                why,
            } => write!(
                f,
                "--{option} {text:?} is not a value of {family}'s --{option}: {why} (a value V \
                 or a range LO..HI)"
            ),
            OptionError::NoFit {
                family,
                draws,
                flags,
            } => write!(
                f,
                "no {family} scene of {draws} draws fits its space with the options {flags}: \
                 give the area more room or the obstacles less"
            ),
        }
    }
}

impl std::error::Error for OptionError {}

/// The options of one family: every option's range, the defaults where none was set.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    family: &'static str,
    specs: &'static [Spec],
    /// Per spec: its range and whether it was set.
    values: Vec<((f64, f64), bool)>,
}

impl Options {
    /// The defaults of the family or kind named `family` (the draws of the generator before it
    /// took options, byte for byte).
    ///
    /// # Panics
    /// For a name outside [`FAMILIES`] (a caller's defect: the names come from the
    /// generators' own `name()`).
    pub fn of(family: &str) -> Self {
        let (name, specs) = FAMILIES
            .iter()
            .find(|(n, _)| *n == family)
            .copied()
            .unwrap_or_else(|| panic!("no family {family:?}"));
        Options {
            family: name,
            specs,
            values: specs.iter().map(|s| (s.default, false)).collect(),
        }
    }

    /// The family's name.
    pub fn family(&self) -> &'static str {
        self.family
    }

    /// The family's options.
    pub fn specs(&self) -> &'static [Spec] {
        self.specs
    }

    /// Sets option `name` from `text` (`V` or `LO..HI`).
    ///
    /// # Errors
    /// [`OptionError`] for an option the family does not have, a value outside its interval
    /// or text that is not a value.
    pub fn set(&mut self, name: &str, text: &str) -> Result<(), OptionError> {
        let Some(k) = self.specs.iter().position(|s| s.name == name) else {
            return Err(OptionError::Unknown {
                option: name.to_owned(),
                family: self.family.to_owned(),
                has: self
                    .specs
                    .iter()
                    .map(|s| format!("--{}", s.name))
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        self.values[k] = (self.specs[k].parse(self.family, text)?, true);
        Ok(())
    }

    /// The range of option `name`.
    ///
    /// # Panics
    /// For a name the family does not have (a generator's defect).
    pub fn range(&self, name: &str) -> (f64, f64) {
        let k = self
            .specs
            .iter()
            .position(|s| s.name == name)
            .unwrap_or_else(|| panic!("{} has no option {name}", self.family));
        self.values[k].0
    }

    /// The range of count option `name` as integers.
    pub fn counts(&self, name: &str) -> (usize, usize) {
        let (lo, hi) = self.range(name);
        (crate::model::count(lo), crate::model::count(hi))
    }

    /// The single value of option `name` (the low end of its range).
    pub fn value(&self, name: &str) -> f64 {
        self.range(name).0
    }

    /// The options set, as flags (`--size 500..800 --buildings 100`); `None` when every
    /// option has its default.
    pub fn flags(&self) -> Option<String> {
        let set: Vec<String> = self
            .specs
            .iter()
            .zip(&self.values)
            .filter(|(_, (_, set))| *set)
            .map(|(s, (r, _))| format!("--{} {}", s.name, Spec::show_range(*r)))
            .collect();
        (!set.is_empty()).then(|| set.join(" "))
    }
}

#[cfg(test)]
mod tests {
    use super::{FAMILIES, OptionError, Options};

    #[test]
    fn every_default_lies_in_its_interval_and_parses_back() {
        for (family, specs) in FAMILIES {
            for s in specs {
                assert!(
                    s.allowed.0 <= s.default.0 && s.default.1 <= s.allowed.1,
                    "{family} {}",
                    s.name
                );
                let mut o = Options::of(family);
                o.set(s.name, &s.default_text())
                    .expect("the default parses");
                assert_eq!(o.range(s.name), s.default, "{family} {}", s.name);
            }
        }
    }

    #[test]
    fn a_value_outside_the_interval_or_of_another_family_is_an_error_naming_both() {
        let mut o = Options::of("city");
        let e = o.set("size", "100").expect_err("below 200");
        assert!(matches!(e, OptionError::OutOfRange { .. }));
        let text = e.to_string();
        assert!(
            text.contains("--size") && text.contains("city") && text.contains("200..5000 m"),
            "{text}"
        );
        let e = o.set("trees", "10").expect_err("a forest option");
        assert!(
            e.to_string().contains("--trees is not an option of city"),
            "{e}"
        );
        assert!(o.set("size", "800..400").is_err());
        assert!(o.set("size", "abc").is_err());
        assert!(o.set("varied", "0..1").is_err(), "a single value");
        let mut f = Options::of("forest");
        assert!(f.set("trees", "10.5").is_err(), "a count");
        assert_eq!(o.flags(), None);
        f.set("trees", "100").expect("valid");
        f.set("size", "400..600").expect("valid");
        assert_eq!(f.flags().as_deref(), Some("--size 400..600 --trees 100"));
        assert_eq!(f.counts("trees"), (100, 100));
    }
}
