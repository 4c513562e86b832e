//! The one engine under every run: [`Engine::period`] is the SPEC §7 control period, and
//! it exists only here. The live backend thread, the headless `adaptune run`, and the
//! direct runs of sweeps and tests all step an [`Engine`]; so does replay, over a plant
//! that plays a recording back ([`Engine::period_at`]).
//!
//! A period is: measure (through the safety decorator), the demand at t_k = k / f_c (a
//! [`DemandTrack`], within 1e-13 rad of the exact formula), the law's
//! torque ([`Controller::command`]), clamp once and write ([`Limited::apply`]), then the
//! estimator with the torque the plant really got ([`Controller::adapt`]), and the record
//! of it all as a [`Sample`]. No threads, clocks or channels here.
//!
//! Before the state is used, a period checks it has not diverged (the estimates within
//! `limits.theta_hat_kg`, every other state within [`STATE_BOUND`]): a diverged state is a
//! fault with zero torque, like a non-finite number, and never reaches an output.

mod direct;
mod fault;

pub use direct::{DirectError, DirectRun, Outcome, run_direct, sim_engine};
pub use fault::FaultCause;

use crate::control::{Controller, DemandPoint, STATE_BOUND};
use crate::numfmt::num;
use crate::plant::{Limited, Plant, PlantError};
use crate::sample::{Sample, flags};
use crate::scenario::plausible::EstimateWatch;
use crate::scenario::{Demand, DemandTrack};

/// A controller driving a plant behind its safety limits, one period at a time.
#[derive(Debug, Clone)]
pub struct Engine<P, const N: usize> {
    plant: Limited<P, N>,
    controller: Controller<N>,
    demand: DemandTrack<N>,
    /// The index of the next sample in this run.
    k: u64,
    /// Implausible estimates, watched only where they fault
    /// (`limits.theta_hat_implausible_faults`, against the masses given to
    /// [`Self::watch_estimates`]); as a warning they are the metrics' to report.
    estimates: Option<EstimateWatch<N>>,
}

impl<P: Plant<N>, const N: usize> Engine<P, N> {
    pub fn new(plant: Limited<P, N>, controller: Controller<N>, demand: Demand<N>) -> Self {
        let rate_hz = controller.rate_hz();
        Self {
            plant,
            controller,
            demand: DemandTrack::new(demand, rate_hz),
            k: 0,
            estimates: None,
        }
    }

    /// The index of the next sample.
    pub fn k(&self) -> u64 {
        self.k
    }

    /// The run time of sample `k`: t_k = k / f_c, exact to the sample.
    pub fn time_s(&self, k: u64) -> f64 {
        k as f64 / self.controller.rate_hz()
    }

    pub fn plant(&self) -> &Limited<P, N> {
        &self.plant
    }

    pub fn plant_mut(&mut self) -> &mut Limited<P, N> {
        &mut self.plant
    }

    pub fn controller(&self) -> &Controller<N> {
        &self.controller
    }

    pub fn controller_mut(&mut self) -> &mut Controller<N> {
        &mut self.controller
    }

    pub fn demand(&self) -> &Demand<N> {
        self.demand.demand()
    }

    /// A new demand from the next period on; the run goes on.
    pub fn set_demand(&mut self, demand: Demand<N>) {
        self.demand = DemandTrack::new(demand, self.controller.rate_hz());
    }

    /// Back to the start: the controller's initial state, the plant's where it has one,
    /// and sample 0. The plant's refusal (a real arm cannot go back) is returned after the
    /// rest is done.
    pub fn restart(&mut self) -> Result<(), PlantError> {
        self.controller.reset();
        self.k = 0;
        if let Some(w) = &mut self.estimates {
            w.reset();
        }
        self.plant.reset()
    }

    /// A new controller and demand from sample 0 (a new scenario, already applied to the
    /// plant).
    pub fn replace(&mut self, controller: Controller<N>, demand: Demand<N>) {
        self.demand = DemandTrack::new(demand, controller.rate_hz());
        self.controller = controller;
        self.k = 0;
        if let Some(w) = &mut self.estimates {
            w.reset();
        }
    }

    /// Watches the estimates against the arm's masses `nominal_kg` with the limits'
    /// check, which faults the run where `limits.theta_hat_implausible_faults` says so.
    /// Call again with a new scenario's arm (after [`Self::replace`]).
    pub fn watch_estimates(&mut self, nominal_kg: [f64; N]) {
        let check = self.plant.limits().estimates;
        self.estimates = check.faults.then(|| EstimateWatch::new(check, nominal_kg));
    }

    /// Whether the controller state that this period would use has diverged: an estimate
    /// beyond the scenario's plausible range (`limits.theta_hat_kg`), or any other state
    /// beyond [`STATE_BOUND`]. Checked before the state is used, so no absurd value
    /// reaches a torque, a sample, a CSV, a plot or a recording.
    fn check_divergence(&mut self, t_s: f64) -> Result<(), FaultCause> {
        let theta_hat = self.controller.state().theta_hat;
        if let Some(watch) = &mut self.estimates
            && let Some(found) = watch.observe(t_s, &theta_hat)
        {
            return Err(FaultCause::Diverged(format!(
                "{found} (a fault because limits.theta_hat_implausible_faults = true)"
            )));
        }
        let state = self.controller.state();
        let bound = &self.plant.limits().theta_hat_max_kg;
        for (i, (&m, &limit)) in state.theta_hat.iter().zip(bound).enumerate() {
            if m.is_nan() || m.abs() > limit {
                // Rounded, a value just past the bound would read as the bound itself.
                let shown = if num(m.abs()) == num(limit) {
                    format!("{m:.6}")
                } else {
                    num(m)
                };
                return Err(FaultCause::Diverged(format!(
                    "estimate diverged: m̂{} = {shown} kg at t = {} s, beyond the plausible range ±{} kg (limits.theta_hat_kg)",
                    i + 1,
                    num(t_s),
                    num(limit)
                )));
            }
        }
        if let Some((what, entry, value)) = state.first_beyond(STATE_BOUND) {
            return Err(FaultCause::Diverged(format!(
                "controller state diverged: {what} (entry {}) = {} at t = {} s, beyond the bound {}",
                entry + 1,
                num(value),
                num(t_s),
                num(STATE_BOUND)
            )));
        }
        Ok(())
    }

    /// One control period (SPEC §7 steps 1–6). On a fault nothing of the period is kept:
    /// the controller state and k are as they were, and the caller makes the plant safe.
    pub fn period(&mut self) -> Result<Sample<N>, FaultCause> {
        self.period_of(self.k, None)
    }

    /// [`Self::period`] as sample `k`, following `demand` in place of the scenario's
    /// track: how a replay feeds a recording's own sample index and demand through the one
    /// period (its plant reads the recorded state and reports the recorded torque as
    /// applied). The next sample is then `k + 1`.
    pub fn period_at(&mut self, k: u64, demand: &DemandPoint<N>) -> Result<Sample<N>, FaultCause> {
        self.period_of(k, Some(demand))
    }

    fn period_of(
        &mut self,
        k: u64,
        given: Option<&DemandPoint<N>>,
    ) -> Result<Sample<N>, FaultCause> {
        let t_s = self.time_s(k);
        self.check_divergence(t_s)?;
        let meas = self.plant.read().map_err(FaultCause::from)?;
        let demand = match given {
            Some(demand) => *demand,
            None => self.demand.at_sample(k),
        };
        let out = self
            .controller
            .command(&meas, &demand)
            .map_err(|nf| FaultCause::NonFinite(nf.what.to_string()))?;
        let applied = self.plant.apply(&out.tau_nm).map_err(FaultCause::from)?;
        self.controller
            .adapt(&applied.tau_nm)
            .map_err(|nf| FaultCause::NonFinite(nf.what.to_string()))?;
        let mut sample_flags = flags::RUNNING;
        if applied.saturated {
            sample_flags |= flags::SATURATED;
        }
        let sample = Sample {
            tau_nm: applied.tau_nm,
            td_nm: self.plant.disturbance_nm(),
            flags: sample_flags,
            ..Sample::from_step(k, t_s, &meas, &demand, &out)
        };
        self.k = k + 1;
        Ok(sample)
    }
}
