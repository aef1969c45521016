//! A small deterministic random number generator for the experiments:
//! SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014). Each test draws from its own stream, seeded
//! from the experiment's seed, the row and the test's index, so a test is
//! the same whichever other tests run and in whatever order.

/// SplitMix64.
#[derive(Clone, Debug)]
pub struct StreamRng(u64);

impl StreamRng {
    pub fn new(seed: u64) -> Self {
        StreamRng(seed)
    }

    /// An independent stream for `(seed, a, b)`.
    pub fn stream(seed: u64, a: u64, b: u64) -> Self {
        let mut r = StreamRng(seed);
        let x = r.next_u64() ^ a.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut r = StreamRng(x);
        let y = r.next_u64() ^ b.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        StreamRng(y)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }

    /// Uniform integer in [a, b] (inclusive).
    pub fn int(&mut self, a: usize, b: usize) -> usize {
        a + (self.next_u64() % (b - a + 1) as u64) as usize
    }

    /// Standard normal (Box-Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values_and_ranges() {
        // SplitMix64 from 0: the published first output.
        assert_eq!(StreamRng::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let mut r = StreamRng::stream(7, 1, 2);
        let mut s = StreamRng::stream(7, 1, 2);
        let mut t = StreamRng::stream(7, 1, 3);
        let (a, b, c) = (r.uniform(), s.uniform(), t.uniform());
        assert_eq!(a, b);
        assert_ne!(a, c);
        let xs: Vec<f64> = (0..10_000).map(|_| r.range(-2.0, 3.0)).collect();
        assert!(xs.iter().all(|x| (-2.0..3.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!((mean - 0.5).abs() < 0.05);
        let ns: Vec<f64> = (0..20_000).map(|_| r.normal()).collect();
        let m = ns.iter().sum::<f64>() / ns.len() as f64;
        let v = ns.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / ns.len() as f64;
        assert!(m.abs() < 0.03 && (v - 1.0).abs() < 0.05, "mean {m} var {v}");
        assert!((0..1000).map(|_| r.int(3, 8)).all(|k| (3..=8).contains(&k)));
    }
}
