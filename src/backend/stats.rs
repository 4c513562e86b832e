//! Loop-period statistics without allocation in the loop: a fixed 1 µs histogram per window.

use super::messages::LoopStats;

/// Periods up to this many µs are binned exactly; longer ones go in the last bin.
const MAX_BINNED_US: usize = 20_000;

/// A window of period and step-time samples, summarised about once a second.
#[derive(Debug, Clone)]
pub struct PeriodStats {
    periods: Vec<u32>,
    steps: Vec<u32>,
    count: u64,
    max_period_us: f64,
    window_start_s: f64,
    pub overruns_total: u64,
    pub overruns_window: u64,
    last: LoopStats,
}

impl PeriodStats {
    pub fn new() -> Self {
        Self {
            periods: vec![0; MAX_BINNED_US + 1],
            steps: vec![0; MAX_BINNED_US + 1],
            count: 0,
            max_period_us: 0.0,
            window_start_s: 0.0,
            overruns_total: 0,
            overruns_window: 0,
            last: LoopStats::default(),
        }
    }

    /// Records one period (start to start) and the time its step took.
    pub fn record(&mut self, period_us: f64, step_us: f64) {
        let bin = |us: f64| (us.max(0.0) as usize).min(MAX_BINNED_US);
        self.periods[bin(period_us)] += 1;
        self.steps[bin(step_us)] += 1;
        self.count += 1;
        self.max_period_us = self.max_period_us.max(period_us);
    }

    pub fn overrun(&mut self) {
        self.overruns_total += 1;
        self.overruns_window += 1;
    }

    /// Closes the window if a second has passed since it opened; returns the overruns in
    /// the closed window when it closes.
    pub fn maybe_close_window(&mut self, now_s: f64) -> Option<u64> {
        if now_s - self.window_start_s < 1.0 {
            return None;
        }
        let elapsed = now_s - self.window_start_s;
        let overruns = self.overruns_window;
        if self.count > 0 {
            self.last = LoopStats {
                rate_hz: self.count as f64 / elapsed,
                period_p50_us: percentile(&self.periods, self.count, 0.50),
                period_p99_us: percentile(&self.periods, self.count, 0.99),
                period_max_us: self.max_period_us,
                overruns_total: self.overruns_total,
                step_p99_us: percentile(&self.steps, self.count, 0.99),
            };
        }
        self.periods.iter_mut().for_each(|b| *b = 0);
        self.steps.iter_mut().for_each(|b| *b = 0);
        self.count = 0;
        self.max_period_us = 0.0;
        self.overruns_window = 0;
        self.window_start_s = now_s;
        Some(overruns)
    }

    /// The last closed window's figures, with the running overrun total.
    pub fn current(&self) -> LoopStats {
        LoopStats {
            overruns_total: self.overruns_total,
            ..self.last
        }
    }
}

impl Default for PeriodStats {
    fn default() -> Self {
        Self::new()
    }
}

fn percentile(bins: &[u32], count: u64, p: f64) -> f64 {
    let target = ((count as f64) * p).ceil().max(1.0) as u64;
    let mut seen = 0u64;
    for (us, n) in bins.iter().enumerate() {
        seen += u64::from(*n);
        if seen >= target {
            return us as f64;
        }
    }
    MAX_BINNED_US as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_distribution() {
        let mut s = PeriodStats::new();
        for i in 0..1000 {
            s.record(if i < 990 { 1000.0 } else { 1500.0 }, 10.0);
        }
        s.overrun();
        assert_eq!(s.maybe_close_window(0.5), None);
        assert_eq!(s.maybe_close_window(1.0), Some(1));
        let st = s.current();
        assert_eq!(st.period_p50_us, 1000.0);
        assert_eq!(st.period_p99_us, 1000.0);
        assert_eq!(st.period_max_us, 1500.0);
        assert_eq!(st.overruns_total, 1);
        assert!((st.rate_hz - 1000.0).abs() < 1e-9);
    }
}
