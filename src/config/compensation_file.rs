//! `[compensation]`: the friction the controller adds to its command (issue #22 §3),
//! viscous plus smooth Coulomb per joint, in the units and ranges of `[arm_effects]`'s
//! friction keys. Absent is off: the paper's law.

use super::ConfigError;
use super::effects_file::closed;
use super::validate::Ctx;
use crate::control::FrictionCompensation;
use crate::model::{DEFAULT_SMOOTHING_RAD_S, JointFriction};
use serde::{Deserialize, Serialize};

/// The `[compensation]` table as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompensationFile {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_nm_s_per_rad: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_nm: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_smoothing_rad_s: Option<f64>,
}

impl CompensationFile {
    pub(super) fn validate<const N: usize>(
        &self,
        ctx: &Ctx,
    ) -> Result<FrictionCompensation<N>, ConfigError> {
        let viscous = closed("viscous_nm_s_per_rad", 0.0, 100.0, "N·m·s/rad")
            .in_section("compensation")
            .read::<N>(ctx, &self.viscous_nm_s_per_rad, 0.0)?;
        let coulomb = closed("coulomb_nm", 0.0, 100.0, "N·m")
            .in_section("compensation")
            .read::<N>(ctx, &self.coulomb_nm, 0.0)?;
        let smoothing = match self.coulomb_smoothing_rad_s {
            None => DEFAULT_SMOOTHING_RAD_S,
            Some(v) => ctx.in_range(
                "compensation.coulomb_smoothing_rad_s",
                v,
                0.0,
                10.0,
                "rad/s",
            )?,
        };
        Ok(FrictionCompensation {
            friction: std::array::from_fn(|i| JointFriction {
                viscous_nm_s_per_rad: viscous[i],
                coulomb_nm: coulomb[i],
                smoothing_rad_s: smoothing,
                stribeck: None,
            }),
        })
    }

    /// The file form: `None` when off (no section is written).
    pub fn from_compensation<const N: usize>(c: &FrictionCompensation<N>) -> Option<Self> {
        if c.is_off() {
            return None;
        }
        let f = &c.friction;
        Some(Self {
            viscous_nm_s_per_rad: Some(f.iter().map(|j| j.viscous_nm_s_per_rad).collect()),
            coulomb_nm: Some(f.iter().map(|j| j.coulomb_nm).collect()),
            coulomb_smoothing_rad_s: f.first().map(|j| j.smoothing_rad_s),
        })
    }
}
