//! The identification's regressor for a session whose recorded q̇ is not the arm's
//! velocity (a drive's low-pass filtered difference of its encoder, as a CAN arm records
//! it; [`velocity_mismatch`] tells): the arm's equation filtered by one smooth zero-phase
//! kernel, with q̂, q̂' and q̂'' from the recorded q alone and the applied torque filtered by
//! the same kernel, so no filter lag and no encoder step enters the velocity.
//!
//! With g the kernel `(1 − (t/R)²)⁴` on |t| < R, the filtered equation is, to second order
//! in the kernel's width, `M(q̂) q̂'' + V(q̂, q̂') q̂' + G(q̂) + J q̂'' + b q̂' +
//! Fc tanh(q̂'/vs) = s (g∗τ)(t − d) − g∗Td`: linear in the ten parameters, one row per
//! joint at every [`DECIMATE`]th sample. The torque is held over each period, so its
//! filtered value weighs each period by the kernel's exact integral over it (5-point
//! Gauss–Legendre, exact for the polynomial kernel). Rows whose kernel span comes within
//! [`super::windows::SLOW_BAND`] smoothing velocities of zero are left out (the smooth sign
//! is not linear through zero).
//!
//! What it cannot do: the sliding-mode law makes the arm's velocity chatter (a cycle of a
//! few periods, tens of mrad/s) around the slow SR motion, so the true Coulomb torque
//! flips within most periods; filtered, that acts like viscous friction, and Coulomb and
//! viscous friction cannot be told apart from such a session.

use super::Param;
use super::windows::{Cut, Rows, SLOW_BAND, Terms};
use crate::model::{ArmGeometry, VecN};

/// Rows are made at every DECIMATE-th sample.
pub const DECIMATE: usize = 5;
/// The kernel's half-width R (s).
pub const HALF_WIDTH_S: f64 = 0.03;
/// Above this relative mismatch between the recorded q̇ and the recorded q's increments
/// (the trapezoid rule), q̇ is taken not to be the arm's velocity.
pub const MISMATCH_LIMIT: f64 = 0.05;

const GAUSS5: [(f64, f64); 5] = [
    (0.5, 0.284_444_444_444_444_4),
    (0.230_765_344_947_158_45, 0.239_314_335_249_683_23),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_23),
    (0.046_910_077_030_668_0, 0.118_463_442_528_094_54),
    (0.953_089_922_969_332, 0.118_463_442_528_094_54),
];

/// Per joint, `rms(Δq/dt − (q̇ₖ + q̇ₖ₊₁)/2) / rms(Δq/dt)` over the terms' contiguous
/// periods: near 0 when q̇ is the arm's velocity (the trapezoid rule is exact for the
/// torque held over a period), about 0.5 for a drive's 100 Hz filtered difference.
pub fn velocity_mismatch(terms: &Terms) -> [f64; 2] {
    let mut err = [0.0; 2];
    let mut sum = [0.0; 2];
    for m in 0..terms.len().saturating_sub(1) {
        if !terms.period_ok[m] {
            continue;
        }
        for i in 0..2 {
            let raw = (terms.q[m + 1][i] - terms.q[m][i]) / terms.dt_s;
            let trap = 0.5 * (terms.qdot[m][i] + terms.qdot[m + 1][i]);
            err[i] += (raw - trap).powi(2);
            sum[i] += raw * raw;
        }
    }
    [0, 1].map(|i| {
        if sum[i] > 0.0 {
            (err[i] / sum[i]).sqrt()
        } else {
            0.0
        }
    })
}

/// The kernel's taps: on samples (for q̂, q̂', q̂'') and on periods (for the torque).
struct Kernel {
    half: usize,
    w0: Vec<f64>,
    w1: Vec<f64>,
    w2: Vec<f64>,
    /// Period j = −half..half−1 (index j + half): the kernel's integral over it.
    wt: Vec<f64>,
}

impl Kernel {
    fn new(half: usize, dt_s: f64) -> Self {
        let r = half as f64 * dt_s;
        let inside = |x: f64| 1.0 - (x / r).powi(2);
        let g = |x: f64| if x.abs() < r { inside(x).powi(4) } else { 0.0 };
        let g1 = |x: f64| {
            if x.abs() < r {
                -8.0 * x / (r * r) * inside(x).powi(3)
            } else {
                0.0
            }
        };
        let g2 = |x: f64| {
            if x.abs() < r {
                -8.0 / (r * r) * inside(x).powi(3) + 48.0 * x * x / r.powi(4) * inside(x).powi(2)
            } else {
                0.0
            }
        };
        let x = |i: usize| (i as f64 - half as f64) * dt_s;
        let taps = 2 * half + 1;
        // Normalised so each is exact on polynomials: Σw0 = 1, Σw1·x = 1, Σw2·x²/2 = 1.
        let norm = |w: Vec<f64>, moment: &dyn Fn(usize) -> f64| {
            let m: f64 = (0..taps).map(|i| w[i] * moment(i)).sum();
            w.into_iter().map(|v| v / m).collect::<Vec<f64>>()
        };
        // (g∗q)'(t_c) = Σ g'(−x) q = −Σ g'(x) q; (g∗q)'' = Σ g''(x) q (g even).
        let w0 = norm((0..taps).map(|i| g(x(i))).collect(), &|_| 1.0);
        let w1 = norm((0..taps).map(|i| -g1(x(i))).collect(), &|i| x(i));
        let w2 = norm((0..taps).map(|i| g2(x(i))).collect(), &|i| {
            x(i) * x(i) / 2.0
        });
        let wt: Vec<f64> = (0..2 * half)
            .map(|i| {
                let a = x(i);
                GAUSS5.iter().map(|(s, w)| w * dt_s * g(a + s * dt_s)).sum()
            })
            .collect();
        let total: f64 = wt.iter().sum();
        Self {
            half,
            w0,
            w1,
            w2,
            wt: wt.into_iter().map(|w| w / total).collect(),
        }
    }
}

/// The filtered q, q̂' and q̂'' at every sample whose kernel span is inside the terms.
pub struct Smoothed {
    kernel: Kernel,
    q: Vec<VecN<2>>,
    v: Vec<VecN<2>>,
    a: Vec<VecN<2>>,
}

impl Smoothed {
    pub fn new(terms: &Terms) -> Self {
        let half = ((HALF_WIDTH_S / terms.dt_s).round() as usize).max(2);
        let kernel = Kernel::new(half, terms.dt_s);
        let n = terms.len();
        let zero = VecN::<2>::zeros();
        let (mut q, mut v, mut a) = (vec![zero; n], vec![zero; n], vec![zero; n]);
        for c in half..n.saturating_sub(half) {
            for j in 0..=2 * half {
                let x = terms.q[c + j - half];
                q[c] += x * kernel.w0[j];
                v[c] += x * kernel.w1[j];
                a[c] += x * kernel.w2[j];
            }
        }
        Self { kernel, q, v, a }
    }

    pub fn half_width(&self) -> usize {
        self.kernel.half
    }
}

/// Prefix counts of `bad(m)` over m in 0..n.
fn prefix(n: usize, bad: impl Fn(usize) -> bool) -> Vec<u32> {
    let mut out = Vec::with_capacity(n + 1);
    out.push(0);
    for m in 0..n {
        out.push(out[m] + u32::from(bad(m)));
    }
    out
}

/// The rows at `cut.delay`, for the joints in `joints`; `skip_slow[i]`: leave out joint
/// i's rows near zero velocity. The instrument of a row is its coefficients `cut.inst_lag`
/// samples beyond the kernel's span earlier, so the disturbance it filters is another.
pub fn rows(
    terms: &Terms,
    sm: &Smoothed,
    geom: &ArmGeometry<2>,
    vs_rad_s: [f64; 2],
    cut: Cut,
    joints: &[usize],
    skip_slow: [bool; 2],
) -> Rows {
    let (delay, inst_lag) = (cut.delay, cut.inst_lag);
    let mut out = Rows::default();
    let n = terms.len();
    let k = sm.kernel.half;
    let lag = inst_lag + 2 * k;
    let unusable = prefix(n, |m| !terms.period_usable(m, delay));
    let slow: Vec<Vec<u32>> = (0..2)
        .map(|i| prefix(n, |m| sm.v[m][i].abs() < SLOW_BAND * vs_rad_s[i]))
        .collect();
    let coefficients = |c: usize, i: usize| -> ([f64; Param::COUNT], f64) {
        let r = geom.regressors(&sm.q[c], &sm.v[c], &sm.v[c], &sm.a[c]);
        let mut tau = 0.0;
        for (j, w) in sm.kernel.wt.iter().enumerate() {
            tau += w * terms.applied_cmd(c + j - k, delay)[i];
        }
        let mut out = [0.0; Param::COUNT];
        for j in 0..2 {
            out[Param::Mass(j).index()] = r.phi[(i, j)];
        }
        out[Param::TorqueScale(i).index()] = -tau;
        out[Param::Inertia(i).index()] = sm.a[c][i];
        out[Param::Viscous(i).index()] = sm.v[c][i];
        out[Param::Coulomb(i).index()] = (sm.v[c][i] / vs_rad_s[i]).tanh();
        (out, tau)
    };
    let mut c = lag + k;
    while c + k < n {
        let (from, to) = (c - lag - k, c + k);
        if unusable[to] == unusable[from] {
            let mut any = false;
            for &i in joints {
                if skip_slow[i] && slow[i][to] != slow[i][c - k] {
                    continue;
                }
                let (row, tau) = coefficients(c, i);
                out.coeffs.push(row);
                out.inst.push(coefficients(c - lag, i).0);
                out.joint.push(i);
                out.start.push(c);
                out.mean_cmd_nm.push(tau);
                any = true;
            }
            out.windows += usize::from(any);
        }
        c += DECIMATE;
    }
    out
}
