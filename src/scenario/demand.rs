//! Demanded joint trajectories with analytic derivatives: sines (the paper's SR demand
//! among them), critically damped filtered step sequences, and hold.

use crate::control::DemandPoint;
use crate::model::VecN;

/// One sine term `amplitude · sin(ω t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineTerm {
    pub amplitude_rad: f64,
    pub omega_rad_s: f64,
    pub phase_rad: f64,
}

/// The demand of one joint.
#[derive(Debug, Clone, PartialEq)]
pub enum JointDemand {
    /// `offset + Σ sine terms`; with no terms this is a hold at `offset`.
    Sines {
        offset_rad: f64,
        terms: Vec<SineTerm>,
    },
    /// Successive critically damped second-order steps, one every `period_s` from t = 0,
    /// starting from 0 rad; step j adds `(level_j − level_{j−1})·(1 − (1 + ωn s) e^{−ωn s})`.
    Steps {
        levels_rad: Vec<f64>,
        period_s: f64,
        wn_rad_s: f64,
    },
}

impl JointDemand {
    /// (position, velocity, acceleration) at `t_s`.
    pub fn at(&self, t_s: f64) -> (f64, f64, f64) {
        match self {
            JointDemand::Sines { offset_rad, terms } => {
                let (mut q, mut qd, mut qdd) = (*offset_rad, 0.0, 0.0);
                for term in terms {
                    let (s, c) = (term.omega_rad_s * t_s + term.phase_rad).sin_cos();
                    let (a, w) = (term.amplitude_rad, term.omega_rad_s);
                    q += a * s;
                    qd += a * w * c;
                    qdd -= a * w * w * s;
                }
                (q, qd, qdd)
            }
            JointDemand::Steps {
                levels_rad,
                period_s,
                wn_rad_s,
            } => {
                let wn = *wn_rad_s;
                let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
                let mut previous = 0.0;
                for (j, level) in levels_rad.iter().enumerate() {
                    let s = t_s - j as f64 * period_s;
                    if s < 0.0 {
                        break;
                    }
                    let delta = level - previous;
                    previous = *level;
                    let decay = (-wn * s).exp();
                    q += delta * (1.0 - (1.0 + wn * s) * decay);
                    qd += delta * wn * wn * s * decay;
                    qdd += delta * wn * wn * (1.0 - wn * s) * decay;
                }
                (q, qd, qdd)
            }
        }
    }
}

/// The demand of every joint of an `N`-joint arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Demand<const N: usize> {
    pub joints: [JointDemand; N],
}

impl<const N: usize> Demand<N> {
    /// qd, q̇d and q̈d at `t_s`. Allocation-free.
    pub fn at(&self, t_s: f64) -> DemandPoint<N> {
        let mut p = DemandPoint {
            q_rad: VecN::<N>::zeros(),
            qdot_rad_s: VecN::<N>::zeros(),
            qddot_rad_s2: VecN::<N>::zeros(),
        };
        for (i, joint) in self.joints.iter().enumerate() {
            let (q, qd, qdd) = joint.at(t_s);
            p.q_rad[i] = q;
            p.qdot_rad_s[i] = qd;
            p.qddot_rad_s2[i] = qdd;
        }
        p
    }

    /// A hold at fixed positions.
    pub fn hold(q_rad: [f64; N]) -> Self {
        Self {
            joints: q_rad.map(|offset_rad| JointDemand::Sines {
                offset_rad,
                terms: Vec::new(),
            }),
        }
    }
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// The paper's SR demand (64), given in degrees with phases in radians.
pub fn sr_demand() -> Demand<2> {
    let term = |amp_deg: f64, omega_rad_s: f64, phase_rad: f64| SineTerm {
        amplitude_rad: deg(amp_deg),
        omega_rad_s,
        phase_rad,
    };
    Demand {
        joints: [
            JointDemand::Sines {
                offset_rad: deg(20.0),
                terms: vec![
                    term(1.0, 0.1, 2.0),
                    term(16.0, 0.2, 10.0),
                    term(18.0, 0.3, 12.0),
                ],
            },
            JointDemand::Sines {
                offset_rad: deg(24.0),
                terms: vec![
                    term(8.0, 0.2, 2.0),
                    term(6.0, 0.3, 10.0),
                    term(9.0, 0.36, 12.0),
                ],
            },
        ],
    }
}

/// The project's Table 5 step sequence (SPEC §7): ωn = 2 rad/s, a step every 10 s.
pub fn steps_demand() -> Demand<2> {
    let steps = |levels_deg: [f64; 6]| JointDemand::Steps {
        levels_rad: levels_deg.iter().map(|d| deg(*d)).collect(),
        period_s: 10.0,
        wn_rad_s: 2.0,
    };
    Demand {
        joints: [
            steps([20.0, -10.0, 25.0, 5.0, -15.0, 10.0]),
            steps([15.0, 5.0, 22.0, 0.0, 18.0, 8.0]),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric_derivative(f: impl Fn(f64) -> f64, t: f64) -> f64 {
        let h = 1e-5;
        (f(t + h) - f(t - h)) / (2.0 * h)
    }

    #[test]
    fn derivatives_are_analytic_and_consistent() {
        for demand in [sr_demand(), steps_demand()] {
            for t in [0.3, 7.7, 12.5, 33.0, 59.9] {
                for j in 0..2 {
                    let joint = &demand.joints[j];
                    let dq = numeric_derivative(|t| joint.at(t).0, t);
                    let ddq = numeric_derivative(|t| joint.at(t).1, t);
                    let (_, qd, qdd) = joint.at(t);
                    assert!((dq - qd).abs() < 1e-6, "joint {j} t {t}: {dq} vs {qd}");
                    assert!((ddq - qdd).abs() < 1e-6, "joint {j} t {t}: {ddq} vs {qdd}");
                }
            }
        }
    }

    /// Formula (64) in degrees, with its analytic first and second derivatives:
    /// (q, q̇, q̈) of each joint at `t`, each a sum of `a·sin(ω t + φ)` terms.
    fn formula_64_deg(joint: usize, t: f64) -> (f64, f64, f64) {
        let (offset, terms): (f64, [(f64, f64, f64); 3]) = match joint {
            0 => (
                20.0,
                [(1.0, 0.1, 2.0), (16.0, 0.2, 10.0), (18.0, 0.3, 12.0)],
            ),
            _ => (24.0, [(8.0, 0.2, 2.0), (6.0, 0.3, 10.0), (9.0, 0.36, 12.0)]),
        };
        let mut out = (offset, 0.0, 0.0);
        for (a, w, phase) in terms {
            out.0 += a * (w * t + phase).sin();
            out.1 += a * w * (w * t + phase).cos();
            out.2 -= a * w * w * (w * t + phase).sin();
        }
        out
    }

    #[test]
    fn sr_demand_matches_formula_64() {
        let d = sr_demand();
        for t in [0.0, 0.5, 3.0, 12.25, 31.4, 47.0, 60.0] {
            let p = d.at(t);
            for j in 0..2 {
                let (q, qd, qdd) = formula_64_deg(j, t);
                let got = (
                    p.q_rad[j].to_degrees(),
                    p.qdot_rad_s[j].to_degrees(),
                    p.qddot_rad_s2[j].to_degrees(),
                );
                assert!(
                    (got.0 - q).abs() < 1e-10
                        && (got.1 - qd).abs() < 1e-10
                        && (got.2 - qdd).abs() < 1e-10,
                    "q{}d at t = {t} s: (q, q̇, q̈) = {got:?} deg, formula (64) gives {:?}",
                    j + 1,
                    (q, qd, qdd)
                );
            }
        }
    }

    #[test]
    fn steps_settle_on_each_level() {
        let d = steps_demand();
        let q = d.at(9.99).q_rad;
        assert!((q[0].to_degrees() - 20.0).abs() < 0.01 && (q[1].to_degrees() - 15.0).abs() < 0.01);
        let q = d.at(29.99).q_rad;
        assert!((q[0].to_degrees() - 25.0).abs() < 0.01 && (q[1].to_degrees() - 22.0).abs() < 0.01);
        assert_eq!(d.at(0.0).q_rad, VecN::<2>::zeros());
    }
}
