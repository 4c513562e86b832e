//! Live streaming to a Rerun viewer, without ever holding up the file or the recorder.
//!
//! Rerun's gRPC client retries a missing viewer forever, and once its 100-message queue is
//! full its `send` blocks. So the viewer is probed over TCP first (a refused connection is
//! reported at once), and messages reach the gRPC sink through a bounded queue on a thread
//! of its own: when the viewer cannot keep up, live messages are dropped and counted while
//! the file keeps every one.

use super::RecordError;
use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TrySendError, bounded};
use rerun::external::re_uri::ProxyUri;
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::str::FromStr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Where a Rerun viewer listens by default (`rerun` with no arguments starts one there).
pub const DEFAULT_VIEWER_URL: &str = "rerun+http://127.0.0.1:9876/proxy";
/// How long the TCP probe waits for the viewer.
pub const PROBE_TIMEOUT: Duration = Duration::from_millis(300);
/// Messages queued for the viewer before live messages are dropped.
const LIVE_QUEUE: usize = 512;
/// How long closing the stream waits for the viewer to take what is queued.
const CLOSE_TIMEOUT: Duration = Duration::from_secs(2);

/// The state of the live stream, for the GUI's status line.
#[derive(Debug, Clone, PartialEq)]
pub enum LiveState {
    /// The viewer port answered; the gRPC stream is being set up.
    Connecting,
    Connected,
    /// Nothing listens at the URL; nothing is streamed (the file, if any, continues).
    NoViewer {
        message: String,
    },
    /// The viewer went away or refused the stream.
    Disconnected {
        message: String,
    },
    /// Streaming was switched off or the recording ended.
    Closed,
}

/// The live stream's state and how many messages it had to drop.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveStatus {
    pub url: String,
    pub state: LiveState,
    /// Messages not sent to the viewer because it was not keeping up.
    pub messages_dropped: u64,
    /// Whether the viewer accepted the stream at some point.
    pub was_connected: bool,
}

/// Parses a viewer URL (`rerun+http://HOST:PORT/proxy`).
pub fn parse_viewer_url(url: &str) -> Result<ProxyUri, RecordError> {
    ProxyUri::from_str(url).map_err(|e| RecordError::InvalidUrl {
        url: url.to_string(),
        reason: e.to_string(),
    })
}

/// Checks that something accepts TCP connections at the viewer's address, within
/// `timeout`. The error is the user-facing reason ("connection refused").
pub fn probe_viewer(uri: &ProxyUri, timeout: Duration) -> Result<SocketAddr, String> {
    let host = uri.origin.format_host();
    let addrs: Vec<SocketAddr> = (host.as_str(), uri.origin.port)
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {host}: {e}"))?
        .collect();
    let mut last = format!("{host} has no address");
    for addr in addrs {
        match TcpStream::connect_timeout(&addr, timeout) {
            Ok(_) => return Ok(addr),
            Err(e) => last = e.to_string(),
        }
    }
    Err(last)
}

/// Polls until a viewer accepts TCP connections at `url` or `within` has passed; for
/// "Open in Rerun" followed by streaming, since a freshly started viewer takes a moment to
/// listen. `Ok(false)` when none came up in time.
pub fn wait_for_viewer(url: &str, within: Duration) -> Result<bool, RecordError> {
    let uri = parse_viewer_url(url)?;
    let deadline = std::time::Instant::now() + within;
    loop {
        if probe_viewer(&uri, PROBE_TIMEOUT.min(within)).is_ok() {
            return Ok(true);
        }
        if std::time::Instant::now() >= deadline {
            return Ok(false);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

enum LiveMsg {
    Log(LogMsg),
    Close,
}

/// The sending end of a live stream, owned by the recording's sink.
pub struct LiveLink {
    tx: Sender<LiveMsg>,
    status: Arc<Mutex<LiveStatus>>,
    done: Receiver<()>,
}

fn lock(status: &Mutex<LiveStatus>) -> std::sync::MutexGuard<'_, LiveStatus> {
    status.lock().unwrap_or_else(|e| e.into_inner())
}

impl LiveLink {
    /// Probes the viewer and, if it answers, starts the forwarding thread. A missing viewer
    /// is not an error: the link is returned in the `NoViewer` state and drops everything.
    pub fn open(url: &str, probe_timeout: Duration) -> Result<Self, RecordError> {
        let uri = parse_viewer_url(url)?;
        let status = Arc::new(Mutex::new(LiveStatus {
            url: url.to_string(),
            state: LiveState::Connecting,
            messages_dropped: 0,
            was_connected: false,
        }));
        let (tx, rx) = bounded(LIVE_QUEUE);
        let (done_tx, done) = bounded(1);
        if let Err(reason) = probe_viewer(&uri, probe_timeout) {
            lock(&status).state = LiveState::NoViewer {
                message: format!("no Rerun viewer at {url} ({reason})"),
            };
            // No thread: the queue's receiver is dropped, so sends fail fast.
            drop(rx);
            let _ = done_tx.send(());
            return Ok(Self { tx, status, done });
        }
        let thread_status = status.clone();
        std::thread::Builder::new()
            .name("adaptune-rerun-live".into())
            .spawn(move || forward(uri, rx, thread_status, done_tx))
            .map_err(|e| RecordError::Setup(format!("cannot start the live stream thread: {e}")))?;
        Ok(Self { tx, status, done })
    }

    pub fn status(&self) -> LiveStatus {
        lock(&self.status).clone()
    }

    /// Whether messages are being forwarded (connecting or connected).
    pub fn is_open(&self) -> bool {
        matches!(
            lock(&self.status).state,
            LiveState::Connecting | LiveState::Connected
        )
    }

    /// Queues a message for the viewer; drops it (and counts) when the queue is full.
    pub fn send(&self, msg: LogMsg) {
        if !self.is_open() {
            return;
        }
        match self.tx.try_send(LiveMsg::Log(msg)) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => lock(&self.status).messages_dropped += 1,
            Err(TrySendError::Disconnected(_)) => {}
        }
    }

    /// Ends the stream: the thread hands the viewer what is queued, within a bound.
    pub fn close(&self) {
        let _ = self.tx.send_timeout(LiveMsg::Close, CLOSE_TIMEOUT);
        if self.done.recv_timeout(2 * CLOSE_TIMEOUT).is_err() {
            let mut s = lock(&self.status);
            s.state = LiveState::Disconnected {
                message: "the viewer did not take the end of the stream in time".into(),
            };
            return;
        }
        let mut s = lock(&self.status);
        if matches!(s.state, LiveState::Connecting | LiveState::Connected) {
            s.state = LiveState::Closed;
        }
    }
}

/// The forwarding thread: owns the gRPC sink and mirrors its connection state.
fn forward(uri: ProxyUri, rx: Receiver<LiveMsg>, status: Arc<Mutex<LiveStatus>>, done: Sender<()>) {
    let sink = GrpcSink::new(uri);
    let update = |sink: &GrpcSink| -> bool {
        let mut s = lock(&status);
        match sink.status() {
            GrpcSinkConnectionState::Connecting { .. } => true,
            GrpcSinkConnectionState::Connected => {
                s.state = LiveState::Connected;
                s.was_connected = true;
                true
            }
            GrpcSinkConnectionState::Disconnected(result) => {
                s.state = LiveState::Disconnected {
                    message: match result {
                        Ok(()) => "the viewer closed the stream".into(),
                        Err(e) => format!("the viewer connection failed: {e}"),
                    },
                };
                false
            }
        }
    };
    loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(LiveMsg::Log(msg)) => sink.send(msg),
            Ok(LiveMsg::Close) | Err(RecvTimeoutError::Disconnected) => {
                let _ = sink.flush_blocking(CLOSE_TIMEOUT);
                update(&sink);
                break;
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
        if !update(&sink) {
            break;
        }
    }
    // Dropping the client can wait on a stalled viewer; the recorder does not wait for it
    // beyond its close timeout.
    drop(sink);
    let _ = done.send(());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_url_parses_and_a_bad_one_is_named() {
        let uri = parse_viewer_url(DEFAULT_VIEWER_URL).expect("the default parses");
        assert_eq!(uri.origin.port, 9876);
        match parse_viewer_url("http://127.0.0.1:9876") {
            Err(RecordError::InvalidUrl { url, .. }) => assert_eq!(url, "http://127.0.0.1:9876"),
            other => panic!("expected InvalidUrl, got {other:?}"),
        }
    }

    #[test]
    fn waiting_for_a_viewer_sees_a_listener_and_gives_up_on_silence() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
        let url = format!(
            "rerun+http://{}/proxy",
            listener.local_addr().expect("addr")
        );
        assert_eq!(
            wait_for_viewer(&url, Duration::from_secs(2)).ok(),
            Some(true)
        );
        drop(listener);
        let started = std::time::Instant::now();
        assert_eq!(
            wait_for_viewer(&url, Duration::from_millis(300)).ok(),
            Some(false)
        );
        assert!(started.elapsed() < Duration::from_secs(2));
    }

    #[test]
    fn a_refused_port_is_no_viewer_at_once() {
        let port = {
            let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
            l.local_addr().expect("addr").port()
        };
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let started = std::time::Instant::now();
        let link = LiveLink::open(&url, PROBE_TIMEOUT).expect("a link");
        assert!(started.elapsed() < Duration::from_secs(1));
        assert!(!link.is_open());
        assert!(matches!(link.status().state, LiveState::NoViewer { .. }));
        link.close();
    }
}
