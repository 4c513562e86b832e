//! The simulated drive between the torque command and the arm's joints ([`SimDrive`]): the
//! transport delay in whole periods, the drive's torque unit, the current loop's
//! first-order lag and the torque-constant error, as the scenario's [`DriveEffects`] set
//! them. The controller never sees what it does: the safety decorator reports the clamped
//! command as applied, as it does for a real arm, whose drives do all this physically.
//! Fixed-size state only, so a period does not allocate.

use crate::model::VecN;
use crate::scenario::{DriveEffects, MAX_DELAY_PERIODS};

/// A drive stepped once per control period.
#[derive(Debug, Clone)]
pub struct SimDrive<const N: usize> {
    effects: DriveEffects<N>,
    /// Per joint: the lag's decay over one period, a = exp(−dt/T), and the weight of the
    /// start value in the period's mean, (T/dt)(1 − a); (0, 0) with no lag.
    decay: [f64; N],
    mean_weight: [f64; N],
    /// The commands in flight, oldest at `head` (only the first `delay_periods` are used).
    pending: [VecN<N>; MAX_DELAY_PERIODS],
    head: usize,
    /// The current loop's torque at the start of the coming period (N·m, before the scale).
    loop_nm: VecN<N>,
}

impl<const N: usize> SimDrive<N> {
    /// A drive with `effects` stepped every `dt_secs`, at rest with nothing in flight.
    pub fn new(effects: DriveEffects<N>, dt_secs: f64) -> Self {
        let mut decay = [0.0; N];
        let mut mean_weight = [0.0; N];
        for i in 0..N {
            let t = effects.current_lag_s[i];
            if t > 0.0 {
                decay[i] = (-dt_secs / t).exp();
                mean_weight[i] = t / dt_secs * (1.0 - decay[i]);
            }
        }
        Self {
            effects,
            decay,
            mean_weight,
            pending: [VecN::<N>::zeros(); MAX_DELAY_PERIODS],
            head: 0,
            loop_nm: VecN::<N>::zeros(),
        }
    }

    pub fn effects(&self) -> &DriveEffects<N> {
        &self.effects
    }

    /// Nothing in flight and the current loop at zero (a reset, or a quick stop).
    pub fn reset(&mut self) {
        self.pending = [VecN::<N>::zeros(); MAX_DELAY_PERIODS];
        self.head = 0;
        self.loop_nm = VecN::<N>::zeros();
    }

    /// Takes the command written at this sample and returns the torque the joints get over
    /// the coming period (N·m): the command of `delay_periods` samples ago (zero before the
    /// first), rounded to the drive's unit, through the current loop (its mean over the
    /// period, which the arm integrates exactly as a held torque), times the scale.
    pub fn torque_nm(&mut self, commanded_nm: &VecN<N>) -> VecN<N> {
        // An ideal drive passes the command itself (the lag's arithmetic would turn −0 into 0).
        if self.effects.is_ideal() {
            return *commanded_nm;
        }
        let d = self.effects.delay_periods;
        let due = if d == 0 {
            *commanded_nm
        } else {
            let oldest = self.pending[self.head];
            self.pending[self.head] = *commanded_nm;
            self.head = (self.head + 1) % d;
            oldest
        };
        VecN::<N>::from_fn(|i, _| {
            let q = self.effects.torque_quantum_nm[i];
            let u = if q > 0.0 {
                (due[i] / q).round() * q
            } else {
                due[i]
            };
            let x0 = self.loop_nm[i];
            let mean = u + (x0 - u) * self.mean_weight[i];
            self.loop_nm[i] = u + (x0 - u) * self.decay[i];
            self.effects.torque_scale[i] * mean
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(f: impl FnOnce(&mut DriveEffects<1>)) -> SimDrive<1> {
        let mut e = DriveEffects::<1>::IDEAL;
        f(&mut e);
        SimDrive::new(e, 1e-3)
    }

    #[test]
    fn an_ideal_drive_passes_the_command_bit_for_bit() {
        let mut d = drive(|_| {});
        for x in [0.1 + 0.2, -1e-300, 7.25e5, -0.0] {
            let tau = VecN::<1>::new(x);
            assert_eq!(d.torque_nm(&tau)[0].to_bits(), x.to_bits());
        }
    }

    #[test]
    fn a_delay_of_d_periods_shifts_the_torque_by_d_samples() {
        for delay in 0..=MAX_DELAY_PERIODS {
            let mut d = drive(|e| e.delay_periods = delay);
            let out: Vec<f64> = (0..10)
                .map(|k| d.torque_nm(&VecN::<1>::new(1.0 + k as f64))[0])
                .collect();
            for (k, &got) in out.iter().enumerate() {
                let want = if k < delay {
                    0.0
                } else {
                    1.0 + (k - delay) as f64
                };
                assert_eq!(got, want, "delay {delay}, sample {k}");
            }
        }
    }
}
