//! Identification of the arm from a recorded session (`adaptune identify`): the link
//! masses, each joint's viscous and Coulomb friction, reflected inertia and torque scale,
//! and the drive's delay, fitted by linear least squares to the recorded q, q̇ and
//! commanded τ, with ±2σ intervals, the regressor's condition, R² per joint and a
//! held-out validation against the nominal arm.
//!
//! What can be separated: the dynamics are linear in all ten parameters *together with
//! the torque scales* (`s τ = Y(q, q̇, q̈) θ + friction + J q̈`), and homogeneous: scaling
//! every mass, friction, inertia and torque scale by one factor predicts the same
//! commanded torque. Torque and motion alone never fix that factor, so one parameter is
//! held (the *anchor*): by default the torque scale of the first joint fitted, at the
//! session's value (1 for a real arm: the drive's rated torque constant is assumed
//! right). Every other parameter is then identified relative to it; the ratios (each mass
//! over each torque scale, the scales' ratio) are what the data carry.

mod check;
mod options;
mod search;
mod smooth;
mod solve;
mod windows;

pub use check::{ArmUnderTest, ValidationTrace, identified, nominal, predict_rms_deg};
pub use options::{FitGroup, IdentifyOptions, parse_fit, parse_joints};

use crate::model::{ArmModel, JointFriction, JointModel, VecN};
use crate::recorded::Recorded;
use crate::sample::flags;
use crate::scenario::{DemandSpec, DriveEffects, Scenario};

/// One of the ten physical parameters (joints and links 0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    Mass(usize),
    TorqueScale(usize),
    Inertia(usize),
    Viscous(usize),
    Coulomb(usize),
}

impl Param {
    pub const COUNT: usize = 10;
    pub const ALL: [Param; Self::COUNT] = [
        Param::Mass(0),
        Param::Mass(1),
        Param::TorqueScale(0),
        Param::TorqueScale(1),
        Param::Inertia(0),
        Param::Inertia(1),
        Param::Viscous(0),
        Param::Viscous(1),
        Param::Coulomb(0),
        Param::Coulomb(1),
    ];

    pub fn index(self) -> usize {
        match self {
            Param::Mass(j) => j,
            Param::TorqueScale(j) => 2 + j,
            Param::Inertia(j) => 4 + j,
            Param::Viscous(j) => 6 + j,
            Param::Coulomb(j) => 8 + j,
        }
    }

    pub fn joint(self) -> usize {
        match self {
            Param::Mass(j)
            | Param::TorqueScale(j)
            | Param::Inertia(j)
            | Param::Viscous(j)
            | Param::Coulomb(j) => j,
        }
    }

    /// The name in reports and `--anchor` (1-based), e.g. `mass2`, `torque_scale1`.
    pub fn name(self) -> String {
        let base = match self {
            Param::Mass(_) => "mass",
            Param::TorqueScale(_) => "torque_scale",
            Param::Inertia(_) => "inertia",
            Param::Viscous(_) => "viscous",
            Param::Coulomb(_) => "coulomb",
        };
        format!("{base}{}", self.joint() + 1)
    }

    pub fn unit(self) -> &'static str {
        match self {
            Param::Mass(_) => "kg",
            Param::TorqueScale(_) => "",
            Param::Inertia(_) => "kg·m²",
            Param::Viscous(_) => "N·m·s/rad",
            Param::Coulomb(_) => "N·m",
        }
    }

    pub fn group(self) -> FitGroup {
        match self {
            Param::Mass(_) => FitGroup::Masses,
            Param::TorqueScale(_) => FitGroup::TorqueScale,
            Param::Inertia(_) => FitGroup::Inertia,
            Param::Viscous(_) => FitGroup::Viscous,
            Param::Coulomb(_) => FitGroup::Coulomb,
        }
    }

    pub fn parse(name: &str) -> Option<Param> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The parameter's value in a scenario (its arm and plant effects).
    pub fn of_scenario(self, s: &Scenario<2>) -> f64 {
        let j = &s.effects.joints;
        match self {
            Param::Mass(i) => s.arm.masses_kg[i],
            Param::TorqueScale(i) => s.effects.drive.torque_scale[i],
            Param::Inertia(i) => j.rotor_inertia_kg_m2[i],
            Param::Viscous(i) => j.friction[i].viscous_nm_s_per_rad,
            Param::Coulomb(i) => j.friction[i].coulomb_nm,
        }
    }
}

/// How a parameter's value was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    Fitted,
    /// Not in `--fit` (or not of a joint in `--joints`): the session's value.
    Held,
    /// Held to fix the scale the data cannot (see the module's note).
    Anchor,
}

impl Origin {
    /// How the report says it: "fitted", "held", "anchor (held)".
    pub fn word(self) -> &'static str {
        match self {
            Origin::Fitted => "fitted",
            Origin::Held => "held",
            Origin::Anchor => "anchor (held)",
        }
    }
}

/// One parameter of the identified arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub param: Param,
    pub value: f64,
    /// The standard deviation from the residual covariance (fitted parameters only).
    pub sigma: Option<f64>,
    pub origin: Origin,
    /// The value in the session's scenario.
    pub session_value: f64,
}

/// The delay search: each candidate's residual RMS (N·m).
#[derive(Debug, Clone, PartialEq)]
pub struct DelayChoice {
    pub periods: usize,
    /// Whether the delay was searched (`delay` in `--fit`) or held at the session's.
    pub searched: bool,
    pub residual_rms_nm: Vec<(usize, f64)>,
}

/// Per joint: how well the fitted model explains the commanded torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFit {
    pub joint: usize,
    pub r2: f64,
    pub residual_rms_nm: f64,
}

/// The held-out validation: the q predicted over horizons from the measured state,
/// under the recorded torque, against the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    pub from_s: f64,
    pub to_s: f64,
    pub horizon_s: f64,
    /// Per joint, RMS of q − q_predicted (degrees), with the identified arm and with the
    /// nominal one (the preset's masses, no friction, no inertia, exact drive).
    pub identified_rms_deg: [f64; 2],
    pub nominal_rms_deg: [f64; 2],
    pub trace: ValidationTrace,
}

/// The fitted against the recorded torque, per window (for the plot).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TorqueTrace {
    /// Per joint: (window start time s, recorded mean τ, fitted mean τ) (N·m).
    pub points: [Vec<(f64, f64, f64)>; 2],
}

/// A session's identified arm.
#[derive(Debug, Clone)]
pub struct Identified {
    pub estimates: Vec<Estimate>,
    pub delay: DelayChoice,
    pub condition: f64,
    pub joints: Vec<JointFit>,
    pub fit_from_s: f64,
    pub fit_to_s: f64,
    pub windows: usize,
    pub window_s: f64,
    pub validation: Option<Validation>,
    pub torque: TorqueTrace,
    /// The smooth-sign velocity vs used for Coulomb friction (rad/s).
    pub smoothing_rad_s: [f64; 2],
    pub notes: Vec<String>,
}

impl Identified {
    pub fn value(&self, p: Param) -> f64 {
        self.estimates[p.index()].value
    }

    /// The identified arm as a scenario's arm: its masses.
    pub fn arm(&self, base: &ArmModel<2>) -> ArmModel<2> {
        ArmModel {
            geometry: base.geometry,
            masses_kg: VecN::<2>::new(self.value(Param::Mass(0)), self.value(Param::Mass(1))),
        }
    }

    /// The identified joints (friction clamped at 0: a small negative fit of a zero
    /// friction is noise, and a plant cannot add energy).
    pub fn joints(&self, base: &JointModel<2>) -> JointModel<2> {
        let mut j = *base;
        for i in 0..2 {
            j.friction[i] = JointFriction {
                viscous_nm_s_per_rad: self.value(Param::Viscous(i)).max(0.0),
                coulomb_nm: self.value(Param::Coulomb(i)).max(0.0),
                smoothing_rad_s: self.smoothing_rad_s[i],
                stribeck: None,
            };
            j.rotor_inertia_kg_m2[i] = self.value(Param::Inertia(i)).max(0.0);
        }
        j
    }

    /// The identified drive: the torque scales and the delay over `base`.
    pub fn drive(&self, base: &DriveEffects<2>) -> DriveEffects<2> {
        let mut d = *base;
        for i in 0..2 {
            d.torque_scale[i] = self.value(Param::TorqueScale(i));
        }
        d.delay_periods = self.delay.periods;
        d
    }
}

/// Why a session cannot be identified.
#[derive(Debug, thiserror::Error)]
pub enum IdentifyError {
    #[error("{flag}: {message}")]
    Option { flag: String, message: String },
    #[error(
        "too short to identify: {got_s} s of usable samples in the fit range (from {from_s} s to {to_s} s); at least {need_s} s are needed. Record longer, or widen --from/--to or --validate-split"
    )]
    TooShort {
        got_s: String,
        need_s: String,
        from_s: String,
        to_s: String,
    },
    #[error(
        "only {windows} windows of the fit range can be used (at least {need} are needed): most samples are paused, faulted or in gaps, or the joints' velocity is near zero on them. Record longer, with the SR demand ([demand] type = \"sr\")"
    )]
    FewWindows { windows: usize, need: usize },
    #[error(
        "no motion: the fastest joint moved at {peak_deg_s} °/s in the fit range; identification needs the arm to move. Record the SR demand ([demand] type = \"sr\")"
    )]
    NoMotion { peak_deg_s: String },
    #[error(
        "joint {joint} hardly moves: only {windows} windows where its velocity stays clear of zero (beyond {band} rad/s); identification needs it to move. Record the SR demand ([demand] type = \"sr\"), or leave it out with --joints"
    )]
    JointStill {
        joint: usize,
        windows: usize,
        band: String,
    },
    #[error(
        "the torque was saturated on {percent}% of the samples in the fit range: the clamp hides the input the arm would have needed, so the fit cannot see the dynamics. Lower the gains or the demand, or raise limits.tau_max_nm, and record again"
    )]
    Saturated { percent: String },
    #[error(
        "not enough excitation: the regressor's condition number is {condition} (the limit is {limit}), so the session cannot separate {params}. {demand} Record the SR demand ([demand] type = \"sr\"), or fit fewer parameters with --fit"
    )]
    NotEnoughExcitation {
        condition: String,
        limit: String,
        params: String,
        demand: String,
    },
}

/// The largest condition number of the (column-scaled) regressor accepted.
pub const MAX_CONDITION: f64 = 1.0e4;
/// The least usable time in the fit range (s).
pub const MIN_FIT_S: f64 = 10.0;
/// The time blocks of the residual covariance (s).
const BLOCK_S: f64 = 0.5;

fn fmt(x: f64) -> String {
    crate::numfmt::num(x)
}

/// What the session's demand was, for the excitation error.
fn demand_words(s: &Scenario<2>) -> String {
    match &s.demand_spec {
        DemandSpec::Hold { .. } => "The session's demand is a hold: the arm stays at one pose, which shows gravity at one point and nothing of inertia or friction.".into(),
        DemandSpec::Sines { joints } if joints.iter().all(|j| j.terms.len() <= 1) => "The session's demand is a single sine per joint: one frequency cannot tell inertia, friction and gravity apart.".into(),
        DemandSpec::Sines { .. } => "The session's demand is a sum of sines.".into(),
        DemandSpec::Steps { .. } => "The session's demand is filtered steps: long holds between short moves.".into(),
        DemandSpec::Sr => "The session's demand is the SR demand, but too little of it is in the fit range.".into(),
    }
}

/// Identifies the arm of `rec` over the options' range.
pub fn identify(rec: &Recorded<2>, opts: &IdentifyOptions) -> Result<Identified, IdentifyError> {
    opts.check()?;
    let scenario = &rec.epochs[0].scenario;
    let (range, notes) = options::sample_range(rec, opts)?;
    let split = range.start + ((range.len() as f64) * opts.validate_split).round() as usize;
    let fit_range = range.start..split.max(range.start);
    let valid_range = split..range.end;
    let dt_s = 1.0 / scenario.rate_hz;
    let t_of = |i: usize| rec.samples.get(i).map_or(0.0, |s| s.t_s);
    let fit_from_s = t_of(fit_range.start);
    let fit_to_s = t_of(fit_range.end.saturating_sub(1)) + dt_s;

    let fit_samples = &rec.samples[fit_range.clone()];
    // A CSV carries no flags: a torque at its limit is saturated too.
    let tau_max = scenario.limits.tau_max_nm;
    let saturated = fit_samples
        .iter()
        .filter(|s| {
            s.flags & flags::SATURATED != 0
                || (0..2).any(|i| s.tau_nm[i].abs() >= tau_max[i] * (1.0 - 1e-9))
        })
        .count();
    if !fit_samples.is_empty() && saturated as f64 > 0.5 * fit_samples.len() as f64 {
        return Err(IdentifyError::Saturated {
            percent: format!("{:.0}", 100.0 * saturated as f64 / fit_samples.len() as f64),
        });
    }
    let peak_rad_s = fit_samples
        .iter()
        .map(|s| s.qdot_rad_s.amax())
        .fold(0.0, f64::max);
    let usable_s = fit_samples.len() as f64 * dt_s;
    if usable_s < MIN_FIT_S {
        return Err(IdentifyError::TooShort {
            got_s: fmt(usable_s),
            need_s: fmt(MIN_FIT_S),
            from_s: fmt(fit_from_s),
            to_s: fmt(fit_to_s),
        });
    }
    if peak_rad_s.to_degrees() < 0.5 {
        return Err(IdentifyError::NoMotion {
            peak_deg_s: fmt(peak_rad_s.to_degrees()),
        });
    }

    let vs = [0, 1].map(|i| scenario.effects.joints.friction[i].smoothing_rad_s);
    let terms = windows::Terms::new(rec, &scenario.arm.geometry, vs, fit_range.clone());
    let mut notes = notes;
    let method = search::method_for(&terms, &mut notes);
    let window_s = match &method {
        search::Method::Windows => ((opts.window_s / dt_s).round()).max(2.0) * dt_s,
        search::Method::Smoothed(sm) => 2.0 * sm.half_width() as f64 * dt_s,
    };
    let found = search::search_or_without_coulomb(&terms, &method, scenario, opts, &mut notes)?;
    let (delay, f) = (found.delay, found.fit);
    if !(f.condition <= MAX_CONDITION && f.iv_condition <= MAX_CONDITION * MAX_CONDITION) {
        return Err(IdentifyError::NotEnoughExcitation {
            condition: fmt(f.condition),
            limit: fmt(MAX_CONDITION),
            params: f
                .estimates
                .iter()
                .filter(|e| e.origin == Origin::Fitted)
                .map(|e| e.param.name())
                .collect::<Vec<_>>()
                .join(", "),
            demand: demand_words(scenario),
        });
    }
    let mut ident = Identified {
        estimates: f.estimates,
        delay: DelayChoice {
            periods: delay,
            searched: found.searched,
            residual_rms_nm: found.tried,
        },
        condition: f.condition,
        joints: f.joints,
        fit_from_s,
        fit_to_s,
        windows: f.windows,
        window_s,
        validation: None,
        torque: TorqueTrace {
            points: f.torque.map(|pts| {
                pts.into_iter()
                    .map(|(m, rec_nm, fit_nm)| (t_of(fit_range.start + m), rec_nm, fit_nm))
                    .collect()
            }),
        },
        smoothing_rad_s: vs,
        notes,
    };
    if valid_range.len() as f64 * dt_s >= 2.0 * opts.horizon_s {
        ident.validation = Some(check::validate(rec, valid_range, &ident, opts.horizon_s));
    } else {
        ident.notes.push(format!(
            "no held-out validation: the part after --validate-split {} is shorter than two {} s horizons",
            fmt(opts.validate_split),
            fmt(opts.horizon_s)
        ));
    }
    Ok(ident)
}

mod fit;
