//! One control sample: what the loop measured, demanded, commanded and estimated.
//!
//! The unit of telemetry shared by the simulation, the backend, the plots and the
//! recorders. Plain `Copy` data on fixed-size types, so the loop can emit it without
//! allocating.

use crate::control::{DemandPoint, Measurement, StepOutput};
use crate::model::VecN;

/// Status flags carried by every sample (bit set).
pub mod flags {
    /// The controller was running (not paused/stopped) at this sample.
    pub const RUNNING: u8 = 1 << 0;
    /// The plant or loop was faulted: zero torque was commanded.
    pub const FAULTED: u8 = 1 << 1;
    /// The e-stop was active.
    pub const ESTOP: u8 = 1 << 2;
    /// At least one joint's torque was clamped to its limit.
    pub const SATURATED: u8 = 1 << 3;
    /// `q_twin_rad` holds the sim twin's prediction (a twin runs beside the plant).
    pub const TWIN: u8 = 1 << 4;
}

/// One control period's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Sample index k since the run (or last reset) started.
    pub k: u64,
    /// Run time t_k = k·dt (s).
    pub t_s: f64,
    /// Measured joint positions q (rad).
    pub q_rad: VecN<N>,
    /// Demanded positions qd (rad).
    pub qd_rad: VecN<N>,
    /// Demanded velocities q̇d (rad/s).
    pub qd_dot_rad_s: VecN<N>,
    /// Demanded accelerations q̈d (rad/s²).
    pub qd_ddot_rad_s2: VecN<N>,
    /// Measured velocities q̇ (rad/s).
    pub qdot_rad_s: VecN<N>,
    /// The torque applied to the plant τ (N·m): the law's command after the clamp.
    pub tau_nm: VecN<N>,
    /// The disturbance applied over this period (N·m); zero on a real arm.
    pub td_nm: VecN<N>,
    /// Θ̂, the link-mass estimates (kg).
    pub theta_hat_kg: VecN<N>,
    pub cond_w: f64,
    pub lambda_min_w: f64,
    /// The sliding adaptation term R.
    pub big_r: VecN<N>,
    /// WΘ̂ − N.
    pub w_err: VecN<N>,
    /// The sliding variable r (rad/s).
    pub r: VecN<N>,
    /// The sim twin's joint positions at this sample (rad): the model's prediction from the
    /// measured state at the start of the twin's horizon and the applied torques since.
    /// Valid only with the [`flags::TWIN`] bit; zero otherwise.
    pub q_twin_rad: VecN<N>,
    /// [`flags`] bits.
    pub flags: u8,
}

impl<const N: usize> Sample<N> {
    /// Sample 0 at rest: every vector zero, cond(W) = 1 (a placeholder to fill in).
    pub fn zero() -> Self {
        let z = VecN::<N>::zeros();
        Sample {
            k: 0,
            t_s: 0.0,
            q_rad: z,
            qd_rad: z,
            qd_dot_rad_s: z,
            qd_ddot_rad_s2: z,
            qdot_rad_s: z,
            tau_nm: z,
            td_nm: z,
            theta_hat_kg: z,
            cond_w: 1.0,
            lambda_min_w: 0.0,
            big_r: z,
            w_err: z,
            r: z,
            q_twin_rad: z,
            flags: 0,
        }
    }

    /// The record of one running period from what the step saw and produced, with the
    /// step's torque and no disturbance; a plant that clamps or disturbs overrides those.
    pub fn from_step(
        k: u64,
        t_s: f64,
        meas: &Measurement<N>,
        demand: &DemandPoint<N>,
        out: &StepOutput<N>,
    ) -> Self {
        Self {
            k,
            t_s,
            q_rad: meas.q_rad,
            qd_rad: demand.q_rad,
            qd_dot_rad_s: demand.qdot_rad_s,
            qd_ddot_rad_s2: demand.qddot_rad_s2,
            qdot_rad_s: meas.qdot_rad_s,
            tau_nm: out.tau_nm,
            td_nm: VecN::<N>::zeros(),
            theta_hat_kg: out.theta_hat,
            cond_w: out.cond_w,
            lambda_min_w: out.lambda_min_w,
            big_r: out.big_r,
            w_err: out.w_err,
            r: out.r,
            q_twin_rad: VecN::<N>::zeros(),
            flags: flags::RUNNING,
        }
    }

    /// The measurement the controller saw at this sample.
    pub fn measurement(&self) -> Measurement<N> {
        Measurement {
            q_rad: self.q_rad,
            qdot_rad_s: self.qdot_rad_s,
        }
    }

    /// The demand the controller followed at this sample.
    pub fn demand(&self) -> DemandPoint<N> {
        DemandPoint {
            q_rad: self.qd_rad,
            qdot_rad_s: self.qd_dot_rad_s,
            qddot_rad_s2: self.qd_ddot_rad_s2,
        }
    }

    /// The tracking error qd − q (rad).
    pub fn error_rad(&self) -> VecN<N> {
        self.qd_rad - self.q_rad
    }

    /// The sim twin's prediction error q − q_twin (rad), where a twin runs.
    pub fn twin_error_rad(&self) -> Option<VecN<N>> {
        (self.flags & flags::TWIN != 0).then(|| self.q_rad - self.q_twin_rad)
    }
}

/// The per-sample CSV's column names, in order (joints and parameters numbered from 1),
/// without the sim twin's `q_twin1_rad …`: what `adaptune run --csv` writes and every
/// reader and the output plan recognise.
pub fn csv_columns<const N: usize>() -> Vec<String> {
    let mut h = vec!["t_s".to_string()];
    let per = |h: &mut Vec<String>, name: &str, unit: &str| {
        for i in 1..=N {
            h.push(format!("{name}{i}{unit}"));
        }
    };
    per(&mut h, "q", "_rad");
    per(&mut h, "qd", "_rad");
    per(&mut h, "qdot", "_rad_s");
    per(&mut h, "tau", "_nm");
    per(&mut h, "m_hat", "_kg");
    per(&mut h, "m_true", "_kg");
    h.push("cond_w".into());
    h.push("lambda_min_w".into());
    per(&mut h, "R", "");
    per(&mut h, "wtheta_n", "");
    per(&mut h, "qd_dot", "_rad_s");
    per(&mut h, "qd_ddot", "_rad_s2");
    h
}
