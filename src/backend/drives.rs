//! When the drives' live state goes out as an [`Event::Drives`](super::Event::Drives): at
//! once when a drive's statusword, NMT state or EMCY (or the fault latch) changes, and
//! otherwise every [`DRIVE_REPORT_INTERVAL_S`] for the counters. A copy and a compare per
//! call; nothing allocates.

use super::messages::DRIVE_REPORT_INTERVAL_S;
use crate::plant::can::DriveReport;

/// The last report sent and the calls since.
#[derive(Debug, Clone)]
pub(super) struct DriveWatch<const N: usize> {
    last: Option<DriveReport<N>>,
    calls_since: u64,
    every_calls: u64,
}

impl<const N: usize> DriveWatch<N> {
    /// For a loop that calls [`Self::poll`] about `rate_hz` times a second.
    pub fn new(rate_hz: f64) -> Self {
        Self {
            last: None,
            calls_since: 0,
            every_calls: (rate_hz * DRIVE_REPORT_INTERVAL_S).round().max(1.0) as u64,
        }
    }

    /// The report to send now, if any.
    pub fn poll(&mut self, report: Option<DriveReport<N>>) -> Option<DriveReport<N>> {
        let report = report?;
        self.calls_since += 1;
        let due = match &self.last {
            None => true,
            Some(last) => report.state_differs(last) || self.calls_since >= self.every_calls,
        };
        if due {
            self.last = Some(report);
            self.calls_since = 0;
        }
        due.then_some(report)
    }
}
