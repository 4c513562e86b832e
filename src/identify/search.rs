//! The delay search: the rows and the fit at each delay candidate (0–3 periods, or the
//! session's delay when `delay` is not in `--fit`), two at a time on threads, and the
//! candidate of least residual; with the regressor the session calls for (the integrated
//! windows when its q̇ is the arm's velocity, the smoothed equation when it is not).

use super::fit::{self, Fit};
use super::smooth::{self, Smoothed};
use super::windows::{self, Cut, Rows, Terms};
use super::{FitGroup, IdentifyError, IdentifyOptions};
use crate::scenario::Scenario;

/// Which regressor the rows come from.
pub enum Method {
    /// Windows integrated between samples, with the recorded q̇ ([`windows`]).
    Windows,
    /// The equation filtered by a smooth kernel, from q alone ([`smooth`]).
    Smoothed(Smoothed),
}

/// The chosen delay and its fit.
pub struct Found {
    pub delay: usize,
    pub fit: Fit,
    /// Each candidate's residual RMS (N·m).
    pub tried: Vec<(usize, f64)>,
    pub searched: bool,
}

/// Fits at every delay candidate and keeps the least residual (the first of equals).
pub fn search(
    terms: &Terms,
    method: &Method,
    scenario: &Scenario<2>,
    opts: &IdentifyOptions,
    skip_slow: [bool; 2],
) -> Result<Found, IdentifyError> {
    let dt_s = terms.dt_s;
    let vs = [0, 1].map(|i| scenario.effects.joints.friction[i].smoothing_rad_s);
    let delays: Vec<usize> = if opts.fit.contains(&FitGroup::Delay) {
        (0..=opts.max_delay_periods).collect()
    } else {
        vec![scenario.effects.drive.delay_periods]
    };
    let fit_at = |d: usize| {
        let cut = Cut {
            len: ((opts.window_s / dt_s).round() as usize).max(2),
            delay: d,
            inst_len: ((opts.inst_window_s / dt_s).round() as usize).max(1),
            inst_lag: (opts.inst_lag_s / dt_s).round() as usize,
        };
        let rows = match method {
            Method::Windows => windows::rows(terms, cut, &opts.joints, skip_slow),
            Method::Smoothed(sm) => smooth::rows(
                terms,
                sm,
                &scenario.arm.geometry,
                vs,
                cut,
                &opts.joints,
                skip_slow,
            ),
        };
        fit::fit(&rows, scenario, opts, dt_s, super::BLOCK_S).map(|f| (rows, f))
    };
    let mut fits = Vec::with_capacity(delays.len());
    for pair in delays.chunks(2) {
        let done: Vec<Result<(Rows, Fit), IdentifyError>> = std::thread::scope(|s| {
            let handles: Vec<_> = pair.iter().map(|&d| s.spawn(move || fit_at(d))).collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        });
        fits.extend(done);
    }
    let mut tried = Vec::new();
    let mut best: Option<(usize, Rows, Fit)> = None;
    for (&d, f) in delays.iter().zip(fits) {
        let (rows, f) = f?;
        tried.push((d, f.total_rms_nm));
        if best
            .as_ref()
            .is_none_or(|(_, _, b)| f.total_rms_nm < b.total_rms_nm)
        {
            best = Some((d, rows, f));
        }
    }
    let Some((delay, rows, fit)) = best else {
        unreachable!("at least one delay is tried")
    };
    Ok(Found {
        delay,
        fit: fit.with_condition(&rows),
        tried,
        searched: delays.len() > 1,
    })
}

/// The regressor a session calls for: the smoothed equation when its recorded q̇ does not
/// follow its q (said in a note), the integrated windows otherwise.
pub fn method_for(terms: &Terms, notes: &mut Vec<String>) -> Method {
    let mismatch = smooth::velocity_mismatch(terms);
    if !mismatch.iter().any(|&m| m > smooth::MISMATCH_LIMIT) {
        return Method::Windows;
    }
    notes.push(format!(
        "the recorded q̇ does not follow the recorded q (the trapezoid rule misses by {}% and {}% on joints 1 and 2): it is not the arm's velocity but a filtered difference of the encoder, as a drive over CAN reports it. Fitted instead to the arm's equation filtered by a smooth kernel of ±{} s, with the velocity and acceleration from q alone. Viscous and Coulomb friction are not reliable from such a session: the sliding-mode chattering makes the velocity cross zero within most periods, which filtered acts like viscous friction",
        super::fmt(100.0 * mismatch[0]),
        super::fmt(100.0 * mismatch[1]),
        super::fmt(smooth::HALF_WIDTH_S)
    ));
    Method::Smoothed(Smoothed::new(terms))
}

/// [`search`]; where too few windows stay clear of zero velocity and the session's own
/// Coulomb friction is 0 (an arm with no friction chatters through zero in most periods,
/// where the smooth sign cannot be integrated), again with Coulomb friction held at 0 and
/// every period used, said in a note.
pub fn search_or_without_coulomb(
    terms: &Terms,
    method: &Method,
    scenario: &Scenario<2>,
    opts: &IdentifyOptions,
    notes: &mut Vec<String>,
) -> Result<Found, IdentifyError> {
    match search(terms, method, scenario, opts, [true; 2]) {
        Err(IdentifyError::FewWindows { .. } | IdentifyError::JointStill { .. })
            if opts.fit.contains(&FitGroup::Coulomb)
                && opts
                    .joints
                    .iter()
                    .all(|&i| scenario.effects.joints.friction[i].coulomb_nm == 0.0) =>
        {
            let mut without = opts.clone();
            without.fit.retain(|g| *g != FitGroup::Coulomb);
            notes.push(
                "Coulomb friction not fitted (held at the session's 0 N·m): the velocity crosses zero in most periods (the sliding-mode chattering of an arm with little or no friction), so the periods clear of zero are too few to fit it; every period is used for the rest".into(),
            );
            search(terms, method, scenario, &without, [false; 2])
        }
        r => r,
    }
}
