//! Arm geometry (lengths, radii, gravity), the true link masses and the BERT II preset.

use super::{MatN, VecN};

/// Joint names of the BERT II preset, in joint order.
pub const BERT2_JOINT_NAMES: [&str; 2] = ["shoulder", "elbow"];
/// Link names of the BERT II preset, in link order.
pub const BERT2_LINK_NAMES: [&str; 2] = ["upper_arm", "forearm"];

/// The known geometry of an `N`-link planar chain of uniform solid cylinders.
///
/// Lengths and radii are known; the link masses are the unknown parameters Θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmGeometry<const N: usize> {
    /// Link lengths, joint axis to joint axis (m).
    pub lengths_m: [f64; N],
    /// Cylinder radii (m).
    pub radii_m: [f64; N],
    /// Gravitational acceleration (m/s²), acting along −y.
    pub gravity_m_s2: f64,
}

impl<const N: usize> ArmGeometry<N> {
    /// Inertia of link `i` about its centre of mass per unit mass (m²): `(3ρ² + l²)/12`.
    pub fn unit_inertia_m2(&self, i: usize) -> f64 {
        let (l, rho) = (self.lengths_m[i], self.radii_m[i]);
        (3.0 * rho * rho + l * l) / 12.0
    }

    /// Absolute link angles θ_j = Σ_{k≤j} q_k, as (sin θ_j, cos θ_j) pairs.
    pub fn absolute_sin_cos(&self, q_rad: &VecN<N>) -> [(f64, f64); N] {
        let mut out = [(0.0, 1.0); N];
        let mut theta = 0.0;
        for (j, sc) in out.iter_mut().enumerate() {
            theta += q_rad[j];
            *sc = theta.sin_cos();
        }
        out
    }

    /// The end point of each link (m), with the base at the origin, x horizontal and y up.
    pub fn link_end_points_m(&self, q_rad: &VecN<N>) -> [[f64; 2]; N] {
        let sc = self.absolute_sin_cos(q_rad);
        let mut out = [[0.0; 2]; N];
        let (mut x, mut y) = (0.0, 0.0);
        for j in 0..N {
            x += self.lengths_m[j] * sc[j].0;
            y -= self.lengths_m[j] * sc[j].1;
            out[j] = [x, y];
        }
        out
    }
}

/// An arm: its geometry together with the true link masses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmModel<const N: usize> {
    pub geometry: ArmGeometry<N>,
    /// True link masses Θ (kg).
    pub masses_kg: VecN<N>,
}

impl<const N: usize> ArmModel<N> {
    /// The mass matrix M(q) with the true masses.
    pub fn mass_matrix(&self, q_rad: &VecN<N>) -> MatN<N> {
        super::LinkTerms::new(&self.geometry, q_rad).mass_matrix(&self.masses_kg)
    }

    /// Total mechanical energy (J): kinetic ½ q̇ᵀ M q̇ plus gravitational potential,
    /// with zero potential at the base height.
    pub fn energy_j(&self, q_rad: &VecN<N>, qdot_rad_s: &VecN<N>) -> f64 {
        let m = self.mass_matrix(q_rad);
        let kinetic = 0.5 * qdot_rad_s.dot(&(m * qdot_rad_s));
        let sc = self.geometry.absolute_sin_cos(q_rad);
        let mut potential = 0.0;
        let mut y_joint = 0.0;
        for (i, &(_, cos_i)) in sc.iter().enumerate() {
            let l = self.geometry.lengths_m[i];
            let y_com = y_joint - 0.5 * l * cos_i;
            potential += self.masses_kg[i] * self.geometry.gravity_m_s2 * y_com;
            y_joint -= l * cos_i;
        }
        kinetic + potential
    }
}

/// The BERT II shoulder/elbow preset of SPEC §1 (Table 1 of the paper).
pub fn bert2() -> ArmModel<2> {
    ArmModel {
        geometry: ArmGeometry {
            lengths_m: [0.2735, 0.44],
            radii_m: [0.05, 0.05],
            gravity_m_s2: 9.81,
        },
        masses_kg: VecN::<2>::new(2.35, 3.0),
    }
}
