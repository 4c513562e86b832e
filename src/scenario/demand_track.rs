//! [`DemandTrack`]: a demand evaluated at consecutive samples t_k = k / f_c, as a control
//! loop asks for it, with one sine evaluation per term every [`ANCHOR_SAMPLES`] samples
//! instead of every sample.
//!
//! Between anchors each sine term's phasor (sin, cos of ω t + φ) turns by ω / f_c per
//! sample by angle addition. The rounding of that rotation grows by about one ulp per
//! sample, and each anchor resets it to the exact value, so a track stays within 1e-13 rad
//! of [`Demand::at`] (tested over a whole 60 s run). Any other sample order (a jump, a
//! restart) re-anchors. Step demands are evaluated exactly every sample.

use super::demand::{Demand, JointDemand};
use crate::control::DemandPoint;
use crate::model::VecN;

/// Samples between exact re-evaluations of every sine term.
pub const ANCHOR_SAMPLES: u64 = 256;

/// One sine term's phase as a unit phasor, and its turn per sample.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phasor {
    sin: f64,
    cos: f64,
    step_sin: f64,
    step_cos: f64,
}

/// A demand with its sine terms' phasors at the last sample asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DemandTrack<const N: usize> {
    demand: Demand<N>,
    rate_hz: f64,
    /// Every sine term of every joint, in joint then term order.
    phasors: Vec<Phasor>,
    /// The sample the phasors are at, if any.
    at_k: Option<u64>,
}

impl<const N: usize> DemandTrack<N> {
    /// A track of `demand` sampled at `rate_hz`.
    pub fn new(demand: Demand<N>, rate_hz: f64) -> Self {
        let mut phasors = Vec::new();
        for joint in &demand.joints {
            if let JointDemand::Sines { terms, .. } = joint {
                for term in terms {
                    let (step_sin, step_cos) = (term.omega_rad_s / rate_hz).sin_cos();
                    phasors.push(Phasor {
                        sin: 0.0,
                        cos: 1.0,
                        step_sin,
                        step_cos,
                    });
                }
            }
        }
        Self {
            demand,
            rate_hz,
            phasors,
            at_k: None,
        }
    }

    pub fn demand(&self) -> &Demand<N> {
        &self.demand
    }

    /// qd, q̇d and q̈d at sample `k`, t_k = k / f_c. Allocation-free.
    pub fn at_sample(&mut self, k: u64) -> DemandPoint<N> {
        let t_s = k as f64 / self.rate_hz;
        let anchor = self.at_k != k.checked_sub(1) || k.is_multiple_of(ANCHOR_SAMPLES);
        self.at_k = Some(k);
        let mut p = DemandPoint {
            q_rad: VecN::<N>::zeros(),
            qdot_rad_s: VecN::<N>::zeros(),
            qddot_rad_s2: VecN::<N>::zeros(),
        };
        let mut next = 0;
        for (i, joint) in self.demand.joints.iter().enumerate() {
            let (q, qd, qdd) = match joint {
                JointDemand::Sines { offset_rad, terms } => {
                    let (mut q, mut qd, mut qdd) = (*offset_rad, 0.0, 0.0);
                    for term in terms {
                        let ph = &mut self.phasors[next];
                        next += 1;
                        if anchor {
                            (ph.sin, ph.cos) = (term.omega_rad_s * t_s + term.phase_rad).sin_cos();
                        } else {
                            let (s, c) = (ph.sin, ph.cos);
                            ph.sin = s * ph.step_cos + c * ph.step_sin;
                            ph.cos = c * ph.step_cos - s * ph.step_sin;
                        }
                        let (a, w) = (term.amplitude_rad, term.omega_rad_s);
                        q += a * ph.sin;
                        qd += a * w * ph.cos;
                        qdd -= a * w * w * ph.sin;
                    }
                    (q, qd, qdd)
                }
                steps => steps.at(t_s),
            };
            p.q_rad[i] = q;
            p.qdot_rad_s[i] = qd;
            p.qddot_rad_s2[i] = qdd;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{sr_demand, steps_demand};

    #[test]
    fn a_track_stays_on_the_exact_demand_over_a_whole_run() {
        for rate_hz in [1000.0, 10_000.0] {
            for demand in [sr_demand(), steps_demand()] {
                let mut track = DemandTrack::new(demand.clone(), rate_hz);
                let mut worst: f64 = 0.0;
                for k in 0..(60.0 * rate_hz) as u64 {
                    let (a, b) = (track.at_sample(k), demand.at(k as f64 / rate_hz));
                    worst = worst
                        .max((a.q_rad - b.q_rad).amax())
                        .max((a.qdot_rad_s - b.qdot_rad_s).amax())
                        .max((a.qddot_rad_s2 - b.qddot_rad_s2).amax());
                }
                assert!(worst < 1e-13, "{rate_hz} Hz: off by {worst:e}");
            }
        }
    }

    #[test]
    fn a_jump_or_restart_re_anchors() {
        let demand = sr_demand();
        let mut track = DemandTrack::new(demand.clone(), 1000.0);
        for k in 0..100 {
            track.at_sample(k);
        }
        for k in [5000, 5001, 0, 1, 37] {
            let exact = demand.at(k as f64 / 1000.0);
            let p = track.at_sample(k);
            assert!((p.q_rad - exact.q_rad).amax() < 1e-15, "k = {k}");
        }
    }
}
