//! The simulated joint sensor ([`SimSensor`]): encoder counts, the velocity filter and
//! seeded noise, as the scenario's [`SensorEffects`] set them, and the low-pass filtered
//! backward difference ([`filtered_velocity`]) that the CAN plant also uses on its
//! encoders. An ideal sensor reads the arm's state exactly. Fixed-size state only.

use crate::control::Measurement;
use crate::model::{ArmState, VecN};
use crate::scenario::SensorEffects;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The velocity filter's pole for a cutoff `cutoff_hz` sampled every `period_s`:
/// α = exp(−2π f_c T).
pub fn velocity_filter_alpha(cutoff_hz: f64, period_s: f64) -> f64 {
    (-std::f64::consts::TAU * cutoff_hz * period_s).exp()
}

/// One step of the velocity filter: `α q̇_prev + (1 − α) Δq / Δt` (rad/s), with Δq the
/// position change over the `elapsed_s` since the previous reading.
pub fn filtered_velocity(alpha: f64, prev_qdot_rad_s: f64, dq_rad: f64, elapsed_s: f64) -> f64 {
    let raw = dq_rad / elapsed_s;
    alpha * prev_qdot_rad_s + (1.0 - alpha) * raw
}

/// A joint sensor read once per control period.
#[derive(Debug, Clone)]
pub struct SimSensor<const N: usize> {
    effects: SensorEffects<N>,
    dt_secs: f64,
    /// The velocity filter's α, when q̇ comes from the measured q.
    alpha: Option<f64>,
    rng: ChaCha8Rng,
    /// The previous reading (the filter's memory); `None` before the first.
    last: Option<Measurement<N>>,
}

impl<const N: usize> SimSensor<N> {
    pub fn new(effects: SensorEffects<N>, dt_secs: f64) -> Self {
        Self {
            effects,
            dt_secs,
            alpha: effects
                .velocity_cutoff_hz
                .map(|f| velocity_filter_alpha(f, dt_secs)),
            rng: ChaCha8Rng::seed_from_u64(effects.noise_seed),
            last: None,
        }
    }

    pub fn effects(&self) -> &SensorEffects<N> {
        &self.effects
    }

    /// Forgets the previous reading and restarts the noise from its seed.
    pub fn reset(&mut self) {
        self.rng = ChaCha8Rng::seed_from_u64(self.effects.noise_seed);
        self.last = None;
    }

    fn noise(&mut self, sigma: f64) -> f64 {
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    /// Reads `state`: q rounded to whole encoder counts, plus noise; q̇ exact plus noise, or
    /// the filtered difference of the measured q (0 at the first reading, as on the CAN
    /// plant).
    pub fn measure(&mut self, state: &ArmState<N>) -> Measurement<N> {
        if self.effects.is_ideal() {
            return Measurement {
                q_rad: state.q_rad,
                qdot_rad_s: state.qdot_rad_s,
            };
        }
        let mut m = Measurement {
            q_rad: VecN::<N>::zeros(),
            qdot_rad_s: VecN::<N>::zeros(),
        };
        for i in 0..N {
            let counts = self.effects.counts_per_rev[i];
            let q = state.q_rad[i];
            let q = if counts > 0 {
                let step = std::f64::consts::TAU / f64::from(counts);
                (q / step).round() * step
            } else {
                q
            };
            let (sq, sqd) = (
                self.effects.noise_q_rad[i],
                self.effects.noise_qdot_rad_s[i],
            );
            m.q_rad[i] = q + self.noise(sq);
            let qdot_noise = self.noise(sqd);
            m.qdot_rad_s[i] = match (self.alpha, &self.last) {
                (None, _) => state.qdot_rad_s[i] + qdot_noise,
                (Some(_), None) => 0.0,
                (Some(a), Some(prev)) => filtered_velocity(
                    a,
                    prev.qdot_rad_s[i],
                    m.q_rad[i] - prev.q_rad[i],
                    self.dt_secs,
                ),
            };
        }
        self.last = Some(m);
        m
    }
}
