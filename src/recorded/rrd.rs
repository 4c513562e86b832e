//! Decoding an `.rrd` file with Rerun's own decoder into per-entity rows on the `t`
//! timeline. A file that ends mid-message (a crashed session's) yields what was whole,
//! and says where it stopped.
//!
//! One thread reads the file as transport messages (cheap) in batches, while the Arrow
//! payloads of the batch before are decompressed and decoded into chunks on every core
//! (the costly part) and gathered in file order.

use rayon::prelude::*;
use re_log_encoding::{DecoderTransport, ToApplication};
use re_protos::common::v1alpha1::StoreKind;
use re_protos::log_msg::v1alpha1::ArrowMsg as TransportArrow;
use re_protos::log_msg::v1alpha1::log_msg::Msg;
use rerun::log::Chunk;
use std::collections::BTreeMap;
use std::path::Path;

/// One entity's rows on the `t` timeline, in time order.
#[derive(Debug, Default, Clone)]
pub struct Series {
    /// `t` of each row (ns).
    pub t_ns: Vec<i64>,
    /// The scalars of each row, `width` a row, row-major (scalar series). A row with fewer
    /// is padded with NaN, one with more cut to `width`.
    pub scalars: Vec<f64>,
    /// Scalars per row: 1 for a one-series entity, N for a multi-series one (the first
    /// row's count; 0 until a scalar row is read).
    pub width: usize,
    /// The text of each row (text logs and documents).
    pub texts: Vec<String>,
}

/// What a decoded recording holds.
#[derive(Debug, Default)]
pub struct Decoded {
    pub temporal: BTreeMap<String, Series>,
    /// Static entities' texts.
    pub statics: BTreeMap<String, Vec<String>>,
    /// Why decoding stopped before the end, if it did.
    pub stopped: Option<String>,
    /// Messages decoded.
    pub messages: usize,
}

/// Why a file could not be read as a recording at all.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The OS error is in the message, not chained as a source, so it is printed once.
    #[error("cannot open {path}: {error}")]
    Open { path: String, error: std::io::Error },
    #[error("{path} is not a Rerun recording: {message}")]
    NotRrd { path: String, message: String },
}

/// A recording's Arrow message as a chunk (a blueprint's or any other store's: `None`).
fn to_chunk(msg: &TransportArrow) -> Result<Option<Chunk>, String> {
    let recording = msg
        .store_id
        .as_ref()
        .is_some_and(|id| id.kind == StoreKind::Recording as i32);
    if !recording {
        return Ok(None);
    }
    let app = msg.to_application(()).map_err(|e| e.to_string())?;
    Chunk::from_arrow_msg(&app)
        .map(Some)
        .map_err(|e| e.to_string())
}

pub(super) fn absorb(out: &mut Decoded, chunk: &Chunk) {
    let path = chunk.entity_path().to_string();
    let scalars_id = rerun::Scalars::descriptor_scalars().component;
    let text_log_id = rerun::TextLog::descriptor_text().component;
    let doc_id = rerun::TextDocument::descriptor_text().component;
    if chunk.is_static() {
        let texts = out.statics.entry(path).or_default();
        for row in chunk.iter_slices::<String>(doc_id) {
            texts.extend(row.iter().map(|s| s.to_string()));
        }
        return;
    }
    let Some(t) = chunk.timelines().get(&rerun::TimelineName::from("t")) else {
        return;
    };
    let series = out.temporal.entry(path).or_default();
    series.t_ns.extend_from_slice(t.times_raw());
    for row in chunk.iter_slices::<f64>(scalars_id) {
        if series.width == 0 {
            series.width = row.len().max(1);
        }
        let w = series.width;
        if row.len() == w {
            series.scalars.extend_from_slice(row);
        } else {
            let kept = row.len().min(w);
            series.scalars.extend_from_slice(&row[..kept]);
            series
                .scalars
                .extend(std::iter::repeat_n(f64::NAN, w - kept));
        }
    }
    for id in [text_log_id, doc_id] {
        for row in chunk.iter_slices::<String>(id) {
            series.texts.extend(row.iter().map(|s| s.to_string()));
        }
    }
}

/// Puts every series in time order (a stable sort: rows at the same time keep their
/// arrival order).
pub(super) fn sort(series: &mut Series) {
    if series.t_ns.windows(2).all(|w| w[0] <= w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..series.t_ns.len()).collect();
    order.sort_by_key(|&i| series.t_ns[i]);
    let w = series.width.max(1);
    series.scalars = order
        .iter()
        .filter_map(|&i| series.scalars.get(i * w..(i + 1) * w))
        .flatten()
        .copied()
        .collect();
    series.texts = order
        .iter()
        .filter_map(|&i| series.texts.get(i).cloned())
        .collect();
    series.t_ns = order.iter().map(|&i| series.t_ns[i]).collect();
}

/// Messages per batch handed from the reading thread to the decoding workers.
const BATCH_MESSAGES: usize = 128;

/// What the reading thread saw of the file.
struct ReadEnd {
    messages: usize,
    /// The transport error that ended the file early, if any.
    stopped: Option<String>,
}

/// Reads transport messages and sends the recording's Arrow messages on in batches; the
/// first message failing to decode means the file is not a recording at all.
fn read_messages(
    file: std::fs::File,
    shown: &str,
    batches: &crossbeam_channel::Sender<Vec<TransportArrow>>,
) -> Result<ReadEnd, DecodeError> {
    let file_bytes = file.metadata().map(|m| m.len()).unwrap_or(0);
    let reader = std::io::BufReader::with_capacity(1 << 20, file);
    let mut end = ReadEnd {
        messages: 0,
        stopped: None,
    };
    let mut batch = Vec::with_capacity(BATCH_MESSAGES);
    let mut messages = DecoderTransport::decode_lazy(reader);
    for msg in messages.by_ref() {
        match msg {
            Ok(Msg::ArrowMsg(arrow)) => batch.push(arrow),
            Ok(_) => {}
            Err(e) if end.messages == 0 => {
                return Err(DecodeError::NotRrd {
                    path: shown.to_string(),
                    message: e.to_string(),
                });
            }
            Err(e) => {
                end.stopped = Some(e.to_string());
                break;
            }
        }
        end.messages += 1;
        if batch.len() == BATCH_MESSAGES {
            let full = std::mem::replace(&mut batch, Vec::with_capacity(BATCH_MESSAGES));
            if batches.send(full).is_err() {
                return Ok(end); // the decoder stopped at a bad chunk
            }
        }
    }
    if !batch.is_empty() {
        let _ = batches.send(batch); // a closed channel means the decoder already stopped
    }
    // Rerun's decoder ends quietly on a message cut short: bytes it never took are the cut.
    let taken = messages.num_bytes_processed();
    if end.stopped.is_none() && taken < file_bytes {
        end.stopped = Some(format!(
            "the last {} bytes are a message cut short",
            file_bytes - taken
        ));
    }
    Ok(end)
}

/// Decodes the file; a decoding error after the first message ends the file there.
///
/// One thread reads the file while the workers decode the batch before, so the whole
/// file's payloads are never held at once.
pub fn decode(path: &Path) -> Result<Decoded, DecodeError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| DecodeError::Open {
        path: shown.clone(),
        error,
    })?;
    let mut out = Decoded::default();
    let (send, batches) = crossbeam_channel::bounded(2);
    let read_end = std::thread::scope(|scope| {
        let reader_shown = shown.clone();
        let reader = scope.spawn(move || read_messages(file, &reader_shown, &send));
        for batch in &batches {
            let chunks: Vec<_> = batch.par_iter().map(to_chunk).collect();
            let bad = chunks.into_iter().find_map(|chunk| match chunk {
                Ok(Some(chunk)) => {
                    absorb(&mut out, &chunk);
                    None
                }
                Ok(None) => None,
                Err(e) => Some(e),
            });
            if let Some(e) = bad {
                out.stopped = Some(e);
                break;
            }
        }
        drop(batches); // ends the reader if the decoder stopped early
        reader.join().unwrap_or_else(|_| {
            Err(DecodeError::NotRrd {
                path: shown.clone(),
                message: "the reading thread panicked".into(),
            })
        })
    })?;
    out.messages = read_end.messages;
    if out.stopped.is_none() {
        out.stopped = read_end.stopped;
    }
    if out.messages == 0 {
        return Err(DecodeError::NotRrd {
            path: shown,
            message: if std::fs::metadata(path).is_ok_and(|m| m.len() == 0) {
                "it is empty (0 bytes)".into()
            } else {
                "it holds no messages".into()
            },
        });
    }
    out.temporal.values_mut().for_each(sort);
    Ok(out)
}
