//! The held-out validation of an identified arm: from the measured state at the start of
//! each horizon, the arm is integrated under the recorded torque (through its torque
//! scale and delay) and its q compared with the recording's, for the identified arm and
//! the nominal one. Horizons, not one open-loop run: the unknown disturbance of a real or
//! simulated session makes a long open-loop run drift whatever the model.

use super::{Identified, Validation};
use crate::model::{ArmModel, ArmState, JointModel, VecN, rk4_step_joints};
use crate::recorded::Recorded;
use crate::scenario::DriveEffects;

/// The validation's q per joint against the recording, at every predicted sample (a plot
/// reduces it to its envelope per pixel column, not to every Nth sample).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ValidationTrace {
    /// (t s, recorded q, identified arm's q, nominal arm's q) per joint, in degrees.
    pub points: [Vec<(f64, f64, f64, f64)>; 2],
}

/// An arm and drive to predict with.
#[derive(Debug, Clone, Copy)]
pub struct ArmUnderTest {
    pub arm: ArmModel<2>,
    pub joints: JointModel<2>,
    pub drive: DriveEffects<2>,
}

/// The predicted q at every sample of `range` (`None` where it is not predicted: a
/// horizon's first sample, across a gap or an epoch's start, or past a failed step).
fn predict(
    rec: &Recorded<2>,
    range: std::ops::Range<usize>,
    model: &ArmUnderTest,
    horizon: usize,
) -> Vec<Option<VecN<2>>> {
    let dt = 1.0 / rec.epochs[0].scenario.rate_hz;
    let s = &rec.samples;
    let d = model.drive.delay_periods;
    let mut out = vec![None; range.len()];
    let mut h0 = range.start;
    while h0 < range.end {
        let first = rec.epoch_of(h0).first;
        let mut state = ArmState {
            q_rad: s[h0].q_rad,
            qdot_rad_s: s[h0].qdot_rad_s,
        };
        let end = (h0 + horizon).min(range.end);
        for m in h0..end.saturating_sub(1) {
            if s[m + 1].k != s[m].k + 1 || rec.epoch_of(m + 1).first != first {
                break;
            }
            let cmd = if m >= first + d && s[m - d].k + d as u64 == s[m].k {
                s[m - d].tau_nm
            } else {
                VecN::<2>::zeros()
            };
            let applied = cmd.component_mul(&VecN::<2>::from(model.drive.torque_scale));
            match rk4_step_joints(
                &model.arm,
                &model.joints,
                &state,
                &applied,
                &VecN::<2>::zeros(),
                dt,
            ) {
                Some(next) => state = next,
                None => break,
            }
            out[m + 1 - range.start] = Some(state.q_rad);
        }
        h0 = end;
    }
    out
}

/// The RMS of q − q_predicted per joint (degrees) over `range`, predicting over horizons
/// of `horizon_s` from the measured state.
pub fn predict_rms_deg(
    rec: &Recorded<2>,
    range: std::ops::Range<usize>,
    model: &ArmUnderTest,
    horizon_s: f64,
) -> [f64; 2] {
    let horizon = (horizon_s * rec.epochs[0].scenario.rate_hz)
        .round()
        .max(2.0) as usize;
    let p = predict(rec, range.clone(), model, horizon);
    rms_deg(rec, range.start, &p)
}

fn rms_deg(rec: &Recorded<2>, start: usize, p: &[Option<VecN<2>>]) -> [f64; 2] {
    let mut ss = [0.0; 2];
    let mut n = 0usize;
    for (k, q) in p.iter().enumerate() {
        if let Some(q) = q {
            let e = rec.samples[start + k].q_rad - q;
            for i in 0..2 {
                ss[i] += e[i].to_degrees().powi(2);
            }
            n += 1;
        }
    }
    ss.map(|x| (x / n.max(1) as f64).sqrt())
}

/// The nominal arm of a session: its preset's masses (BERT II's for `bert2`), ideal
/// joints and an exact drive.
pub fn nominal(rec: &Recorded<2>) -> ArmUnderTest {
    let s = &rec.epochs[0].scenario;
    let mut arm = s.arm;
    if s.arm_preset == "bert2" {
        arm.masses_kg = crate::model::bert2().masses_kg;
    }
    ArmUnderTest {
        arm,
        joints: JointModel::IDEAL,
        drive: DriveEffects::IDEAL,
    }
}

/// The identified arm of a session.
pub fn identified(rec: &Recorded<2>, ident: &Identified) -> ArmUnderTest {
    let s = &rec.epochs[0].scenario;
    ArmUnderTest {
        arm: ident.arm(&s.arm),
        joints: ident.joints(&s.effects.joints),
        drive: ident.drive(&s.effects.drive),
    }
}

pub(super) fn validate(
    rec: &Recorded<2>,
    range: std::ops::Range<usize>,
    ident: &Identified,
    horizon_s: f64,
) -> Validation {
    let rate = rec.epochs[0].scenario.rate_hz;
    let horizon = (horizon_s * rate).round().max(2.0) as usize;
    let id = predict(rec, range.clone(), &identified(rec, ident), horizon);
    let nom = predict(rec, range.clone(), &nominal(rec), horizon);
    let mut trace = ValidationTrace::default();
    for (k, (a, b)) in id.iter().zip(&nom).enumerate() {
        let (Some(a), Some(b)) = (a, b) else {
            continue;
        };
        let s = &rec.samples[range.start + k];
        for i in 0..2 {
            trace.points[i].push((
                s.t_s,
                s.q_rad[i].to_degrees(),
                a[i].to_degrees(),
                b[i].to_degrees(),
            ));
        }
    }
    Validation {
        from_s: rec.samples[range.start].t_s,
        to_s: rec.samples[range.end - 1].t_s + 1.0 / rate,
        horizon_s: horizon as f64 / rate,
        identified_rms_deg: rms_deg(rec, range.start, &id),
        nominal_rms_deg: rms_deg(rec, range.start, &nom),
        trace,
    }
}
