//! The discrete-stability check: gain combinations whose forward-Euler step (the fixed-step
//! digital controller of SPEC §7) is near or past its stability limit, as warnings that
//! name the gain, the loop and which way to go. Refusals (κ below its margin, kFF·dt ≥ 1)
//! are in `gains.rs`; these only warn, at validation and in the GUI before a change is
//! sent.
//!
//! Three loops, each a one-step recursion whose pole leaves the unit circle at a figure of
//! 2 (the bounds were found by sweeping with the direct engine, `adaptune-bench
//! stability`, and are tested in `tests/reliability_stability.rs`):
//! - **Velocity loop**: τ = Kr2·r held over a period gives q̇ₖ₊₁ ≈ (I − Kr2·dt·M⁻¹) q̇ₖ, so
//!   the figure is Kr2·dt/λmin(M), λmin(M) the smallest effective inertia over the joint
//!   range.
//! - **Estimator** (novel law): Θ̂ₖ₊₁ ≈ (I − Γ·ω2·W·dt) Θ̂ₖ + …, figure γ·ω2·λmax(W)·dt,
//!   with λmax(W) from the live value where known, else the larger of W(0) = k and
//!   λmax of the mean φᵀφ along the demand (W is a slow average of φfᵀφf).
//! - **LS covariance**: Pₖ₊₁ = Pₖ − dt·PφᵀφP + …, figure P0·λmax(φᵀφ)·dt.

use super::gains::{Algorithm, Gain, GainId, GainWarning, Gains};
use super::law::DemandPoint;
use super::linalg::symmetric_extreme_eigenvalues;
use crate::model::{ArmModel, BERT2_JOINT_NAMES, MatN, VecN};
use crate::numfmt::num;

/// A loop's figure from which the check warns that it is near its stability limit (half
/// the theoretical limit of 2).
pub const NEAR_FIGURE: f64 = 1.0;
/// A loop's figure from which it is past its limit: the sweeps went unstable from about
/// here (Kr2 at 1.5 at 1 kHz and 1.67 at 10 kHz, ω2 at 1.6 with the validation estimate
/// of W and at 2 with the live one), below the one-mode theory's 2 because the loops
/// couple.
pub const PAST_FIGURE: f64 = 1.5;

/// What the check needs besides the gains and the rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityContext<const N: usize> {
    /// The plausible range of the estimates (`limits.theta_hat_kg`), |m̂ᵢ| ≤ this (kg).
    pub theta_hat_max_kg: [f64; N],
    /// λmin(M) over the joint range (kg·m²).
    pub inertia_min: f64,
    /// The joint whose loop that inertia belongs to (index from 0).
    pub inertia_joint: usize,
    /// max λmax(φᵀφ) of the control regressor along the demand (the LS step sees the
    /// instantaneous φ).
    pub phi_sq_max: f64,
    /// λmax of the mean of φᵀφ along the demand: what W, a slow (1/kFF) average of
    /// φfᵀφf, settles near.
    pub phi_sq_mean: f64,
    /// λmax(W) now, where a run is live (the GUI); `None` at validation.
    pub lambda_max_w: Option<f64>,
}

/// The figures of the three loops (each unstable at 2 in theory, from about
/// [`PAST_FIGURE`] in the sweeps) and the sliding step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures<const N: usize> {
    /// Kr2·dt/λmin(M).
    pub velocity: f64,
    /// max over links of γ·ω2·λmax(W)·dt (novel law only; 0 otherwise).
    pub estimator: f64,
    /// P0·λmax(φᵀφ)·dt (LS only; 0 otherwise).
    pub ls: f64,
    /// γᵢ·ω1·dt: how far one step of the sliding adaptation moves m̂ᵢ (kg; novel law only).
    pub sliding_step_kg: [f64; N],
}

/// The name of joint `j` in messages: shoulder/elbow on a 2-joint arm, else `joint j+1`.
pub fn joint_name(j: usize, n: usize) -> String {
    if n == 2 {
        BERT2_JOINT_NAMES[j.min(1)].to_string()
    } else {
        format!("joint {}", j + 1)
    }
}

/// λmin(M) over the joint range, and the joint whose loop it is. M depends on every joint
/// but the first, which is gridded over its range (every 2°, 181 points at most); for
/// N > 3 the grid is the corners and the midpoints of each range.
pub fn smallest_effective_inertia<const N: usize>(
    arm: &ArmModel<N>,
    q_min_rad: &[f64; N],
    q_max_rad: &[f64; N],
) -> (f64, usize) {
    let mut best = (f64::INFINITY, N.saturating_sub(1));
    let mut consider = |q: &VecN<N>| {
        let m = arm.mass_matrix(q);
        let (lo, _) = symmetric_extreme_eigenvalues(&m);
        if lo < best.0 {
            // The loop is the joint with the largest (M⁻¹)_jj: the lightest one to turn.
            let joint = m
                .try_inverse()
                .map(|inv: MatN<N>| {
                    (0..N)
                        .max_by(|&a, &b| inv[(a, a)].total_cmp(&inv[(b, b)]))
                        .unwrap_or(0)
                })
                .unwrap_or(N - 1);
            best = (lo, joint);
        }
    };
    if N == 2 {
        let (lo, hi) = (q_min_rad[1], q_max_rad[1]);
        let steps = (((hi - lo) / 2f64.to_radians()).ceil() as usize).clamp(1, 180);
        for s in 0..=steps {
            let mut q = VecN::<N>::zeros();
            q[1] = lo + (hi - lo) * s as f64 / steps as f64;
            consider(&q);
        }
    } else {
        for pick in 0..3usize.pow(N.saturating_sub(1).min(6) as u32) {
            let mut q = VecN::<N>::zeros();
            let mut code = pick;
            for j in 1..N {
                let f = (code % 3) as f64 / 2.0;
                code /= 3;
                q[j] = q_min_rad[j] + (q_max_rad[j] - q_min_rad[j]) * f;
            }
            consider(&q);
        }
    }
    best
}

/// (max λmax(φᵀφ), λmax(mean φᵀφ)) of the control regressor φ(qd, q̇d, q̇d, q̈d) along
/// demand points (the regressor of perfect tracking).
pub fn regressor_stats<const N: usize>(
    arm: &ArmModel<N>,
    points: impl IntoIterator<Item = DemandPoint<N>>,
) -> (f64, f64) {
    let mut peak = 0.0f64;
    let mut sum = MatN::<N>::zeros();
    let mut count = 0usize;
    for d in points {
        let reg = arm
            .geometry
            .regressors(&d.q_rad, &d.qdot_rad_s, &d.qdot_rad_s, &d.qddot_rad_s2);
        let sq = reg.phi.transpose() * reg.phi;
        peak = peak.max(symmetric_extreme_eigenvalues(&sq).1);
        sum += sq;
        count += 1;
    }
    let mean = if count > 0 {
        symmetric_extreme_eigenvalues(&(sum / count as f64)).1
    } else {
        0.0
    };
    (peak, mean)
}

/// The figures of these gains at `rate_hz` for `algorithm`.
pub fn figures<const N: usize>(
    gains: &Gains<N>,
    algorithm: Algorithm,
    rate_hz: f64,
    ctx: &StabilityContext<N>,
) -> Figures<N> {
    let dt = 1.0 / rate_hz;
    let lambda_w = ctx
        .lambda_max_w
        .filter(|l| l.is_finite())
        .unwrap_or_else(|| gains.w0_k.max(ctx.phi_sq_mean));
    let gamma_max = gains.gamma.iter().copied().fold(0.0, f64::max);
    Figures {
        velocity: gains.kr2 * dt / ctx.inertia_min,
        estimator: if algorithm == Algorithm::Novel {
            gamma_max * gains.omega2 * lambda_w * dt
        } else {
            0.0
        },
        ls: if algorithm == Algorithm::Ls {
            gains.ls_p0 * ctx.phi_sq_max * dt
        } else {
            0.0
        },
        sliding_step_kg: std::array::from_fn(|i| {
            if algorithm == Algorithm::Novel {
                gains.gamma[i] * gains.omega1 * dt
            } else {
                0.0
            }
        }),
    }
}

fn rate_text(rate_hz: f64) -> String {
    if rate_hz >= 1000.0 && (rate_hz / 1000.0).fract() == 0.0 {
        format!("{} kHz", num(rate_hz / 1000.0))
    } else {
        format!("{} Hz", num(rate_hz))
    }
}

fn closeness(figure: f64) -> &'static str {
    if figure >= PAST_FIGURE {
        "is past its stability limit"
    } else {
        "is near its stability limit"
    }
}

/// Warnings for every loop whose figure is at least [`NEAR_FIGURE`], e.g. "Kr2 = 45
/// N·m·s/rad at 1 kHz: the elbow loop is past its stability limit …", and for a sliding
/// step of at least half the estimate's plausible range.
pub fn check<const N: usize>(
    gains: &Gains<N>,
    algorithm: Algorithm,
    rate_hz: f64,
    ctx: &StabilityContext<N>,
) -> Vec<GainWarning> {
    let f = figures(gains, algorithm, rate_hz, ctx);
    let at = rate_text(rate_hz);
    let limit = NEAR_FIGURE;
    let mut out = Vec::new();
    if f.velocity >= limit {
        let id = GainId::from(Gain::Kr2);
        let largest = limit * ctx.inertia_min * rate_hz;
        out.push(GainWarning {
            id,
            message: format!(
                "{id} = {} at {at}: the {} loop {} (Kr2·dt/λmin(M) = {} of 2, λmin(M) = {} kg·m²); keep Kr2 below {} or raise the rate",
                id.value_text(gains.kr2),
                joint_name(ctx.inertia_joint, N),
                closeness(f.velocity),
                num(f.velocity),
                num(ctx.inertia_min),
                num(largest),
            ),
        });
    }
    if f.estimator >= limit {
        let gamma = num(gains.gamma.iter().copied().fold(0.0, f64::max));
        let live = ctx.lambda_max_w.filter(|l| l.is_finite());
        let (id, message) = match live {
            Some(l) => {
                let id = GainId::from(Gain::Omega2);
                (
                    id,
                    format!(
                        "{id} = {} with γ = {gamma} at {at}: the estimator {} (γ·ω2·λmax(W)·dt = {} of 2, with λmax(W) = {} now); lower ω2 or γ, or raise the rate",
                        num(gains.omega2),
                        closeness(f.estimator),
                        num(f.estimator),
                        num(l),
                    ),
                )
            }
            None if gains.w0_k >= ctx.phi_sq_mean => {
                let id = GainId::from(Gain::W0K);
                (
                    id,
                    format!(
                        "{id} = {} with γ = {gamma} and ω2 = {} at {at}: the estimator {} from the start (γ·ω2·λmax(W)·dt = {} of 2, with W(0) = k·I); lower k, ω2 or γ, or raise the rate",
                        num(gains.w0_k),
                        num(gains.omega2),
                        closeness(f.estimator),
                        num(f.estimator),
                    ),
                )
            }
            None => {
                let id = GainId::from(Gain::Omega2);
                (
                    id,
                    format!(
                        "{id} = {} with γ = {gamma} at {at}: the estimator {} (γ·ω2·λmax(W)·dt = {} of 2, with λmax(W) ≈ {} expected along this demand); lower ω2 or γ, or raise the rate",
                        num(gains.omega2),
                        closeness(f.estimator),
                        num(f.estimator),
                        num(ctx.phi_sq_mean),
                    ),
                )
            }
        };
        out.push(GainWarning { id, message });
    }
    if f.ls >= limit {
        let id = GainId::from(Gain::LsP0);
        out.push(GainWarning {
            id,
            message: format!(
                "{id} = {} at {at}: the LS covariance step {} (P0·λmax(φᵀφ)·dt = {} of 2); lower P0 or raise the rate",
                num(gains.ls_p0),
                closeness(f.ls),
                num(f.ls),
            ),
        });
    }
    for i in 0..N {
        let (step, bound) = (f.sliding_step_kg[i], ctx.theta_hat_max_kg[i]);
        if step >= 0.5 * bound {
            let id = GainId::new(Gain::Gamma, i);
            let what = if step >= bound {
                "so the first steps already leave"
            } else {
                "half or more of"
            };
            out.push(GainWarning {
                id,
                message: format!(
                    "{id} = {} with ω1 = {} at {at}: each step of the sliding adaptation moves m̂{} by up to γ·ω1·dt = {} kg, {what} its plausible range ±{} kg (limits.theta_hat_kg); lower {id} or ω1, or raise the rate",
                    num(gains.gamma[i]),
                    num(gains.omega1),
                    i + 1,
                    num(step),
                    num(bound),
                ),
            });
        }
    }
    out
}
