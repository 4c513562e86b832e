//! Raw file → typed [`Scenario`]: lengths, ranges and finiteness, each error naming its field.

use super::ConfigError;
use super::file::{LimitsFile, ScenarioFile};
use super::gains_file::GainFileError;
use crate::control::{FrictionCompensation, GainError};
use crate::model::{ArmGeometry, ArmModel, VecN, bert2};
use crate::numfmt::num;
use crate::scenario::plausible::EstimateCheck;
use crate::scenario::{ArmEffects, DisturbanceSpec, FieldError, InitialState, Limits, Scenario};

/// Allowed controller rates (Hz).
pub const RATE_RANGE_HZ: (f64, f64) = (0.0, 1.0e6);
/// Allowed run lengths (s).
pub const DURATION_RANGE_S: (f64, f64) = (0.0, 86_400.0);

pub(super) struct Ctx<'a> {
    pub(super) origin: &'a str,
}

impl Ctx<'_> {
    pub(super) fn invalid(
        &self,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> ConfigError {
        ConfigError::Invalid {
            origin: self.origin.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    pub(super) fn finite(&self, field: &str, v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(field, format!("{v} is not a finite number")))
        }
    }

    pub(super) fn in_range(
        &self,
        field: &str,
        v: f64,
        lo: f64,
        hi: f64,
        unit: &str,
    ) -> Result<f64, ConfigError> {
        let v = self.finite(field, v)?;
        if v > lo && v <= hi {
            Ok(v)
        } else {
            Err(self.invalid(
                field,
                format!(
                    "{} is out of range; allowed range ({}, {}] {unit}",
                    num(v),
                    num(lo),
                    num(hi)
                ),
            ))
        }
    }

    pub(super) fn array<const N: usize>(
        &self,
        field: &str,
        v: &[f64],
    ) -> Result<[f64; N], ConfigError> {
        if v.len() != N {
            return Err(self.invalid(
                field,
                format!("has {} values but the arm has {N} joints", v.len()),
            ));
        }
        let mut out = [0.0; N];
        for (i, x) in v.iter().enumerate() {
            out[i] = self.finite(&format!("{field}[{i}]"), *x)?;
        }
        Ok(out)
    }

    fn gain_error(&self, e: GainError) -> ConfigError {
        self.invalid(format!("gains.{}", e.id().def().key), e.to_string())
    }

    fn field_error(&self, e: FieldError) -> ConfigError {
        self.invalid(e.field, e.message)
    }
}

fn limits_from_file<const N: usize>(
    ctx: &Ctx,
    preset: &str,
    masses_kg: &VecN<N>,
    f: &LimitsFile,
) -> Result<Limits<N>, ConfigError> {
    let mut l = Limits::<N>::preset(preset)
        .ok_or_else(|| ctx.invalid("arm.preset", format!("no limits for preset '{preset}'")))?;
    l.theta_hat_max_kg = Limits::default_theta_hat_max_kg(masses_kg);
    if let Some(v) = &f.theta_hat_kg {
        l.theta_hat_max_kg = ctx.array("limits.theta_hat_kg", v)?;
    }
    l.estimates = EstimateCheck::default();
    if let Some(v) = f.theta_hat_plausible_multiple {
        l.estimates.multiple = v;
    }
    if let Some(v) = f.theta_hat_implausible_s {
        l.estimates.after_s = v;
    }
    if let Some(v) = f.theta_hat_implausible_faults {
        l.estimates.faults = v;
    }
    let deg = |a: [f64; N]| a.map(f64::to_radians);
    if let Some(v) = &f.tau_max_nm {
        l.tau_max_nm = ctx.array("limits.tau_max_nm", v)?;
    }
    if let Some(v) = &f.q_min_deg {
        l.q_min_rad = deg(ctx.array("limits.q_min_deg", v)?);
    }
    if let Some(v) = &f.q_max_deg {
        l.q_max_rad = deg(ctx.array("limits.q_max_deg", v)?);
    }
    if let Some(v) = &f.qdot_max_deg_s {
        l.qdot_max_rad_s = deg(ctx.array("limits.qdot_max_deg_s", v)?);
    }
    l.validate().map_err(|e| ctx.field_error(e))?;
    Ok(l)
}

fn arm_preset<const N: usize>(name: &str) -> Option<ArmModel<N>> {
    let bert = bert2();
    match name {
        "bert2" if N == 2 => Some(ArmModel {
            geometry: ArmGeometry {
                lengths_m: std::array::from_fn(|i| bert.geometry.lengths_m[i]),
                radii_m: std::array::from_fn(|i| bert.geometry.radii_m[i]),
                gravity_m_s2: bert.geometry.gravity_m_s2,
            },
            masses_kg: VecN::<N>::from_fn(|i, _| bert.masses_kg[i]),
        }),
        _ => None,
    }
}

impl ScenarioFile {
    /// Checks every field and builds the typed scenario for an `N`-joint arm.
    pub fn validate<const N: usize>(&self, origin: &str) -> Result<Scenario<N>, ConfigError> {
        let ctx = Ctx { origin };
        let rate_hz = ctx.in_range(
            "rate_hz",
            self.rate_hz,
            RATE_RANGE_HZ.0,
            RATE_RANGE_HZ.1,
            "Hz",
        )?;
        let duration_s = ctx.in_range(
            "duration_s",
            self.duration_s,
            DURATION_RANGE_S.0,
            DURATION_RANGE_S.1,
            "s",
        )?;
        if duration_s * rate_hz < 1.0 - 1e-9 {
            return Err(ctx.invalid(
                "duration_s",
                format!(
                    "{} s is shorter than one sample at {} Hz (dt = {} s); a run needs at least one",
                    num(duration_s),
                    num(rate_hz),
                    num(1.0 / rate_hz)
                ),
            ));
        }
        if let Some(t) = self.paper_table
            && !(3..=5).contains(&t)
        {
            return Err(ctx.invalid(
                "paper_table",
                format!("{t} is not one of the paper's tables 3, 4, 5"),
            ));
        }
        let mut arm = arm_preset::<N>(&self.arm.preset).ok_or_else(|| {
            ctx.invalid(
                "arm.preset",
                format!(
                    "unknown preset '{}' for a {N}-joint arm; the presets are: bert2 (2 joints)",
                    self.arm.preset
                ),
            )
        })?;
        if let Some(m) = &self.arm.masses_kg {
            let m = ctx.array::<N>("arm.masses_kg", m)?;
            for (i, x) in m.iter().enumerate() {
                ctx.in_range(&format!("arm.masses_kg[{i}]"), *x, 0.0, 1000.0, "kg")?;
            }
            arm.masses_kg = VecN::<N>::from(m);
        }
        let gains = self
            .gains
            .to_gains::<N>()
            .map_err(|GainFileError { field, message }| ctx.invalid(field, message))?;
        gains.validate(rate_hz).map_err(|e| ctx.gain_error(e))?;
        let demand = self.demand.build::<N>().map_err(|e| ctx.field_error(e))?;
        let d = &self.disturbance;
        let disturbance = DisturbanceSpec {
            enabled: d.enabled,
            power: {
                let p = ctx.finite("disturbance.power", d.power)?;
                if !(0.0..=1e4).contains(&p) {
                    return Err(ctx.invalid(
                        "disturbance.power",
                        format!(
                            "{} is out of range; allowed range [0, 10000] (N·m)²·s",
                            num(p)
                        ),
                    ));
                }
                p
            },
            sample_time_s: ctx.in_range(
                "disturbance.sample_time_s",
                d.sample_time_s,
                0.0,
                60.0,
                "s",
            )?,
        };
        let i = &self.initial;
        let initial = InitialState {
            q_rad: match &i.q_deg {
                Some(v) => Some(VecN::<N>::from(
                    ctx.array::<N>("initial.q_deg", v)?.map(f64::to_radians),
                )),
                None => None,
            },
            qdot_rad_s: match &i.qdot_deg_s {
                Some(v) => VecN::<N>::from(
                    ctx.array::<N>("initial.qdot_deg_s", v)?
                        .map(f64::to_radians),
                ),
                None => VecN::<N>::zeros(),
            },
            theta_hat_kg: match &i.theta_hat_kg {
                Some(v) => VecN::<N>::from(ctx.array::<N>("initial.theta_hat_kg", v)?),
                None => VecN::<N>::zeros(),
            },
        };
        let limits = limits_from_file::<N>(&ctx, &self.arm.preset, &arm.masses_kg, &self.limits)?;
        for i in 0..N {
            let (m, bound) = (arm.masses_kg[i], limits.theta_hat_max_kg[i]);
            if m >= bound {
                return Err(ctx.invalid(
                    format!("limits.theta_hat_kg[{i}]"),
                    format!(
                        "{} kg does not cover the arm's mass m{} = {} kg; the estimates must be able to reach it (the default is 10·m{})",
                        num(bound),
                        i + 1,
                        num(m),
                        i + 1
                    ),
                ));
            }
            let start = initial.theta_hat_kg[i];
            if start.abs() > bound {
                return Err(ctx.invalid(
                    format!("initial.theta_hat_kg[{i}]"),
                    format!(
                        "m̂{}(0) = {} kg is beyond the plausible range ±{} kg (limits.theta_hat_kg[{i}])",
                        i + 1,
                        num(start),
                        num(bound)
                    ),
                ));
            }
        }
        let effects = match &self.arm_effects {
            None => ArmEffects::IDEAL,
            Some(f) => f.validate::<N>(&ctx)?,
        };
        let compensation = match &self.compensation {
            None => FrictionCompensation::OFF,
            Some(f) => f.validate::<N>(&ctx)?,
        };
        Ok(Scenario {
            compensation,
            effects,
            limits,
            name: self.name.clone(),
            paper_table: self.paper_table,
            arm_preset: self.arm.preset.clone(),
            arm,
            algorithm: self.algorithm,
            gains,
            demand_spec: self.demand.clone(),
            demand,
            disturbance,
            rate_hz,
            duration_s,
            seed: self.seed,
            initial,
        })
    }
}
