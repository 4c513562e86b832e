//! Estimates that no arm can have: an m̂ᵢ below 0 kg, or above a multiple of the arm's
//! nominal mass, held for a while. A mis-set arm (a torque scale or sign wrong, unmodelled
//! friction, another arm's preset) drives the estimates there while the tracking still
//! looks fine, so it is worth a warning, though not a fault unless the scenario says so
//! (`limits.theta_hat_implausible_faults`).
//!
//! Why the hold: a sound run's estimates start at 0 and may dip below it while they
//! converge. Measured on the shipped scenarios with all three laws, the longest such dip
//! is 3.3 s (least squares, Table 4) and the largest value 2.1 × the mass (least squares,
//! Table 5). A sign flip keeps m̂ beyond 3 × the mass for 47 s of 60, and a torque scale of
//! 0.5 for 56 s. Pure and allocation-free.

use crate::numfmt::num;

/// An estimate beyond this multiple of the arm's mass is implausible (by default).
pub const DEFAULT_PLAUSIBLE_MULTIPLE: f64 = 3.0;
/// ... once it has stayed implausible this long (s).
pub const DEFAULT_IMPLAUSIBLE_AFTER_S: f64 = 5.0;
/// The longest hold a file may set (s).
pub const MAX_IMPLAUSIBLE_AFTER_S: f64 = 3600.0;

/// When an estimate counts as implausible, and what follows: settings only; the masses
/// it is relative to are the scenario's arm's, given where the watch is made (so they
/// cannot go stale when the arm changes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimateCheck {
    /// Above `multiple` × the nominal mass is implausible (`limits.theta_hat_plausible_multiple`).
    pub multiple: f64,
    /// For at least this long, continuously (`limits.theta_hat_implausible_s`).
    pub after_s: f64,
    /// Whether it is a fault (`limits.theta_hat_implausible_faults`); else a warning.
    pub faults: bool,
}

impl Default for EstimateCheck {
    /// A warning after 5 s below 0 or above 3 × the mass.
    fn default() -> Self {
        Self {
            multiple: DEFAULT_PLAUSIBLE_MULTIPLE,
            after_s: DEFAULT_IMPLAUSIBLE_AFTER_S,
            faults: false,
        }
    }
}

/// One estimate found implausible.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ImplausibleEstimate {
    /// The joint (from 0).
    pub joint: usize,
    /// When it had been implausible for the hold (s).
    pub t_s: f64,
    /// Its value then (kg).
    pub value_kg: f64,
    /// The range it left: [0, max_kg].
    pub max_kg: f64,
    pub nominal_kg: f64,
    /// How long it had been outside (s).
    pub held_s: f64,
}

impl std::fmt::Display for ImplausibleEstimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let j = self.joint + 1;
        let side = if self.value_kg < 0.0 {
            "below 0 kg".to_string()
        } else {
            format!(
                "above {} kg ({} × the arm's {} kg)",
                num(self.max_kg),
                num(self.max_kg / self.nominal_kg),
                num(self.nominal_kg)
            )
        };
        write!(
            f,
            "implausible estimate: m̂{j} = {} kg at t = {} s, {side} for {} s; no arm has that mass, so the arm is likely not the model: check joint {j}'s torque scale and sign, friction, and that the arm preset is this arm's",
            num(self.value_kg),
            num(self.t_s),
            num(self.held_s)
        )
    }
}

/// Watches the estimates sample by sample; each joint is reported once per run.
#[derive(Debug, Clone)]
pub struct EstimateWatch<const N: usize> {
    check: EstimateCheck,
    /// The arm's masses the estimates should converge to (kg).
    nominal_kg: [f64; N],
    /// When each estimate left its range, while it stays out.
    outside_since_s: [Option<f64>; N],
    reported: [bool; N],
}

impl<const N: usize> EstimateWatch<N> {
    pub fn new(check: EstimateCheck, nominal_kg: [f64; N]) -> Self {
        Self {
            check,
            nominal_kg,
            outside_since_s: [None; N],
            reported: [false; N],
        }
    }

    pub fn check(&self) -> &EstimateCheck {
        &self.check
    }

    /// A new run: nothing outside, nothing reported.
    pub fn reset(&mut self) {
        self.outside_since_s = [None; N];
        self.reported = [false; N];
    }

    /// The estimates at `t_s`; the first joint that has now been implausible for the hold
    /// and was not reported yet (at most one per call; the others follow on later calls).
    pub fn observe(
        &mut self,
        t_s: f64,
        theta_hat_kg: &crate::model::VecN<N>,
    ) -> Option<ImplausibleEstimate> {
        let mut found = None;
        for i in 0..N {
            let m = theta_hat_kg[i];
            let max_kg = self.check.multiple * self.nominal_kg[i];
            let outside = m < 0.0 || m > max_kg;
            if !outside {
                self.outside_since_s[i] = None;
                continue;
            }
            let since = *self.outside_since_s[i].get_or_insert(t_s);
            let held_s = t_s - since;
            if found.is_none() && !self.reported[i] && held_s >= self.check.after_s {
                self.reported[i] = true;
                found = Some(ImplausibleEstimate {
                    joint: i,
                    t_s,
                    value_kg: m,
                    max_kg,
                    nominal_kg: self.nominal_kg[i],
                    held_s,
                });
            }
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VecN;

    fn watch(after_s: f64) -> EstimateWatch<2> {
        EstimateWatch::new(
            EstimateCheck {
                after_s,
                ..EstimateCheck::default()
            },
            [2.0, 3.0],
        )
    }

    #[test]
    fn a_dip_shorter_than_the_hold_is_quiet_and_a_longer_one_is_named_once() {
        let mut w = watch(1.0);
        let dip = VecN::<2>::new(-0.5, 3.0);
        let fine = VecN::<2>::new(2.0, 3.0);
        for k in 0..900 {
            assert_eq!(w.observe(k as f64 * 1e-3, &dip), None);
        }
        assert_eq!(w.observe(0.9, &fine), None);
        let mut found = Vec::new();
        for k in 1000..4000 {
            found.extend(w.observe(k as f64 * 1e-3, &dip));
        }
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].joint, 0);
        assert!((found[0].t_s - 2.0).abs() < 1e-9, "{:?}", found[0]);
        assert!(
            found[0].to_string().contains("m̂1 = -0.5 kg"),
            "{}",
            found[0]
        );
        assert!(found[0].to_string().contains("below 0 kg"), "{}", found[0]);
    }

    #[test]
    fn above_the_multiple_names_the_joint_and_the_bound() {
        let mut w = watch(0.0);
        let high = VecN::<2>::new(2.0, 9.5);
        let e = w.observe(0.0, &high).expect("named at once with no hold");
        assert_eq!(e.joint, 1);
        assert_eq!(e.max_kg, 9.0);
        let text = e.to_string();
        assert!(text.contains("m̂2 = 9.5 kg"), "{text}");
        assert!(text.contains("above 9 kg (3 × the arm's 3 kg)"), "{text}");
        assert!(text.contains("torque scale and sign"), "{text}");
        // Exactly at the bound is still plausible.
        let mut w = watch(0.0);
        assert_eq!(w.observe(0.0, &VecN::<2>::new(6.0, 9.0)), None);
    }

    #[test]
    fn two_joints_are_named_on_successive_samples_and_reset_rearms() {
        let mut w = watch(0.0);
        let both = VecN::<2>::new(-1.0, -1.0);
        assert_eq!(w.observe(0.0, &both).map(|e| e.joint), Some(0));
        assert_eq!(w.observe(0.001, &both).map(|e| e.joint), Some(1));
        assert_eq!(w.observe(0.002, &both), None);
        w.reset();
        assert_eq!(w.observe(0.003, &both).map(|e| e.joint), Some(0));
    }
}
