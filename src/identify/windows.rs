//! The identification's regressor: the arm's dynamics integrated over short windows of
//! samples (the momentum form, which needs no acceleration), one row per joint and window,
//! linear in the ten physical parameters of [`Param`].
//!
//! Over a period the true arm obeys
//! `d/dt((M(q) + J) q̇) − Ṁ q̇ + V q̇ + G + b q̇ + Fc tanh(q̇ / vs) = s τ(k − d) − Td`.
//! Integrated from sample a to sample b = a + L, each term is exact or a trapezoid:
//! `[M q̇ + J q̇]ₐᵇ + ∫(−Ṁ q̇ + V q̇ + G) + b (q_b − q_a) + Fc ∫tanh − s Σ τ dt = −∫Td`.
//! Divided by the window's length, a row's coefficients `c` give `c·p` = the window's
//! mean disturbance (N·m), the equation error the fit minimises. The integral over a
//! window is a moving-average (FIR) filter of the equation, decimated by L: the same idea
//! as the paper's first-order κ filter, but offline.

use super::Param;
use crate::model::{ArmGeometry, MatN, VecN};
use crate::recorded::Recorded;
use crate::sample::flags;

/// A period whose velocity comes within this many smoothing velocities of zero is not used
/// for that joint's row.
pub const SLOW_BAND: f64 = 3.0;

/// The 5-point Gauss–Legendre nodes and weights on [0, 1].
const GAUSS5: [(f64, f64); 5] = [
    (0.5, 0.284_444_444_444_444_4),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.046_910_077_030_668_0, 0.118_463_442_528_094_54),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

/// ∫ tanh(q̇ / vs) over the period from `a` to `b` (s), with q̇ between the samples from the
/// cubic Hermite interpolant of q (its ends' q and q̇), by 5-point Gauss–Legendre; and per
/// joint whether q̇ comes near zero (within [`SLOW_BAND`] vs) in the period.
fn smooth_sign_integral(
    a: &crate::sample::Sample<2>,
    b: &crate::sample::Sample<2>,
    dt_s: f64,
    vs_rad_s: [f64; 2],
) -> (VecN<2>, [bool; 2]) {
    let mut out = VecN::<2>::zeros();
    let mut near = [false; 2];
    for i in 0..2 {
        let (q0, q1, v0, v1) = (a.q_rad[i], b.q_rad[i], a.qdot_rad_s[i], b.qdot_rad_s[i]);
        let band = SLOW_BAND * vs_rad_s[i];
        near[i] = v0.abs() < band || v1.abs() < band || v0.signum() != v1.signum();
        for (s, w) in GAUSS5 {
            let v = (6.0 * s * s - 6.0 * s) * (q0 - q1) / dt_s
                + (3.0 * s * s - 4.0 * s + 1.0) * v0
                + (3.0 * s * s - 2.0 * s) * v1;
            near[i] |= v.abs() < band;
            out[i] += w * dt_s * (v / vs_rad_s[i]).tanh();
        }
    }
    (out, near)
}

/// Per-sample terms that do not depend on the delay, and where the usable runs are.
pub struct Terms {
    pub dt_s: f64,
    /// M_j q̇ per unit mass (column j), at each sample.
    p: Vec<MatN<2>>,
    /// Prefix sums of the trapezoids of (−Ṁ q̇ + V q̇ + G) per unit mass.
    h_sum: Vec<MatN<2>>,
    /// Prefix sums of the trapezoids of tanh(q̇ / vs).
    c_sum: Vec<VecN<2>>,
    pub(super) q: Vec<VecN<2>>,
    pub(super) qdot: Vec<VecN<2>>,
    tau: Vec<VecN<2>>,
    /// Whether the period from sample m to m + 1 is usable (running, no fault, the next
    /// sample follows in the same epoch).
    pub(super) period_ok: Vec<bool>,
    /// Per period and joint: whether the velocity comes near zero within it (closer than
    /// [`SLOW_BAND`] smoothing velocities), where the smooth sign turns within the period
    /// and its integral from the samples is unreliable.
    slow: Vec<[bool; 2]>,
    /// The first sample of the epoch each sample belongs to, relative to the range's
    /// start (negative when the epoch began before the range).
    epoch_first: Vec<i64>,
}

impl Terms {
    /// The terms of samples `[from, to)` of `rec`, with smooth-sign velocities `vs`.
    pub fn new(
        rec: &Recorded<2>,
        geom: &ArmGeometry<2>,
        vs_rad_s: [f64; 2],
        range: std::ops::Range<usize>,
    ) -> Self {
        let samples = &rec.samples[range.clone()];
        let n = samples.len();
        let dt_s = 1.0 / rec.epochs[0].scenario.rate_hz;
        let zero = VecN::<2>::zeros();
        let mut p = Vec::with_capacity(n);
        let mut h = Vec::with_capacity(n);
        for s in samples {
            let r = geom.regressors(&s.q_rad, &s.qdot_rad_s, &zero, &zero);
            p.push(r.phi_m1);
            h.push(r.phi_m2 + r.phi_vg);
        }
        let mut h_sum = Vec::with_capacity(n + 1);
        let mut c_sum = Vec::with_capacity(n + 1);
        h_sum.push(MatN::<2>::zeros());
        c_sum.push(zero);
        let mut slow: Vec<[bool; 2]> = Vec::with_capacity(n);
        for m in 0..n {
            let next = (m + 1).min(n - 1);
            h_sum.push(h_sum[m] + (h[m] + h[next]) * (0.5 * dt_s));
            let (c, near_zero) = smooth_sign_integral(&samples[m], &samples[next], dt_s, vs_rad_s);
            c_sum.push(c_sum[m] + c);
            slow.push(near_zero);
        }
        let bad = flags::FAULTED | flags::ESTOP;
        let mut epoch_first = Vec::with_capacity(n);
        let mut period_ok = Vec::with_capacity(n);
        for (m, s) in samples.iter().enumerate() {
            let global = range.start + m;
            let first = rec.epoch_of(global).first;
            epoch_first.push(first);
            let next_ok = samples
                .get(m + 1)
                .is_some_and(|next| rec.epoch_of(global + 1).first == first && next.k == s.k + 1);
            period_ok.push(next_ok && s.flags & flags::RUNNING != 0 && s.flags & bad == 0);
        }
        Self {
            dt_s,
            p,
            h_sum,
            c_sum,
            q: samples.iter().map(|s| s.q_rad).collect(),
            qdot: samples.iter().map(|s| s.qdot_rad_s).collect(),
            tau: samples.iter().map(|s| s.tau_nm).collect(),
            period_ok,
            slow,
            epoch_first: epoch_first
                .into_iter()
                .map(|f| f as i64 - range.start as i64)
                .collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// The torque commanded d samples before m, as the drive applies it over period m:
    /// zero before the epoch's first sample (the drive starts with nothing in flight).
    pub fn applied_cmd(&self, m: usize, delay: usize) -> VecN<2> {
        let from = m as i64 - delay as i64;
        if from < self.epoch_first[m] || from < 0 {
            VecN::<2>::zeros()
        } else {
            self.tau[m - delay]
        }
    }

    /// Whether period m is usable with this delay (its delayed command is in the epoch and
    /// the samples between are contiguous).
    pub(super) fn period_usable(&self, m: usize, delay: usize) -> bool {
        let from = m as i64 - delay as i64;
        if !self.period_ok[m] {
            false
        } else if from < self.epoch_first[m] {
            // Before the epoch's first command: the drive applies zero.
            true
        } else if from < 0 {
            // The command was sent before the range: not in the terms.
            false
        } else {
            self.contiguous(m - delay, m)
        }
    }

    fn contiguous(&self, from: usize, to: usize) -> bool {
        (from..to).all(|x| self.period_ok[x])
    }
}

/// The windows' rows for one delay.
#[derive(Default)]
pub struct Rows {
    /// Per row: the coefficients of every [`Param`], in [`Param::ALL`] order.
    pub coeffs: Vec<[f64; Param::COUNT]>,
    /// Per row: the instrument, the same coefficients over an earlier stretch of the
    /// session (ending `lag` before the window), which the disturbance acting in the
    /// window cannot have moved.
    pub inst: Vec<[f64; Param::COUNT]>,
    /// Per row: its joint (0-based).
    pub joint: Vec<usize>,
    /// Per row: the window's first sample (into the terms' range) and its mean commanded
    /// torque (N·m).
    pub start: Vec<usize>,
    pub mean_cmd_nm: Vec<f64>,
    /// The number of windows.
    pub windows: usize,
}

/// How rows are cut.
#[derive(Debug, Clone, Copy)]
pub struct Cut {
    /// The window length (samples).
    pub len: usize,
    pub delay: usize,
    /// The instrument's stretch (samples) and how long before the window it ends.
    pub inst_len: usize,
    pub inst_lag: usize,
}

/// Joint i's coefficients over samples [a, b).
fn coefficients(
    terms: &Terms,
    a: usize,
    b: usize,
    delay: usize,
    i: usize,
) -> ([f64; Param::COUNT], f64) {
    let dt = terms.dt_s;
    let inv_t = 1.0 / ((b - a) as f64 * dt);
    let mut tau_sum = 0.0;
    for m in a..b {
        tau_sum += terms.applied_cmd(m, delay)[i];
    }
    let mut c = [0.0; Param::COUNT];
    for j in 0..2 {
        c[Param::Mass(j).index()] = (terms.p[b][(i, j)] - terms.p[a][(i, j)]
            + terms.h_sum[b][(i, j)]
            - terms.h_sum[a][(i, j)])
            * inv_t;
    }
    c[Param::TorqueScale(i).index()] = -tau_sum * dt * inv_t;
    c[Param::Inertia(i).index()] = (terms.qdot[b][i] - terms.qdot[a][i]) * inv_t;
    c[Param::Viscous(i).index()] = (terms.q[b][i] - terms.q[a][i]) * inv_t;
    c[Param::Coulomb(i).index()] = (terms.c_sum[b][i] - terms.c_sum[a][i]) * inv_t;
    (c, tau_sum / (b - a) as f64)
}

/// The rows of every window of `cut.len` samples that lies wholly in usable periods and
/// has its instrument's stretch usable too, for the joints in `joints`; `skip_slow[i]`:
/// leave out joint i's windows with a period near zero velocity.
pub fn rows(terms: &Terms, cut: Cut, joints: &[usize], skip_slow: [bool; 2]) -> Rows {
    let mut out = Rows::default();
    let n = terms.len();
    let len = cut.len;
    let back = cut.inst_lag + cut.inst_len;
    let mut a = back;
    while a + len < n {
        // The first unusable period in [a − back, a + len), if any: start after it.
        if let Some(bad) = (a - back..a + len)
            .rev()
            .find(|&m| !terms.period_usable(m, cut.delay))
        {
            a = bad + 1 + back;
            continue;
        }
        let b = a + len;
        let (z0, z1) = (a - back, a - cut.inst_lag);
        let mut any = false;
        for &i in joints {
            if skip_slow[i] && (a..b).any(|m| terms.slow[m][i]) {
                continue;
            }
            let (c, mean) = coefficients(terms, a, b, cut.delay, i);
            let (z, _) = coefficients(terms, z0, z1, cut.delay, i);
            out.coeffs.push(c);
            out.inst.push(z);
            out.joint.push(i);
            out.start.push(a);
            out.mean_cmd_nm.push(mean);
            any = true;
        }
        if any {
            out.windows += 1;
        }
        a = b;
    }
    out
}
