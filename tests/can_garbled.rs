//! Garbled and foreign frames: random bytes on every id never panic the master or the
//! virtual drives; frames from unconfigured nodes are ignored and counted; anything that
//! does fault the plant does so with a named hardware error.

mod can_common;

use adaptune::plant::can::frame::{Emcy, NmtState};
use adaptune::plant::can::pdo::TpdoFeedback;
use adaptune::plant::can::{CanBus, CanFrame, NodeId};
use adaptune::plant::{Plant, PlantError};
use can_common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

#[test]
fn random_frames_never_panic_and_faults_are_named() {
    let mut rig = rig(Default::default());
    let mut intruder = rig.bus.endpoint("intruder");
    rig.plant.configure().unwrap();
    rig.plant.activate().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0xCA11);
    let mut faults = 0;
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
            Ok(m) => {
                let _ = rig.plant.write(&hold_torque(&m));
            }
            Err(PlantError::Hardware(m)) => {
                faults += 1;
                assert!(m.starts_with("node "), "{m}");
                // Clear and go on, as an engineer would.
                let _ = rig.plant.activate();
            }
            // Random RPDOs and SDO writes reach the drives too (as another master's would),
            // so the arm can be thrown about: the limits then fault, by name.
            Err(e @ PlantError::LimitHit { .. }) => {
                faults += 1;
                assert!(e.to_string().starts_with("joint "), "{e}");
                rig.plant.halt();
                let _ = rig.plant.activate();
            }
            Err(other) => panic!("unexpected {other:?}"),
        }
    }
    let c = rig.plant.inner().counters();
    assert!(c.foreign_frames > 0 && c.garbled_frames > 0, "{c:?}");
    eprintln!("{faults} faults from random frames; {c:?}");
}
