//! Pure dynamics of a planar serial arm of uniform solid cylinders in the vertical plane.
//!
//! Owns the geometry ([`ArmGeometry`]), the dynamics terms M(q), V(q, q̇), G(q) and Ṁ(q, q̇),
//! the link-mass regressors and the RK4 integrator of the unforced/forced arm, and the true
//! arm's joint friction and reflected inertia ([`JointModel`]), which the controller's
//! model leaves out. Everything here is generic in the number of joints `N`,
//! allocation-free and free of I/O, threads and clocks. Angles are in radians; q = 0 is the link hanging straight down and each
//! joint angle is relative to the previous link. For N = 2 a closed form (`two_link`)
//! stands behind the same API on the hot path.

mod dynamics;
mod geometry;
mod integrate;
mod joint;
mod two_link;

pub use dynamics::{LinkTerms, Regressors};
pub use geometry::{ArmGeometry, ArmModel, BERT2_JOINT_NAMES, BERT2_LINK_NAMES, bert2};
pub use integrate::{
    ArmState, rk4_step, rk4_step_generic, rk4_step_joints, rk4_step_joints_generic,
};
pub use joint::{DEFAULT_SMOOTHING_RAD_S, JointFriction, JointModel, Stribeck};

/// A fixed-size column vector of `N` reals.
pub type VecN<const N: usize> = nalgebra::SVector<f64, N>;
/// A fixed-size `N`×`N` real matrix.
pub type MatN<const N: usize> = nalgebra::SMatrix<f64, N, N>;
