//! splitmix64: a small, portable, seeded generator, so that a scene's bytes depend only on its
//! (family, seed, index).

/// The splitmix64 generator (Steele, Lea & Flood 2014).
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator whose stream is fixed by the three numbers.
    pub fn new(family: u64, seed: u64, index: u64) -> Self {
        let mut r = Rng { state: seed };
        r.state ^= r.next_u64() ^ family.wrapping_mul(0xD1B5_4A32_D192_ED03);
        r.state ^= r.next_u64() ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        r.next_u64();
        r
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[a, b)`.
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Uniform in `[lo, hi)` of an option's range (`lo` itself when `lo == hi`).
    pub fn uniform_in(&mut self, (lo, hi): (f64, f64)) -> f64 {
        self.uniform(lo, hi)
    }

    /// Uniform integer in `lo..=hi` of a count option's range.
    pub fn int_in(&mut self, (lo, hi): (usize, usize)) -> usize {
        self.int(lo, hi)
    }

    /// Uniform integer in `a..=b` (`a <= b`).
    pub fn int(&mut self, a: usize, b: usize) -> usize {
        let span = (b - a + 1) as u64;
        // The modulo bias is below 2^-50 for the small spans used here.
        a + usize::try_from(self.next_u64() % span).unwrap_or(0)
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// One element of a non-empty slice.
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.int(0, items.len() - 1)]
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn splitmix64_matches_its_reference_stream() {
        // splitmix64 from state 0: the published first output.
        let mut r = Rng { state: 0 };
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn streams_differ_by_family_seed_and_index_and_repeat_for_equal_ones() {
        let first = |f, s, i| Rng::new(f, s, i).next_u64();
        assert_eq!(first(1, 2, 3), first(1, 2, 3));
        assert_ne!(first(1, 2, 3), first(2, 2, 3));
        assert_ne!(first(1, 2, 3), first(1, 3, 3));
        assert_ne!(first(1, 2, 3), first(1, 2, 4));
        let mut r = Rng::new(0, 0, 0);
        for _ in 0..1000 {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            let k = r.int(3, 5);
            assert!((3..=5).contains(&k));
        }
    }
}
