//! The Monte Carlo run's own random numbers: xoshiro256** seeded through SplitMix64 (as its
//! authors recommend), normals by Marsaglia's polar method. Written here, not taken from a
//! crate, so a seed gives the same stream whatever crate versions the build resolves: the
//! stream is integer arithmetic; the normals use only `ln` and `sqrt`.

/// SplitMix64's step: the seeder xoshiro's authors recommend.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256** (Blackman and Vigna), with a cached second normal.
#[derive(Debug, Clone)]
pub(crate) struct Normals {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Normals {
    pub(crate) fn seeded(seed: u64) -> Normals {
        let mut state = seed;
        let s = [(); 4].map(|()| splitmix64(&mut state));
        Normals { s, spare: None }
    }

    #[inline(always)]
    pub(crate) fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[-1, 1)`, from the top 53 bits.
    #[inline(always)]
    fn symmetric_uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }

    /// A standard normal.
    #[inline(always)]
    pub(crate) fn normal(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        loop {
            let (u, v) = (self.symmetric_uniform(), self.symmetric_uniform());
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let m = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * m);
                return u * m;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_its_reference_output() {
        // The first outputs of SplitMix64 from seed 0 (Vigna's splitmix64.c).
        let mut state = 0;
        assert_eq!(splitmix64(&mut state), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut state), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn a_seed_gives_one_stream_and_another_seed_another() {
        let (mut a, mut b, mut c) = (Normals::seeded(7), Normals::seeded(7), Normals::seeded(8));
        let first: Vec<u64> = (0..16).map(|_| a.next_u64()).collect();
        let again: Vec<u64> = (0..16).map(|_| b.next_u64()).collect();
        let other: Vec<u64> = (0..16).map(|_| c.next_u64()).collect();
        assert_eq!(first, again);
        assert_ne!(first, other);
    }

    #[test]
    fn normals_have_mean_zero_and_variance_one() {
        let mut normals = Normals::seeded(42);
        let n = 200_000;
        let draws: Vec<f64> = (0..n).map(|_| normals.normal()).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let variance = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: 1/sqrt(n) for the mean, sqrt(2/n) for the variance; 5 of them.
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (variance - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "variance {variance}"
        );
        let beyond_196 = draws.iter().filter(|x| x.abs() > 1.959_964).count() as f64 / n as f64;
        assert!((beyond_196 - 0.05).abs() < 0.003, "tail {beyond_196}");
    }
}
