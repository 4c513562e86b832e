//! The recorder thread: drains its own telemetry and event streams, places samples and
//! events on the timelines, sends batches, flushes the file, and finalizes at the end.

use super::columns::ColumnBatch;
use super::options::{RecordSummary, RecorderState};
use super::session::{SessionInfo, log_provenance};
use super::session_rows::SessionRows;
use super::session_time::SessionTime;
use super::tee::Tee;
use super::{RecordError, paths};
use crate::backend::{Clock, Event, TelemetryBlock};
use crate::control::GainId;
use crossbeam_channel::{Receiver, never, select};
use rerun::{RecordingStream, RecordingStreamResult, TextLogLevel, TimeColumn};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How long the final flush may take before the file is finalized anyway.
const FINAL_FLUSH_TIMEOUT: Duration = Duration::from_secs(5);
/// How long a periodic flush may wait for Rerun's pipeline.
const PERIODIC_FLUSH_TIMEOUT: Duration = Duration::from_secs(2);

/// What the handle asks of the thread.
pub enum Control {
    Stop,
    SetSession(Box<SessionInfo>),
    Note(String),
    /// Answered once the thread has acted on its clock as it reads after this arrived
    /// (sent a batch that was due, flushed): a barrier for tests on a manual clock.
    Sync(crossbeam_channel::Sender<()>),
}

pub(super) fn wall_now_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// A text log row waiting for the next batch.
pub(super) struct TextRow {
    t_s: f64,
    wall_s: f64,
    text: String,
    level: &'static str,
}

/// An event whose time is not known yet (its epoch's samples have not arrived).
pub(super) struct Deferred {
    epoch: Option<u32>,
    k: u64,
    wall_s: f64,
    what: DeferredWhat,
}

pub(super) enum DeferredWhat {
    Text(String, &'static str),
    Gains(Vec<(GainId, f64)>),
    /// The law (index in `Algorithm::ALL`) from this sample on.
    Algorithm(usize),
    /// The scenario (TOML) in force from this epoch's first sample.
    Scenario(String),
}

/// Gain changes announced for sample `k` of an epoch: (epoch, k, new values).
pub(super) type GainChangeAt = (Option<u32>, u64, Vec<(GainId, f64)>);

/// Counters the status line shows, shared with the handle.
#[derive(Debug, Default)]
pub struct Counters {
    pub samples_written: u64,
    pub samples_received: u64,
    pub batches_sent: u64,
    pub samples_dropped: u64,
    pub recorded_until_s: f64,
    pub last_error: Option<String>,
    pub state: Option<RecorderState>,
}

pub fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Everything the thread owns.
pub struct Worker<const N: usize> {
    pub rec: RecordingStream,
    pub tee: Arc<Tee>,
    pub counters: Arc<Mutex<Counters>>,
    pub session: SessionInfo,
    pub batch: ColumnBatch<N>,
    pub time: SessionTime,
    pub batch_interval: Duration,
    pub file_batch_interval: Duration,
    pub max_batch_samples: usize,
    pub file_flush_interval: Duration,
    pub finalize_on_run_end: bool,
    /// What the batch and flush intervals are measured on.
    pub clock: Arc<dyn Clock>,
    /// The gains in force at the latest recorded sample.
    pub gains: Vec<(GainId, f64)>,
    /// Announced changes not yet reached by the samples: (epoch, k, values).
    pub(super) gain_changes: Vec<GainChangeAt>,
    pub(super) file_path: Option<std::path::PathBuf>,
    pub(super) texts: Vec<TextRow>,
    pub(super) gain_rows: Vec<(GainId, f64, f64, f64)>,
    pub(super) session_rows: SessionRows,
    pub(super) deferred: Vec<Deferred>,
    pub(super) event_epoch: Option<u32>,
    pub(super) segments_seen: usize,
    pub(super) last_wall_s: f64,
    pub(super) samples_written: u64,
    pub(super) batches_sent: u64,
    pub(super) dropped_total: u64,
}

impl<const N: usize> Worker<N> {
    pub fn new(
        rec: RecordingStream,
        tee: Arc<Tee>,
        counters: Arc<Mutex<Counters>>,
        session: SessionInfo,
        batch: ColumnBatch<N>,
        options: &super::RecordOptions,
    ) -> Self {
        let gains = session.gains.clone();
        let time = SessionTime::new(1.0 / session.rate_hz);
        Self {
            rec,
            tee,
            counters,
            session,
            batch,
            time,
            batch_interval: options.batch_interval,
            file_batch_interval: options.file_batch_interval,
            max_batch_samples: options.max_batch_samples.max(1),
            file_flush_interval: options.file_flush_interval,
            finalize_on_run_end: options.finalize_on_run_end,
            clock: options.clock.clone(),
            gains,
            gain_changes: Vec::new(),
            file_path: options.file.clone(),
            texts: Vec::new(),
            gain_rows: Vec::new(),
            session_rows: SessionRows::default(),
            deferred: Vec::new(),
            event_epoch: None,
            segments_seen: 0,
            last_wall_s: 0.0,
            samples_written: 0,
            batches_sent: 0,
            dropped_total: 0,
        }
    }

    pub(super) fn note_error(&mut self, message: String) {
        lock(&self.counters).last_error = Some(message);
    }

    /// The thread body. Returns how the recording ended.
    pub fn run(
        mut self,
        telemetry: Receiver<TelemetryBlock<N>>,
        events: Receiver<Event<N>>,
        control: Receiver<Control>,
    ) -> Result<RecordSummary, RecordError> {
        let (mut telemetry, mut events, mut control) = (telemetry, events, control);
        let (mut telemetry_open, mut events_open) = (true, true);
        let mut batch_due: Option<Duration> = None;
        let mut next_flush = self.clock.now() + self.file_flush_interval;
        let mut synced: Option<crossbeam_channel::Sender<()>> = None;
        loop {
            let now = self.clock.now();
            let wake = batch_due.map_or(next_flush, |d| d.min(next_flush));
            let timeout = wake.saturating_sub(now);
            let mut end = false;
            select! {
                recv(telemetry) -> block => match block {
                    Ok(block) => self.ingest(&block),
                    Err(_) => {
                        telemetry = never();
                        telemetry_open = false;
                    }
                },
                recv(events) -> event => match event {
                    Ok(event) => {
                        if self.handle_event(event) {
                            if self.finalize_on_run_end {
                                end = true;
                            } else {
                                self.checkpoint(&telemetry);
                            }
                        }
                    }
                    Err(_) => {
                        events = never();
                        events_open = false;
                    }
                },
                recv(control) -> c => match c {
                    Ok(Control::Stop) | Err(_) => {
                        control = never();
                        end = true;
                    }
                    Ok(Control::SetSession(info)) => self.set_session(*info),
                    Ok(Control::Note(text)) => {
                        let (t, wall) = (self.time.now_s(), wall_now_s());
                        self.push_text(t, wall, text, TextLogLevel::INFO);
                    }
                    Ok(Control::Sync(reply)) => synced = Some(reply),
                },
                default(timeout) => {}
            }
            if end || !(telemetry_open || events_open) {
                break;
            }
            let now = self.clock.now();
            if self.batch.is_empty()
                && self.texts.is_empty()
                && self.gain_rows.is_empty()
                && self.session_rows.is_empty()
            {
                batch_due = None;
            } else if batch_due.is_none() {
                let interval = if self.tee.live_is_open() {
                    self.batch_interval
                } else {
                    self.file_batch_interval
                };
                batch_due = Some(now + interval);
            }
            if batch_due.is_some_and(|d| now >= d)
                || self.batch.pending_samples() >= self.max_batch_samples
            {
                self.send_batch();
                batch_due = None;
            }
            if now >= next_flush {
                // The flush sends the batch too: the next one starts from here.
                self.periodic_flush();
                next_flush = now + self.file_flush_interval;
                batch_due = None;
            }
            if let Some(reply) = synced.take() {
                let _ = reply.send(());
            }
        }
        self.drain(&telemetry, &events);
        self.finalize()
    }

    /// Takes every block and event already queued (they were sent before the end).
    fn drain(&mut self, telemetry: &Receiver<TelemetryBlock<N>>, events: &Receiver<Event<N>>) {
        while let Ok(block) = telemetry.try_recv() {
            self.ingest_bounded(&block);
        }
        while let Ok(event) = events.try_recv() {
            self.handle_event(event);
        }
    }

    /// A run ended but the recording goes on: everything so far goes to disk.
    fn checkpoint(&mut self, telemetry: &Receiver<TelemetryBlock<N>>) {
        while let Ok(block) = telemetry.try_recv() {
            self.ingest_bounded(&block);
        }
        self.send_batch();
        if let Err(e) = self.rec.flush_with_timeout(PERIODIC_FLUSH_TIMEOUT) {
            self.note_error(format!("flushing the recording: {e}"));
        }
        if let Err(e) = self.tee.flush_file(true) {
            self.note_error(e.to_string());
        }
    }

    /// [`Self::ingest`], sending a batch whenever the size limit is reached.
    fn ingest_bounded(&mut self, block: &TelemetryBlock<N>) {
        self.ingest(block);
        if self.batch.pending_samples() >= self.max_batch_samples {
            self.send_batch();
        }
    }

    fn ingest(&mut self, block: &TelemetryBlock<N>) {
        let samples = block.samples();
        let Some(last) = samples.last() else {
            return;
        };
        let wall_last = wall_now_s();
        let t_last_s = last.t_s;
        for (i, s) in samples.iter().enumerate() {
            let t = self.time.place(block.epoch, s.k, s.t_s);
            let segments = self.time.segment_count();
            if segments != self.segments_seen {
                self.segments_seen = segments;
                self.start_epoch(t, wall_last);
                if i == 0 && s.k > 0 {
                    // Picked up mid-epoch: the law's state here makes the replay exact.
                    let state = crate::control::state_to_text(&block.controller_at_first);
                    self.session_rows.controller_state(t, wall_last, state);
                }
            }
            if !self.gain_changes.is_empty() {
                self.apply_gain_changes(Some((self.time.current_epoch(), s.k)));
            }
            let wall = (wall_last - (t_last_s - s.t_s)).max(self.last_wall_s);
            self.last_wall_s = wall;
            self.batch.push_sample(t, wall, s);
        }
        self.dropped_total = block.dropped_samples_total;
        let t = self.time.now_s();
        self.batch.push_block(
            t,
            self.last_wall_s,
            &block.loop_stats,
            block.dropped_samples_total,
        );
        self.resolve_deferred(false);
        lock(&self.counters).samples_received += samples.len() as u64;
    }

    /// Brings the gains in force up to sample `at` (`None`: apply every change announced).
    fn apply_gain_changes(&mut self, at: Option<(Option<u32>, u64)>) {
        let pending = std::mem::take(&mut self.gain_changes);
        for (epoch, k, values) in pending {
            let due = match at {
                None => true,
                Some((current, sample_k)) => match (epoch.or(current), current) {
                    (Some(e), Some(c)) if e < c => true,
                    (Some(e), Some(c)) if e > c => false,
                    _ => k <= sample_k,
                },
            };
            if due {
                for (id, v) in values {
                    if let Some(slot) = self.gains.iter_mut().find(|(g, _)| *g == id) {
                        slot.1 = v;
                    }
                }
            } else {
                self.gain_changes.push((epoch, k, values));
            }
        }
    }

    /// A new epoch's first sample: mark it. The first epoch recorded also gets the
    /// session's scenario and every gain restated at its start; later ones get both from
    /// the backend's reset event (`events.rs`), which knows what the new epoch runs.
    fn start_epoch(&mut self, t_s: f64, wall_s: f64) {
        let epoch = self.time.current_epoch().unwrap_or(0);
        let text = format!("epoch {epoch} starts (t = {t_s:.3} s)");
        self.push_text(t_s, wall_s, text, TextLogLevel::DEBUG);
        self.session_rows.epoch(t_s, wall_s, epoch);
        if self.segments_seen == 1 {
            let toml = self.session.scenario_toml.clone();
            self.session_rows.scenario(t_s, wall_s, toml);
            let gains = self.gains.clone();
            for (id, v) in gains {
                self.gain_rows.push((id, t_s, wall_s, v));
            }
        }
    }

    pub(super) fn push_text(&mut self, t_s: f64, wall_s: f64, text: String, level: &'static str) {
        self.texts.push(TextRow {
            t_s,
            wall_s,
            text,
            level,
        });
    }

    /// Queues an event at sample `k` of `epoch` (or of the latest epoch the events named).
    pub(super) fn at_sample(&mut self, epoch: Option<u32>, k: u64, what: DeferredWhat) {
        self.deferred.push(Deferred {
            epoch: epoch.or(self.event_epoch),
            k,
            wall_s: wall_now_s(),
            what,
        });
        self.resolve_deferred(false);
    }

    /// Places the events whose epoch has samples now; `force` places the rest at the end.
    fn resolve_deferred(&mut self, force: bool) {
        if self.deferred.is_empty() {
            return;
        }
        let pending = std::mem::take(&mut self.deferred);
        for d in pending {
            let epoch = d.epoch.or(self.time.current_epoch());
            let t = epoch.and_then(|e| self.time.time_of(e, d.k));
            let t = match (t, force) {
                (Some(t), _) => t,
                (None, true) => self.time.now_s(),
                (None, false) => {
                    self.deferred.push(d);
                    continue;
                }
            };
            match d.what {
                DeferredWhat::Text(text, level) => self.push_text(t, d.wall_s, text, level),
                DeferredWhat::Gains(values) => {
                    for (id, v) in values {
                        self.gain_rows.push((id, t, d.wall_s, v));
                    }
                }
                DeferredWhat::Algorithm(index) => self.session_rows.algorithm(t, d.wall_s, index),
                DeferredWhat::Scenario(toml) => self.session_rows.scenario(t, d.wall_s, toml),
            }
        }
    }

    pub(super) fn set_session(&mut self, info: SessionInfo) {
        if let Err(e) = log_provenance(&self.rec, &info) {
            self.note_error(format!("logging the session description: {e}"));
        }
        let text = format!(
            "session: {} ({} at {} Hz)",
            info.recording_name, info.algorithm, info.rate_hz
        );
        let (t, wall) = (self.time.now_s(), wall_now_s());
        self.push_text(t, wall, text, TextLogLevel::INFO);
        self.time.set_nominal_dt(1.0 / info.rate_hz);
        self.session = info;
    }

    /// Sends what waits: samples, block statistics, poses, texts and gain steps.
    fn send_batch(&mut self) {
        if let Err(e) = self.try_send_batch() {
            self.note_error(format!("sending a batch: {e}"));
        }
        let mut c = lock(&self.counters);
        c.samples_written = self.samples_written;
        c.batches_sent = self.batches_sent;
        c.samples_dropped = self.dropped_total;
        c.recorded_until_s = self.time.now_s();
    }

    fn try_send_batch(&mut self) -> RecordingStreamResult<()> {
        let mut anything = !self.batch.is_empty();
        let sent = self.batch.send(&self.rec, &self.session.masses_true_kg)?;
        self.samples_written += sent as u64;
        if !self.texts.is_empty() {
            anything = true;
            let texts = std::mem::take(&mut self.texts);
            let t: Vec<f64> = texts.iter().map(|r| r.t_s).collect();
            let wall: Vec<f64> = texts.iter().map(|r| r.wall_s).collect();
            self.rec.send_columns(
                paths::EVENTS,
                [
                    TimeColumn::new_duration_secs(paths::TIMELINE_T, t),
                    TimeColumn::new_timestamp_secs_since_epoch(paths::TIMELINE_WALL, wall),
                ],
                rerun::TextLog::update_fields()
                    .with_many_text(texts.iter().map(|r| r.text.clone()))
                    .with_many_level(texts.iter().map(|r| r.level))
                    .columns_of_unit_batches()?,
            )?;
        }
        if !self.gain_rows.is_empty() {
            anything = true;
            let mut rows = std::mem::take(&mut self.gain_rows);
            rows.sort_by(|a, b| a.1.total_cmp(&b.1));
            let ids: Vec<GainId> = self.gains.iter().map(|(id, _)| *id).collect();
            for id in ids {
                let mine: Vec<&(GainId, f64, f64, f64)> =
                    rows.iter().filter(|r| r.0 == id).collect();
                if mine.is_empty() {
                    continue;
                }
                self.rec.send_columns(
                    paths::gain(id),
                    [
                        TimeColumn::new_duration_secs(paths::TIMELINE_T, mine.iter().map(|r| r.1)),
                        TimeColumn::new_timestamp_secs_since_epoch(
                            paths::TIMELINE_WALL,
                            mine.iter().map(|r| r.2),
                        ),
                    ],
                    rerun::Scalars::new(mine.iter().map(|r| r.3)).columns_of_unit_batches()?,
                )?;
            }
        }
        if self.session_rows.send(&self.rec)? {
            anything = true;
        }
        if anything {
            self.batches_sent += 1;
        }
        Ok(())
    }

    fn periodic_flush(&mut self) {
        self.send_batch();
        if let Err(e) = self.rec.flush_with_timeout(PERIODIC_FLUSH_TIMEOUT) {
            self.note_error(format!("flushing the recording: {e}"));
        }
    }

    /// The end: last rows, gains held to the end, footer, live stream closed.
    fn finalize(mut self) -> Result<RecordSummary, RecordError> {
        self.resolve_deferred(true);
        self.apply_gain_changes(None);
        let (t, wall) = (self.time.now_s(), wall_now_s().max(self.last_wall_s));
        if self.samples_written > 0 || !self.batch.is_empty() {
            let gains = self.gains.clone();
            for (id, v) in gains {
                self.gain_rows.push((id, t, wall, v));
            }
        }
        self.push_text(
            t,
            wall,
            format!("recording ends at t = {t:.3} s"),
            TextLogLevel::INFO,
        );
        self.send_batch();
        if let Err(e) = self.rec.flush_with_timeout(FINAL_FLUSH_TIMEOUT) {
            self.note_error(format!("the final flush: {e}"));
        }
        let file_result = self.tee.finish_file();
        let live = self.tee.detach_live();
        let file = self.tee.file_figures();
        let summary = RecordSummary {
            file: self.file_path.clone(),
            file_bytes: file.as_ref().map_or(0, |f| f.bytes_written),
            samples_written: self.samples_written,
            batches_sent: self.batches_sent,
            samples_dropped: self.dropped_total,
            recorded_until_s: self.time.now_s(),
            live,
        };
        let result = match file_result {
            Ok(()) => Ok(summary),
            Err(e) => Err(e),
        };
        {
            let mut c = lock(&self.counters);
            c.state = Some(match &result {
                Ok(_) => RecorderState::Finished,
                Err(e) => RecorderState::Failed(e.clone()),
            });
            if let Err(e) = &result {
                c.last_error = Some(e.to_string());
            }
        }
        // The stream holds no file any more: dropping it cannot wait on the disk.
        drop(self.rec);
        result
    }
}
