//! The controller state and its per-sample step (SPEC §2–5, stepped as in SPEC §7).

use super::compensation::FrictionCompensation;
use super::gains::{Algorithm, GainError, GainWarning, Gains};
use super::linalg::{condition_number, symmetric_extreme_eigenvalues, unit_or_zero};
use crate::model::{ArmGeometry, MatN, VecN};

/// Measured joint state at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const N: usize> {
    pub q_rad: VecN<N>,
    pub qdot_rad_s: VecN<N>,
}

/// The demanded trajectory at one sample: qd, q̇d, q̈d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemandPoint<const N: usize> {
    pub q_rad: VecN<N>,
    pub qdot_rad_s: VecN<N>,
    pub qddot_rad_s2: VecN<N>,
}

/// Everything the controller integrates: filters, W, N, Θ̂ and the LS covariance P.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerState<const N: usize> {
    /// Θ̂, the link-mass estimates (kg).
    pub theta_hat: VecN<N>,
    /// Filter states of φm1, φm2, φvg and τ (κ ẋ + x = input, x(0) = 0).
    pub phi_m1_f: MatN<N>,
    pub phi_m2_f: MatN<N>,
    pub phi_vg_f: MatN<N>,
    pub tau_f: VecN<N>,
    /// The auxiliary matrix W and vector N (29)–(30).
    pub w: MatN<N>,
    pub n: VecN<N>,
    /// LS covariance P.
    pub p: MatN<N>,
}

impl<const N: usize> ControllerState<N> {
    /// The initial state: Θ̂(0) as given, filters and N zero, W(0) = k·I, P(0) = P0·I.
    pub fn initial(theta_hat0: VecN<N>, gains: &Gains<N>) -> Self {
        Self {
            theta_hat: theta_hat0,
            phi_m1_f: MatN::<N>::zeros(),
            phi_m2_f: MatN::<N>::zeros(),
            phi_vg_f: MatN::<N>::zeros(),
            tau_f: VecN::<N>::zeros(),
            w: MatN::<N>::identity() * gains.w0_k,
            n: VecN::<N>::zeros(),
            p: MatN::<N>::identity() * gains.ls_p0,
        }
    }

    /// The first entry of the filters, W, N or P whose magnitude is beyond `bound` (or is
    /// not finite), as (which state, its entry, the value). Θ̂ is bounded separately, by
    /// the scenario's `limits.theta_hat_kg`.
    pub fn first_beyond(&self, bound: f64) -> Option<(&'static str, usize, f64)> {
        let states: [(&'static str, &[f64]); 7] = [
            ("the φm1 filter", self.phi_m1_f.as_slice()),
            ("the φm2 filter", self.phi_m2_f.as_slice()),
            ("the φvg filter", self.phi_vg_f.as_slice()),
            ("the τ filter", self.tau_f.as_slice()),
            ("W", self.w.as_slice()),
            ("N", self.n.as_slice()),
            ("LS P", self.p.as_slice()),
        ];
        states.into_iter().find_map(|(name, values)| {
            values
                .iter()
                .position(|v| v.is_nan() || v.abs() > bound)
                .map(|i| (name, i, values[i]))
        })
    }

    fn is_finite(&self) -> bool {
        let all = |s: &[f64]| s.iter().all(|v| v.is_finite());
        all(self.theta_hat.as_slice())
            && all(self.phi_m1_f.as_slice())
            && all(self.phi_m2_f.as_slice())
            && all(self.phi_vg_f.as_slice())
            && all(self.tau_f.as_slice())
            && all(self.w.as_slice())
            && all(self.n.as_slice())
            && all(self.p.as_slice())
    }
}

/// What one step commands and what it saw, for plots, metrics and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutput<const N: usize> {
    /// The commanded torque τ_k (N·m).
    pub tau_nm: VecN<N>,
    /// The tracking error e = qd − q (rad).
    pub e_rad: VecN<N>,
    /// The sliding variable r = ė + Λe (rad/s).
    pub r: VecN<N>,
    /// The sliding adaptation term R (37); zero for the baselines.
    pub big_r: VecN<N>,
    /// WΘ̂ − N, the measured parameter error.
    pub w_err: VecN<N>,
    /// cond(W) = λmax/λmin; +∞ when W is not positive definite to working precision
    /// (λmin ≤ 0 or subnormal), which is a monitoring figure, not a fault.
    pub cond_w: f64,
    /// λmin(W).
    pub lambda_min_w: f64,
    /// Θ̂_k, the estimates used for τ_k (kg).
    pub theta_hat: VecN<N>,
    /// The filtered regressor φf and filtered torque τf at this sample.
    pub phi_f: MatN<N>,
    pub tau_f: VecN<N>,
    /// The filtered-identity residual φf Θ̂ − τf.
    pub residual: VecN<N>,
}

/// Every entry of the filter states, W, N and P stays within this magnitude; beyond it the
/// state has diverged and the period faults ([`ControllerState::first_beyond`]). It is
/// ten times the largest LS covariance the gain table allows (λmax(P) ≤
/// [`LS_P_MAX_FACTOR`]·P0 with P0 ≤ 1e6), so a bounded P never reaches it.
pub const STATE_BOUND: f64 = 1e10;

/// LS P is bounded by λmax(P) ≤ this many times P0: while P is at the bound, forgetting is
/// switched off (Ṗ = −PφᵀφP), which keeps P below it; below the bound the law is SPEC §5's
/// Ṗ = βP − PφᵀφP exactly ("LS with forgetting factor and a bound on P", Ioannou & Sun,
/// *Robust Adaptive Control*, §4.3.6). Without it, a long rest with β > 0 (no excitation,
/// Ṗ = βP) overflows P after about 700/β s. In the paper's scenarios λmax(P) stays far below
/// 1000·P0, so their results are unchanged to the last digit.
pub const LS_P_MAX_FACTOR: f64 = 1000.0;

/// The LS forgetting rate: β while λmax(P) is below [`LS_P_MAX_FACTOR`]·P0, else 0.
pub fn bounded_gain_forgetting<const N: usize>(beta: f64, p0: f64, p: &MatN<N>) -> f64 {
    let (_, lambda_max) = symmetric_extreme_eigenvalues(p);
    if lambda_max < LS_P_MAX_FACTOR * p0 {
        beta
    } else {
        0.0
    }
}

/// A non-finite number met in a step; the state was left as it was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("non-finite {what} in the controller step")]
pub struct NonFinite {
    pub what: &'static str,
}

/// The paper's controller or one of its baselines, with its integrated state.
#[derive(Debug, Clone)]
pub struct Controller<const N: usize> {
    geometry: ArmGeometry<N>,
    gains: Gains<N>,
    algorithm: Algorithm,
    rate_hz: f64,
    dt_secs: f64,
    theta_hat0: VecN<N>,
    state: ControllerState<N>,
    /// The next state staged by [`Controller::command`], waiting for the applied torque.
    pending: Option<ControllerState<N>>,
    /// The friction compensation added to the command (off: the paper's law), and what it
    /// added to the staged command (N·m), taken back off the applied torque in `adapt`.
    compensation: FrictionCompensation<N>,
    pending_compensation_nm: VecN<N>,
}

impl<const N: usize> Controller<N> {
    /// A controller at rate `rate_hz` with validated gains; returns the paper's warnings.
    pub fn new(
        geometry: ArmGeometry<N>,
        gains: Gains<N>,
        algorithm: Algorithm,
        rate_hz: f64,
        theta_hat0: VecN<N>,
    ) -> Result<(Self, Vec<GainWarning>), GainError> {
        let warnings = gains.validate(rate_hz)?;
        let ctrl = Self {
            geometry,
            gains,
            algorithm,
            rate_hz,
            dt_secs: 1.0 / rate_hz,
            theta_hat0,
            state: ControllerState::initial(theta_hat0, &gains),
            pending: None,
            compensation: FrictionCompensation::OFF,
            pending_compensation_nm: VecN::<N>::zeros(),
        };
        Ok((ctrl, warnings))
    }

    /// A controller whose gains are checked against their ranges only, not against the
    /// rate: for stability sweeps that look past the rate limits (`adaptune-bench
    /// stability`). Runs use [`Self::new`].
    pub fn new_unchecked_rate(
        geometry: ArmGeometry<N>,
        gains: Gains<N>,
        algorithm: Algorithm,
        rate_hz: f64,
        theta_hat0: VecN<N>,
    ) -> Result<Self, GainError> {
        gains.check_ranges()?;
        Ok(Self {
            geometry,
            gains,
            algorithm,
            rate_hz,
            dt_secs: 1.0 / rate_hz,
            theta_hat0,
            state: ControllerState::initial(theta_hat0, &gains),
            pending: None,
            compensation: FrictionCompensation::OFF,
            pending_compensation_nm: VecN::<N>::zeros(),
        })
    }

    /// This controller with `compensation` added to its command (§3 of issue #22).
    pub fn with_compensation(mut self, compensation: FrictionCompensation<N>) -> Self {
        self.compensation = compensation;
        self
    }

    pub fn compensation(&self) -> &FrictionCompensation<N> {
        &self.compensation
    }

    pub fn gains(&self) -> &Gains<N> {
        &self.gains
    }
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }
    pub fn state(&self) -> &ControllerState<N> {
        &self.state
    }
    pub fn dt_secs(&self) -> f64 {
        self.dt_secs
    }
    /// The controller rate f_c (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Replaces the gains bumplessly: all integrated states carry over.
    pub fn set_gains(&mut self, gains: Gains<N>) -> Result<Vec<GainWarning>, GainError> {
        let warnings = gains.validate(self.rate_hz)?;
        self.gains = gains;
        Ok(warnings)
    }

    /// Switches the adaptation law; the integrated states carry over.
    pub fn set_algorithm(&mut self, algorithm: Algorithm) {
        self.algorithm = algorithm;
    }

    /// Takes up `state` as its own (a recording's state at its first sample, so a replay
    /// of a recording started mid-run starts where the live law was).
    pub fn restore_state(&mut self, state: ControllerState<N>) {
        self.pending = None;
        self.state = state;
    }

    /// Puts estimates, filters, W, N and P back to their initial values.
    pub fn reset(&mut self) {
        self.pending = None;
        self.state = ControllerState::initial(self.theta_hat0, &self.gains);
    }

    /// One whole control period with the commanded torque as the applied one:
    /// [`Self::command`] then [`Self::adapt`]. For the tests of the law alone: every run
    /// and replay steps [`crate::engine::Engine::period`] instead.
    pub fn step(
        &mut self,
        meas: &Measurement<N>,
        demand: &DemandPoint<N>,
    ) -> Result<StepOutput<N>, NonFinite> {
        let out = self.command(meas, demand)?;
        self.adapt(&out.tau_nm)?;
        Ok(out)
    }

    /// The first half of a period (SPEC §7 steps 1–4): τ_k from the current state, and
    /// every state derivative that does not need the applied torque. Nothing is advanced
    /// until [`Self::adapt`] is given the torque the plant really applied; a second
    /// `command` before that replaces the first.
    ///
    /// On a non-finite input, output or next state the error names what went non-finite
    /// and nothing is staged.
    pub fn command(
        &mut self,
        meas: &Measurement<N>,
        demand: &DemandPoint<N>,
    ) -> Result<StepOutput<N>, NonFinite> {
        self.pending = None;
        let finite = |v: &VecN<N>| v.iter().all(|x| x.is_finite());
        if !finite(&meas.q_rad) || !finite(&meas.qdot_rad_s) {
            return Err(NonFinite {
                what: "measurement",
            });
        }
        if !finite(&demand.q_rad) || !finite(&demand.qdot_rad_s) || !finite(&demand.qddot_rad_s2) {
            return Err(NonFinite { what: "demand" });
        }
        let g = &self.gains;
        let s = &self.state;
        let lambda = VecN::<N>::from(g.lambda);
        let gamma = VecN::<N>::from(g.gamma);

        // §2: tracking law.
        let e = demand.q_rad - meas.q_rad;
        let e_dot = demand.qdot_rad_s - meas.qdot_rad_s;
        let u = demand.qdot_rad_s + lambda.component_mul(&e);
        let u_dot = demand.qddot_rad_s2 + lambda.component_mul(&e_dot);
        let r = u - meas.qdot_rad_s;
        let reg = self
            .geometry
            .regressors(&meas.q_rad, &meas.qdot_rad_s, &u, &u_dot);
        let use_kr1 = self.algorithm == Algorithm::Novel || g.baseline_kr1;
        let kr1 = if use_kr1 { g.kr1 } else { 0.0 };
        let mut tau = reg.phi * s.theta_hat + unit_or_zero(&r, g.eps_r) * kr1 + r * g.kr2;
        let compensation_nm = if self.compensation.is_off() {
            VecN::<N>::zeros()
        } else {
            let c = self.compensation.torque_nm(&demand.qdot_rad_s);
            tau += c;
            c
        };

        // §3: filtered regressor from the filter states before they are updated.
        let kappa = g.kappa_s;
        let phi_f = (reg.phi_m1 - s.phi_m1_f) / kappa + s.phi_m2_f + s.phi_vg_f;
        let tau_f = s.tau_f;

        // §4–5: W, N, R and the estimate derivative.
        let w_err = s.w * s.theta_hat - s.n;
        let big_r = match self.algorithm {
            Algorithm::Novel => unit_or_zero(&w_err, g.eps_w) * g.omega1 + w_err * g.omega2,
            _ => VecN::<N>::zeros(),
        };
        let phi_t_r = reg.phi.transpose() * r;
        let (theta_dot, p_dot) = match self.algorithm {
            Algorithm::Novel => (gamma.component_mul(&(phi_t_r - big_r)), MatN::<N>::zeros()),
            Algorithm::Gradient => (gamma.component_mul(&phi_t_r), MatN::<N>::zeros()),
            Algorithm::Ls => {
                let p_phi_t = s.p * reg.phi.transpose();
                (
                    p_phi_t * r,
                    s.p * bounded_gain_forgetting(g.ls_beta, g.ls_p0, &s.p)
                        - p_phi_t * reg.phi * s.p,
                )
            }
        };
        let w_dot = (phi_f.transpose() * phi_f - s.w) * g.k_ff;
        let n_dot = (phi_f.transpose() * tau_f - s.n) * g.k_ff;

        let (lambda_min_w, lambda_max_w) = symmetric_extreme_eigenvalues(&s.w);
        let cond_w = condition_number(lambda_min_w, lambda_max_w);
        let out = StepOutput {
            tau_nm: tau,
            e_rad: e,
            r,
            big_r,
            w_err,
            cond_w,
            lambda_min_w,
            theta_hat: s.theta_hat,
            phi_f,
            tau_f,
            residual: phi_f * s.theta_hat - tau_f,
        };

        // §7 step 5: forward Euler on every state but τf, which waits for the applied τ.
        let dt = self.dt_secs;
        let next = ControllerState {
            theta_hat: s.theta_hat + theta_dot * dt,
            phi_m1_f: s.phi_m1_f + (reg.phi_m1 - s.phi_m1_f) * (dt / kappa),
            phi_m2_f: s.phi_m2_f + (reg.phi_m2 - s.phi_m2_f) * (dt / kappa),
            phi_vg_f: s.phi_vg_f + (reg.phi_vg - s.phi_vg_f) * (dt / kappa),
            tau_f: s.tau_f,
            w: s.w + w_dot * dt,
            n: s.n + n_dot * dt,
            p: s.p + p_dot * dt,
        };
        if !finite(&out.tau_nm) {
            return Err(NonFinite { what: "torque" });
        }
        if !next.is_finite() {
            return Err(NonFinite {
                what: "controller state",
            });
        }
        self.pending = Some(next);
        self.pending_compensation_nm = compensation_nm;
        Ok(out)
    }

    /// The second half of a period (SPEC §3, §7 step 5): the τ filter takes the torque the
    /// plant really applied (after any clamp), and every state advances by one Euler step.
    /// Without a [`Self::command`] since the last `adapt` nothing happens.
    pub fn adapt(&mut self, tau_applied_nm: &VecN<N>) -> Result<(), NonFinite> {
        let Some(mut next) = self.pending.take() else {
            return Ok(());
        };
        let s = &self.state;
        let dt_over_kappa = self.dt_secs / self.gains.kappa_s;
        let tau_links_nm = if self.compensation.is_off() {
            *tau_applied_nm
        } else {
            tau_applied_nm - self.pending_compensation_nm
        };
        next.tau_f = s.tau_f + (tau_links_nm - s.tau_f) * dt_over_kappa;
        if !next.tau_f.iter().all(|x| x.is_finite()) {
            return Err(NonFinite {
                what: "applied torque",
            });
        }
        self.state = next;
        Ok(())
    }
}
