//! Maps (epoch, sample index) to the recording's `t` timeline.
//!
//! The backend restarts `k` and `t_s` from 0 at every reset (a new epoch). A recording
//! keeps one `t` timeline, so epochs are laid end to end: the first epoch recorded keeps its
//! own `t_s`, and each later one starts one period after the previous one ended. An epoch
//! boundary is recognised in the data itself (the sample index goes back), so a block that
//! carries the tail of one epoch and the head of the next is still split correctly.

/// One epoch's place on the recording's timeline.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    epoch: u32,
    /// Recording time of the epoch's `t_s = 0` (s).
    offset_s: f64,
    /// The period seen in this epoch's samples (s), once two samples have arrived.
    dt_s: Option<f64>,
}

/// Where recorded samples sit on the `t` timeline.
#[derive(Debug, Clone, Default)]
pub struct SessionTime {
    segments: Vec<Segment>,
    last: Option<(u64, f64)>,
    /// The period to assume before one has been measured (s).
    nominal_dt_s: f64,
}

impl SessionTime {
    /// `nominal_dt_s`: the controller period, used until a period has been measured.
    pub fn new(nominal_dt_s: f64) -> Self {
        Self {
            segments: Vec::new(),
            last: None,
            nominal_dt_s,
        }
    }

    /// Sets the nominal period (after a scenario change).
    pub fn set_nominal_dt(&mut self, dt_s: f64) {
        self.nominal_dt_s = dt_s;
    }

    /// Places one sample, in arrival order, and returns its recording time (s).
    /// `block_epoch` is the epoch of the block that carried it.
    pub fn place(&mut self, block_epoch: u32, k: u64, t_s: f64) -> f64 {
        let restart = match self.last {
            None => true,
            Some((last_k, _)) => k <= last_k,
        };
        if restart {
            let offset_s = match (self.segments.last(), self.last) {
                (Some(seg), Some((_, last_t))) => {
                    last_t + seg.dt_s.unwrap_or(self.nominal_dt_s) - t_s
                }
                _ => 0.0,
            };
            self.segments.push(Segment {
                epoch: block_epoch,
                offset_s,
                dt_s: None,
            });
        }
        let Some(seg) = self.segments.last_mut() else {
            return t_s;
        };
        let t = seg.offset_s + t_s;
        if !restart
            && seg.dt_s.is_none()
            && let Some((last_k, last_t)) = self.last
            && k > last_k
        {
            seg.dt_s = Some((t - last_t) / (k - last_k) as f64);
        }
        self.last = Some((k, t));
        t
    }

    /// The recording time of sample `k` of `epoch`, or `None` for an epoch whose samples
    /// have not arrived yet (the caller waits for them, or falls back to [`Self::now_s`]).
    pub fn time_of(&self, epoch: u32, k: u64) -> Option<f64> {
        let seg = self.segments.iter().rev().find(|s| s.epoch == epoch)?;
        Some(seg.offset_s + k as f64 * seg.dt_s.unwrap_or(self.nominal_dt_s))
    }

    /// How many epochs have been placed (a new one starts at every restart of `k`).
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// The epoch of the latest placed sample.
    pub fn current_epoch(&self) -> Option<u32> {
        self.segments.last().map(|s| s.epoch)
    }

    /// The recording time of the latest sample, 0 before any.
    pub fn now_s(&self) -> f64 {
        self.last.map_or(0.0, |(_, t)| t)
    }

    /// Where the next epoch would start: one period after the latest sample.
    pub fn next_epoch_start_s(&self) -> f64 {
        match (self.segments.last(), self.last) {
            (Some(seg), Some((_, t))) => t + seg.dt_s.unwrap_or(self.nominal_dt_s),
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn the_first_epoch_keeps_its_own_time() {
        let mut st = SessionTime::new(1e-3);
        for k in 0..10u64 {
            let t = st.place(0, k, k as f64 * 1e-3);
            assert!(close(t, k as f64 * 1e-3));
        }
        assert_eq!(st.time_of(0, 5).map(|t| close(t, 5e-3)), Some(true));
    }

    #[test]
    fn a_restart_continues_one_period_after_the_last_sample() {
        let mut st = SessionTime::new(1e-3);
        for k in 0..100u64 {
            st.place(3, k, k as f64 * 1e-3);
        }
        // The next epoch arrives in a block still labelled with the old epoch's tail first.
        let t0 = st.place(4, 0, 0.0);
        assert!(close(t0, 0.1), "epoch 4 starts at {t0}");
        let t1 = st.place(4, 1, 1e-3);
        assert!(close(t1, 0.101));
        assert_eq!(st.current_epoch(), Some(4));
        assert!(close(st.time_of(4, 10).unwrap_or(f64::NAN), 0.11));
        assert!(close(st.time_of(3, 10).unwrap_or(f64::NAN), 0.01));
        assert_eq!(st.time_of(5, 0), None, "an epoch not seen yet");
    }

    #[test]
    fn a_recorder_attached_mid_epoch_keeps_the_sample_times() {
        let mut st = SessionTime::new(1e-4);
        let t = st.place(2, 5000, 0.5);
        assert!(close(t, 0.5));
        assert!(close(st.place(2, 5001, 0.5001), 0.5001));
        assert!(close(st.time_of(2, 6000).unwrap_or(f64::NAN), 0.6));
    }
}
