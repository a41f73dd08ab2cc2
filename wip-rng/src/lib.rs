//! The workspace's one seeded random generator, for test samples, the random models of
//! `tests/derived/build.rs`, the `wip verify` reports and the engine's numerical rank checks: the same
//! seed gives the same numbers on every machine and every build, with no `rand` dependency.
//!
//! The generator is SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014, as in Vigna's reference `splitmix64.c`): a Weyl sequence with step
//! `0x9E37_79B9_7F4A_7C15` through a 64-bit finalizer. It passes BigCrush, and every seed, zero
//! included, starts a full-period stream, so callers need not avoid any seed (xorshift generators
//! stay at zero from a zero seed). It is not for cryptography.
//!
//! ```
//! use wip_rng::Rng;
//!
//! let mut rng = Rng::new(7);
//! let q: [f64; 3] = rng.array(-3.0, 3.0);
//! assert!(q.iter().all(|x| (-3.0..3.0).contains(x)));
//! assert_eq!(Rng::new(7).array::<3>(-3.0, 3.0), q);
//! ```
#![no_std]
#![warn(missing_docs)]

/// A SplitMix64 stream; see the [crate docs](crate).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// The stream of `seed`; any value, zero included.
    pub const fn new(seed: u64) -> Rng {
        Rng { state: seed }
    }

    /// The next 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`: the top 53 bits of [`Self::next_u64`], every value a multiple of
    /// 2⁻⁵³.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `0..n`.
    ///
    /// # Panics
    /// If `n` is zero.
    pub fn below(&mut self, n: usize) -> usize {
        // The `% n` only guards against rounding of `unit() * n` up to `n` for huge `n`.
        (self.unit() * n as f64) as usize % n
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// `N` values uniform in `[lo, hi)`, drawn in index order.
    pub fn array<const N: usize>(&mut self, lo: f64, hi: f64) -> [f64; N] {
        core::array::from_fn(|_| self.uniform(lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    /// The first outputs of Vigna's `splitmix64.c` from state 0, so a change to the algorithm
    /// (and with it to every seeded test in the workspace) cannot go unnoticed.
    #[test]
    fn matches_the_reference_splitmix64() {
        let mut rng = Rng::new(0);
        assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(rng.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn samples_lie_in_their_ranges() {
        let mut rng = Rng::new(1);
        for _ in 0..10_000 {
            assert!((0.0..1.0).contains(&rng.unit()));
            assert!((-2.0..3.0).contains(&rng.uniform(-2.0, 3.0)));
            assert!(rng.below(7) < 7);
        }
    }

    #[test]
    fn below_and_chance_are_roughly_uniform() {
        let mut rng = Rng::new(2);
        let mut counts = [0usize; 4];
        let mut heads = 0;
        for _ in 0..40_000 {
            counts[rng.below(4)] += 1;
            heads += usize::from(rng.chance(0.25));
        }
        // 10,000 expected per bin, standard deviation about 87: 5σ either way.
        assert!(counts.iter().all(|&c| c.abs_diff(10_000) < 450), "{counts:?}");
        assert!(heads.abs_diff(10_000) < 450, "{heads}");
    }
}
