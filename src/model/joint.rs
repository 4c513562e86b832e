//! The joints of the true arm beyond its links: friction per joint (viscous, Coulomb with
//! a smooth sign, an optional Stribeck hump) and the reflected rotor and gear inertia that
//! adds to M's diagonal. The controller's model never includes them (its arm is the
//! nominal one); only the simulated plant integrates them. Pure and allocation-free.

use super::VecN;

/// The Stribeck hump: at rest the friction level is the breakaway torque, and it falls to
/// the Coulomb level as exp(−(q̇ / velocity)²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    /// The friction level at zero velocity (N·m).
    pub breakaway_nm: f64,
    /// The velocity scale of the fall to the Coulomb level (rad/s), > 0.
    pub velocity_rad_s: f64,
}

/// One joint's friction torque, opposing its velocity:
/// `τf(q̇) = b q̇ + [Fc + (Fs − Fc) exp(−(q̇/vst)²)] tanh(q̇ / vs)`, where the Stribeck term
/// is present only with [`Stribeck`]. Every term has the sign of q̇, so q̇·τf ≥ 0: friction
/// only ever removes energy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction {
    /// b (N·m·s/rad), ≥ 0.
    pub viscous_nm_s_per_rad: f64,
    /// Fc (N·m), ≥ 0.
    pub coulomb_nm: f64,
    /// vs of the smooth sign tanh(q̇ / vs) (rad/s), > 0.
    pub smoothing_rad_s: f64,
    pub stribeck: Option<Stribeck>,
}

/// The default smooth-sign velocity vs (rad/s): 0.01 rad/s, about 0.6 °/s.
pub const DEFAULT_SMOOTHING_RAD_S: f64 = 0.01;

impl JointFriction {
    /// No friction.
    pub const NONE: Self = Self {
        viscous_nm_s_per_rad: 0.0,
        coulomb_nm: 0.0,
        smoothing_rad_s: DEFAULT_SMOOTHING_RAD_S,
        stribeck: None,
    };

    /// Whether this joint has no friction at all.
    pub fn is_none(&self) -> bool {
        self.viscous_nm_s_per_rad == 0.0 && self.coulomb_nm == 0.0 && self.stribeck.is_none()
    }

    /// The friction torque at velocity `qdot_rad_s` (N·m), with the sign of the velocity.
    pub fn torque_nm(&self, qdot_rad_s: f64) -> f64 {
        let level = match self.stribeck {
            None => self.coulomb_nm,
            Some(s) => {
                let x = qdot_rad_s / s.velocity_rad_s;
                self.coulomb_nm + (s.breakaway_nm - self.coulomb_nm) * (-x * x).exp()
            }
        };
        self.viscous_nm_s_per_rad * qdot_rad_s + level * (qdot_rad_s / self.smoothing_rad_s).tanh()
    }
}

/// The joint-side effects of an `N`-joint arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointModel<const N: usize> {
    pub friction: [JointFriction; N],
    /// The rotor and gear inertia reflected to each joint (kg·m²), added to M(q)'s
    /// diagonal, ≥ 0.
    pub rotor_inertia_kg_m2: [f64; N],
}

impl<const N: usize> Default for JointModel<N> {
    fn default() -> Self {
        Self::IDEAL
    }
}

impl<const N: usize> JointModel<N> {
    /// Frictionless joints with no reflected inertia: the arm of the paper.
    pub const IDEAL: Self = Self {
        friction: [JointFriction::NONE; N],
        rotor_inertia_kg_m2: [0.0; N],
    };

    /// Whether the joints add nothing to the links' dynamics.
    pub fn is_ideal(&self) -> bool {
        self.friction.iter().all(JointFriction::is_none)
            && self.rotor_inertia_kg_m2.iter().all(|&j| j == 0.0)
    }

    /// The friction torque of every joint at `qdot_rad_s` (N·m).
    pub fn friction_nm(&self, qdot_rad_s: &VecN<N>) -> VecN<N> {
        VecN::<N>::from_fn(|i, _| self.friction[i].torque_nm(qdot_rad_s[i]))
    }

    /// The rotors' kinetic energy ½ Σ Jᵢ q̇ᵢ² (J), to add to the links'
    /// [`super::ArmModel::energy_j`].
    pub fn rotor_energy_j(&self, qdot_rad_s: &VecN<N>) -> f64 {
        (0..N)
            .map(|i| 0.5 * self.rotor_inertia_kg_m2[i] * qdot_rad_s[i] * qdot_rad_s[i])
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_opposes_motion_and_has_its_levels() {
        let f = JointFriction {
            viscous_nm_s_per_rad: 0.5,
            coulomb_nm: 0.3,
            smoothing_rad_s: 0.01,
            stribeck: Some(Stribeck {
                breakaway_nm: 0.6,
                velocity_rad_s: 0.1,
            }),
        };
        for v in [-3.0, -0.05, -1e-4, 1e-4, 0.05, 3.0] {
            assert!(v * f.torque_nm(v) > 0.0, "q̇ = {v}: τf = {}", f.torque_nm(v));
        }
        assert_eq!(f.torque_nm(0.0), 0.0);
        // Fast: Coulomb plus viscous; just past the smoothing band: near breakaway.
        assert!((f.torque_nm(3.0) - (0.3 + 1.5)).abs() < 1e-9);
        assert!((f.torque_nm(0.05) - (0.3 + 0.3 * (-0.25f64).exp() + 0.025)).abs() < 1e-3);
        assert_eq!(f.torque_nm(-2.0), -f.torque_nm(2.0));
    }
}
