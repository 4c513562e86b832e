//! Friction compensation (issue #22 §3): a known viscous plus smooth-Coulomb friction
//! torque, per joint, that the controller adds to its command at the demanded velocity
//! q̇d. It goes beyond the paper's law, so it is off by default. The estimator is fed the
//! applied torque less the compensation, the torque the law meant for the links. Pure.
//!
//! Why q̇d and not the measured q̇: the sliding term makes the measured velocity chatter by
//! about Kr1·dt/M (5e-3 rad/s at 10 kHz), as wide as the smooth sign's vs = 0.01 rad/s, so
//! a compensation at the measured q̇ toggles the Coulomb torque. Under Table 3's conditions
//! with b = 1/0.5 N·m·s/rad and Fc = 0.5/0.3 N·m, compensating at q̇ left m̂1 outside 2 %
//! until 32.7 s (ideal arm: 22.0 s); at q̇d it is inside from 22.4 s.

use crate::model::{JointFriction, VecN};

/// The friction the controller compensates, per joint (no Stribeck hump: the law knows
/// only b q̇ + Fc tanh(q̇ / vs)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionCompensation<const N: usize> {
    pub friction: [JointFriction; N],
}

impl<const N: usize> Default for FrictionCompensation<N> {
    fn default() -> Self {
        Self::OFF
    }
}

impl<const N: usize> FrictionCompensation<N> {
    /// No compensation: the paper's law.
    pub const OFF: Self = Self {
        friction: [JointFriction::NONE; N],
    };

    pub fn is_off(&self) -> bool {
        self.friction.iter().all(JointFriction::is_none)
    }

    /// The torque added to the command at the velocity `qdot_rad_s` (N·m).
    pub fn torque_nm(&self, qdot_rad_s: &VecN<N>) -> VecN<N> {
        VecN::<N>::from_fn(|i, _| self.friction[i].torque_nm(qdot_rad_s[i]))
    }
}
