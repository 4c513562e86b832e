//! The drives' state changes in words, for the event log: a node's CiA 402 state or a new
//! EMCY, not the counters that change every cycle.

use crate::plant::can::DriveReport;

/// "node 2: SwitchedOn → OperationEnabled", one entry per drive whose state or EMCY
/// changed since `before` (every drive with a state, the first time).
pub fn changes<const N: usize>(
    before: Option<&DriveReport<N>>,
    now: &DriveReport<N>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (i, d) in now.drives.iter().enumerate() {
        let old = before.and_then(|b| b.drives.get(i));
        let (old_state, old_emcy) = (old.and_then(|o| o.state()), old.and_then(|o| o.last_emcy));
        if d.state() != old_state
            && let Some(state) = d.state()
        {
            out.push(match old_state {
                Some(from) => format!("node {}: {from:?} → {state:?}", d.node),
                None => format!("node {}: {state:?}", d.node),
            });
        }
        if d.last_emcy != old_emcy && d.last_emcy.is_some() {
            out.push(format!("node {}: {}", d.node, d.emcy_text()));
        }
    }
    out
}
