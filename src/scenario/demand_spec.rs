//! [`DemandSpec`]: a demand as a user writes it (degrees), and its evaluated form.
//!
//! The file format (`[demand]` in a scenario) and the backend's `SetDemand` both carry
//! this pure description; [`DemandSpec::build`] checks every value and evaluates it into
//! a [`Demand`] in radians.

use super::FieldError;
use super::demand::{Demand, JointDemand, SineTerm, sr_demand, steps_demand};
use crate::numfmt::num;
use serde::{Deserialize, Serialize};

fn default_step_period_s() -> f64 {
    10.0
}
fn default_wn_rad_s() -> f64 {
    2.0
}

/// A demand, picked by `type` in a file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum DemandSpec {
    /// The paper's SR sines (64).
    #[default]
    Sr,
    /// Filtered steps; with no `levels_deg`, the project's Table 5 levels.
    Steps {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        levels_deg: Option<Vec<Vec<f64>>>,
        #[serde(default = "default_step_period_s")]
        step_period_s: f64,
        #[serde(default = "default_wn_rad_s")]
        wn_rad_s: f64,
    },
    /// Plain sines per joint.
    Sines { joints: Vec<SineJointSpec> },
    /// Hold fixed positions.
    Hold { q_deg: Vec<f64> },
}

/// One joint of a `sines` demand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineJointSpec {
    #[serde(default)]
    pub offset_deg: f64,
    #[serde(default)]
    pub terms: Vec<SineTermSpec>,
}

/// One term `amplitude_deg · sin(omega_rad_s · t + phase_rad)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineTermSpec {
    pub amplitude_deg: f64,
    pub omega_rad_s: f64,
    #[serde(default)]
    pub phase_rad: f64,
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> FieldError {
    FieldError {
        field: field.into(),
        message: message.into(),
    }
}

fn finite(field: &str, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("{v} is not a finite number")))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, FieldError> {
    let v = finite(field, v)?;
    if v > lo && v <= hi {
        Ok(v)
    } else {
        Err(invalid(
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

fn joints<const N: usize>(
    field: &str,
    v: Vec<JointDemand>,
) -> Result<[JointDemand; N], FieldError> {
    let len = v.len();
    v.try_into().map_err(|_| {
        invalid(
            field,
            format!("has {len} joints but the arm has {N} joints"),
        )
    })
}

impl DemandSpec {
    /// Checks every value and evaluates the demand for an `N`-joint arm. Errors name the
    /// field as in a file (`demand.levels_deg[1][0]`).
    pub fn build<const N: usize>(&self) -> Result<Demand<N>, FieldError> {
        let for_bert = |d: Demand<2>| -> Result<[JointDemand; N], FieldError> {
            joints::<N>("demand.type", d.joints.into_iter().collect()).map_err(|_| {
                invalid(
                    "demand.type",
                    "this demand is defined for the 2-joint BERT II arm",
                )
            })
        };
        let joints = match self {
            DemandSpec::Sr => for_bert(sr_demand())?,
            DemandSpec::Steps {
                levels_deg,
                step_period_s,
                wn_rad_s,
            } => {
                let period = in_range("demand.step_period_s", *step_period_s, 0.0, 3600.0, "s")?;
                let wn = in_range("demand.wn_rad_s", *wn_rad_s, 0.0, 1000.0, "rad/s")?;
                match levels_deg {
                    None => for_bert(steps_demand())?.map(|j| match j {
                        JointDemand::Steps { levels_rad, .. } => JointDemand::Steps {
                            levels_rad,
                            period_s: period,
                            wn_rad_s: wn,
                        },
                        other => other,
                    }),
                    Some(levels) => {
                        let mut out = Vec::with_capacity(levels.len());
                        for (j, lv) in levels.iter().enumerate() {
                            let mut rad = Vec::with_capacity(lv.len());
                            for (k, x) in lv.iter().enumerate() {
                                let field = format!("demand.levels_deg[{j}][{k}]");
                                rad.push(finite(&field, *x)?.to_radians());
                            }
                            out.push(JointDemand::Steps {
                                levels_rad: rad,
                                period_s: period,
                                wn_rad_s: wn,
                            });
                        }
                        joints::<N>("demand.levels_deg", out)?
                    }
                }
            }
            DemandSpec::Sines { joints: spec } => {
                let mut out = Vec::with_capacity(spec.len());
                for (j, jf) in spec.iter().enumerate() {
                    let offset = finite(&format!("demand.joints[{j}].offset_deg"), jf.offset_deg)?;
                    let mut terms = Vec::with_capacity(jf.terms.len());
                    for (k, t) in jf.terms.iter().enumerate() {
                        let field = |n: &str| format!("demand.joints[{j}].terms[{k}].{n}");
                        let omega = finite(&field("omega_rad_s"), t.omega_rad_s)?;
                        if !(0.0..=1000.0).contains(&omega) {
                            return Err(invalid(
                                field("omega_rad_s"),
                                format!(
                                    "{} is out of range; allowed range [0, 1000] rad/s",
                                    num(omega)
                                ),
                            ));
                        }
                        terms.push(SineTerm {
                            amplitude_rad: finite(&field("amplitude_deg"), t.amplitude_deg)?
                                .to_radians(),
                            omega_rad_s: omega,
                            phase_rad: finite(&field("phase_rad"), t.phase_rad)?,
                        });
                    }
                    out.push(JointDemand::Sines {
                        offset_rad: offset.to_radians(),
                        terms,
                    });
                }
                joints::<N>("demand.joints", out)?
            }
            DemandSpec::Hold { q_deg } => {
                let mut out = Vec::with_capacity(q_deg.len());
                for (j, q) in q_deg.iter().enumerate() {
                    out.push(JointDemand::Sines {
                        offset_rad: finite(&format!("demand.q_deg[{j}]"), *q)?.to_radians(),
                        terms: Vec::new(),
                    });
                }
                joints::<N>("demand.q_deg", out)?
            }
        };
        Ok(Demand { joints })
    }
}
