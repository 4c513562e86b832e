//! The sim twin beside a CAN plant (real or virtual): a [`SimArm`] of the scenario's arm
//! model that, every `horizon_s`, is reset to the measured state and then integrated
//! open loop with the torques the plant was really given. Where the arm and the model
//! agree, the twin's q stays close to the measured q over each horizon; a wrong torque
//! constant, gear ratio or sign makes them part (see [`check`]).
//!
//! It is not another controller and not another control period: the backend calls
//! [`Twin::observe`] with each finished sample, after the period's torque went out (the
//! post-period work), and the twin only integrates one RK4 step of the arm with that
//! sample's applied torque. Allocation-free.
//!
//! Timing (SPEC §7): sample k holds q_k measured at t_k and the torque τ_k commanded
//! then. At every sample the twin reports its q, then integrates one period with the
//! torque acting over it: beside a CAN bus τ_{k−1} at least, since the drives take a
//! synchronous RPDO's torque at the next SYNC ([`BUS_DELAY_PERIODS`],
//! [`TwinModel::beside_bus`]), or older with a longer `delay_periods`. So q − q_twin
//! starts near zero at each horizon and grows with the model's error.
//!
//! **The reset.** The measured q̇ of a CAN arm is a filtered backward difference: about
//! 2 ms late, and the 1 kHz sliding loop makes the true q̇ zigzag by a few 0.01 rad/s from
//! one sample to the next. Starting the twin from it put a matched arm's twin 0.5–1° RMS
//! off over a 1 s horizon. So the reset fits the state instead: the twin is integrated
//! over the last [`FIT_WINDOW`] samples with their applied torques from the measured q and
//! q̇ of the window's first sample, a per-joint velocity correction is fitted by least
//! squares to the measured positions over the window (with the window's end held on the
//! measured position), and the corrected start is integrated up to now. The twin then
//! starts on the measured q, with the velocity its own model and the torques imply (two
//! passes of 32 RK4 steps, once per horizon). With fewer samples behind it (the start of a
//! run, after a pause) it takes q and q̇ as measured.

pub mod allowance;
pub mod check;

use crate::model::{ArmModel, ArmState, JointModel, VecN};
use crate::plant::SimArm;
use crate::sample::{Sample, flags};
use crate::scenario::{DisturbanceSpec, Scenario};

pub use crate::scenario::twin_settings::{
    DEFAULT_HORIZON_S, DISTURBED_HORIZON_S, MAX_HORIZON_S, TwinError, TwinMasses, TwinSettings,
    default_horizon_s,
};

/// Samples behind a horizon's start that its initial state is fitted to.
pub const FIT_WINDOW: usize = 32;

/// Fewer samples behind than this: the reset takes the measured state as it is.
const MIN_FIT_SAMPLES: usize = 8;

/// With [`TwinMasses::Estimates`], an estimate below this fraction of the nominal mass is
/// not used (the estimates start at zero, which no arm can be integrated with).
pub const MIN_ESTIMATE_FRACTION: f64 = 0.05;

/// The periods of transport delay a CANopen bus gives: the drives take a synchronous
/// RPDO's torque at the SYNC after it was sent.
pub const BUS_DELAY_PERIODS: usize = 1;

/// What the twin integrates: the arm, its joints' friction and reflected inertia, and
/// the drive's torque scale and delay (periods). The scenario's arm alone (ideal joints and
/// drive) is the nominal model being checked; an identified arm brings all of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinModel<const N: usize> {
    pub arm: ArmModel<N>,
    pub joints: JointModel<N>,
    pub torque_scale: [f64; N],
    pub delay_periods: usize,
}

impl<const N: usize> TwinModel<N> {
    /// `arm` with ideal joints and drive.
    pub fn nominal(arm: ArmModel<N>) -> Self {
        Self {
            arm,
            joints: JointModel::IDEAL,
            torque_scale: [1.0; N],
            delay_periods: 0,
        }
    }

    /// A scenario's arm with its joint effects, torque scale and delay (at most the ring
    /// of recent samples the twin keeps).
    /// This model as the twin beside a bus integrates it: with at least the bus's delay.
    pub fn beside_bus(self) -> Self {
        Self {
            delay_periods: self.delay_periods.max(BUS_DELAY_PERIODS),
            ..self
        }
    }

    pub fn of_scenario(s: &Scenario<N>) -> Self {
        Self {
            arm: s.arm,
            joints: s.effects.joints,
            torque_scale: s.effects.drive.torque_scale,
            delay_periods: s.effects.drive.delay_periods.min(FIT_WINDOW - 1),
        }
    }
}

/// The twin itself.
#[derive(Debug, Clone)]
pub struct Twin<const N: usize> {
    arm: SimArm<N>,
    model: TwinModel<N>,
    settings: TwinSettings,
    dt_secs: f64,
    horizon_samples: u64,
    /// The sample the current horizon started at; `None`: the next sample starts one.
    start_k: Option<u64>,
    /// The last samples' measured q, q̇ and applied τ, for the reset's fit.
    recent: Recent<N>,
}

/// A ring of the last [`FIT_WINDOW`] samples (fixed size: nothing allocates).
#[derive(Debug, Clone)]
struct Recent<const N: usize> {
    q: [VecN<N>; FIT_WINDOW],
    qdot: [VecN<N>; FIT_WINDOW],
    tau: [VecN<N>; FIT_WINDOW],
    /// Where the next sample goes, and how many are held.
    head: usize,
    len: usize,
    /// The index of the newest sample held.
    last_k: Option<u64>,
}

impl<const N: usize> Recent<N> {
    fn new() -> Self {
        let z = VecN::<N>::zeros();
        Self {
            q: [z; FIT_WINDOW],
            qdot: [z; FIT_WINDOW],
            tau: [z; FIT_WINDOW],
            head: 0,
            len: 0,
            last_k: None,
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        self.last_k = None;
    }

    /// The `i`-th oldest sample held.
    fn at(&self, i: usize) -> usize {
        (self.head + FIT_WINDOW - self.len + i) % FIT_WINDOW
    }

    fn push(&mut self, s: &Sample<N>) {
        if self.last_k.is_some_and(|k| k + 1 != s.k) {
            // Not the next sample (a new epoch): the window starts again.
            self.len = 0;
        }
        self.q[self.head] = s.q_rad;
        self.qdot[self.head] = s.qdot_rad_s;
        self.tau[self.head] = s.tau_nm;
        self.head = (self.head + 1) % FIT_WINDOW;
        self.len = (self.len + 1).min(FIT_WINDOW);
        self.last_k = Some(s.k);
    }
}

impl<const N: usize> Twin<N> {
    /// A twin of `arm` (ideal joints and drive) at the controller's rate.
    pub fn new(arm: ArmModel<N>, settings: TwinSettings, rate_hz: f64) -> Self {
        Self::of_model(TwinModel::nominal(arm), settings, rate_hz)
    }

    /// A twin of a whole model (an identified arm) at the controller's rate.
    pub fn of_model(model: TwinModel<N>, settings: TwinSettings, rate_hz: f64) -> Self {
        let rest = ArmState {
            q_rad: VecN::<N>::zeros(),
            qdot_rad_s: VecN::<N>::zeros(),
        };
        let off = DisturbanceSpec {
            enabled: false,
            ..DisturbanceSpec::default()
        };
        Self {
            arm: SimArm::new(model.arm, rest, off, 0).with_joints(model.joints),
            model,
            settings,
            dt_secs: 1.0 / rate_hz,
            horizon_samples: (settings.horizon_s * rate_hz).round().max(1.0) as u64,
            start_k: None,
            recent: Recent::new(),
        }
    }

    pub fn settings(&self) -> &TwinSettings {
        &self.settings
    }

    /// A new scenario's arm model and rate; the next sample starts a horizon.
    pub fn set_model(&mut self, model: ArmModel<N>, rate_hz: f64) {
        *self = Self::new(model, self.settings, rate_hz);
    }

    /// The twin beside a bus for `scenario`: its arm and `[arm_effects]`, with at least
    /// the bus's delay ([`TwinModel::beside_bus`]), at the scenario's rate.
    pub fn for_scenario(scenario: &Scenario<N>, settings: TwinSettings) -> Self {
        Self::of_model(
            TwinModel::of_scenario(scenario).beside_bus(),
            settings,
            scenario.rate_hz,
        )
    }

    /// A new scenario's model beside the bus (as [`Self::for_scenario`]); the next sample
    /// starts a horizon.
    pub fn set_scenario(&mut self, scenario: &Scenario<N>) {
        *self = Self::for_scenario(scenario, self.settings);
    }

    /// Another whole model at the same rate (an identified arm); the next sample starts a
    /// horizon.
    pub fn set_twin_model(&mut self, model: TwinModel<N>) {
        *self = Self::of_model(model, self.settings, 1.0 / self.dt_secs);
    }

    pub fn model(&self) -> &TwinModel<N> {
        &self.model
    }

    /// The torque at the joints over the period after the `i`-th oldest held sample: the
    /// command `delay_periods` samples before it (zero before the epoch's first; the
    /// oldest held one where the ring starts later), scaled by the drive.
    fn joint_torque(&self, i: usize) -> VecN<N> {
        let (r, d) = (&self.recent, self.model.delay_periods);
        // Before the epoch's first command the drive has nothing in flight: zero.
        let oldest_k = r.last_k.map_or(0, |k| k + 1 - r.len as u64);
        if oldest_k + (i as u64) < d as u64 {
            return VecN::<N>::zeros();
        }
        let tau = r.tau[r.at(i.saturating_sub(d))];
        VecN::<N>::from_fn(|j, _| tau[j] * self.model.torque_scale[j])
    }

    /// The next sample starts a new horizon (after a pause, a reset, a fault: the arm may
    /// have moved without torques the twin saw).
    pub fn restart(&mut self) {
        self.start_k = None;
        self.recent.clear();
    }

    /// Sets the sample's `q_twin_rad` and its [`flags::TWIN`] bit, then integrates the
    /// period with the sample's applied torque.
    pub fn observe(&mut self, sample: &mut Sample<N>) {
        let k = sample.k;
        let new_horizon = match self.start_k {
            None => true,
            Some(k0) => k < k0 || k - k0 >= self.horizon_samples,
        };
        if new_horizon {
            self.start_k = Some(k);
            if self.settings.masses == TwinMasses::Estimates {
                self.arm.arm.masses_kg = VecN::<N>::from_fn(|i, _| {
                    let (est, nominal) = (sample.theta_hat_kg[i], self.model.arm.masses_kg[i]);
                    if est.is_finite() && est >= MIN_ESTIMATE_FRACTION * nominal {
                        est
                    } else {
                        nominal
                    }
                });
            }
            self.reset_to(sample);
        }
        self.recent.push(sample);
        sample.q_twin_rad = self.arm.state().q_rad;
        sample.flags |= flags::TWIN;
        // The twin has no disturbance (disabled noise is zero at any time), so its time is
        // irrelevant. A step that diverges ends the horizon: the next sample starts one.
        let tau = self.joint_torque(self.recent.len - 1);
        if self.arm.advance(&tau, 0.0, self.dt_secs).is_err() {
            self.start_k = None;
        }
    }
}

impl<const N: usize> Twin<N> {
    /// The twin's state at `now`: fitted to the last samples' positions where there are
    /// enough contiguous ones before it, else the measured state.
    fn reset_to(&mut self, now: &Sample<N>) {
        let measured = ArmState {
            q_rad: now.q_rad,
            qdot_rad_s: now.qdot_rad_s,
        };
        let r = &self.recent;
        if r.len < MIN_FIT_SAMPLES || r.last_k.is_none_or(|k| k + 1 != now.k) {
            self.arm.set_state(measured);
            return;
        }
        // With a delay of d periods the window starts d samples into the ring, so that
        // the command acting over its first period is held too.
        let off = self.model.delay_periods.min(r.len - MIN_FIT_SAMPLES);
        let m = r.len - off;
        let first = r.at(off);
        let start = ArmState {
            q_rad: r.q[first],
            qdot_rad_s: r.qdot[first],
        };
        // Pass 1: the window from the measured start; its residuals against the positions.
        let Some(residuals) = self.integrate_window(start, off, m, |arm, j, state| {
            let q_meas = if j < m {
                arm.q[arm.at(off + j)]
            } else {
                now.q_rad
            };
            q_meas - state.q_rad
        }) else {
            self.arm.set_state(measured);
            return;
        };
        // Least squares per joint for a velocity correction c with the end held on the
        // measured position: residual_j − residual_m ≈ c·(t_j − t_m), j = 0..=m.
        let end = residuals[m];
        let mut num = VecN::<N>::zeros();
        let mut den = 0.0;
        for (j, res) in residuals.iter().take(m + 1).enumerate() {
            let dt = (j as f64 - m as f64) * self.dt_secs;
            num += (res - end) * dt;
            den += dt * dt;
        }
        let c = num / den;
        let t_end = m as f64 * self.dt_secs;
        let fitted = ArmState {
            q_rad: start.q_rad + end - c * t_end,
            qdot_rad_s: start.qdot_rad_s + c,
        };
        // Pass 2: the corrected start integrated up to now; then exactly on the measured q.
        match self.integrate_window(fitted, off, m, |_, _, _| VecN::<N>::zeros()) {
            Some(_) => {
                let qdot_rad_s = self.arm.state().qdot_rad_s;
                self.arm.set_state(ArmState {
                    q_rad: now.q_rad,
                    qdot_rad_s,
                });
            }
            None => self.arm.set_state(measured),
        }
    }

    /// Integrates the twin from `start` over the `m` held samples' torques from the
    /// `off`-th oldest on, calling `f` at each sample j = 0..=m with the state there;
    /// leaves the twin at the end. `None` if the arm diverged.
    fn integrate_window(
        &mut self,
        start: ArmState<N>,
        off: usize,
        m: usize,
        f: impl Fn(&Recent<N>, usize, &ArmState<N>) -> VecN<N>,
    ) -> Option<[VecN<N>; FIT_WINDOW + 1]> {
        let mut out = [VecN::<N>::zeros(); FIT_WINDOW + 1];
        self.arm.set_state(start);
        for (j, slot) in out.iter_mut().enumerate().take(m + 1) {
            *slot = f(&self.recent, j, self.arm.state());
            if j < m {
                let tau = self.joint_torque(off + j);
                self.arm.advance(&tau, 0.0, self.dt_secs).ok()?;
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests;
