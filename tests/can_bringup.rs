//! Bring-up failures over the in-memory bus: a missing node, a rejected SDO write, a drive
//! that does not reboot, a rated-torque mismatch and an unknown object. Each gives a clear
//! error naming the node and object, and leaves every drive disabled and not started.

mod can_common;

use adaptune::plant::can::epos;
use adaptune::plant::can::frame::NmtState;
use adaptune::plant::can::master;
use adaptune::plant::can::pdo::Cia402State;
use adaptune::plant::can::sdo::SdoAbortCode;
use adaptune::plant::can::{CanBus, DriveFaults, NodeId};
use adaptune::plant::{Lifecycle, Plant, PlantError};
use can_common::*;
use std::time::Duration;

fn hardware(e: PlantError) -> String {
    match e {
        PlantError::Hardware(m) => m,
        other => panic!("expected a hardware error, got {other:?}"),
    }
}

/// No drive enabled and none NMT-started.
fn assert_nothing_enabled(rig: &Rig) {
    rig.with_bench(|b| {
        for j in 0..2 {
            if let Some(d) = b.drive(j) {
                assert!(!d.enabled(), "joint {j} enabled");
                assert_ne!(d.state(), Cia402State::OperationEnabled);
                assert_ne!(d.nmt_state(), NmtState::Operational, "joint {j} started");
            }
        }
    });
}

#[test]
fn bring_up_then_enable_reaches_operation_enabled() {
    let mut rig = rig(Default::default());
    rig.plant.configure().unwrap();
    assert_eq!(rig.plant.lifecycle(), Lifecycle::Inactive);
    rig.with_bench(|b| {
        for j in 0..2 {
            let d = b.drive(j).unwrap();
            assert_eq!(d.nmt_state(), NmtState::Operational);
            assert_eq!(d.state(), Cia402State::SwitchOnDisabled);
        }
    });
    rig.plant.activate().unwrap();
    rig.with_bench(|b| assert!(b.drive(0).unwrap().enabled() && b.drive(1).unwrap().enabled()));
    rig.plant.deactivate().unwrap();
    rig.with_bench(|b| {
        assert_eq!(b.drive(1).unwrap().state(), Cia402State::SwitchedOn);
    });
    assert!(
        rig.plant.describe().contains("node 2 epos4"),
        "{}",
        rig.plant.describe()
    );
}

#[test]
fn a_missing_node_names_the_node_and_enables_nothing() {
    let mut rig = rig_with(settings(), vec![(0, DriveFaults::default())]);
    let e = hardware(rig.plant.configure().unwrap_err());
    assert!(
        e.starts_with("node 2: no boot-up message (COB-ID 0x702)"),
        "{e}"
    );
    assert_eq!(rig.plant.lifecycle(), Lifecycle::Unconfigured);
    assert_nothing_enabled(&rig);
    // And it cannot be activated or read.
    assert!(rig.plant.activate().is_err());
    assert!(rig.plant.read().is_err());
}

#[test]
fn a_rejected_sdo_write_names_node_object_and_abort_code() {
    let faults = DriveFaults {
        reject_sdo_write_index: Some(0x6060),
        ..Default::default()
    };
    let mut rig = rig([DriveFaults::default(), faults]);
    let e = hardware(rig.plant.configure().unwrap_err());
    assert!(
        e.starts_with(
            "node 2: the drive refused the SDO write of 0x6060:00 (modes of operation) = 10"
        ),
        "{e}"
    );
    assert!(e.contains("0x08000022"), "{e}");
    assert_nothing_enabled(&rig);
}

#[test]
fn a_drive_that_does_not_reboot_is_a_wrong_boot_state() {
    let faults = DriveFaults {
        ignore_reset: true,
        ..Default::default()
    };
    let mut rig = rig([faults, DriveFaults::default()]);
    let e = hardware(rig.plant.configure().unwrap_err());
    assert!(e.starts_with("node 1: answered NMT reset communication with heartbeats in state PreOperational but no boot-up"), "{e}");
    assert_nothing_enabled(&rig);
}

#[test]
fn a_rated_torque_mismatch_is_refused() {
    let mut file = adaptune::plant::can::settings::example_bert2("mem");
    file.joints[1].rated_torque_nm = Some(0.2);
    let master_settings = file.validate::<2>().unwrap();
    // The drives keep the real rated torque (0.128 N·m).
    let mut rig = rig(Default::default());
    rig.plant = adaptune::plant::Limited::new(
        adaptune::plant::can::CanPlant::new(Box::new(rig.bus.endpoint("master2")), master_settings),
        limits(),
    );
    let e = hardware(rig.plant.configure().unwrap_err());
    assert!(
        e.starts_with(
            "node 2: motor rated torque 0x6076 = 128 mN·m, but the settings say 200 mN·m"
        ),
        "{e}"
    );
    assert_nothing_enabled(&rig);
}

#[test]
fn an_unknown_object_is_aborted_with_object_does_not_exist() {
    let rig = rig(Default::default());
    let mut bus = rig.bus.endpoint("tool");
    let node = NodeId::new(2).unwrap();
    let unknown = epos::Object {
        index: 0x2345,
        sub: 0,
        name: "made-up object",
        size_bytes: 2,
        writable: true,
    };
    let timeout = Duration::from_millis(10);
    match master::sdo_read(&mut bus, node, unknown, timeout) {
        Err(master::MasterError::SdoAbort { code, what, .. }) => {
            assert_eq!(code, SdoAbortCode::OBJECT_DOES_NOT_EXIST);
            assert!(what.contains("0x2345:00 (made-up object)"), "{what}");
        }
        other => panic!("{other:?}"),
    }
    let sub = epos::Object {
        index: 0x6041,
        sub: 7,
        ..unknown
    };
    match master::sdo_read(&mut bus, node, sub, timeout) {
        Err(master::MasterError::SdoAbort { code, .. }) => {
            assert_eq!(code, SdoAbortCode::SUBINDEX_DOES_NOT_EXIST)
        }
        other => panic!("{other:?}"),
    }
    let e = master::sdo_write(&mut bus, node, epos::STATUSWORD, 1u16.into(), timeout).unwrap_err();
    assert!(e.to_string().contains("0x06010002"), "{e}");
    let e = master::sdo_write(&mut bus, node, epos::CONTROLWORD, 1u32.into(), timeout).unwrap_err();
    assert!(e.to_string().contains("0x06070010"), "{e}");
    // A node nobody answers for times out naming node and object.
    let absent = NodeId::new(9).unwrap();
    let e = master::sdo_read(&mut bus, absent, epos::DEVICE_TYPE, timeout).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("node 9: no answer to the SDO read of 0x1000:00 (device type)"),
        "{e}"
    );
    assert!(bus.describe().contains("tool"));
}
