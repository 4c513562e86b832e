//! The closed form of the 2-link arm (BERT II's shoulder and elbow): the same regressors
//! and forward dynamics as the generic unit-term model, written out for N = 2 so that the
//! hot path evaluates four sines instead of Jacobian products and Christoffel sums.
//!
//! Used through the generic API (`ArmGeometry::regressors`, `ArmModel::acceleration`,
//! `rk4_step`) whenever N = 2; `tests/dynamics.rs` holds it equal to the generic model to
//! 1e-12 over random states. Its RK4 step evaluates the sines once per step: the later
//! stages turn them by their small angle offsets (angle addition, with a Taylor series
//! for the offset's sine and cosine).
//!
//! With θ1 = q1, θ2 = q1 + q2, centres of mass at c = l/2 and unit inertias k = (3ρ² + l²)/12,
//! per unit mass of each link:
//! - link 1: M₁ = [[c1² + k1, 0], [0, 0]], G₁ = [g c1 sin θ1, 0], V₁ = Ṁ₁ = 0;
//! - link 2, with a = l1² + c2² + k2, b = l1 c2, d = c2² + k2, s = sin q2:
//!   M₂ = [[a + 2b cos q2, d + b cos q2], [d + b cos q2, d]],
//!   G₂ = [g (l1 sin θ1 + c2 sin θ2), g c2 sin θ2],
//!   V₂ = [[−b s q̇2, −b s (q̇1 + q̇2)], [b s q̇1, 0]] (the Christoffel form),
//!   Ṁ₂ = [[−2b s q̇2, −b s q̇2], [−b s q̇2, 0]].

use super::{ArmGeometry, JointModel, MatN, Regressors, VecN};

/// The geometry's constants (per unit mass).
struct Consts {
    l1: f64,
    c1: f64,
    c2: f64,
    /// M₁(0,0) = c1² + k1.
    m1_00: f64,
    /// b = l1 c2 and d = c2² + k2 of M₂.
    b: f64,
    d: f64,
    g: f64,
}

impl Consts {
    fn new<const N: usize>(geom: &ArmGeometry<N>) -> Self {
        let (l1, l2) = (geom.lengths_m[0], geom.lengths_m[1]);
        let (c1, c2) = (0.5 * l1, 0.5 * l2);
        Self {
            l1,
            c1,
            c2,
            m1_00: c1 * c1 + geom.unit_inertia_m2(0),
            b: l1 * c2,
            d: c2 * c2 + geom.unit_inertia_m2(1),
            g: geom.gravity_m_s2,
        }
    }
}

/// sin and cos of both joint angles.
#[derive(Clone, Copy)]
struct Trig {
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
}

/// Below this |δ| (rad), sin δ and cos δ come from their Taylor series (the first omitted
/// terms, δ⁹/9! and δ¹⁰/10!, are below 3e-24): an RK4 stage's angle step is about q̇·dt/2.
const SMALL_ANGLE_RAD: f64 = 0.01;

fn small_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= SMALL_ANGLE_RAD {
        return x.sin_cos();
    }
    let x2 = x * x;
    let sin = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)));
    let cos = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
    (sin, cos)
}

impl Trig {
    fn new<const N: usize>(q: &VecN<N>) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        Self { s1, c1, s2, c2 }
    }

    /// The angles turned by (δ1, δ2), by the angle-addition formulas.
    fn turned(&self, d1: f64, d2: f64) -> Self {
        let (sd1, cd1) = small_sin_cos(d1);
        let (sd2, cd2) = small_sin_cos(d2);
        Self {
            s1: self.s1 * cd1 + self.c1 * sd1,
            c1: self.c1 * cd1 - self.s1 * sd1,
            s2: self.s2 * cd2 + self.c2 * sd2,
            c2: self.c2 * cd2 - self.s2 * sd2,
        }
    }
}

/// The configuration-dependent numbers of both links at one q.
struct Terms {
    /// M₁(0,0), constant.
    m1_00: f64,
    /// M₂ entries.
    m2_00: f64,
    m2_01: f64,
    m2_11: f64,
    /// b·sin q2, the Coriolis and Ṁ factor.
    bs: f64,
    /// G₁(0) and G₂ per unit mass.
    g1_0: f64,
    g2_0: f64,
    g2_1: f64,
}

impl Terms {
    fn new(k: &Consts, t: &Trig) -> Self {
        let s12 = t.s1 * t.c2 + t.c1 * t.s2;
        Self {
            m1_00: k.m1_00,
            m2_00: k.l1 * k.l1 + k.d + 2.0 * k.b * t.c2,
            m2_01: k.d + k.b * t.c2,
            m2_11: k.d,
            bs: k.b * t.s2,
            g1_0: k.g * k.c1 * t.s1,
            g2_0: k.g * (k.l1 * t.s1 + k.c2 * s12),
            g2_1: k.g * k.c2 * s12,
        }
    }

    /// M₂ x.
    fn m2(&self, x: &[f64; 2]) -> [f64; 2] {
        [
            self.m2_00 * x[0] + self.m2_01 * x[1],
            self.m2_01 * x[0] + self.m2_11 * x[1],
        ]
    }

    /// V₂(q̇) x.
    fn v2(&self, qdot: &[f64; 2], x: &[f64; 2]) -> [f64; 2] {
        [
            -self.bs * (qdot[1] * x[0] + (qdot[0] + qdot[1]) * x[1]),
            self.bs * qdot[0] * x[0],
        ]
    }
}

fn pair<const N: usize>(v: &VecN<N>) -> [f64; 2] {
    [v[0], v[1]]
}

fn set_columns<const N: usize>(m: &mut MatN<N>, col0: [f64; 2], col1: [f64; 2]) {
    m[(0, 0)] = col0[0];
    m[(1, 0)] = col0[1];
    m[(0, 1)] = col1[0];
    m[(1, 1)] = col1[1];
}

/// φ, φm1, φm2 and φvg of SPEC §2–3 for N = 2.
pub(super) fn regressors<const N: usize>(
    geom: &ArmGeometry<N>,
    q: &VecN<N>,
    qdot: &VecN<N>,
    u: &VecN<N>,
    udot: &VecN<N>,
) -> Regressors<N> {
    let t = Terms::new(&Consts::new(geom), &Trig::new(q));
    let (qd, u, ud) = (pair(qdot), pair(u), pair(udot));
    let mut out = Regressors {
        phi: MatN::<N>::zeros(),
        phi_m1: MatN::<N>::zeros(),
        phi_m2: MatN::<N>::zeros(),
        phi_vg: MatN::<N>::zeros(),
    };
    // Link 1: only its (0) row is non-zero, and it has no velocity terms.
    let m2_ud = t.m2(&ud);
    let v2_u = t.v2(&qd, &u);
    set_columns(
        &mut out.phi,
        [t.m1_00 * ud[0] + t.g1_0, 0.0],
        [m2_ud[0] + v2_u[0] + t.g2_0, m2_ud[1] + v2_u[1] + t.g2_1],
    );
    set_columns(&mut out.phi_m1, [t.m1_00 * qd[0], 0.0], t.m2(&qd));
    let bs_qd2 = t.bs * qd[1];
    set_columns(
        &mut out.phi_m2,
        [0.0, 0.0],
        [bs_qd2 * (2.0 * qd[0] + qd[1]), bs_qd2 * qd[0]],
    );
    let v2_qd = t.v2(&qd, &qd);
    set_columns(
        &mut out.phi_vg,
        [t.g1_0, 0.0],
        [v2_qd[0] + t.g2_0, v2_qd[1] + t.g2_1],
    );
    out
}

/// q̈ = M⁻¹(τ − Td − V q̇ − G) with the link masses `theta`, or `None` unless M is
/// positive definite.
pub(super) fn acceleration<const N: usize>(
    geom: &ArmGeometry<N>,
    theta: &VecN<N>,
    q: &VecN<N>,
    qdot: &VecN<N>,
    rhs_nm: &VecN<N>,
) -> Option<VecN<N>> {
    let t = Terms::new(&Consts::new(geom), &Trig::new(q));
    let a = accel(&t, pair(theta), pair(qdot), pair(rhs_nm))?;
    Some(vector(a))
}

fn vector<const N: usize>(x: [f64; 2]) -> VecN<N> {
    let mut v = VecN::<N>::zeros();
    v[0] = x[0];
    v[1] = x[1];
    v
}

/// q̈ from the terms at q, the masses, q̇ and τ − Td.
fn accel(t: &Terms, theta: [f64; 2], qd: [f64; 2], rhs_nm: [f64; 2]) -> Option<[f64; 2]> {
    accel_with(t, theta, qd, rhs_nm, [0.0, 0.0])
}

/// [`accel`] with `extra_kg_m2` on M's diagonal (adding 0.0 leaves every bit as it was).
fn accel_with(
    t: &Terms,
    theta: [f64; 2],
    qd: [f64; 2],
    rhs_nm: [f64; 2],
    extra_kg_m2: [f64; 2],
) -> Option<[f64; 2]> {
    let [m1, m2] = theta;
    let a00 = m1 * t.m1_00 + m2 * t.m2_00 + extra_kg_m2[0];
    let a01 = m2 * t.m2_01;
    let a11 = m2 * t.m2_11 + extra_kg_m2[1];
    let v = t.v2(&qd, &qd);
    let r0 = rhs_nm[0] - m2 * v[0] - m1 * t.g1_0 - m2 * t.g2_0;
    let r1 = rhs_nm[1] - m2 * v[1] - m2 * t.g2_1;
    let det = a00 * a11 - a01 * a01;
    if !(a00 > 0.0 && det > 0.0) {
        return None;
    }
    let inv_det = 1.0 / det;
    Some([
        (a11 * r0 - a01 * r1) * inv_det,
        (a00 * r1 - a01 * r0) * inv_det,
    ])
}

/// One classical RK4 step of the arm (as `integrate::rk4_step`) that evaluates the sines
/// once: each stage turns the start's angles by its small offset.
pub(super) fn rk4_step<const N: usize>(
    geom: &ArmGeometry<N>,
    theta: &VecN<N>,
    q: &VecN<N>,
    qdot: &VecN<N>,
    rhs_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<(VecN<N>, VecN<N>)> {
    let (theta, rhs) = (pair(theta), pair(rhs_nm));
    rk4_with(geom, q, qdot, dt_secs, |t, v| accel(t, theta, v, rhs))
}

/// [`rk4_step`] of the arm with its joints: the reflected inertia on M's diagonal and the
/// friction at each stage's velocity subtracted from τ − Td.
pub(super) fn rk4_step_joints<const N: usize>(
    geom: &ArmGeometry<N>,
    theta: &VecN<N>,
    joints: &JointModel<N>,
    q: &VecN<N>,
    qdot: &VecN<N>,
    rhs_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<(VecN<N>, VecN<N>)> {
    let (theta, rhs) = (pair(theta), pair(rhs_nm));
    let (f, j) = (&joints.friction, &joints.rotor_inertia_kg_m2);
    rk4_with(geom, q, qdot, dt_secs, |t, v| {
        let rhs = [rhs[0] - f[0].torque_nm(v[0]), rhs[1] - f[1].torque_nm(v[1])];
        accel_with(t, theta, v, rhs, [j[0], j[1]])
    })
}

/// The RK4 stages of the 2-link arm with q̈ = `accel_at(terms at q, q̇)`.
fn rk4_with<const N: usize>(
    geom: &ArmGeometry<N>,
    q: &VecN<N>,
    qdot: &VecN<N>,
    dt_secs: f64,
    accel_at: impl Fn(&Terms, [f64; 2]) -> Option<[f64; 2]>,
) -> Option<(VecN<N>, VecN<N>)> {
    let k = Consts::new(geom);
    let (q0, v0) = (pair(q), pair(qdot));
    let base = Trig::new(q);
    // The derivative at q0 + dq, q̇0 + dv.
    let deriv = |dq: [f64; 2], dv: [f64; 2]| -> Option<([f64; 2], [f64; 2])> {
        let trig = if dq == [0.0, 0.0] {
            base
        } else {
            base.turned(dq[0], dq[1])
        };
        let v = [v0[0] + dv[0], v0[1] + dv[1]];
        Some((v, accel_at(&Terms::new(&k, &trig), v)?))
    };
    let scale = |x: [f64; 2], h: f64| [x[0] * h, x[1] * h];
    let h = 0.5 * dt_secs;
    let (k1q, k1v) = deriv([0.0, 0.0], [0.0, 0.0])?;
    let (k2q, k2v) = deriv(scale(k1q, h), scale(k1v, h))?;
    let (k3q, k3v) = deriv(scale(k2q, h), scale(k2v, h))?;
    let (k4q, k4v) = deriv(scale(k3q, dt_secs), scale(k3v, dt_secs))?;
    let w = dt_secs / 6.0;
    let step = |x0: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]| {
        [
            x0[0] + (a[0] + (b[0] + c[0]) * 2.0 + d[0]) * w,
            x0[1] + (a[1] + (b[1] + c[1]) * 2.0 + d[1]) * w,
        ]
    };
    Some((
        vector(step(q0, k1q, k2q, k3q, k4q)),
        vector(step(v0, k1v, k2v, k3v, k4v)),
    ))
}
