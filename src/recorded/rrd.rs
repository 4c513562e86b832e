//! Decoding an `.rrd` file with Rerun's own decoder into per-entity rows on the `t`
//! timeline. A file that ends mid-message (a crashed session's) yields what was whole,
//! and says where it stopped.
//!
//! The file is read as transport messages first (cheap), and their Arrow payloads are
//! decompressed and decoded into chunks on every core (the costly part), then gathered in
//! file order.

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
    /// The first scalar of each row (scalar series).
    pub scalars: Vec<f64>,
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

fn absorb(out: &mut Decoded, chunk: &Chunk) {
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
        series
            .scalars
            .push(row.first().copied().unwrap_or(f64::NAN));
    }
    for id in [text_log_id, doc_id] {
        for row in chunk.iter_slices::<String>(id) {
            series.texts.extend(row.iter().map(|s| s.to_string()));
        }
    }
}

/// Puts every series in time order (a stable sort: rows at the same time keep their
/// arrival order).
fn sort(series: &mut Series) {
    if series.t_ns.windows(2).all(|w| w[0] <= w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..series.t_ns.len()).collect();
    order.sort_by_key(|&i| series.t_ns[i]);
    series.scalars = order
        .iter()
        .filter_map(|&i| series.scalars.get(i).copied())
        .collect();
    series.texts = order
        .iter()
        .filter_map(|&i| series.texts.get(i).cloned())
        .collect();
    series.t_ns = order.iter().map(|&i| series.t_ns[i]).collect();
}

/// Decodes the file; a decoding error after the first message ends the file there.
pub fn decode(path: &Path) -> Result<Decoded, DecodeError> {
    let shown = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|error| DecodeError::Open {
        path: shown.clone(),
        error,
    })?;
    let mut out = Decoded::default();
    let mut arrows = Vec::new();
    for msg in DecoderTransport::decode_lazy(std::io::BufReader::new(file)) {
        match msg {
            Ok(Msg::ArrowMsg(arrow)) => arrows.push(arrow),
            Ok(_) => {}
            Err(e) if out.messages == 0 && arrows.is_empty() => {
                return Err(DecodeError::NotRrd {
                    path: shown,
                    message: e.to_string(),
                });
            }
            Err(e) => {
                out.stopped = Some(e.to_string());
                break;
            }
        }
        out.messages += 1;
    }
    if out.messages == 0 {
        return Err(DecodeError::NotRrd {
            path: shown,
            message: "it holds no messages".into(),
        });
    }
    let chunks: Vec<Result<Option<Chunk>, String>> = arrows.par_iter().map(to_chunk).collect();
    for chunk in chunks {
        match chunk {
            Ok(Some(chunk)) => absorb(&mut out, &chunk),
            Ok(None) => {}
            Err(e) => {
                out.stopped.get_or_insert(e);
                break;
            }
        }
    }
    out.temporal.values_mut().for_each(sort);
    Ok(out)
}
