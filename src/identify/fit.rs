//! One fit at one delay: which parameters are fitted, held or the anchor, the system
//! `A x = y` from the windows' rows (held parameters moved to the right), its solution,
//! and the per-joint figures (R², residual) and fitted torque.

use super::solve::solve;
use super::windows::Rows;
use super::{Estimate, IdentifyError, IdentifyOptions, JointFit, Origin, Param};
use crate::scenario::Scenario;

pub struct Fit {
    pub estimates: Vec<Estimate>,
    /// The regressor's condition number: NaN until [`Fit::with_condition`].
    pub condition: f64,
    /// The fitted columns and the rows' final weights, for the condition number.
    cols: Vec<usize>,
    weight: [f64; 2],
    pub iv_condition: f64,
    pub joints: Vec<JointFit>,
    pub windows: usize,
    pub total_rms_nm: f64,
    /// Per joint: (window's first sample, recorded mean τ, fitted mean τ).
    pub torque: [Vec<(usize, f64, f64)>; 2],
}

impl Fit {
    /// The fit with its regressor's condition number (of `rows`, those it was fitted to).
    pub fn with_condition(mut self, rows: &Rows) -> Self {
        self.condition =
            super::solve::condition(&rows.coeffs, &rows.joint, &self.cols, &self.weight);
        self
    }
}

pub fn fit(
    rows: &Rows,
    scenario: &Scenario<2>,
    opts: &IdentifyOptions,
    dt_s: f64,
    block_s: f64,
) -> Result<Fit, IdentifyError> {
    let n = rows.coeffs.len();
    if rows.windows < 100 {
        return Err(IdentifyError::FewWindows {
            windows: rows.windows,
            need: 100,
        });
    }
    for &i in &opts.joints {
        let count = rows.joint.iter().filter(|&&j| j == i).count();
        if count < 100 {
            return Err(IdentifyError::JointStill {
                joint: i + 1,
                windows: count,
                band: super::fmt(
                    super::windows::SLOW_BAND * scenario.effects.joints.friction[i].smoothing_rad_s,
                ),
            });
        }
    }
    let involved: Vec<bool> = (0..Param::COUNT)
        .map(|c| rows.coeffs.iter().any(|r| r[c] != 0.0))
        .collect();
    let mut origin: Vec<Origin> = Param::ALL
        .iter()
        .map(|p| {
            if opts.fit.contains(&p.group())
                && opts.joints.contains(&p.joint())
                && involved[p.index()]
            {
                Origin::Fitted
            } else {
                Origin::Held
            }
        })
        .collect();
    let held: Vec<f64> = Param::ALL.iter().map(|p| p.of_scenario(scenario)).collect();
    // A parameter held at 0 (a Coulomb friction not fitted) does not fix the scale.
    let anchor = opts.anchor.or_else(|| {
        let free = (0..Param::COUNT)
            .all(|c| !involved[c] || origin[c] == Origin::Fitted || held[c] == 0.0);
        free.then(|| Param::TorqueScale(opts.joints[0]))
    });
    if let Some(a) = anchor {
        origin[a.index()] = Origin::Anchor;
    }
    let cols: Vec<usize> = (0..Param::COUNT)
        .filter(|&c| origin[c] == Origin::Fitted)
        .collect();
    let y: Vec<f64> = rows
        .coeffs
        .iter()
        .map(|r| {
            -(0..Param::COUNT)
                .filter(|&c| origin[c] != Origin::Fitted)
                .map(|c| r[c] * held[c])
                .sum::<f64>()
        })
        .collect();
    let block: Vec<usize> = rows
        .start
        .iter()
        .map(|&m| (m as f64 * dt_s / block_s) as usize)
        .collect();
    let solved = if cols.is_empty() {
        None
    } else {
        solve(&rows.coeffs, &rows.inst, &y, &rows.joint, &block, &cols)
    };
    let Some(sol) = solved else {
        return Err(IdentifyError::NotEnoughExcitation {
            condition: "∞".into(),
            limit: super::fmt(super::MAX_CONDITION),
            params: cols
                .iter()
                .map(|&c| Param::ALL[c].name())
                .collect::<Vec<_>>()
                .join(", "),
            demand: super::demand_words(scenario),
        });
    };
    let mut value = held.clone();
    let mut sigma = [None; Param::COUNT];
    for (k, &c) in cols.iter().enumerate() {
        value[c] = sol.x[k];
        sigma[c] = Some(sol.cov[(k, k)].max(0.0).sqrt());
    }
    let estimates = Param::ALL
        .iter()
        .map(|&p| Estimate {
            param: p,
            value: value[p.index()],
            sigma: sigma[p.index()],
            origin: origin[p.index()],
            session_value: held[p.index()],
        })
        .collect();
    // The fitted commanded torque: the row's equation solved for the command.
    let mut torque: [Vec<(usize, f64, f64)>; 2] = [Vec::new(), Vec::new()];
    for r in 0..n {
        let i = rows.joint[r];
        let s = value[Param::TorqueScale(i).index()];
        let recorded = rows.mean_cmd_nm[r];
        torque[i].push((rows.start[r], recorded, recorded - sol.residual[r] / s));
    }
    let joints = opts
        .joints
        .iter()
        .map(|&i| {
            let pts = &torque[i];
            let mean = pts.iter().map(|p| p.1).sum::<f64>() / pts.len().max(1) as f64;
            let ss_tot: f64 = pts.iter().map(|p| (p.1 - mean).powi(2)).sum();
            let ss_res: f64 = pts.iter().map(|p| (p.1 - p.2).powi(2)).sum();
            JointFit {
                joint: i,
                r2: if ss_tot > 0.0 {
                    1.0 - ss_res / ss_tot
                } else {
                    f64::NAN
                },
                residual_rms_nm: (ss_res / pts.len().max(1) as f64).sqrt(),
            }
        })
        .collect();
    let total_rms_nm = (sol.residual.iter().map(|e| e * e).sum::<f64>() / n.max(1) as f64).sqrt();
    Ok(Fit {
        estimates,
        condition: f64::NAN,
        cols,
        weight: sol.weight,
        iv_condition: sol.iv_condition,
        joints,
        windows: rows.windows,
        total_rms_nm,
        torque,
    })
}
