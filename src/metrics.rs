//! The paper's performance index E_IAE (63) and the bench figures: time to enter 2%,
//! max cond(W) after 5 s, peak torque, chattering, the RMS tracking error and, beside a
//! CAN plant, the sim twin's RMS error. Pure; fed one sample at a time.

use crate::model::VecN;
use crate::sample::Sample;
use crate::scenario::plausible::{EstimateCheck, EstimateWatch, ImplausibleEstimate};
use serde::Serialize;

/// The band an estimate must enter and stay in, as a fraction of the truth.
pub const CONVERGENCE_BAND: f64 = 0.02;
/// cond(W) is judged after this time, once W has forgotten W(0).
pub const COND_W_AFTER_S: f64 = 5.0;

/// Running sums over a run.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator<const N: usize> {
    dt_secs: f64,
    theta_true: VecN<N>,
    samples: u64,
    iae_mass: VecN<N>,
    iae_q: VecN<N>,
    /// Time of the first sample of the current in-band stretch, per parameter.
    in_band_since: [Option<f64>; N],
    max_cond_w_after: Option<f64>,
    cond_w_infinite_from: Option<f64>,
    cond_w_infinite_samples: u64,
    peak_tau: VecN<N>,
    total_variation: VecN<N>,
    previous_tau: Option<VecN<N>>,
    last_theta: VecN<N>,
    /// Σ(qd − q)² per joint, for the RMS tracking error.
    sq_error_q: VecN<N>,
    /// Σ(q − q_twin)² per joint over the samples a sim twin ran beside, and their count.
    sq_twin: VecN<N>,
    twin_samples: u64,
    /// Estimates no arm can have (below 0 kg, or above a multiple of the mass, held).
    estimate_watch: EstimateWatch<N>,
    implausible: [Option<ImplausibleEstimate>; N],
}

/// The figures of one run (JSON-friendly).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    pub duration_s: f64,
    pub samples: u64,
    /// E_IAE per mass (kg).
    pub iae_mass_kg: Vec<f64>,
    /// E_IAE per joint (rad).
    pub iae_q_rad: Vec<f64>,
    /// Time each estimate entered and then stayed within 2% of the truth (s); `None` if it
    /// was outside at the end.
    pub time_to_2pct_s: Vec<Option<f64>>,
    /// The largest finite cond(W) after 5 s.
    pub max_cond_w_after_5s: Option<f64>,
    /// When cond(W) was first ∞ (W not positive definite, e.g. decayed to nothing during
    /// a long rest at the hanging pose), if ever (s).
    pub cond_w_infinite_from_s: Option<f64>,
    /// How many samples had cond(W) = ∞.
    pub cond_w_infinite_samples: u64,
    pub peak_tau_nm: Vec<f64>,
    /// Mean absolute torque change per second (total variation per second), per joint.
    pub chattering_nm_per_s: Vec<f64>,
    pub final_theta_hat_kg: Vec<f64>,
    pub theta_true_kg: Vec<f64>,
    /// RMS of the tracking error qd − q per joint (rad).
    pub tracking_rms_rad: Vec<f64>,
    /// RMS of q − q_twin per joint over the sim twin's horizons (rad); `None` when no twin
    /// ran beside the plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub twin_rms_rad: Option<Vec<f64>>,
    /// The estimates that were implausible (below 0 kg or above a multiple of the arm's
    /// mass for the scenario's hold), first found first: a warning, see
    /// [`crate::scenario::plausible`].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub implausible_estimates: Vec<ImplausibleEstimate>,
}

impl<const N: usize> MetricsAccumulator<N> {
    /// With the default check of implausible estimates against masses `theta_true`
    /// ([`EstimateCheck::default`]); a scenario's own is set with
    /// [`Self::with_estimate_check`].
    pub fn new(dt_secs: f64, theta_true: VecN<N>) -> Self {
        let nominal: [f64; N] = std::array::from_fn(|i| theta_true[i]);
        Self {
            dt_secs,
            theta_true,
            samples: 0,
            iae_mass: VecN::<N>::zeros(),
            iae_q: VecN::<N>::zeros(),
            in_band_since: [None; N],
            max_cond_w_after: None,
            cond_w_infinite_from: None,
            cond_w_infinite_samples: 0,
            peak_tau: VecN::<N>::zeros(),
            total_variation: VecN::<N>::zeros(),
            previous_tau: None,
            last_theta: VecN::<N>::zeros(),
            sq_error_q: VecN::<N>::zeros(),
            sq_twin: VecN::<N>::zeros(),
            twin_samples: 0,
            estimate_watch: EstimateWatch::new(EstimateCheck::default(), nominal),
            implausible: [None; N],
        }
    }

    /// For a run of `scenario`: its rate, its arm's masses as the truth and its check of
    /// implausible estimates.
    pub fn for_scenario(scenario: &crate::scenario::Scenario<N>) -> Self {
        Self::new(scenario.dt_secs(), scenario.arm.masses_kg)
            .with_estimate_check(scenario.limits.estimates)
    }

    /// The scenario's check of implausible estimates (`limits.theta_hat_*`).
    pub fn with_estimate_check(mut self, check: EstimateCheck) -> Self {
        self.estimate_watch =
            EstimateWatch::new(check, std::array::from_fn(|i| self.theta_true[i]));
        self
    }

    /// Adds one control sample (rectangle rule over its period); an estimate found
    /// implausible with this sample is returned (once per joint and run).
    pub fn push(&mut self, s: &Sample<N>) -> Option<ImplausibleEstimate> {
        self.samples += 1;
        let mass_err = (self.theta_true - s.theta_hat_kg).abs();
        self.iae_mass += mass_err * self.dt_secs;
        self.iae_q += s.error_rad().abs() * self.dt_secs;
        self.sq_error_q += s.error_rad().map(|e| e * e);
        if let Some(twin) = s.twin_error_rad() {
            self.sq_twin += twin.map(|e| e * e);
            self.twin_samples += 1;
        }
        for i in 0..N {
            let inside = mass_err[i] <= CONVERGENCE_BAND * self.theta_true[i].abs();
            match (inside, self.in_band_since[i]) {
                (true, None) => self.in_band_since[i] = Some(s.t_s),
                (false, _) => self.in_band_since[i] = None,
                _ => {}
            }
        }
        if s.cond_w.is_finite() {
            if s.t_s >= COND_W_AFTER_S {
                let m = self.max_cond_w_after.get_or_insert(s.cond_w);
                *m = m.max(s.cond_w);
            }
        } else {
            self.cond_w_infinite_from.get_or_insert(s.t_s);
            self.cond_w_infinite_samples += 1;
        }
        self.peak_tau = self.peak_tau.zip_map(&s.tau_nm, |p, t| p.max(t.abs()));
        if let Some(prev) = self.previous_tau {
            self.total_variation += (s.tau_nm - prev).abs();
        }
        self.previous_tau = Some(s.tau_nm);
        self.last_theta = s.theta_hat_kg;
        let found = self.estimate_watch.observe(s.t_s, &s.theta_hat_kg);
        if let Some(found) = found {
            self.implausible[found.joint] = Some(found);
        }
        found
    }

    /// The figures so far.
    pub fn finish(&self) -> Metrics {
        let duration_s = self.samples as f64 * self.dt_secs;
        let per_time = |v: &VecN<N>| -> Vec<f64> {
            v.iter()
                .map(|x| {
                    if duration_s > 0.0 {
                        x / duration_s
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        Metrics {
            duration_s,
            samples: self.samples,
            iae_mass_kg: per_time(&self.iae_mass),
            iae_q_rad: per_time(&self.iae_q),
            time_to_2pct_s: self.in_band_since.to_vec(),
            max_cond_w_after_5s: self.max_cond_w_after,
            cond_w_infinite_from_s: self.cond_w_infinite_from,
            cond_w_infinite_samples: self.cond_w_infinite_samples,
            peak_tau_nm: self.peak_tau.iter().copied().collect(),
            chattering_nm_per_s: per_time(&self.total_variation),
            final_theta_hat_kg: self.last_theta.iter().copied().collect(),
            theta_true_kg: self.theta_true.iter().copied().collect(),
            tracking_rms_rad: rms(&self.sq_error_q, self.samples),
            twin_rms_rad: (self.twin_samples > 0).then(|| rms(&self.sq_twin, self.twin_samples)),
            implausible_estimates: {
                let mut found: Vec<_> = self.implausible.iter().flatten().copied().collect();
                found.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
                found
            },
        }
    }
}

/// √(Σx²/n) per entry; zero for no samples.
fn rms<const N: usize>(sum_sq: &VecN<N>, n: u64) -> Vec<f64> {
    sum_sq
        .iter()
        .map(|s| if n > 0 { (s / n as f64).sqrt() } else { 0.0 })
        .collect()
}
