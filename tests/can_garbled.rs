//! Garbled and foreign frames: random bytes on every id never panic the master or the
//! virtual drives; frames from unconfigured nodes are ignored and counted; anything that
//! does fault the plant does so with a named hardware error.

mod can_common;

use adaptune::plant::can::frame::{Emcy, NmtState};
use adaptune::plant::can::pdo::TpdoFeedback;
use adaptune::plant::can::{CanBus, CanFrame, NodeId};
use adaptune::plant::{Lifecycle, Plant, PlantError};
use can_common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// A stiff PD hold around 20°, 24° (the run does not need the paper's controller).
fn hold_torque(m: &adaptune::control::Measurement<2>) -> adaptune::model::VecN<2> {
    let target = adaptune::model::VecN::<2>::new(20f64.to_radians(), 24f64.to_radians());
    (target - m.q_rad) * 150.0 - m.qdot_rad_s * 15.0
}

#[test]
fn frames_from_unconfigured_nodes_are_ignored_and_counted() {
    let mut rig = rig(Default::default());
    let mut intruder = rig.bus.endpoint("intruder");
    rig.plant.configure().unwrap();
    rig.plant.activate().unwrap();
    let stranger = NodeId::new(5).unwrap();
    let mut sent = 0;
    for k in 0..300u32 {
        let frames = [
            TpdoFeedback {
                statusword: 0x27,
                position_counts: k as i32,
                effort_actual: 0,
            }
            .encode(stranger),
            Emcy {
                error_code: 0x2310,
                error_register: 1,
                manufacturer_specific: [0; 5],
            }
            .encode(stranger),
            NmtState::Stopped.encode_heartbeat(stranger),
            CanFrame::new(0x100, &[1, 2, 3]).unwrap(), // TIME, not used
        ];
        for f in &frames {
            intruder.send(f).unwrap();
            sent += 1;
        }
        let m = rig.plant.read().unwrap();
        rig.plant.write(&hold_torque(&m)).unwrap();
    }
    let c = rig.plant.inner().counters();
    assert_eq!(c.foreign_frames, sent, "{c:?}");
    assert!(rig.plant.inner().fault().is_none());
}

/// Every error the plant returned, by kind: how many, and the first message of each.
type Kinds = BTreeMap<&'static str, (u32, String)>;

fn count(kinds: &mut Kinds, kind: &'static str, message: String) {
    kinds.entry(kind).or_insert((0, message)).0 += 1;
}

/// After a fault the loop activates again, as an engineer would. That is refused while a
/// drive is still faulted or disturbed, naming the node; the next writes then say so.
fn activate_again(plant: &mut can_common::Plant, kinds: &mut Kinds) {
    match plant.activate() {
        Ok(()) => {}
        Err(PlantError::Hardware(m)) => {
            assert!(m.starts_with("node "), "activate: {m}");
            count(kinds, "activate refused by a node", m);
        }
        Err(other) => panic!("activate: an error of an unexpected kind: {other:?}"),
    }
}

#[test]
fn random_frames_never_panic_and_faults_are_named() {
    let mut rig = rig(Default::default());
    let mut intruder = rig.bus.endpoint("intruder");
    rig.plant.configure().unwrap();
    rig.plant.activate().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0xCA11);
    let mut faults = 0;
    let mut kinds = Kinds::new();
    for _ in 0..3000 {
        for _ in 0..rng.random_range(0..4) {
            // Bias toward the ids that matter: nodes 1, 2 and a stranger.
            let base = [0x000u16, 0x080, 0x180, 0x200, 0x580, 0x600, 0x700][rng.random_range(0..7)];
            let node = [0u16, 1, 2, 5, 127][rng.random_range(0..5)];
            let id = if rng.random_bool(0.8) {
                base + node
            } else {
                rng.random_range(0..0x800)
            };
            let len = rng.random_range(0..=8usize);
            let bytes: [u8; 8] = rng.random();
            intruder
                .send(&CanFrame::new(id.min(0x7FF), &bytes[..len]).unwrap())
                .unwrap();
        }
        match rig.plant.read() {
            Ok(m) => match rig.plant.write(&hold_torque(&m)) {
                Ok(()) => {}
                // Refused while the fault is latched (activate was refused), naming it.
                Err(PlantError::Hardware(m)) => {
                    assert!(
                        m.starts_with("the CAN arm is faulted (node ")
                            || m.starts_with("the CAN arm is faulted (joint "),
                        "write: {m}"
                    );
                    count(&mut kinds, "write refused: fault latched", m);
                }
                Err(e @ PlantError::NotActive(Lifecycle::Inactive)) => {
                    count(&mut kinds, "write refused: inactive", e.to_string());
                }
                Err(other) => panic!("write: an error of an unexpected kind: {other:?}"),
            },
            Err(PlantError::Hardware(m)) => {
                faults += 1;
                assert!(m.starts_with("node "), "{m}");
                count(&mut kinds, "read fault from a node", m);
                activate_again(&mut rig.plant, &mut kinds);
            }
            // Random RPDOs and SDO writes reach the drives too (as another master's would),
            // so the arm can be thrown about: the limits then fault, by name.
            Err(e @ PlantError::LimitHit { .. }) => {
                faults += 1;
                assert!(e.to_string().starts_with("joint "), "{e}");
                count(&mut kinds, "read fault: a limit", e.to_string());
                rig.plant.halt();
                activate_again(&mut rig.plant, &mut kinds);
            }
            Err(other) => panic!("read: an error of an unexpected kind: {other:?}"),
        }
    }
    let c = rig.plant.inner().counters();
    assert!(c.foreign_frames > 0 && c.garbled_frames > 0, "{c:?}");
    eprintln!("{faults} faults from random frames; {c:?}; errors by kind: {kinds:#?}");
    // With this seed the random frames do fault the plant, both ways, so the checks on
    // the names above ran (1728 faults: 203 named by a node, 1525 by a joint limit).
    assert!(
        faults > 0,
        "3000 cycles of random frames never faulted the plant; {c:?}"
    );
    for kind in ["read fault from a node", "read fault: a limit"] {
        assert!(kinds.contains_key(kind), "no {kind:?} in {kinds:#?}");
    }
}
