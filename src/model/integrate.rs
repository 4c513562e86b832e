//! Forward dynamics and the fixed-step RK4 integrator of the arm, with τ and Td held, and
//! optionally with the joints' friction and reflected inertia ([`rk4_step_joints`]).

use super::{ArmModel, JointModel, LinkTerms, VecN, two_link};

/// Joint positions (rad) and velocities (rad/s) of the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmState<const N: usize> {
    pub q_rad: VecN<N>,
    pub qdot_rad_s: VecN<N>,
}

impl<const N: usize> ArmModel<N> {
    /// Joint accelerations q̈ = M⁻¹ (τ − Td − V q̇ − G), or `None` when M is not positive
    /// definite (which a physical chain never is, but a corrupted state may be). The
    /// closed form for N = 2, [`Self::acceleration_generic`] otherwise.
    pub fn acceleration(
        &self,
        state: &ArmState<N>,
        tau_nm: &VecN<N>,
        td_nm: &VecN<N>,
    ) -> Option<VecN<N>> {
        if N == 2 {
            return two_link::acceleration(
                &self.geometry,
                &self.masses_kg,
                &state.q_rad,
                &state.qdot_rad_s,
                &(tau_nm - td_nm),
            );
        }
        self.acceleration_generic(state, tau_nm, td_nm)
    }

    /// [`Self::acceleration`] from the unit link terms, for any N.
    pub fn acceleration_generic(
        &self,
        state: &ArmState<N>,
        tau_nm: &VecN<N>,
        td_nm: &VecN<N>,
    ) -> Option<VecN<N>> {
        let terms = LinkTerms::new(&self.geometry, &state.q_rad);
        let m = terms.mass_matrix(&self.masses_kg);
        let v = terms.coriolis(&self.masses_kg, &state.qdot_rad_s);
        let rhs = tau_nm - td_nm - v * state.qdot_rad_s - terms.gravity(&self.masses_kg);
        m.cholesky().map(|c| c.solve(&rhs))
    }
}

/// Advances the arm by one classical RK4 step of `dt_secs`, holding `tau_nm` and the
/// disturbance `td_nm` constant over the step (zero-order hold, SPEC §7 step 6).
/// Returns `None` if the mass matrix stopped being positive definite.
pub fn rk4_step<const N: usize>(
    arm: &ArmModel<N>,
    state: &ArmState<N>,
    tau_nm: &VecN<N>,
    td_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<ArmState<N>> {
    if N == 2 {
        let (q_rad, qdot_rad_s) = two_link::rk4_step(
            &arm.geometry,
            &arm.masses_kg,
            &state.q_rad,
            &state.qdot_rad_s,
            &(tau_nm - td_nm),
            dt_secs,
        )?;
        return Some(ArmState { q_rad, qdot_rad_s });
    }
    rk4_step_generic(arm, state, tau_nm, td_nm, dt_secs)
}

/// [`rk4_step`] on [`ArmModel::acceleration_generic`], for any N.
pub fn rk4_step_generic<const N: usize>(
    arm: &ArmModel<N>,
    state: &ArmState<N>,
    tau_nm: &VecN<N>,
    td_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<ArmState<N>> {
    rk4(state, dt_secs, |s| {
        arm.acceleration_generic(s, tau_nm, td_nm)
    })
}

/// One classical RK4 step of `dt_secs` from `state` with the accelerations `accel` gives
/// (`None` stops the step): the one integrator under both generic steps.
fn rk4<const N: usize>(
    state: &ArmState<N>,
    dt_secs: f64,
    accel: impl Fn(&ArmState<N>) -> Option<VecN<N>>,
) -> Option<ArmState<N>> {
    let deriv = |s: &ArmState<N>| Some((s.qdot_rad_s, accel(s)?));
    let offset = |d: &(VecN<N>, VecN<N>), h: f64| ArmState {
        q_rad: state.q_rad + d.0 * h,
        qdot_rad_s: state.qdot_rad_s + d.1 * h,
    };
    let k1 = deriv(state)?;
    let k2 = deriv(&offset(&k1, 0.5 * dt_secs))?;
    let k3 = deriv(&offset(&k2, 0.5 * dt_secs))?;
    let k4 = deriv(&offset(&k3, dt_secs))?;
    let w = dt_secs / 6.0;
    Some(ArmState {
        q_rad: state.q_rad + (k1.0 + (k2.0 + k3.0) * 2.0 + k4.0) * w,
        qdot_rad_s: state.qdot_rad_s + (k1.1 + (k2.1 + k3.1) * 2.0 + k4.1) * w,
    })
}

/// [`rk4_step`] of the arm with its joints ([`JointModel`]): M(q) + diag(J) and the
/// friction at each stage's velocity, with τ and Td held. Ideal joints take
/// [`rk4_step`] itself, so the paper's arm steps bit for bit as without joints.
pub fn rk4_step_joints<const N: usize>(
    arm: &ArmModel<N>,
    joints: &JointModel<N>,
    state: &ArmState<N>,
    tau_nm: &VecN<N>,
    td_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<ArmState<N>> {
    if joints.is_ideal() {
        return rk4_step(arm, state, tau_nm, td_nm, dt_secs);
    }
    if N == 2 {
        let (q_rad, qdot_rad_s) = two_link::rk4_step_joints(
            &arm.geometry,
            &arm.masses_kg,
            joints,
            &state.q_rad,
            &state.qdot_rad_s,
            &(tau_nm - td_nm),
            dt_secs,
        )?;
        return Some(ArmState { q_rad, qdot_rad_s });
    }
    rk4_step_joints_generic(arm, joints, state, tau_nm, td_nm, dt_secs)
}

/// [`rk4_step_joints`] from the unit link terms, for any N.
pub fn rk4_step_joints_generic<const N: usize>(
    arm: &ArmModel<N>,
    joints: &JointModel<N>,
    state: &ArmState<N>,
    tau_nm: &VecN<N>,
    td_nm: &VecN<N>,
    dt_secs: f64,
) -> Option<ArmState<N>> {
    let accel = |s: &ArmState<N>| -> Option<VecN<N>> {
        let terms = LinkTerms::new(&arm.geometry, &s.q_rad);
        let mut m = terms.mass_matrix(&arm.masses_kg);
        for i in 0..N {
            m[(i, i)] += joints.rotor_inertia_kg_m2[i];
        }
        let v = terms.coriolis(&arm.masses_kg, &s.qdot_rad_s);
        let rhs = tau_nm
            - td_nm
            - joints.friction_nm(&s.qdot_rad_s)
            - v * s.qdot_rad_s
            - terms.gravity(&arm.masses_kg);
        m.cholesky().map(|c| c.solve(&rhs))
    };
    rk4(state, dt_secs, accel)
}
