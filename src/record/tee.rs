//! The recording's one Rerun sink: a file, a live viewer and (for tests) memory, each of
//! which can come and go during the session.
//!
//! Rerun's `MultiSink` fixes its children at creation and blocks on the slowest. This sink
//! writes the file synchronously (it must keep every message), queues for the viewer
//! without blocking (see [`LiveLink`]), and keeps the session's opening messages (store
//! info, blueprint, static series styles and provenance) so a viewer connected later still
//! gets a complete recording from that point on.

use super::RecordError;
use super::live::{LiveLink, LiveStatus};
use super::rrd_file::RrdFile;
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Every message a recording produced, kept in memory (for tests and tools).
#[derive(Clone, Default)]
pub struct MemoryCapture(Arc<Mutex<Vec<LogMsg>>>);

impl std::fmt::Debug for MemoryCapture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "MemoryCapture({} messages)", lock(&self.0).len())
    }
}

impl MemoryCapture {
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes the messages captured so far.
    pub fn take(&self) -> Vec<LogMsg> {
        std::mem::take(&mut *lock(&self.0))
    }

    fn push(&self, msg: LogMsg) {
        lock(&self.0).push(msg);
    }
}

/// The state shared between the sink (called on Rerun's sink thread) and the recorder.
pub struct Tee {
    file: Mutex<Option<RrdFile>>,
    live: Mutex<Option<LiveLink>>,
    memory: Option<MemoryCapture>,
    /// The opening messages; `sealed` once the session header has been written.
    preamble: Mutex<(Vec<LogMsg>, bool)>,
}

/// File figures for the status line.
#[derive(Debug, Clone, PartialEq)]
pub struct FileFigures {
    pub bytes_written: u64,
    pub error: Option<RecordError>,
    pub finished: bool,
}

impl Tee {
    pub fn new(
        file: Option<RrdFile>,
        live: Option<LiveLink>,
        memory: Option<MemoryCapture>,
    ) -> Arc<Self> {
        Arc::new(Self {
            file: Mutex::new(file),
            live: Mutex::new(live),
            memory,
            preamble: Mutex::new((Vec::new(), false)),
        })
    }

    /// Stops collecting opening messages (call once the session header is flushed).
    pub fn seal_preamble(&self) {
        lock(&self.preamble).1 = true;
    }

    /// Attaches a live viewer, first replaying the opening messages to it.
    pub fn attach_live(&self, link: LiveLink) {
        let mut live = lock(&self.live);
        let old = live.take();
        for msg in lock(&self.preamble).0.iter() {
            link.send(msg.clone());
        }
        *live = Some(link);
        drop(live);
        // Closing can wait on a stalled viewer: not while the file's writer needs the lock.
        if let Some(old) = old {
            old.close();
        }
    }

    /// Ends the live stream, if any, and returns its last status.
    pub fn detach_live(&self) -> Option<LiveStatus> {
        let link = lock(&self.live).take()?;
        link.close();
        Some(link.status())
    }

    /// Whether a viewer is being streamed to (connecting or connected).
    pub fn live_is_open(&self) -> bool {
        lock(&self.live).as_ref().is_some_and(LiveLink::is_open)
    }

    pub fn live_status(&self) -> Option<LiveStatus> {
        lock(&self.live).as_ref().map(LiveLink::status)
    }

    pub fn file_figures(&self) -> Option<FileFigures> {
        lock(&self.file).as_ref().map(|f| FileFigures {
            bytes_written: f.bytes_written(),
            error: f.record_error(),
            finished: f.is_finished(),
        })
    }

    /// Hands buffered file data to the OS; `durable` also syncs it to disk.
    pub fn flush_file(&self, durable: bool) -> Result<(), RecordError> {
        match lock(&self.file).as_mut() {
            Some(f) if durable => f.sync(),
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }

    /// Writes the file's footer; later messages no longer reach the file.
    pub fn finish_file(&self) -> Result<(), RecordError> {
        match lock(&self.file).as_mut() {
            Some(f) => f.finish(),
            None => Ok(()),
        }
    }

    fn send(&self, msg: LogMsg) {
        {
            let mut preamble = lock(&self.preamble);
            if !preamble.1 {
                preamble.0.push(msg.clone());
            }
        }
        if let Some(f) = lock(&self.file).as_mut() {
            f.append(&msg);
        }
        if let Some(memory) = &self.memory {
            memory.push(msg.clone());
        }
        if let Some(live) = lock(&self.live).as_ref() {
            live.send(msg);
        }
    }
}

/// The [`LogSink`] face of a [`Tee`].
pub struct TeeSink(pub Arc<Tee>);

impl LogSink for TeeSink {
    fn send(&self, msg: LogMsg) {
        self.0.send(msg);
    }

    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        // The file is the durable part; the live stream is best effort and never waited on.
        self.0
            .flush_file(false)
            .map_err(|e| SinkFlushError::failed(e.to_string()))
    }
}
