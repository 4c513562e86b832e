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
