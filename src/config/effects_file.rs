//! `[arm_effects]`: the simulated arm's joint, drive and sensor effects (friction,
//! reflected inertia, torque scale and unit, current-loop lag, transport delay, encoder
//! counts, velocity filter, noise). Every key is optional and a missing one is off; the raw
//! table, its validation into the pure [`ArmEffects`] (each error naming the key and its
//! allowed range), and the file form of a typed one.

use super::ConfigError;
use super::validate::Ctx;
use crate::model::{DEFAULT_SMOOTHING_RAD_S, JointFriction, JointModel, Stribeck};
use crate::numfmt::num;
use crate::scenario::{ArmEffects, DriveEffects, MAX_DELAY_PERIODS, SensorEffects};
use serde::{Deserialize, Serialize};

/// The largest encoder resolution taken (counts per joint revolution), 2³⁰.
pub const MAX_COUNTS_PER_REV: u64 = 1 << 30;
/// The smallest non-zero encoder resolution taken (counts per joint revolution).
pub const MIN_COUNTS_PER_REV: u64 = 16;

/// The `[arm_effects]` table as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmEffectsFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_nm_s_per_rad: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_nm: Option<Vec<f64>>,
    /// vs of the smooth sign tanh(q̇ / vs), all joints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_smoothing_rad_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_breakaway_nm: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity_rad_s: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotor_inertia_kg_m2: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_scale: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_quantum_nm: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_lag_s: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_periods: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub counts_per_rev: Option<Vec<u64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_cutoff_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_q_rad: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_qdot_rad_s: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
}

/// A per-joint key: absent is `default` for every joint; present, each value must lie in
/// `[lo, hi]` (or `(lo, hi]` with `open_lo`).
pub(super) struct PerJoint<'a> {
    section: &'a str,
    key: &'a str,
    lo: f64,
    hi: f64,
    open_lo: bool,
    unit: &'a str,
}

impl<'a> PerJoint<'a> {
    /// The same key in another section (`[compensation]`).
    pub(super) fn in_section(self, section: &'a str) -> Self {
        Self { section, ..self }
    }

    pub(super) fn read<const N: usize>(
        &self,
        ctx: &Ctx,
        v: &Option<Vec<f64>>,
        default: f64,
    ) -> Result<[f64; N], ConfigError> {
        let Some(v) = v else {
            return Ok([default; N]);
        };
        let field = format!("{}.{}", self.section, self.key);
        let values = ctx.array::<N>(&field, v)?;
        for (i, &x) in values.iter().enumerate() {
            let ok = if self.open_lo {
                x > self.lo
            } else {
                x >= self.lo
            } && x <= self.hi;
            if !ok {
                let open = if self.open_lo { "(" } else { "[" };
                return Err(ctx.invalid(
                    format!("{field}[{i}]"),
                    format!(
                        "{} is out of range; allowed range {open}{}, {}] {}",
                        num(x),
                        num(self.lo),
                        num(self.hi),
                        self.unit
                    ),
                ));
            }
        }
        Ok(values)
    }
}

pub(super) const fn closed<'a>(key: &'a str, lo: f64, hi: f64, unit: &'a str) -> PerJoint<'a> {
    PerJoint {
        section: "arm_effects",
        key,
        lo,
        hi,
        open_lo: false,
        unit,
    }
}

const fn open<'a>(key: &'a str, lo: f64, hi: f64, unit: &'a str) -> PerJoint<'a> {
    PerJoint {
        section: "arm_effects",
        key,
        lo,
        hi,
        open_lo: true,
        unit,
    }
}

impl ArmEffectsFile {
    /// Checks every key and builds the typed effects of an `N`-joint arm.
    pub(super) fn validate<const N: usize>(&self, ctx: &Ctx) -> Result<ArmEffects<N>, ConfigError> {
        Ok(ArmEffects {
            joints: self.joints(ctx)?,
            drive: self.drive(ctx)?,
            sensor: self.sensor(ctx)?,
        })
    }

    fn joints<const N: usize>(&self, ctx: &Ctx) -> Result<JointModel<N>, ConfigError> {
        let viscous = closed("viscous_nm_s_per_rad", 0.0, 100.0, "N·m·s/rad").read::<N>(
            ctx,
            &self.viscous_nm_s_per_rad,
            0.0,
        )?;
        let coulomb =
            closed("coulomb_nm", 0.0, 100.0, "N·m").read::<N>(ctx, &self.coulomb_nm, 0.0)?;
        let smoothing = match self.coulomb_smoothing_rad_s {
            None => DEFAULT_SMOOTHING_RAD_S,
            Some(v) => {
                ctx.in_range("arm_effects.coulomb_smoothing_rad_s", v, 0.0, 10.0, "rad/s")?
            }
        };
        let stribeck = match (&self.stribeck_breakaway_nm, &self.stribeck_velocity_rad_s) {
            (None, None) => None,
            (Some(_), None) | (None, Some(_)) => {
                let (given, missing) = if self.stribeck_breakaway_nm.is_some() {
                    ("stribeck_breakaway_nm", "stribeck_velocity_rad_s")
                } else {
                    ("stribeck_velocity_rad_s", "stribeck_breakaway_nm")
                };
                return Err(ctx.invalid(
                    format!("arm_effects.{missing}"),
                    format!("is missing; the Stribeck hump needs both {given} and {missing}"),
                ));
            }
            (b, v) => Some((
                closed("stribeck_breakaway_nm", 0.0, 100.0, "N·m").read::<N>(ctx, b, 0.0)?,
                open("stribeck_velocity_rad_s", 0.0, 100.0, "rad/s").read::<N>(ctx, v, 1.0)?,
            )),
        };
        let rotor = closed("rotor_inertia_kg_m2", 0.0, 100.0, "kg·m²").read::<N>(
            ctx,
            &self.rotor_inertia_kg_m2,
            0.0,
        )?;
        Ok(JointModel {
            friction: std::array::from_fn(|i| JointFriction {
                viscous_nm_s_per_rad: viscous[i],
                coulomb_nm: coulomb[i],
                smoothing_rad_s: smoothing,
                stribeck: stribeck.map(|(b, v)| Stribeck {
                    breakaway_nm: b[i],
                    velocity_rad_s: v[i],
                }),
            }),
            rotor_inertia_kg_m2: rotor,
        })
    }

    fn drive<const N: usize>(&self, ctx: &Ctx) -> Result<DriveEffects<N>, ConfigError> {
        let delay = self.delay_periods.unwrap_or(0);
        if delay > MAX_DELAY_PERIODS as u64 {
            return Err(ctx.invalid(
                "arm_effects.delay_periods",
                format!(
                    "{delay} is out of range; allowed range 0 ..= {MAX_DELAY_PERIODS} whole control periods"
                ),
            ));
        }
        Ok(DriveEffects {
            torque_scale: open("torque_scale", 0.0, 10.0, "(real / commanded torque)").read::<N>(
                ctx,
                &self.torque_scale,
                1.0,
            )?,
            torque_quantum_nm: closed("torque_quantum_nm", 0.0, 10.0, "N·m").read::<N>(
                ctx,
                &self.torque_quantum_nm,
                0.0,
            )?,
            current_lag_s: closed("current_lag_s", 0.0, 1.0, "s").read::<N>(
                ctx,
                &self.current_lag_s,
                0.0,
            )?,
            delay_periods: delay as usize,
        })
    }

    fn sensor<const N: usize>(&self, ctx: &Ctx) -> Result<SensorEffects<N>, ConfigError> {
        let mut counts_per_rev = [0u32; N];
        if let Some(v) = &self.counts_per_rev {
            if v.len() != N {
                return Err(ctx.invalid(
                    "arm_effects.counts_per_rev",
                    format!("has {} values but the arm has {N} joints", v.len()),
                ));
            }
            for (i, &c) in v.iter().enumerate() {
                if c != 0 && !(MIN_COUNTS_PER_REV..=MAX_COUNTS_PER_REV).contains(&c) {
                    return Err(ctx.invalid(
                        format!("arm_effects.counts_per_rev[{i}]"),
                        format!(
                            "{c} is out of range; allowed 0 (an exact reading) or {MIN_COUNTS_PER_REV} ..= {MAX_COUNTS_PER_REV} counts per joint revolution"
                        ),
                    ));
                }
                counts_per_rev[i] = c as u32;
            }
        }
        let velocity_cutoff_hz = match self.velocity_cutoff_hz {
            None => None,
            Some(v) => Some(ctx.in_range("arm_effects.velocity_cutoff_hz", v, 0.0, 1e5, "Hz")?),
        };
        Ok(SensorEffects {
            counts_per_rev,
            velocity_cutoff_hz,
            noise_q_rad: closed("noise_q_rad", 0.0, 0.1, "rad").read::<N>(
                ctx,
                &self.noise_q_rad,
                0.0,
            )?,
            noise_qdot_rad_s: closed("noise_qdot_rad_s", 0.0, 10.0, "rad/s").read::<N>(
                ctx,
                &self.noise_qdot_rad_s,
                0.0,
            )?,
            noise_seed: self.noise_seed.unwrap_or(0),
        })
    }

    /// The file form of typed effects: `None` for the ideal arm (no section is written),
    /// otherwise every key.
    pub fn from_effects<const N: usize>(e: &ArmEffects<N>) -> Option<Self> {
        if e.is_ideal() {
            return None;
        }
        let f = &e.joints.friction;
        let per = |g: &dyn Fn(usize) -> f64| Some((0..N).map(g).collect::<Vec<f64>>());
        let stribeck = f.iter().all(|j| j.stribeck.is_some());
        let s = |i: usize| {
            f[i].stribeck.unwrap_or(Stribeck {
                breakaway_nm: 0.0,
                velocity_rad_s: 1.0,
            })
        };
        Some(Self {
            viscous_nm_s_per_rad: per(&|i| f[i].viscous_nm_s_per_rad),
            coulomb_nm: per(&|i| f[i].coulomb_nm),
            coulomb_smoothing_rad_s: f.first().map(|j| j.smoothing_rad_s),
            stribeck_breakaway_nm: if stribeck {
                per(&|i| s(i).breakaway_nm)
            } else {
                None
            },
            stribeck_velocity_rad_s: if stribeck {
                per(&|i| s(i).velocity_rad_s)
            } else {
                None
            },
            rotor_inertia_kg_m2: per(&|i| e.joints.rotor_inertia_kg_m2[i]),
            torque_scale: per(&|i| e.drive.torque_scale[i]),
            torque_quantum_nm: per(&|i| e.drive.torque_quantum_nm[i]),
            current_lag_s: per(&|i| e.drive.current_lag_s[i]),
            delay_periods: Some(e.drive.delay_periods as u64),
            counts_per_rev: Some(
                e.sensor
                    .counts_per_rev
                    .iter()
                    .map(|&c| u64::from(c))
                    .collect(),
            ),
            velocity_cutoff_hz: e.sensor.velocity_cutoff_hz,
            noise_q_rad: per(&|i| e.sensor.noise_q_rad[i]),
            noise_qdot_rad_s: per(&|i| e.sensor.noise_qdot_rad_s[i]),
            noise_seed: Some(e.sensor.noise_seed),
        })
    }
}
