//! The Simulink-style band-limited white-noise disturbance Td, seeded and reproducible.

use crate::model::VecN;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The disturbance settings of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceSpec {
    pub enabled: bool,
    /// Noise power (the height of the PSD, as Simulink's block), (N·m)²·s.
    pub power: f64,
    /// Hold time between draws (s).
    pub sample_time_s: f64,
}

impl Default for DisturbanceSpec {
    /// The paper's setting: power 0.1 held for 0.02 s (σ ≈ 2.236 N·m), enabled.
    fn default() -> Self {
        Self {
            enabled: true,
            power: 0.1,
            sample_time_s: 0.02,
        }
    }
}

impl DisturbanceSpec {
    /// The standard deviation of each held value, `sqrt(power/ts)` (N·m).
    pub fn sigma_nm(&self) -> f64 {
        (self.power / self.sample_time_s).sqrt()
    }
}

/// Band-limited white noise: `sqrt(power/ts)·N(0, 1)` per joint, held for `ts`.
///
/// Draw j covers `[j·ts, (j+1)·ts)`; each draw takes one normal per joint, in joint order,
/// from a ChaCha8 generator seeded with the scenario seed. Asking for an earlier time than
/// the last one restarts the sequence, so a reset replays the same noise.
#[derive(Debug, Clone)]
pub struct BandLimitedNoise<const N: usize> {
    spec: DisturbanceSpec,
    seed: u64,
    rng: ChaCha8Rng,
    /// Index of the draw held in `value`, or −1 before the first draw.
    index: i64,
    value: VecN<N>,
}

impl<const N: usize> BandLimitedNoise<N> {
    pub fn new(spec: DisturbanceSpec, seed: u64) -> Self {
        Self {
            spec,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            index: -1,
            value: VecN::<N>::zeros(),
        }
    }

    pub fn spec(&self) -> &DisturbanceSpec {
        &self.spec
    }

    /// Turns the disturbance on or off without disturbing the draw sequence.
    pub fn set_enabled(&mut self, enabled: bool) {
        self.spec.enabled = enabled;
    }

    /// Td at `t_s` (N·m); zero when disabled. Allocation-free.
    pub fn at(&mut self, t_s: f64) -> VecN<N> {
        let target = (t_s / self.spec.sample_time_s + 1e-9).floor() as i64;
        if target < self.index {
            *self = Self::new(self.spec, self.seed);
        }
        while self.index < target {
            let sigma = self.spec.sigma_nm();
            for i in 0..N {
                let z: f64 = StandardNormal.sample(&mut self.rng);
                self.value[i] = sigma * z;
            }
            self.index += 1;
        }
        if self.spec.enabled {
            self.value
        } else {
            VecN::<N>::zeros()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_held_seeded_and_has_the_simulink_sigma() {
        let spec = DisturbanceSpec::default();
        let mut a = BandLimitedNoise::<2>::new(spec, 7);
        assert_eq!(a.at(0.0), a.at(0.0199), "held within one sample time");
        assert_ne!(a.at(0.0), a.at(0.02));
        // Seeded: the same seed gives the same sequence, another seed another one.
        let draws = |seed: u64| -> Vec<VecN<2>> {
            let mut noise = BandLimitedNoise::<2>::new(spec, seed);
            (0..500).map(|k| noise.at(k as f64 * 0.02)).collect()
        };
        let (first, again, other) = (draws(7), draws(7), draws(8));
        assert_eq!(first, again, "two seed-7 sequences differ");
        let equal = first.iter().zip(&other).filter(|(x, y)| x == y).count();
        assert_eq!(
            equal, 0,
            "{equal} of 500 draws of seed 8 equal those of seed 7"
        );
        // The joints draw independently: not one value shared between them.
        assert!(
            first.iter().all(|v| v[0] != v[1]),
            "joint 1 repeats joint 0"
        );
        let mut b = BandLimitedNoise::<2>::new(spec, 7);
        let (mut sum, mut sum_sq, mut n) = (0.0, 0.0, 0.0);
        for k in 0..20_000 {
            let t = k as f64 * 0.02;
            let v = b.at(t);
            for x in v.iter() {
                sum += x;
                sum_sq += x * x;
                n += 1.0;
            }
        }
        let mean = sum / n;
        let sigma = (sum_sq / n - mean * mean).sqrt();
        assert!((sigma - 2.2360679).abs() < 0.03, "sigma {sigma}");
        assert!(mean.abs() < 0.04, "mean {mean}");
    }

    #[test]
    fn going_back_in_time_replays_and_disabled_is_zero() {
        let mut a = BandLimitedNoise::<2>::new(DisturbanceSpec::default(), 3);
        let first = a.at(0.05);
        a.at(10.0);
        assert_eq!(a.at(0.05), first);
        a.set_enabled(false);
        assert_eq!(a.at(0.07), VecN::<2>::zeros());
    }
}
