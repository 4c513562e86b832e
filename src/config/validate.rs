//! Raw file → typed [`Scenario`]: lengths, ranges and finiteness, each error naming its field.

use super::ConfigError;
use super::file::{DemandFile, GainsFile, LimitsFile, ScenarioFile};
use crate::control::{GainError, Gains};
use crate::model::{ArmGeometry, ArmModel, VecN, bert2};
use crate::plant::Limits;
use crate::scenario::{
    Demand, DisturbanceSpec, InitialState, JointDemand, Scenario, SineTerm, sr_demand, steps_demand,
};

/// Allowed controller rates (Hz).
pub const RATE_RANGE_HZ: (f64, f64) = (0.0, 1.0e6);
/// Allowed run lengths (s).
pub const DURATION_RANGE_S: (f64, f64) = (0.0, 86_400.0);

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn invalid(&self, field: impl Into<String>, message: impl Into<String>) -> ConfigError {
        ConfigError::Invalid {
            origin: self.origin.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(field, format!("{v} is not a finite number")))
        }
    }

    fn in_range(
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
                format!("{v} is out of range; allowed range ({lo}, {hi}] {unit}"),
            ))
        }
    }

    fn array<const N: usize>(&self, field: &str, v: &[f64]) -> Result<[f64; N], ConfigError> {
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
        let field = match &e {
            GainError::NonFinite { field, .. }
            | GainError::OutOfRange { field, .. }
            | GainError::NoSuchElement { field, .. }
            | GainError::TooFastForRate { field, .. } => format!("gains.{field}"),
        };
        self.invalid(field, e.to_string())
    }
}

/// The BERT II preset's safety limits (project choices; SPEC gives none): τ within
/// ±40 / ±30 N·m, shoulder −120°…200°, elbow −45°…160°, |q̇| ≤ 360 °/s.
pub const BERT2_LIMITS_DEG: ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) = (
    [40.0, 30.0],
    [-120.0, -45.0],
    [200.0, 160.0],
    [360.0, 360.0],
);

fn preset_limits<const N: usize>(name: &str) -> Option<Limits<N>> {
    let (tau, lo, hi, qd) = BERT2_LIMITS_DEG;
    match name {
        "bert2" if N == 2 => Some(Limits {
            tau_max_nm: std::array::from_fn(|i| tau[i]),
            q_min_rad: std::array::from_fn(|i| lo[i].to_radians()),
            q_max_rad: std::array::from_fn(|i| hi[i].to_radians()),
            qdot_max_rad_s: std::array::from_fn(|i| qd[i].to_radians()),
        }),
        _ => None,
    }
}

fn limits_from_file<const N: usize>(
    ctx: &Ctx,
    preset: &str,
    f: &LimitsFile,
) -> Result<Limits<N>, ConfigError> {
    let mut l = preset_limits::<N>(preset)
        .ok_or_else(|| ctx.invalid("arm.preset", format!("no limits for preset '{preset}'")))?;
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
    l.validate().map_err(|e| ctx.invalid(e.field, e.message))?;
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

fn gains_from_file<const N: usize>(ctx: &Ctx, f: &GainsFile) -> Result<Gains<N>, ConfigError> {
    let mut g = Gains::<N>::default();
    if let Some(v) = &f.gamma {
        g.gamma = ctx.array("gains.gamma", v)?;
    }
    if let Some(v) = &f.lambda {
        g.lambda = ctx.array("gains.lambda", v)?;
    }
    let scalars = [
        (f.k_ff, &mut g.k_ff),
        (f.kappa_s, &mut g.kappa_s),
        (f.omega1, &mut g.omega1),
        (f.omega2, &mut g.omega2),
        (f.kr1, &mut g.kr1_nm),
        (f.kr2, &mut g.kr2),
        (f.w0_k, &mut g.w0_k),
        (f.ls_beta, &mut g.ls_beta),
        (f.ls_p0, &mut g.ls_p0),
        (f.eps_r, &mut g.eps_r),
        (f.eps_w, &mut g.eps_w),
    ];
    for (value, slot) in scalars {
        if let Some(v) = value {
            *slot = v;
        }
    }
    if let Some(b) = f.baseline_kr1 {
        g.baseline_kr1 = b;
    }
    Ok(g)
}

/// Builds the evaluated demand from its file form, checking every value.
pub fn demand_from_file<const N: usize>(
    f: &DemandFile,
    origin: &str,
) -> Result<Demand<N>, ConfigError> {
    let ctx = Ctx { origin };
    demand(&ctx, f)
}

fn demand<const N: usize>(ctx: &Ctx, f: &DemandFile) -> Result<Demand<N>, ConfigError> {
    let for_bert = |d: Demand<2>| -> Result<Demand<N>, ConfigError> {
        let joints: Vec<JointDemand> = d.joints.into_iter().collect();
        let joints: [JointDemand; N] = joints.try_into().map_err(|_| {
            ctx.invalid(
                "demand.type",
                "this demand is defined for the 2-joint BERT II arm",
            )
        })?;
        Ok(Demand { joints })
    };
    match f {
        DemandFile::Sr => for_bert(sr_demand()),
        DemandFile::Steps {
            levels_deg,
            step_period_s,
            wn_rad_s,
        } => {
            let period = ctx.in_range("demand.step_period_s", *step_period_s, 0.0, 3600.0, "s")?;
            let wn = ctx.in_range("demand.wn_rad_s", *wn_rad_s, 0.0, 1000.0, "rad/s")?;
            let Some(levels) = levels_deg else {
                let mut d = for_bert(steps_demand())?;
                for j in d.joints.iter_mut() {
                    if let JointDemand::Steps {
                        period_s, wn_rad_s, ..
                    } = j
                    {
                        *period_s = period;
                        *wn_rad_s = wn;
                    }
                }
                return Ok(d);
            };
            if levels.len() != N {
                return Err(ctx.invalid(
                    "demand.levels_deg",
                    format!(
                        "has {} joints' levels but the arm has {N} joints",
                        levels.len()
                    ),
                ));
            }
            let mut joints = Vec::with_capacity(N);
            for (j, lv) in levels.iter().enumerate() {
                let mut rad = Vec::with_capacity(lv.len());
                for (k, x) in lv.iter().enumerate() {
                    rad.push(
                        ctx.finite(&format!("demand.levels_deg[{j}][{k}]"), *x)?
                            .to_radians(),
                    );
                }
                joints.push(JointDemand::Steps {
                    levels_rad: rad,
                    period_s: period,
                    wn_rad_s: wn,
                });
            }
            Ok(Demand {
                joints: joints
                    .try_into()
                    .map_err(|_| ctx.invalid("demand", "joint count"))?,
            })
        }
        DemandFile::Sines { joints } => {
            if joints.len() != N {
                return Err(ctx.invalid(
                    "demand.joints",
                    format!("has {} joints but the arm has {N} joints", joints.len()),
                ));
            }
            let mut out = Vec::with_capacity(N);
            for (j, jf) in joints.iter().enumerate() {
                let offset =
                    ctx.finite(&format!("demand.joints[{j}].offset_deg"), jf.offset_deg)?;
                let mut terms = Vec::with_capacity(jf.terms.len());
                for (k, t) in jf.terms.iter().enumerate() {
                    let field = |n: &str| format!("demand.joints[{j}].terms[{k}].{n}");
                    let omega = ctx.finite(&field("omega_rad_s"), t.omega_rad_s)?;
                    if !(0.0..=1000.0).contains(&omega) {
                        return Err(ctx.invalid(
                            field("omega_rad_s"),
                            format!("{omega} is out of range; allowed range [0, 1000] rad/s"),
                        ));
                    }
                    terms.push(SineTerm {
                        amplitude_rad: ctx
                            .finite(&field("amplitude_deg"), t.amplitude_deg)?
                            .to_radians(),
                        omega_rad_s: omega,
                        phase_rad: ctx.finite(&field("phase_rad"), t.phase_rad)?,
                    });
                }
                out.push(JointDemand::Sines {
                    offset_rad: offset.to_radians(),
                    terms,
                });
            }
            Ok(Demand {
                joints: out
                    .try_into()
                    .map_err(|_| ctx.invalid("demand", "joint count"))?,
            })
        }
        DemandFile::Hold { q_deg } => {
            let q = ctx.array::<N>("demand.q_deg", q_deg)?;
            Ok(Demand::hold(q.map(f64::to_radians)))
        }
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
        let gains = gains_from_file::<N>(&ctx, &self.gains)?;
        gains.validate(rate_hz).map_err(|e| ctx.gain_error(e))?;
        let demand = demand::<N>(&ctx, &self.demand)?;
        let d = &self.disturbance;
        let disturbance = DisturbanceSpec {
            enabled: d.enabled,
            power: {
                let p = ctx.finite("disturbance.power", d.power)?;
                if !(0.0..=1e4).contains(&p) {
                    return Err(ctx.invalid(
                        "disturbance.power",
                        format!("{p} is out of range; allowed range [0, 10000] (N·m)²·s"),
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
        let limits = limits_from_file::<N>(&ctx, &self.arm.preset, &self.limits)?;
        Ok(Scenario {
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
