//! [`RecorderHandle`]: starts a recording on its own thread and is the GUI's and the CLI's
//! only way to see and steer it.

use super::RecordError;
use super::blueprint::default_blueprint;
use super::columns::ColumnBatch;
use super::live::{LiveLink, LiveStatus};
use super::options::{RecordOptions, RecordSummary, RecorderState, RecorderStatus};
use super::rrd_file::RrdFile;
use super::session::{SessionInfo, log_header, log_mean_names};
use super::tee::{Tee, TeeSink};
use super::worker::{Control, Counters, Worker, lock};
use crate::backend::{BackendHandle, Event, SubscribeOptions, TelemetryBlock};
use crate::model::ArmGeometry;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, bounded};
use rerun::blueprint::BlueprintActivation;
use rerun::log::ChunkBatcherConfig;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// How long [`RecorderHandle::stop`] waits for the thread to finalize the file.
pub const FINALIZE_TIMEOUT: Duration = Duration::from_secs(15);
/// Event queue of the recorder's own event stream.
const EVENT_CAPACITY: usize = 4096;

/// A running (or finished) recording.
pub struct RecorderHandle {
    control: Sender<Control>,
    done: Receiver<Result<RecordSummary, RecordError>>,
    thread: Option<JoinHandle<()>>,
    tee: Arc<Tee>,
    counters: Arc<Mutex<Counters>>,
    file: Option<std::path::PathBuf>,
    probe_timeout: Duration,
    outcome: Option<Result<RecordSummary, RecordError>>,
}

impl RecorderHandle {
    /// Subscribes a telemetry stream and an event stream of its own on `backend` and
    /// starts recording them. `geometry` draws the arm; `session` is the provenance.
    pub fn attach<const N: usize>(
        backend: &BackendHandle<N>,
        geometry: ArmGeometry<N>,
        session: SessionInfo,
        options: RecordOptions,
    ) -> Result<Self, RecordError> {
        let backend_error = |e: crate::backend::BackendError| RecordError::Backend(e.to_string());
        let events = backend
            .subscribe_events(EVENT_CAPACITY)
            .map_err(backend_error)?;
        let telemetry = backend
            .subscribe(SubscribeOptions {
                name: "recorder".into(),
                capacity_blocks: options.telemetry_capacity_blocks,
                lossless: options.lossless,
            })
            .map_err(backend_error)?;
        Self::spawn(telemetry, events, geometry, session, options)
    }

    /// Starts recording the given streams (which the caller subscribed).
    pub fn spawn<const N: usize>(
        telemetry: Receiver<TelemetryBlock<N>>,
        events: Receiver<Event<N>>,
        geometry: ArmGeometry<N>,
        session: SessionInfo,
        options: RecordOptions,
    ) -> Result<Self, RecordError> {
        for (what, len) in [
            ("joint names", session.joint_names.len()),
            ("link names", session.link_names.len()),
            ("true masses", session.masses_true_kg.len()),
        ] {
            if len != N {
                return Err(RecordError::Mismatch {
                    expected: N,
                    what: format!("{len} {what}"),
                });
            }
        }
        let file = options.file.as_deref().map(RrdFile::create).transpose()?;
        let live = options
            .live_url
            .as_deref()
            .map(|url| LiveLink::open(url, options.probe_timeout))
            .transpose()?;
        let tee = Tee::new(file, live, options.memory.clone());
        let rec = open_stream(&session, &tee)?;
        log_header(&rec, &session).map_err(|e| RecordError::Setup(e.to_string()))?;
        if let Err(e) = rec.flush_with_timeout(Duration::from_secs(5)) {
            // A full disk shows here already: report it as the write error it is.
            return Err(tee
                .file_figures()
                .and_then(|f| f.error)
                .unwrap_or_else(|| RecordError::Setup(e.to_string())));
        }
        tee.seal_preamble();

        let counters = Arc::new(Mutex::new(Counters::default()));
        log_mean_names(&rec, &session, options.mean_window_s)
            .map_err(|e| RecordError::Setup(e.to_string()))?;
        let batch = ColumnBatch::new(geometry, options.pose_rate_hz, options.mean_window_s);
        let worker = Worker::new(rec, tee.clone(), counters.clone(), session, batch, &options);
        let (control_tx, control_rx) = bounded(64);
        let (done_tx, done_rx) = bounded(1);
        let thread = std::thread::Builder::new()
            .name("adaptune-recorder".into())
            .spawn(move || {
                let result = worker.run(telemetry, events, control_rx);
                let _ = done_tx.send(result);
            })
            .map_err(|e| RecordError::Thread(e.to_string()))?;
        Ok(Self {
            control: control_tx,
            done: done_rx,
            thread: Some(thread),
            tee,
            counters,
            file: options.file,
            probe_timeout: options.probe_timeout,
            outcome: None,
        })
    }

    /// A snapshot of the recording's progress (cheap; call it every frame).
    pub fn status(&self) -> RecorderStatus {
        let c = lock(&self.counters);
        let file = self.tee.file_figures();
        let state = match &self.outcome {
            Some(Ok(_)) => RecorderState::Finished,
            Some(Err(e)) => RecorderState::Failed(e.clone()),
            None => c.state.clone().unwrap_or(RecorderState::Recording),
        };
        let file_error = file
            .as_ref()
            .and_then(|f| f.error.as_ref().map(|e| e.to_string()));
        RecorderStatus {
            state,
            file: self.file.clone(),
            file_bytes: file.as_ref().map_or(0, |f| f.bytes_written),
            samples_written: c.samples_written,
            samples_received: c.samples_received,
            batches_sent: c.batches_sent,
            samples_dropped: c.samples_dropped,
            recorded_until_s: c.recorded_until_s,
            live: self.tee.live_status(),
            last_error: file_error.or_else(|| c.last_error.clone()),
        }
    }

    /// Whether the thread is still recording.
    pub fn is_recording(&self) -> bool {
        self.outcome.is_none() && lock(&self.counters).state.is_none()
    }

    /// Starts (`Some(url)`) or stops (`None`) live streaming during the recording. A viewer
    /// connected later gets the session header and everything from then on. Returns the
    /// new live status (e.g. `NoViewer` with the reason, at once, when nothing listens).
    /// Probing takes at most [`RecordOptions::probe_timeout`]; closing a stalled viewer's
    /// stream waits at most about 6 s.
    pub fn set_live(&self, url: Option<&str>) -> Result<Option<LiveStatus>, RecordError> {
        match url {
            None => Ok(self.tee.detach_live()),
            Some(url) => {
                let link = LiveLink::open(url, self.probe_timeout)?;
                let status = link.status();
                self.tee.attach_live(link);
                Ok(Some(status))
            }
        }
    }

    /// Replaces the provenance documents (after a scenario change) and notes it in the log.
    pub fn set_session(&self, session: SessionInfo) {
        let _ = self
            .control
            .try_send(Control::SetSession(Box::new(session)));
    }

    /// Waits (at most `timeout`) until the thread has acted on its clock as it reads now:
    /// any batch or flush due by then is done. False if it did not answer (it ended, or
    /// is stuck). Tests on a manual clock use it to see that nothing is sent early.
    pub fn sync_within(&self, timeout: Duration) -> bool {
        let (tx, rx) = crossbeam_channel::bounded(1);
        self.control
            .send_timeout(Control::Sync(tx), timeout)
            .is_ok()
            && rx.recv_timeout(timeout).is_ok()
    }

    /// Adds a line to the recording's event log at the latest sample's time.
    pub fn note(&self, text: impl Into<String>) {
        let _ = self.control.try_send(Control::Note(text.into()));
    }

    /// Ends the recording: sends what is queued, writes the footer, closes the live stream.
    /// Waits at most [`FINALIZE_TIMEOUT`]. Idempotent: later calls return the same result.
    pub fn stop(&mut self) -> Result<RecordSummary, RecordError> {
        self.stop_within(FINALIZE_TIMEOUT)
    }

    /// [`Self::stop`] with a bound of your choice.
    pub fn stop_within(&mut self, timeout: Duration) -> Result<RecordSummary, RecordError> {
        if let Some(outcome) = &self.outcome {
            return outcome.clone();
        }
        let _ = self.control.send_timeout(Control::Stop, timeout);
        let outcome = match self.done.recv_timeout(timeout) {
            Ok(outcome) => outcome,
            Err(RecvTimeoutError::Timeout) => {
                return Err(RecordError::Thread(format!(
                    "the recorder did not finish within {timeout:?}"
                )));
            }
            Err(RecvTimeoutError::Disconnected) => {
                Err(RecordError::Thread("the recorder thread panicked".into()))
            }
        };
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        self.outcome = Some(outcome.clone());
        outcome
    }

    /// Waits up to `timeout` for the recording to end by itself (the run ended, faulted or
    /// the backend shut down), without asking it to stop. `None` if it is still going.
    pub fn wait_within(&mut self, timeout: Duration) -> Option<Result<RecordSummary, RecordError>> {
        if let Some(outcome) = &self.outcome {
            return Some(outcome.clone());
        }
        let outcome = self.done.recv_timeout(timeout).ok()?;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        self.outcome = Some(outcome.clone());
        Some(outcome)
    }
}

impl Drop for RecorderHandle {
    fn drop(&mut self) {
        if self.outcome.is_none() {
            let _ = self.stop();
        }
    }
}

/// A recording stream whose only sink is the tee, with the default blueprint sent.
fn open_stream(
    session: &SessionInfo,
    tee: &Arc<Tee>,
) -> Result<rerun::RecordingStream, RecordError> {
    let setup = |e: &dyn std::fmt::Display| RecordError::Setup(e.to_string());
    let (_enabled, store_info, properties, _batcher, hooks, _blueprint) =
        rerun::RecordingStreamBuilder::new("adaptune")
            .recording_name(session.recording_name.clone())
            .into_args();
    // Samples arrive in columns already batched; rows (static headers) go out quickly.
    let rec = rerun::RecordingStream::new(
        store_info,
        properties,
        Some(ChunkBatcherConfig::LOW_LATENCY),
        hooks,
        Box::new(TeeSink(tee.clone())),
    )
    .map_err(|e| setup(&e))?;
    default_blueprint(session)
        .send(
            &rec,
            BlueprintActivation {
                make_active: true,
                make_default: true,
            },
        )
        .map_err(|e| setup(&e))?;
    Ok(rec)
}
