//! Reading only some entities of an `.rrd` file through its footer: the manifest Rerun
//! writes at the end of a finished recording lists every chunk's entity and byte span, so
//! the chunks of the entities asked for are read and decoded (on every core) and the rest
//! of the file is never touched. A file without a footer (a crashed session's, cut short,
//! or an older one) gives `None`, and the caller decodes it whole.

use super::rrd::{Decoded, absorb, sort};
use rayon::prelude::*;
use re_log_encoding::{RrdManifest, read_chunks, read_rrd_footer};
use rerun::external::re_log_types::StoreKind;
use std::future::Future;
use std::path::Path;
use std::task::{Context, Poll, Waker};

/// Runs a future whose reads are synchronous (a `std::fs::File` answers at once).
fn block_on<F: Future>(f: F) -> F::Output {
    let mut f = std::pin::pin!(f);
    let mut cx = Context::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = f.as_mut().poll(&mut cx) {
            return v;
        }
        std::thread::yield_now();
    }
}

/// Chunks per read: the reads of one group are merged where their spans are near.
const GROUP_CHUNKS: usize = 256;

/// The entities for which `keep(path)` holds (paths as `/joint/shoulder/q`), read through
/// the footer; `None` when the file has no usable footer or a chunk does not decode.
pub fn decode_only(path: &Path, keep: &(dyn Fn(&str) -> bool + Sync)) -> Option<Decoded> {
    let file = std::fs::File::open(path).ok()?;
    let footer = block_on(read_rrd_footer(&file)).ok()??;
    let raw = footer
        .manifests
        .iter()
        .find(|(id, _)| id.kind() == StoreKind::Recording)
        .map(|(_, m)| m)?;
    let manifest = RrdManifest::try_new(raw).ok()?;
    let ids: Vec<_> = manifest
        .col_chunk_ids()
        .iter()
        .zip(manifest.col_chunk_entity_path())
        .filter(|(_, e)| keep(&e.to_string()))
        .map(|(id, _)| *id)
        .collect();
    let groups: Vec<_> = ids
        .par_chunks(GROUP_CHUNKS)
        .map(|group| block_on(read_chunks(&file, &manifest, group)).ok())
        .collect();
    let mut out = Decoded::default();
    for group in groups {
        for chunk in group? {
            absorb(&mut out, &chunk);
            out.messages += 1;
        }
    }
    out.temporal.values_mut().for_each(sort);
    Some(out)
}
