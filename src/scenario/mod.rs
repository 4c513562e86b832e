//! Pure experiment definitions: demands, the disturbance, initial state and run length.
//!
//! Owns the typed [`Scenario`] (validated, in SI units and radians), its safety
//! [`Limits`], its plant-side [`ArmEffects`], the pure [`DemandSpec`] and the paper's
//! shipped scenarios with their published tables ([`paper`]). Files are parsed in `config` into these types; nothing
//! here reads files or clocks, or imports `config`, `plant`, `backend`, `gui`, `record`
//! or `cli` (a test greps for that).

mod demand;
mod demand_spec;
mod demand_track;
mod disturbance;
mod effects;
mod limits;
pub mod paper;
pub mod plausible;
pub mod twin_settings;

pub use demand::{Demand, JointDemand, SineTerm, sr_demand, steps_demand};
pub use demand_spec::{DemandSpec, SineJointSpec, SineTermSpec};
pub use demand_track::{ANCHOR_SAMPLES, DemandTrack};
pub use disturbance::{BandLimitedNoise, DisturbanceSpec};
pub use effects::{ArmEffects, DriveEffects, MAX_DELAY_PERIODS, SensorEffects};
pub use limits::{BERT2_LIMITS_DEG, Limits};

use crate::control::stability::{self, StabilityContext};
use crate::control::{Algorithm, Controller, FrictionCompensation, GainError, GainWarning, Gains};
use crate::model::{ArmModel, VecN};

/// A value in a scenario that cannot be used, naming the field as in a file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct FieldError {
    pub field: String,
    pub message: String,
}

/// Where a run starts. `q_rad = None` starts on the demand, q(0) = qd(0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState<const N: usize> {
    pub q_rad: Option<VecN<N>>,
    pub qdot_rad_s: VecN<N>,
    /// Θ̂(0) (kg).
    pub theta_hat_kg: VecN<N>,
}

impl<const N: usize> Default for InitialState<N> {
    fn default() -> Self {
        Self {
            q_rad: None,
            qdot_rad_s: VecN::<N>::zeros(),
            theta_hat_kg: VecN::<N>::zeros(),
        }
    }
}

/// A complete, validated experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario<const N: usize> {
    pub name: String,
    /// The paper table this scenario reproduces (3, 4 or 5), if any.
    pub paper_table: Option<u8>,
    /// The arm preset's name (`bert2`) and the arm with its true masses.
    pub arm_preset: String,
    pub arm: ArmModel<N>,
    pub algorithm: Algorithm,
    pub gains: Gains<N>,
    /// The demand as written in the file (degrees), and evaluated (radians).
    pub demand_spec: DemandSpec,
    pub demand: Demand<N>,
    pub disturbance: DisturbanceSpec,
    pub rate_hz: f64,
    pub duration_s: f64,
    pub seed: u64,
    pub initial: InitialState<N>,
    /// The safety limits of the arm (torque clamp, joint range, velocity).
    pub limits: Limits<N>,
    /// The simulated arm's joint, drive and sensor effects (all off by default); the
    /// controller never sees them.
    pub effects: ArmEffects<N>,
    /// The friction the controller compensates (`[compensation]`; off by default).
    pub compensation: FrictionCompensation<N>,
}

impl<const N: usize> Scenario<N> {
    /// The controller period (s).
    pub fn dt_secs(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// The number of control samples in the run, `round(duration · rate)`.
    pub fn sample_count(&self) -> u64 {
        (self.duration_s * self.rate_hz).round() as u64
    }

    /// The scenario's controller at its initial state: its gains (validated against its
    /// rate), algorithm and Θ̂(0); returns the paper's warnings on the gains and the
    /// discrete-stability check's ([`Self::stability_warnings`]).
    pub fn controller(&self) -> Result<(Controller<N>, Vec<GainWarning>), GainError> {
        let (controller, mut warnings) = Controller::new(
            self.arm.geometry,
            self.gains,
            self.algorithm,
            self.rate_hz,
            self.initial.theta_hat_kg,
        )?;
        let controller = controller.with_compensation(self.compensation);
        warnings.extend(self.stability_warnings(&self.gains, None));
        Ok((controller, warnings))
    }

    /// What the discrete-stability check knows of this scenario: the arm's smallest
    /// effective inertia over the joint range and the regressor's peak along the first
    /// minute of the demand (600 points).
    pub fn stability_context(&self) -> StabilityContext<N> {
        let (inertia_min, inertia_joint) = stability::smallest_effective_inertia(
            &self.arm,
            &self.limits.q_min_rad,
            &self.limits.q_max_rad,
        );
        let span_s = self.duration_s.min(60.0);
        let points = (0..=600).map(|i| self.demand.at(span_s * i as f64 / 600.0));
        let (phi_sq_max, phi_sq_mean) = stability::regressor_stats(&self.arm, points);
        StabilityContext {
            theta_hat_max_kg: self.limits.theta_hat_max_kg,
            inertia_min,
            inertia_joint,
            phi_sq_max,
            phi_sq_mean,
            lambda_max_w: None,
        }
    }

    /// The discrete-stability warnings for `gains` on this scenario (its rate, algorithm
    /// and arm), with λmax(W) from a live run where known.
    pub fn stability_warnings(
        &self,
        gains: &Gains<N>,
        lambda_max_w: Option<f64>,
    ) -> Vec<GainWarning> {
        let ctx = StabilityContext {
            lambda_max_w,
            ..self.stability_context()
        };
        stability::check(gains, self.algorithm, self.rate_hz, &ctx)
    }

    /// The initial joint position: as given, or on the demand.
    pub fn initial_q_rad(&self) -> VecN<N> {
        self.initial
            .q_rad
            .unwrap_or_else(|| self.demand.at(0.0).q_rad)
    }
}
