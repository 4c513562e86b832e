//! M(q), V(q, q̇), G(q), Ṁ(q, q̇) and the link-mass regressors, from per-unit-mass link terms.
//!
//! Every term of a planar chain with fixed geometry is linear in the link masses, so the
//! dynamics are built from the terms of each link evaluated with unit mass ("unit terms").
//! Column i of every regressor is the corresponding dynamics term with unit mass on link i
//! and zero on the others (SPEC §1, property 2).

use super::{ArmGeometry, MatN, VecN, two_link};

impl<const N: usize> ArmGeometry<N> {
    /// The four regressors of SPEC §2–3 at one sample: the closed form for N = 2, the unit
    /// link terms ([`LinkTerms::regressors`]) otherwise.
    pub fn regressors(
        &self,
        q_rad: &VecN<N>,
        qdot: &VecN<N>,
        u: &VecN<N>,
        udot: &VecN<N>,
    ) -> Regressors<N> {
        if N == 2 {
            return two_link::regressors(self, q_rad, qdot, u, udot);
        }
        LinkTerms::new(self, q_rad).regressors(qdot, u, udot)
    }
}

/// Per-unit-mass terms of every link at one configuration q.
#[derive(Debug, Clone, Copy)]
pub struct LinkTerms<const N: usize> {
    /// `m_unit[i]` = M_i(q), link i's contribution to M with unit mass.
    pub m_unit: [MatN<N>; N],
    /// `dm_unit[i][k]` = ∂M_i/∂q_k.
    pub dm_unit: [[MatN<N>; N]; N],
    /// `g_unit[i]` = G_i(q), link i's gravity torque with unit mass (N·m/kg).
    pub g_unit: [VecN<N>; N],
}

/// The regressors the controller needs at one sample; column i belongs to link mass i.
#[derive(Debug, Clone, Copy)]
pub struct Regressors<const N: usize> {
    /// φ(q, q̇, u, u̇): φΘ = M u̇ + V u + G.
    pub phi: MatN<N>,
    /// φm1(q, q̇): φm1 Θ = M q̇.
    pub phi_m1: MatN<N>,
    /// φm2(q, q̇): φm2 Θ = −Ṁ q̇.
    pub phi_m2: MatN<N>,
    /// φvg(q, q̇): φvg Θ = V q̇ + G.
    pub phi_vg: MatN<N>,
}

impl<const N: usize> LinkTerms<N> {
    /// Evaluates the unit terms of every link at `q_rad`.
    pub fn new(geom: &ArmGeometry<N>, q_rad: &VecN<N>) -> Self {
        let sc = geom.absolute_sin_cos(q_rad);
        let mut m_unit = [MatN::<N>::zeros(); N];
        let mut dm_unit = [[MatN::<N>::zeros(); N]; N];
        let mut g_unit = [VecN::<N>::zeros(); N];
        for i in 0..N {
            // Lever of link j's direction in the centre of mass of link i.
            let lever = |j: usize| {
                if j < i {
                    geom.lengths_m[j]
                } else {
                    0.5 * geom.lengths_m[i]
                }
            };
            // Translational Jacobian of link i's centre of mass (2×N); column k sums
            // lever_j · (cos θ_j, sin θ_j) over k ≤ j ≤ i.
            let mut jac = nalgebra::SMatrix::<f64, 2, N>::zeros();
            // ∂J/∂q_m (column k sums lever_j · (−sin θ_j, cos θ_j) over max(k, m) ≤ j ≤ i).
            let mut djac = [nalgebra::SMatrix::<f64, 2, N>::zeros(); N];
            for k in 0..=i {
                for (j, &(sin_j, cos_j)) in sc.iter().enumerate().take(i + 1).skip(k) {
                    let a = lever(j);
                    jac[(0, k)] += a * cos_j;
                    jac[(1, k)] += a * sin_j;
                    for dj in djac.iter_mut().take(j + 1) {
                        dj[(0, k)] -= a * sin_j;
                        dj[(1, k)] += a * cos_j;
                    }
                }
            }
            let inertia = geom.unit_inertia_m2(i);
            let mut m_i = jac.transpose() * jac;
            for r in 0..=i {
                for c in 0..=i {
                    m_i[(r, c)] += inertia;
                }
            }
            m_unit[i] = m_i;
            for m in 0..N {
                let t = djac[m].transpose() * jac;
                dm_unit[i][m] = t + t.transpose();
            }
            for k in 0..N {
                g_unit[i][k] = geom.gravity_m_s2 * jac[(1, k)];
            }
        }
        Self {
            m_unit,
            dm_unit,
            g_unit,
        }
    }

    /// M(q) = Σ_i Θ_i M_i(q).
    pub fn mass_matrix(&self, theta: &VecN<N>) -> MatN<N> {
        let mut m = MatN::<N>::zeros();
        for i in 0..N {
            m += self.m_unit[i] * theta[i];
        }
        m
    }

    /// G(q) = Σ_i Θ_i G_i(q).
    pub fn gravity(&self, theta: &VecN<N>) -> VecN<N> {
        let mut g = VecN::<N>::zeros();
        for i in 0..N {
            g += self.g_unit[i] * theta[i];
        }
        g
    }

    /// Ṁ_i(q, q̇) = Σ_k ∂M_i/∂q_k · q̇_k for unit mass on link i.
    pub fn mdot_unit(&self, i: usize, qdot: &VecN<N>) -> MatN<N> {
        let mut out = MatN::<N>::zeros();
        for k in 0..N {
            out += self.dm_unit[i][k] * qdot[k];
        }
        out
    }

    /// V_i(q, q̇), the Christoffel-based Coriolis/centripetal matrix for unit mass on link i:
    /// `V_kj = Σ_m ½(∂M_kj/∂q_m + ∂M_km/∂q_j − ∂M_jm/∂q_k) q̇_m`.
    pub fn coriolis_unit(&self, i: usize, qdot: &VecN<N>) -> MatN<N> {
        let dm = &self.dm_unit[i];
        let mut v = MatN::<N>::zeros();
        for k in 0..N {
            for j in 0..N {
                let mut s = 0.0;
                for m in 0..N {
                    s += 0.5 * (dm[m][(k, j)] + dm[j][(k, m)] - dm[k][(j, m)]) * qdot[m];
                }
                v[(k, j)] = s;
            }
        }
        v
    }

    /// V(q, q̇) = Σ_i Θ_i V_i(q, q̇).
    pub fn coriolis(&self, theta: &VecN<N>, qdot: &VecN<N>) -> MatN<N> {
        let mut v = MatN::<N>::zeros();
        for i in 0..N {
            v += self.coriolis_unit(i, qdot) * theta[i];
        }
        v
    }

    /// Ṁ(q, q̇) = Σ_i Θ_i Ṁ_i(q, q̇).
    pub fn mass_matrix_dot(&self, theta: &VecN<N>, qdot: &VecN<N>) -> MatN<N> {
        let mut md = MatN::<N>::zeros();
        for i in 0..N {
            md += self.mdot_unit(i, qdot) * theta[i];
        }
        md
    }

    /// The general regressor φ(q, q̇, a, b): φΘ = M a + V b + G.
    pub fn regressor(&self, qdot: &VecN<N>, a: &VecN<N>, b: &VecN<N>) -> MatN<N> {
        let mut phi = MatN::<N>::zeros();
        for i in 0..N {
            let col = self.m_unit[i] * a + self.coriolis_unit(i, qdot) * b + self.g_unit[i];
            phi.set_column(i, &col);
        }
        phi
    }

    /// All four regressors the finite-time law uses at one sample, sharing the unit terms.
    pub fn regressors(&self, qdot: &VecN<N>, u: &VecN<N>, udot: &VecN<N>) -> Regressors<N> {
        let mut out = Regressors {
            phi: MatN::<N>::zeros(),
            phi_m1: MatN::<N>::zeros(),
            phi_m2: MatN::<N>::zeros(),
            phi_vg: MatN::<N>::zeros(),
        };
        for i in 0..N {
            let v_i = self.coriolis_unit(i, qdot);
            let md_i = self.mdot_unit(i, qdot);
            let m_i = &self.m_unit[i];
            let g_i = &self.g_unit[i];
            out.phi.set_column(i, &(m_i * udot + v_i * u + g_i));
            out.phi_m1.set_column(i, &(m_i * qdot));
            out.phi_m2.set_column(i, &(-(md_i * qdot)));
            out.phi_vg.set_column(i, &(v_i * qdot + g_i));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::bert2;

    #[test]
    fn hanging_arm_has_no_gravity_torque() {
        let arm = bert2();
        let terms = LinkTerms::new(&arm.geometry, &VecN::<2>::zeros());
        assert!(terms.gravity(&arm.masses_kg).norm() < 1e-12);
    }

    #[test]
    fn horizontal_upper_arm_gravity_matches_hand_formula() {
        // q1 = 90°, q2 = 0: the whole arm is horizontal.
        let arm = bert2();
        let q = VecN::<2>::new(std::f64::consts::FRAC_PI_2, 0.0);
        let g = LinkTerms::new(&arm.geometry, &q).gravity(&arm.masses_kg);
        let (m1, m2) = (2.35, 3.0);
        let (l1, l2) = (0.2735, 0.44);
        let expect_shoulder = 9.81 * (m1 * l1 / 2.0 + m2 * (l1 + l2 / 2.0));
        let expect_elbow = 9.81 * m2 * l2 / 2.0;
        assert!(
            (g[0] - expect_shoulder).abs() < 1e-9,
            "{} vs {expect_shoulder}",
            g[0]
        );
        assert!(
            (g[1] - expect_elbow).abs() < 1e-9,
            "{} vs {expect_elbow}",
            g[1]
        );
    }

    #[test]
    fn two_link_mass_matrix_matches_textbook_closed_form() {
        let arm = bert2();
        let q = VecN::<2>::new(0.3, -0.7);
        let m = arm.mass_matrix(&q);
        let (m1, m2, l1, l2) = (2.35, 3.0, 0.2735, 0.44);
        let (i1, i2) = (
            m1 * arm.geometry.unit_inertia_m2(0),
            m2 * arm.geometry.unit_inertia_m2(1),
        );
        let (c1, c2) = (l1 / 2.0, l2 / 2.0);
        let cos2 = q[1].cos();
        let m11 = m1 * c1 * c1 + i1 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * cos2) + i2;
        let m12 = m2 * (c2 * c2 + l1 * c2 * cos2) + i2;
        let m22 = m2 * c2 * c2 + i2;
        assert!((m[(0, 0)] - m11).abs() < 1e-12);
        assert!((m[(0, 1)] - m12).abs() < 1e-12);
        assert!((m[(1, 0)] - m12).abs() < 1e-12);
        assert!((m[(1, 1)] - m22).abs() < 1e-12);
    }
}
