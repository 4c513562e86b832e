//! Decoding an `.rrd` file with Rerun's own decoder into per-entity rows on the `t`
//! timeline. A file that ends mid-message (a crashed session's) yields what was whole,
//! and says where it stopped.

use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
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
    #[error("cannot open {path}: {source}")]
    Open {
        path: String,
        source: std::io::Error,
    },
    #[error("{path} is not a Rerun recording: {message}")]
    NotRrd { path: String, message: String },
}

fn absorb(out: &mut Decoded, msg: LogMsg) -> Result<(), String> {
    let LogMsg::ArrowMsg(store_id, arrow_msg) = msg else {
        return Ok(());
    };
    if !store_id.is_recording() {
        return Ok(());
    }
    let chunk = Chunk::from_arrow_msg(&arrow_msg).map_err(|e| e.to_string())?;
    let path = chunk.entity_path().to_string();
    let scalars_id = rerun::Scalars::descriptor_scalars().component;
    let text_log_id = rerun::TextLog::descriptor_text().component;
    let doc_id = rerun::TextDocument::descriptor_text().component;
    if chunk.is_static() {
        let texts = out.statics.entry(path).or_default();
        for row in chunk.iter_slices::<String>(doc_id) {
            texts.extend(row.iter().map(|s| s.to_string()));
        }
        return Ok(());
    }
    let Some(t) = chunk.timelines().get(&rerun::TimelineName::from("t")) else {
        return Ok(());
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
    Ok(())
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
    let file = std::fs::File::open(path).map_err(|source| DecodeError::Open {
        path: shown.clone(),
        source,
    })?;
    let mut out = Decoded::default();
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let result = msg
            .map_err(|e| e.to_string())
            .and_then(|m| absorb(&mut out, m));
        match result {
            Ok(()) => out.messages += 1,
            Err(message) if out.messages == 0 => {
                return Err(DecodeError::NotRrd {
                    path: shown,
                    message,
                });
            }
            Err(message) => {
                out.stopped = Some(message);
                break;
            }
        }
    }
    if out.messages == 0 {
        return Err(DecodeError::NotRrd {
            path: shown,
            message: "it holds no messages".into(),
        });
    }
    out.temporal.values_mut().for_each(sort);
    Ok(out)
}
