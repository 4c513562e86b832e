//! The identification's options (`--fit`, `--joints`, `--from`/`--to`, `--validate-split`,
//! `--anchor`), their parsing and checks, and the sample range they select.

use super::{IdentifyError, Param};
use crate::recorded::Recorded;

/// A group of parameters `--fit` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitGroup {
    Masses,
    Viscous,
    Coulomb,
    TorqueScale,
    Inertia,
    Delay,
}

impl FitGroup {
    pub const ALL: [FitGroup; 6] = [
        FitGroup::Masses,
        FitGroup::Viscous,
        FitGroup::Coulomb,
        FitGroup::TorqueScale,
        FitGroup::Inertia,
        FitGroup::Delay,
    ];

    pub fn key(self) -> &'static str {
        match self {
            FitGroup::Masses => "masses",
            FitGroup::Viscous => "viscous",
            FitGroup::Coulomb => "coulomb",
            FitGroup::TorqueScale => "torque_scale",
            FitGroup::Inertia => "inertia",
            FitGroup::Delay => "delay",
        }
    }
}

fn option_error(flag: &str, message: String) -> IdentifyError {
    IdentifyError::Option {
        flag: flag.into(),
        message,
    }
}

/// Parses `--fit masses,viscous,…`.
pub fn parse_fit(text: &str) -> Result<Vec<FitGroup>, IdentifyError> {
    let keys: Vec<&str> = FitGroup::ALL.iter().map(|g| g.key()).collect();
    let mut out = Vec::new();
    for word in text.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        let g = FitGroup::ALL
            .into_iter()
            .find(|g| g.key() == word)
            .ok_or_else(|| {
                option_error(
                    "--fit",
                    format!(
                        "unknown parameter group '{word}'; give some of {}",
                        keys.join(",")
                    ),
                )
            })?;
        if !out.contains(&g) {
            out.push(g);
        }
    }
    if out.is_empty() {
        return Err(option_error(
            "--fit",
            format!("name at least one of {}", keys.join(",")),
        ));
    }
    Ok(out)
}

/// Parses `--joints 1,2` (1-based) into 0-based joints.
pub fn parse_joints(text: &str) -> Result<Vec<usize>, IdentifyError> {
    let mut out = Vec::new();
    for word in text.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        match word.parse::<usize>() {
            Ok(j @ 1..=2) if !out.contains(&(j - 1)) => out.push(j - 1),
            Ok(1..=2) => {}
            _ => {
                return Err(option_error(
                    "--joints",
                    format!("'{word}' is not a joint; give joints from 1 to 2, e.g. --joints 1,2"),
                ));
            }
        }
    }
    if out.is_empty() {
        return Err(option_error(
            "--joints",
            "give joints from 1 to 2, e.g. --joints 1,2".into(),
        ));
    }
    out.sort_unstable();
    Ok(out)
}

/// Everything `identify` takes besides the session.
#[derive(Debug, Clone)]
pub struct IdentifyOptions {
    pub fit: Vec<FitGroup>,
    /// The joints whose equations are used and whose parameters are fitted (0-based).
    pub joints: Vec<usize>,
    pub from_s: Option<f64>,
    pub to_s: Option<f64>,
    /// The share of the range fitted; the rest is the held-out validation.
    pub validate_split: f64,
    /// The parameter held to fix the scale (see the module's note); `None`: the torque
    /// scale of the first joint, when the fit would otherwise leave the scale free.
    pub anchor: Option<Param>,
    /// The length of the integration windows (s).
    pub window_s: f64,
    /// The validation's prediction horizon (s).
    pub horizon_s: f64,
    /// The instruments: the stretch they average (s) and how long before each window it
    /// ends (s); the lag must exceed the disturbance's correlation time (the sim's holds
    /// each draw 0.02 s).
    pub inst_window_s: f64,
    pub inst_lag_s: f64,
    /// The longest delay searched (periods).
    pub max_delay_periods: usize,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            fit: FitGroup::ALL.to_vec(),
            joints: vec![0, 1],
            from_s: None,
            to_s: None,
            validate_split: 0.7,
            anchor: None,
            window_s: 0.002,
            horizon_s: 0.1,
            inst_window_s: 0.02,
            inst_lag_s: 0.05,
            max_delay_periods: 3,
        }
    }
}

impl IdentifyOptions {
    pub fn check(&self) -> Result<(), IdentifyError> {
        if !(self.validate_split > 0.0 && self.validate_split <= 1.0) {
            return Err(option_error(
                "--validate-split",
                format!(
                    "{} is out of range; allowed range (0, 1] (the share of the range fitted)",
                    self.validate_split
                ),
            ));
        }
        for (flag, v) in [("--from", self.from_s), ("--to", self.to_s)] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(option_error(flag, format!("{v} s: give a time ≥ 0 s")));
            }
        }
        if let (Some(a), Some(b)) = (self.from_s, self.to_s)
            && b <= a
        {
            return Err(option_error(
                "--to",
                format!("{b} s is not after --from {a} s"),
            ));
        }
        if !(self.window_s > 0.0 && self.window_s <= 1.0) {
            return Err(option_error(
                "--window-s",
                format!("{} is out of range; allowed range (0, 1] s", self.window_s),
            ));
        }
        if !(self.horizon_s > 0.0 && self.horizon_s <= 10.0) {
            return Err(option_error(
                "--horizon-s",
                format!(
                    "{} is out of range; allowed range (0, 10] s",
                    self.horizon_s
                ),
            ));
        }
        if let Some(p) = self.anchor
            && !self.joints.contains(&p.joint())
            && !matches!(p, Param::Mass(_))
        {
            return Err(option_error(
                "--anchor",
                format!("{} is of a joint not in --joints", p.name()),
            ));
        }
        Ok(())
    }
}

/// The samples `--from`/`--to` select, and notes on the range (a file cut short).
pub fn sample_range(
    rec: &Recorded<2>,
    opts: &IdentifyOptions,
) -> Result<(std::ops::Range<usize>, Vec<String>), IdentifyError> {
    let mut notes = Vec::new();
    let start = opts
        .from_s
        .map_or(0, |t| rec.samples.partition_point(|s| s.t_s < t));
    let end = opts.to_s.map_or(rec.samples.len(), |t| {
        rec.samples.partition_point(|s| s.t_s < t)
    });
    let last_s = rec.samples.last().map_or(0.0, |s| s.t_s);
    if let Some(t) = opts.from_s
        && start >= rec.samples.len()
    {
        return Err(option_error(
            "--from",
            format!(
                "{} s is past the session's last sample at {} s",
                super::fmt(t),
                super::fmt(last_s)
            ),
        ));
    }
    if let Some(why) = &rec.truncated {
        notes.push(format!(
            "the file is cut short ({why}); fitted up to the cut, at t = {} s",
            super::fmt(last_s)
        ));
    }
    if let Some(t) = opts.to_s
        && t > last_s
    {
        notes.push(format!(
            "--to {} s is past the session's last sample at {} s: the range ends there",
            super::fmt(t),
            super::fmt(last_s)
        ));
    }
    notes.extend(rec.notes.iter().cloned());
    Ok((start..end.max(start), notes))
}
