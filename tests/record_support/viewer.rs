//! A stand-in Rerun viewer: a TCP listener that speaks just enough HTTP/2 to take the
//! SDK's gRPC `WriteMessages` stream (the message proxy a viewer serves at
//! `rerun+http://host:port/proxy`) and decodes every message that arrives, so a test can
//! assert what reached the viewer. The connection probe the recorder makes first (a bare
//! TCP connect) is accepted and ignored.
//!
//! HTTP/2 here: the client preface, an empty SETTINGS frame and its acknowledgements,
//! PING answers, WINDOW_UPDATE for every DATA frame (so the stream never stalls), and at
//! the end of a stream a `200` with `grpc-status: 0`. Request headers are not decoded.

use super::{Recording, read_messages};
use re_log_encoding::{CachingApplicationIdInjector, ToApplication};
use re_protos::external::prost::Message as _;
use re_protos::sdk_comms::v1alpha1::WriteMessagesRequest;
use rerun::log::LogMsg;
use std::collections::HashMap;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const PREFACE: &[u8; 24] = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n";
const DATA: u8 = 0x0;
const SETTINGS: u8 = 0x4;
const PING: u8 = 0x6;
const GOAWAY: u8 = 0x7;
const WINDOW_UPDATE: u8 = 0x8;
const END_STREAM: u8 = 0x1;
const ACK: u8 = 0x1;
const PADDED: u8 = 0x8;
const END_HEADERS: u8 = 0x4;

/// What the stand-in saw.
#[derive(Default)]
struct Seen {
    messages: Vec<LogMsg>,
    errors: Vec<String>,
}

pub struct StandInViewer {
    port: u16,
    seen: Arc<Mutex<Seen>>,
    stop: Arc<AtomicBool>,
}

impl StandInViewer {
    pub fn start() -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind the stand-in viewer");
        let port = listener.local_addr().expect("its address").port();
        listener.set_nonblocking(true).expect("nonblocking accept");
        let seen = Arc::new(Mutex::new(Seen::default()));
        let stop = Arc::new(AtomicBool::new(false));
        let (thread_seen, thread_stop) = (seen.clone(), stop.clone());
        std::thread::Builder::new()
            .name("stand-in-viewer".into())
            .spawn(move || {
                while !thread_stop.load(Ordering::SeqCst) {
                    match listener.accept() {
                        Ok((stream, _)) => {
                            let seen = thread_seen.clone();
                            let _ = std::thread::Builder::new()
                                .name("stand-in-viewer-conn".into())
                                .spawn(move || serve(stream, &seen));
                        }
                        Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                            std::thread::sleep(Duration::from_millis(5));
                        }
                        Err(_) => return,
                    }
                }
            })
            .expect("the stand-in viewer's thread");
        Self { port, seen, stop }
    }

    pub fn url(&self) -> String {
        format!("rerun+http://127.0.0.1:{}/proxy", self.port)
    }

    /// Everything received so far, decoded.
    pub fn recording(&self) -> Recording {
        let seen = lock(&self.seen);
        assert!(seen.errors.is_empty(), "stand-in viewer: {:?}", seen.errors);
        read_messages(seen.messages.clone())
    }

    pub fn message_count(&self) -> usize {
        lock(&self.seen).messages.len()
    }

    /// Waits (up to `patience`) until what arrived satisfies `done`, and returns it.
    pub fn wait_for(
        &self,
        patience: Duration,
        what: &str,
        done: impl Fn(&Recording) -> bool,
    ) -> Recording {
        let deadline = Instant::now() + patience;
        loop {
            let rec = self.recording();
            if done(&rec) {
                return rec;
            }
            assert!(
                Instant::now() < deadline,
                "the stand-in viewer waited {patience:?} for {what}; it has {} messages, \
                 entities {:?}",
                self.message_count(),
                rec.temporal.keys().collect::<Vec<_>>()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for StandInViewer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

fn lock(seen: &Mutex<Seen>) -> std::sync::MutexGuard<'_, Seen> {
    seen.lock().unwrap_or_else(|e| e.into_inner())
}

fn frame(kind: u8, flags: u8, stream: u32, payload: &[u8]) -> Vec<u8> {
    let len = payload.len() as u32;
    let mut out = vec![(len >> 16) as u8, (len >> 8) as u8, len as u8, kind, flags];
    out.extend_from_slice(&(stream & 0x7FFF_FFFF).to_be_bytes());
    out.extend_from_slice(payload);
    out
}

/// A literal header field without indexing, with a new name (RFC 7541 §6.2.2).
fn literal(name: &str, value: &str) -> Vec<u8> {
    let mut out = vec![0x00, name.len() as u8];
    out.extend_from_slice(name.as_bytes());
    out.push(value.len() as u8);
    out.extend_from_slice(value.as_bytes());
    out
}

/// One connection: the probe (closes at once) or the SDK's gRPC client.
fn serve(mut stream: TcpStream, seen: &Mutex<Seen>) {
    let _ = stream.set_nodelay(true);
    let mut preface = [0u8; 24];
    if stream.read_exact(&mut preface).is_err() {
        return; // the recorder's connection probe
    }
    if &preface != PREFACE {
        lock(seen).errors.push(format!("not HTTP/2: {preface:?}"));
        return;
    }
    if stream.write_all(&frame(SETTINGS, 0, 0, &[])).is_err() {
        return;
    }
    let mut buffers: HashMap<u32, Vec<u8>> = HashMap::new();
    let mut injector = CachingApplicationIdInjector::default();
    loop {
        let mut header = [0u8; 9];
        if stream.read_exact(&mut header).is_err() {
            return;
        }
        let len =
            (usize::from(header[0]) << 16) | (usize::from(header[1]) << 8) | usize::from(header[2]);
        let (kind, flags) = (header[3], header[4]);
        let id = u32::from_be_bytes([header[5], header[6], header[7], header[8]]) & 0x7FFF_FFFF;
        let mut payload = vec![0u8; len];
        if stream.read_exact(&mut payload).is_err() {
            return;
        }
        let mut reply = Vec::new();
        match kind {
            DATA => {
                let mut data = &payload[..];
                if flags & PADDED != 0 && !data.is_empty() {
                    let pad = usize::from(data[0]);
                    data = &data[1..data.len().saturating_sub(pad).max(1)];
                }
                if len > 0 {
                    let credit = (len as u32).to_be_bytes();
                    reply.extend(frame(WINDOW_UPDATE, 0, 0, &credit));
                    reply.extend(frame(WINDOW_UPDATE, 0, id, &credit));
                }
                let buffer = buffers.entry(id).or_default();
                buffer.extend_from_slice(data);
                let mut decoded = Vec::new();
                let mut errors = Vec::new();
                // gRPC messages: 1 byte compressed flag, 4 bytes length (big endian).
                while buffer.len() >= 5 {
                    let n =
                        u32::from_be_bytes([buffer[1], buffer[2], buffer[3], buffer[4]]) as usize;
                    if buffer.len() < 5 + n {
                        break;
                    }
                    let body: Vec<u8> = buffer.drain(..5 + n).skip(5).collect();
                    match WriteMessagesRequest::decode(&body[..]) {
                        Ok(WriteMessagesRequest { log_msg: Some(msg) }) => {
                            match msg.to_application((&mut injector, None)) {
                                Ok(m) => decoded.push(m),
                                Err(e) => errors.push(format!("a log message: {e}")),
                            }
                        }
                        Ok(_) => errors.push("a WriteMessagesRequest without a message".into()),
                        Err(e) => errors.push(format!("a WriteMessagesRequest: {e}")),
                    }
                }
                {
                    let mut s = lock(seen);
                    s.messages.extend(decoded);
                    s.errors.extend(errors);
                }
                if flags & END_STREAM != 0 {
                    // The client is done: answer 200 with grpc-status 0 in the trailers.
                    let mut headers = vec![0x88]; // :status 200 (static table 8)
                    headers.extend(literal("content-type", "application/grpc"));
                    reply.extend(frame(0x1, END_HEADERS, id, &headers));
                    reply.extend(frame(
                        0x1,
                        END_HEADERS | END_STREAM,
                        id,
                        &literal("grpc-status", "0"),
                    ));
                }
            }
            SETTINGS if flags & ACK == 0 => reply.extend(frame(SETTINGS, ACK, 0, &[])),
            PING if flags & ACK == 0 => reply.extend(frame(PING, ACK, 0, &payload)),
            GOAWAY => return,
            _ => {}
        }
        if !reply.is_empty() && stream.write_all(&reply).is_err() {
            return;
        }
    }
}
