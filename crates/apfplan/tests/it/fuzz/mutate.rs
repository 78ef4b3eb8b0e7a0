//! The mutators: seeded, deterministic edits of scenario text, OBJ meshes, ESRI grids and SRTM
//! tiles that aim at what a hostile or careless user writes (extreme numbers, deleted or
//! repeated lines, special files, truncation, flipped bytes).

/// splitmix64: a small, fixed, portable generator, so a seed names the same case on every
/// machine and with every version of every dependency.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// The generator for one case of a run.
    pub fn new(seed: u64, case: u64) -> Self {
        let mut r = Self(seed ^ case.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        r.next();
        r
    }

    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform index below `n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        usize::try_from(self.next() % n as u64).expect("below n, so it fits")
    }

    /// One element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
}

/// Numbers users have written and programs have choked on.
const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "1e30",
    "-1e30",
    "1e18",
    "1e14",
    "3e13",
    "5e5",
    "1000000",
    "0",
    "-0.0",
    "1e-300",
    "1e-11",
    "1e-6",
    "0.001",
    "-1",
    "2",
    "100",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "1e400",
];

/// Lines that set a key to something hard, for any table they land in.
const HARD_KEYS: &[&str] = &[
    "dt = 100.0",
    "dt = 5e5",
    "dt = 1e-6",
    "mass = 0.001",
    "mass = 1e-6",
    "horizon = 1000000",
    "max_steps = 1000000",
    "epsilon = 3e13",
    "resolution = 0.001",
    "u_max = 1e9",
    "damping = 1e9",
    "safety_distance = 1e12",
    "arrive_tolerance = 1e-12",
    "terminal_velocity = \"zero\"",
    "control_bound = \"box\"",
    "file = \"/dev/zero\"",
    "file = \"fifo\"",
    "file = \".\"",
    "file = \"/etc/passwd\"",
];

/// Whole obstacles that are far, huge or tiny.
const HARD_OBSTACLES: &[&str] = &[
    "[[obstacle]]\nkind = \"ball\"\ncenter = [1e14, 50.0, 50.0]\nradius = 5.0\n",
    "[[obstacle]]\nkind = \"ball\"\ncenter = [1e30, 50.0, 50.0]\nradius = 5.0\n",
    "[[obstacle]]\nkind = \"cuboid\"\ncenter = [50.0, 50.0, 50.0]\nhalf_extents = [3e13, 1.0, 1.0]\n",
    "[[obstacle]]\nkind = \"ball\"\ncenter = [50.0, 50.0, 50.0]\nradius = 1e-11\n",
    "[[obstacle]]\nkind = \"mesh\"\nfile = \"/dev/zero\"\n",
    "[[obstacle]]\nkind = \"mesh\"\nfile = \"fifo\"\n",
    "[[obstacle]]\nkind = \"convex\"\npoints = [[0.0, 0.0, 0.0], [1e-300, 0.0, 0.0], [0.0, 1e-300, 0.0], [0.0, 0.0, 1e-300]]\n",
];

/// Byte ranges of the numeric literals of `text` (a digit, optionally signed, with `.`, `e`).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let word_before = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !word_before {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || matches!(b[i], b'.' | b'e' | b'E')
                    || (matches!(b[i], b'-' | b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// One edit of a text file (scenario, OBJ, ESRI grid).
pub fn mutate_text(text: &str, rng: &mut Rng, scenario: bool) -> String {
    let nums = numbers(text);
    let lines: Vec<&str> = text.lines().collect();
    match rng.below(if scenario { 10 } else { 7 }) {
        0..=1 if !nums.is_empty() => {
            let (s, e) = *rng.pick(&nums);
            format!("{}{}{}", &text[..s], rng.pick(EXTREMES), &text[e..])
        }
        2 if !nums.is_empty() => {
            let (s, e) = *rng.pick(&nums);
            let power = i32::try_from(rng.below(28)).expect("small") - 12;
            let scaled = text[s..e]
                .parse::<f64>()
                .map_or(0.0, |v| v * 10f64.powi(power));
            format!("{}{scaled:e}{}", &text[..s], &text[e..])
        }
        3 if !lines.is_empty() => {
            let k = rng.below(lines.len());
            join(
                lines
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != k)
                    .map(|(_, l)| *l),
            )
        }
        4 if !lines.is_empty() => {
            let k = rng.below(lines.len());
            let n = if rng.chance(0.1) {
                5000
            } else {
                1 + rng.below(3)
            };
            let mut v: Vec<&str> = Vec::with_capacity(lines.len() + n);
            for (i, l) in lines.iter().enumerate() {
                v.push(l);
                if i == k {
                    v.extend(std::iter::repeat_n(*l, n));
                }
            }
            join(v.into_iter())
        }
        5 => {
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..=rng.below(4) {
                if bytes.is_empty() {
                    break;
                }
                let k = rng.below(bytes.len());
                bytes[k] = *rng.pick(b"0123456789.-e[]{}=\",# \n\x00\xff");
            }
            String::from_utf8_lossy(&bytes).into_owned()
        }
        6 => {
            let cut = rng.below(text.len().max(1));
            let cut = (0..=cut)
                .rev()
                .find(|&c| text.is_char_boundary(c))
                .unwrap_or(0);
            text[..cut].to_owned()
        }
        7..=8 if !lines.is_empty() => {
            // A hard key right after a random table header.
            let headers: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].starts_with('['))
                .collect();
            let at = if headers.is_empty() {
                0
            } else {
                *rng.pick(&headers) + 1
            };
            let mut v: Vec<&str> = lines.clone();
            v.insert(at.min(v.len()), *rng.pick(HARD_KEYS));
            join(v.into_iter())
        }
        _ => format!("{text}\n{}", rng.pick(HARD_OBSTACLES)),
    }
}

fn join<'a>(lines: impl Iterator<Item = &'a str>) -> String {
    let mut s = lines.collect::<Vec<_>>().join("\n");
    s.push('\n');
    s
}

/// One edit of an SRTM tile: truncated, grown, voids, extreme heights or flipped bytes.
pub fn mutate_tile(tile: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut t = tile.to_vec();
    match rng.below(5) {
        0 => t.truncate(rng.below(t.len())),
        1 => t.extend(std::iter::repeat_n(0u8, 1 + rng.below(4000))),
        2 => {
            let v = *rng.pick(&[i16::MIN, i16::MAX, -32767, 9000, -500]);
            let start = rng.below(t.len() / 2) * 2;
            let n = 1 + rng.below(20_000);
            for k in (start..t.len()).step_by(2).take(n) {
                t[k..k + 2].copy_from_slice(&v.to_be_bytes());
            }
        }
        _ => {
            for _ in 0..=rng.below(64) {
                let k = rng.below(t.len());
                t[k] = rng.next().to_le_bytes()[0];
            }
        }
    }
    t
}
