//! Helpers shared by the codec unit tests (test builds only): valid nodes and frames,
//! the seeded generator and random SDO data.

use super::frame::{CanFrame, NodeId};
use super::sdo::SdoData;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub fn node(raw: u8) -> NodeId {
    NodeId::new(raw).unwrap()
}

pub fn frame(id: u16, bytes: &[u8]) -> CanFrame {
    CanFrame::new(id, bytes).unwrap()
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn random_node(rng: &mut ChaCha8Rng) -> NodeId {
    node(rng.random_range(1..=127))
}

pub fn random_sdo_data(rng: &mut ChaCha8Rng) -> SdoData {
    let size = rng.random_range(1..=4usize);
    let bytes: [u8; 4] = rng.random();
    SdoData::from_le_bytes(&bytes[..size]).unwrap()
}
