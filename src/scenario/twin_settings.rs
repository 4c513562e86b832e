//! The sim twin's settings (its horizon and which masses its model uses), validated: plain
//! data below `plant`, so the `[can]` file's twin keys and the twin itself share them
//! without a cycle. The twin is `crate::twin`.

use serde::{Deserialize, Serialize};

/// The twin's horizon unless the scenario's `[can]` section or `--twin-horizon-s` says
/// otherwise (s).
pub const DEFAULT_HORIZON_S: f64 = 1.0;
/// The default horizon where the scenario's disturbance acts on the arm (s). The twin
/// cannot know the disturbance, so its error grows with the horizon; over 0.5 s a
/// mis-set arm stands further above the disturbance's share than over 1 s (Table 2's
/// preset, seeds 1–8: a sign flip's twin error is 1.9–2.4 × a clean run's over 2 s,
/// against 1.5–2.0 × with 1 s; see `twin::allowance`).
pub const DISTURBED_HORIZON_S: f64 = 0.5;

/// The horizon when none is set: [`DEFAULT_HORIZON_S`], or [`DISTURBED_HORIZON_S`] where
/// the disturbance is on.
pub fn default_horizon_s(disturbed: bool) -> f64 {
    if disturbed {
        DISTURBED_HORIZON_S
    } else {
        DEFAULT_HORIZON_S
    }
}
/// The longest horizon allowed (s).
pub const MAX_HORIZON_S: f64 = 600.0;

/// Which link masses the twin's model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TwinMasses {
    /// The scenario's nominal masses (`[arm] masses_kg`): the model being checked.
    #[default]
    Nominal,
    /// The live estimates Θ̂ at the start of each horizon. A mis-scaled torque is partly
    /// absorbed by the estimates, so this shows less of a configuration error.
    Estimates,
}

impl TwinMasses {
    pub fn name(self) -> &'static str {
        match self {
            TwinMasses::Nominal => "nominal",
            TwinMasses::Estimates => "estimates",
        }
    }
}

/// The twin's settings, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwinSettings {
    /// How long the twin runs open loop before it is reset to the measured state (s).
    pub horizon_s: f64,
    pub masses: TwinMasses,
}

impl Default for TwinSettings {
    fn default() -> Self {
        Self {
            horizon_s: DEFAULT_HORIZON_S,
            masses: TwinMasses::Nominal,
        }
    }
}

/// A twin setting that cannot be used; the message names the field and the range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: must be in [{min_s}, {MAX_HORIZON_S}] s (at least one control period)")]
pub struct TwinError {
    pub field: String,
    pub value: f64,
    pub min_s: f64,
}

impl TwinSettings {
    /// Checks the horizon against the controller rate; `field` names where it came from
    /// (`can.twin_horizon_s`, `--twin-horizon-s`).
    pub fn validate(
        horizon_s: f64,
        masses: TwinMasses,
        rate_hz: f64,
        field: &str,
    ) -> Result<Self, TwinError> {
        let min_s = 1.0 / rate_hz;
        if !(horizon_s.is_finite()
            && horizon_s >= min_s * (1.0 - 1e-9)
            && horizon_s <= MAX_HORIZON_S)
        {
            return Err(TwinError {
                field: field.to_string(),
                value: horizon_s,
                min_s,
            });
        }
        Ok(Self { horizon_s, masses })
    }

    /// "1 s horizon, nominal masses".
    pub fn describe(&self) -> String {
        format!(
            "{} s horizon, {} masses",
            crate::numfmt::num(self.horizon_s),
            self.masses.name()
        )
    }
}
