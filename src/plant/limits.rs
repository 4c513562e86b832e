//! Safety as a decorator: [`Limited`] wraps any plant with a per-joint torque clamp (the
//! only one), joint-range and velocity limits that fault, and a latched e-stop. The
//! limits come from the scenario and follow it when it changes.

use super::{Lifecycle, Plant, PlantError};
use crate::control::Measurement;
use crate::model::VecN;
use crate::scenario::{FieldError, Limits, Scenario};

/// What the plant really got in one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applied<const N: usize> {
    /// The torque the plant got, after the clamp, as it reports it (N·m).
    pub tau_nm: VecN<N>,
    /// Whether any joint was clamped.
    pub saturated: bool,
}

/// A plant behind the safety limits. Torque beyond the limit is never passed on.
#[derive(Debug, Clone)]
pub struct Limited<P, const N: usize> {
    inner: P,
    limits: Limits<N>,
    estop: bool,
    /// Whether the last write clamped any joint.
    saturated: bool,
}

impl<P: Plant<N>, const N: usize> Limited<P, N> {
    pub fn new(inner: P, limits: Limits<N>) -> Self {
        Self {
            inner,
            limits,
            estop: false,
            saturated: false,
        }
    }

    pub fn limits(&self) -> &Limits<N> {
        &self.limits
    }

    /// Enforces new limits from the next write on; invalid ones are refused and the old
    /// ones stay.
    pub fn set_limits(&mut self, limits: Limits<N>) -> Result<(), FieldError> {
        limits.validate()?;
        self.limits = limits;
        Ok(())
    }

    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// Latches the e-stop: zero torque now, and every write refused until cleared.
    pub fn estop(&mut self) {
        self.estop = true;
        self.inner.halt();
    }

    /// Releases the e-stop latch (the deliberate "clear fault").
    pub fn clear_estop(&mut self) {
        self.estop = false;
    }

    pub fn estop_active(&self) -> bool {
        self.estop
    }

    /// Whether the last write clamped any joint's torque.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// τ clamped per joint to ±τmax.
    pub fn clamp(&self, tau_nm: &VecN<N>) -> VecN<N> {
        VecN::<N>::from_fn(|i, _| {
            let m = self.limits.tau_max_nm[i];
            tau_nm[i].clamp(-m, m)
        })
    }

    /// Writes τ clamped to the limits and says what the plant got; refused while the
    /// e-stop is latched or τ is not finite (then zero torque is commanded instead).
    pub fn apply(&mut self, tau_nm: &VecN<N>) -> Result<Applied<N>, PlantError> {
        if self.estop {
            self.inner.halt();
            return Err(PlantError::EStopActive);
        }
        if !tau_nm.iter().all(|x| x.is_finite()) {
            self.inner.halt();
            return Err(PlantError::NonFinite("torque command"));
        }
        let clamped = self.clamp(tau_nm);
        self.saturated = clamped != *tau_nm;
        self.inner.write(&clamped)?;
        Ok(Applied {
            tau_nm: self.inner.applied_torque_nm(&clamped),
            saturated: self.saturated,
        })
    }

    fn check(&self, m: &Measurement<N>) -> Result<(), PlantError> {
        for i in 0..N {
            let (q, qd) = (m.q_rad[i], m.qdot_rad_s[i]);
            if !q.is_finite() || !qd.is_finite() {
                return Err(PlantError::NonFinite("joint state"));
            }
            let deg = |x: f64| x.to_degrees();
            if q < self.limits.q_min_rad[i] || q > self.limits.q_max_rad[i] {
                let limit = if q < self.limits.q_min_rad[i] {
                    self.limits.q_min_rad[i]
                } else {
                    self.limits.q_max_rad[i]
                };
                return Err(PlantError::LimitHit {
                    joint: i,
                    quantity: "position",
                    value: deg(q),
                    limit: deg(limit),
                    unit: "deg",
                });
            }
            if qd.abs() > self.limits.qdot_max_rad_s[i] {
                return Err(PlantError::LimitHit {
                    joint: i,
                    quantity: "velocity",
                    value: deg(qd),
                    limit: deg(self.limits.qdot_max_rad_s[i]),
                    unit: "deg/s",
                });
            }
        }
        Ok(())
    }
}

impl<P: Plant<N>, const N: usize> Plant<N> for Limited<P, N> {
    fn describe(&self) -> String {
        self.inner.describe()
    }
    fn lifecycle(&self) -> Lifecycle {
        self.inner.lifecycle()
    }
    fn configure(&mut self) -> Result<(), PlantError> {
        self.inner.configure()
    }
    fn activate(&mut self) -> Result<(), PlantError> {
        if self.estop {
            return Err(PlantError::EStopActive);
        }
        self.inner.activate()
    }
    fn deactivate(&mut self) -> Result<(), PlantError> {
        self.inner.deactivate()
    }

    /// Reads the inner plant and faults on a non-finite state or a range/velocity limit.
    fn read(&mut self) -> Result<Measurement<N>, PlantError> {
        let m = self.inner.read()?;
        self.check(&m)?;
        Ok(m)
    }

    /// Writes τ clamped to the limits ([`Limited::apply`] without the report).
    fn write(&mut self, tau_nm: &VecN<N>) -> Result<(), PlantError> {
        self.apply(tau_nm).map(|_| ())
    }

    fn halt(&mut self) {
        self.inner.halt();
    }
    fn reset(&mut self) -> Result<(), PlantError> {
        self.inner.reset()
    }
    fn applied_torque_nm(&self, written_nm: &VecN<N>) -> VecN<N> {
        self.inner.applied_torque_nm(written_nm)
    }
    fn disturbance_nm(&self) -> VecN<N> {
        self.inner.disturbance_nm()
    }
    fn set_disturbance(&mut self, enabled: bool) -> Result<(), PlantError> {
        self.inner.set_disturbance(enabled)
    }
    /// The inner plant takes the scenario, and its limits are enforced from now on.
    fn apply_scenario(&mut self, scenario: &Scenario<N>) -> Result<(), PlantError> {
        scenario
            .limits
            .validate()
            .map_err(|e| PlantError::Hardware(format!("the scenario's limits: {e}")))?;
        self.inner.apply_scenario(scenario)?;
        self.limits = scenario.limits;
        Ok(())
    }
    fn idle(&mut self) -> Result<(), PlantError> {
        self.inner.idle()
    }
    fn deadlines_matter(&self) -> bool {
        self.inner.deadlines_matter()
    }
    fn drive_report(&self) -> Option<super::can::DriveReport<N>> {
        self.inner.drive_report()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::load_scenario;
    use crate::plant::SimPlant;

    fn limited() -> Limited<SimPlant<2>, 2> {
        let s = load_scenario("table4").expect("table4");
        let mut p = Limited::new(SimPlant::from_scenario(&s), s.limits);
        p.configure().expect("configure");
        p
    }

    #[test]
    fn torque_is_refused_until_active_and_clamped_after() {
        let mut p = limited();
        let tau = VecN::<2>::new(1000.0, -1000.0);
        assert_eq!(
            p.write(&tau),
            Err(PlantError::NotActive(Lifecycle::Inactive))
        );
        p.activate().expect("activate");
        p.write(&tau).expect("write");
        assert!(p.saturated());
        assert_eq!(p.clamp(&tau), VecN::<2>::new(40.0, -30.0));
        p.write(&VecN::<2>::new(1.0, 1.0)).expect("write");
        assert!(!p.saturated());
    }

    #[test]
    fn estop_latches_until_cleared() {
        let mut p = limited();
        p.activate().expect("activate");
        p.estop();
        assert_eq!(p.write(&VecN::<2>::zeros()), Err(PlantError::EStopActive));
        p.deactivate().expect("deactivate");
        assert_eq!(p.activate(), Err(PlantError::EStopActive));
        p.clear_estop();
        p.activate().expect("activate after clearing");
        p.write(&VecN::<2>::zeros()).expect("write");
    }

    #[test]
    fn a_non_finite_torque_is_never_passed_on() {
        let mut p = limited();
        p.activate().expect("activate");
        let q_before = p.read().expect("read").q_rad;
        let err = p.write(&VecN::<2>::new(f64::NAN, 0.0));
        assert_eq!(err, Err(PlantError::NonFinite("torque command")));
        assert_eq!(
            p.read().expect("read").q_rad,
            q_before,
            "nothing was integrated"
        );
    }

    #[test]
    fn bad_limits_name_the_field() {
        let mut l = limited().limits;
        l.tau_max_nm[1] = -1.0;
        assert_eq!(
            l.validate().expect_err("negative").field,
            "limits.tau_max_nm[1]"
        );
        let mut l = limited().limits;
        l.q_min_rad[0] = l.q_max_rad[0];
        assert_eq!(
            l.validate().expect_err("empty").field,
            "limits.q_min_deg[0]"
        );
    }
}
