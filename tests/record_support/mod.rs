//! Reading Rerun recordings back for the recorder tests: decodes an `.rrd` file (or the
//! messages of a memory capture) into per-entity rows with their `t` times.

#![allow(dead_code, clippy::unwrap_used)]

pub mod viewer;

use re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One entity's temporal rows, in the order the chunks arrived.
#[derive(Debug, Default, Clone)]
pub struct Series {
    pub chunks: usize,
    /// Rows per chunk, in arrival order.
    pub chunk_rows: Vec<usize>,
    /// `t` of every row (ns).
    pub t_ns: Vec<i64>,
    /// The scalars of every row (one or more per row).
    pub scalars: Vec<Vec<f64>>,
    /// The text of every row (text logs).
    pub texts: Vec<String>,
    pub has_wall: bool,
}

/// What a recording holds.
#[derive(Debug, Default)]
pub struct Recording {
    pub temporal: BTreeMap<String, Series>,
    /// Static entities and their texts (if any).
    pub statics: BTreeMap<String, Vec<String>>,
    pub recording_stores: BTreeSet<String>,
    pub blueprint_messages: usize,
    /// Decoding went to the end without an error.
    pub complete: bool,
    pub decode_error: Option<String>,
}

/// Where a one-joint path of format 1 (`/joint/elbow/q`, `/adapt/R/2/mean`) lives in a
/// format 2 recording: the multi-series entity (`/joint/q`) and the column.
pub fn wide_path(path: &str) -> Option<(String, usize)> {
    let (path, mean) = match path.strip_suffix("/mean") {
        Some(p) => (p, "/mean"),
        None => (path, ""),
    };
    let parts: Vec<&str> = path.trim_start_matches('/').split('/').collect();
    let joint = |j: &str| ["shoulder", "elbow"].iter().position(|x| *x == j);
    let link = |l: &str| ["upper_arm", "forearm"].iter().position(|x| *x == l);
    let (entity, col) = match parts.as_slice() {
        ["joint", j, s] => (format!("/joint/{s}"), joint(j)?),
        ["estimate", m, l] => (format!("/estimate/{m}"), link(l)?),
        ["adapt", a @ ("R" | "WthetaN"), i] => {
            (format!("/adapt/{a}"), i.parse::<usize>().ok()? - 1)
        }
        _ => return None,
    };
    Some((format!("{entity}{mean}"), col))
}

impl Recording {
    /// An entity's rows; a format 1 one-joint path (`/joint/elbow/q`) gives that joint's
    /// column of the multi-series entity (`/joint/q`).
    pub fn series(&self, path: &str) -> Series {
        if let Some(s) = self.temporal.get(path) {
            return s.clone();
        }
        let (entity, col) = wide_path(path)
            .unwrap_or_else(|| panic!("no entity {path}; have {:?}", self.temporal.keys()));
        let wide = self
            .temporal
            .get(&entity)
            .unwrap_or_else(|| panic!("no entity {entity}; have {:?}", self.temporal.keys()));
        Series {
            scalars: wide.scalars.iter().map(|row| vec![row[col]]).collect(),
            ..wide.clone()
        }
    }

    /// Whether the recording has this entity (or the multi-series one holding it).
    pub fn has(&self, path: &str) -> bool {
        self.temporal.contains_key(path)
            || wide_path(path).is_some_and(|(e, _)| self.temporal.contains_key(&e))
    }

    /// Every scalar of a one-scalar-per-row series.
    pub fn values(&self, path: &str) -> Vec<f64> {
        self.series(path).scalars.iter().map(|r| r[0]).collect()
    }

    /// The event log's (t in s, text) rows, sorted by time.
    pub fn events(&self) -> Vec<(f64, String)> {
        let s = self.series("/events");
        let mut rows: Vec<(f64, String)> = s
            .t_ns
            .iter()
            .zip(&s.texts)
            .map(|(t, x)| (*t as f64 * 1e-9, x.clone()))
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        rows
    }
}

fn absorb(rec: &mut Recording, msg: LogMsg) {
    let LogMsg::ArrowMsg(store_id, arrow_msg) = msg else {
        return;
    };
    if !store_id.is_recording() {
        rec.blueprint_messages += 1;
        return;
    }
    rec.recording_stores.insert(format!("{store_id:?}"));
    let chunk = Chunk::from_arrow_msg(&arrow_msg).expect("a chunk");
    let path = chunk.entity_path().to_string();
    let scalars_id = rerun::Scalars::descriptor_scalars().component;
    let text_log_id = rerun::TextLog::descriptor_text().component;
    let doc_id = rerun::TextDocument::descriptor_text().component;
    if chunk.is_static() {
        let texts = rec.statics.entry(path).or_default();
        for row in chunk.iter_slices::<String>(doc_id) {
            texts.extend(row.iter().map(|s| s.to_string()));
        }
        return;
    }
    let series = rec.temporal.entry(path).or_default();
    series.chunks += 1;
    series.chunk_rows.push(chunk.num_rows());
    let t = chunk
        .timelines()
        .get(&rerun::TimelineName::from("t"))
        .expect("every temporal chunk is on the t timeline");
    series.t_ns.extend_from_slice(t.times_raw());
    series.has_wall = chunk
        .timelines()
        .contains_key(&rerun::TimelineName::from("wall"));
    for row in chunk.iter_slices::<f64>(scalars_id) {
        series.scalars.push(row.to_vec());
    }
    for row in chunk.iter_slices::<String>(text_log_id) {
        series.texts.extend(row.iter().map(|s| s.to_string()));
    }
}

/// Decodes an `.rrd` file; stops at the first error (a file still being written ends
/// mid-message) and says so in `complete`.
pub fn read_rrd(path: &Path) -> Recording {
    let reader = std::io::BufReader::new(std::fs::File::open(path).expect("open the .rrd"));
    let mut rec = Recording::default();
    for msg in DecoderApp::decode_lazy(reader) {
        match msg {
            Ok(msg) => absorb(&mut rec, msg),
            Err(e) => {
                rec.decode_error = Some(e.to_string());
                return rec;
            }
        }
    }
    rec.complete = true;
    rec
}

/// Decodes the messages of a memory capture.
pub fn read_messages(msgs: Vec<LogMsg>) -> Recording {
    let mut rec = Recording::default();
    for msg in msgs {
        absorb(&mut rec, msg);
    }
    rec.complete = true;
    rec
}

/// Whether the file ends with Rerun's stream footer (`RRF2` `FOOT`).
pub fn has_footer(path: &Path) -> bool {
    let bytes = std::fs::read(path).expect("read the .rrd");
    bytes.len() >= 12 && &bytes[bytes.len() - 12..bytes.len() - 4] == b"RRF2FOOT"
}

/// A fresh temporary directory for one test.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The entity paths every BERT II recording has (format 2: one entity per quantity).
pub fn expected_paths() -> Vec<String> {
    let mut v = Vec::new();
    for p in [
        "/joint/q",
        "/joint/qd",
        "/joint/qdot",
        "/joint/qd_dot",
        "/joint/qd_ddot",
        "/joint/error",
        "/joint/tau",
        "/estimate/m_hat",
        "/estimate/m_true",
        "/adapt/R",
        "/adapt/WthetaN",
    ] {
        v.push(p.to_string());
    }
    for p in [
        "/adapt/cond_w",
        "/adapt/lambda_min_w",
        "/loop/period_us",
        "/loop/overruns",
        "/arm/actual",
        "/arm/desired",
        "/events",
        "/gains/kr2",
        "/gains/gamma1",
    ] {
        v.push(p.to_string());
    }
    v
}
