//! Tests for `virtual_drive.rs`: the CiA 402 state machine, the SDO server's abort codes,
//! heartbeats and boot-up, driven frame by frame.

use super::*;
use crate::plant::can::pdo::controlword;
use crate::plant::can::settings::example_bert2;

fn drive() -> VirtualDrive {
    let s = example_bert2("mem").validate::<2>().unwrap();
    VirtualDrive::new(s.joints[1], 1e-3, DriveFaults::default(), 1)
}

fn cw(d: &mut VirtualDrive, word: u16) -> Cia402State {
    let req = SdoRequest::Download {
        index: 0x6040,
        sub: 0,
        data: SdoData::from_u16(word),
    };
    let mut out = Vec::new();
    d.handle(&req.encode(d.node()), true, &mut out);
    assert_eq!(out.len(), 1, "one SDO answer");
    d.state()
}

fn sdo(d: &mut VirtualDrive, req: SdoRequest) -> SdoResponse {
    let mut out = Vec::new();
    d.handle(&req.encode(d.node()), true, &mut out);
    SdoResponse::decode(&out[0]).unwrap().1
}

#[test]
fn the_power_state_machine_follows_cia402() {
    use Cia402State::*;
    let mut d = drive();
    d.power_on(&mut Vec::new());
    assert_eq!(d.state(), SwitchOnDisabled);
    assert_eq!(
        cw(&mut d, controlword::SWITCH_ON),
        SwitchOnDisabled,
        "no skipping"
    );
    assert_eq!(cw(&mut d, controlword::SHUTDOWN), ReadyToSwitchOn);
    assert_eq!(cw(&mut d, controlword::SWITCH_ON), SwitchedOn);
    assert_eq!(cw(&mut d, controlword::ENABLE_OPERATION), OperationEnabled);
    assert_eq!(
        cw(&mut d, controlword::SWITCH_ON),
        SwitchedOn,
        "disable operation"
    );
    assert_eq!(cw(&mut d, controlword::ENABLE_OPERATION), OperationEnabled);
    assert_eq!(cw(&mut d, controlword::QUICK_STOP), QuickStopActive);
    assert_eq!(cw(&mut d, controlword::ENABLE_OPERATION), QuickStopActive);
    assert_eq!(cw(&mut d, controlword::DISABLE_VOLTAGE), SwitchOnDisabled);
    // Fault reset acts on the rising edge of bit 7 only.
    d.enter_fault(0x2310, &mut Vec::new());
    assert_eq!(d.state(), Fault);
    assert_eq!(
        cw(&mut d, controlword::SHUTDOWN),
        Fault,
        "bit 7 low: no reset"
    );
    assert_eq!(
        cw(&mut d, controlword::FAULT_RESET),
        SwitchOnDisabled,
        "bit 7 rises: reset"
    );
    // A new fault while bit 7 is still held high: holding it is not a new edge.
    d.enter_fault(0x2310, &mut Vec::new());
    assert_eq!(d.state(), Fault);
    assert_eq!(
        cw(&mut d, controlword::FAULT_RESET),
        Fault,
        "bit 7 held high through a new fault must not reset it"
    );
    assert_eq!(
        cw(&mut d, controlword::FAULT_RESET | controlword::SHUTDOWN),
        Fault,
        "bit 7 still held, with other bits changing"
    );
    assert_eq!(
        cw(&mut d, controlword::SHUTDOWN),
        Fault,
        "bit 7 falls: still Fault"
    );
    assert_eq!(
        cw(&mut d, controlword::FAULT_RESET),
        SwitchOnDisabled,
        "bit 7 rises again: reset"
    );
    // Out of Fault, the usual path to operation enabled is open again.
    assert_eq!(cw(&mut d, controlword::SHUTDOWN), ReadyToSwitchOn);
    assert_eq!(cw(&mut d, controlword::SWITCH_ON), SwitchedOn);
    assert_eq!(cw(&mut d, controlword::ENABLE_OPERATION), OperationEnabled);
}

#[test]
fn torque_only_in_operation_enabled_with_the_right_mode() {
    let mut d = drive();
    d.power_on(&mut Vec::new());
    for w in [
        controlword::SHUTDOWN,
        controlword::SWITCH_ON,
        controlword::ENABLE_OPERATION,
    ] {
        cw(&mut d, w);
    }
    let set = |d: &mut VirtualDrive, index, data| {
        sdo(
            d,
            SdoRequest::Download {
                index,
                sub: 0,
                data,
            },
        )
    };
    set(&mut d, 0x6071, SdoData::from_i16(500));
    assert!(!d.enabled(), "mode of operation not set yet");
    assert_eq!(d.tau_nm(), 0.0);
    set(&mut d, 0x6060, SdoData::from_i8(10));
    assert!(d.enabled());
    // 500 per mille of 0.128 N·m at the motor, × 160 at the joint.
    assert!((d.tau_nm() - 0.5 * 0.128 * 160.0).abs() < 1e-9);
}

#[test]
fn the_sdo_server_aborts_with_the_right_codes() {
    let mut d = drive();
    d.power_on(&mut Vec::new());
    let abort = |r: SdoResponse| match r {
        SdoResponse::Abort { code, .. } => code,
        other => panic!("{other:?}"),
    };
    let up = |index, sub| SdoRequest::Upload { index, sub };
    assert_eq!(
        abort(sdo(&mut d, up(0x1234, 0))),
        SdoAbortCode::OBJECT_DOES_NOT_EXIST
    );
    assert_eq!(
        abort(sdo(&mut d, up(0x6041, 3))),
        SdoAbortCode::SUBINDEX_DOES_NOT_EXIST
    );
    let write = |index, data| SdoRequest::Download {
        index,
        sub: 0,
        data,
    };
    let r = sdo(&mut d, write(0x6041, SdoData::from_u16(1)));
    assert_eq!(abort(r), SdoAbortCode::READ_ONLY);
    let r = sdo(&mut d, write(0x6040, SdoData::from_u32(6)));
    assert_eq!(abort(r), SdoAbortCode::TYPE_LENGTH_MISMATCH);
    match sdo(&mut d, up(0x1000, 0)) {
        SdoResponse::UploadData { data, .. } => assert_eq!(data.as_u32(), Ok(0x0002_0192)),
        other => panic!("{other:?}"),
    }
    match sdo(&mut d, up(0x6076, 0)) {
        SdoResponse::UploadData { data, .. } => assert_eq!(data.as_u32(), Ok(128)),
        other => panic!("{other:?}"),
    }
    d.faults_mut().reject_sdo_write_index = Some(0x6060);
    let r = sdo(&mut d, write(0x6060, SdoData::from_i8(10)));
    assert_eq!(abort(r), SdoAbortCode::CANNOT_TRANSFER_DEVICE_STATE);
}

#[test]
fn heartbeats_follow_0x1017_and_reset_gives_a_boot_up() {
    let mut d = drive();
    let mut out = Vec::new();
    d.power_on(&mut out);
    assert_eq!(out, vec![NmtState::BootUp.encode_heartbeat(d.node())]);
    sdo(
        &mut d,
        SdoRequest::Download {
            index: 0x1017,
            sub: 0,
            data: SdoData::from_u16(20),
        },
    );
    let mut beats = Vec::new();
    for ms in 0..=100 {
        d.set_now_ms(f64::from(ms));
        d.poll(&mut beats);
    }
    assert_eq!(beats.len(), 5, "{beats:?}");
    assert!(
        beats
            .iter()
            .all(|f| *f == NmtState::PreOperational.encode_heartbeat(d.node()))
    );
    let reset = Nmt {
        command: NmtCommand::ResetCommunication,
        target: NmtTarget::All,
    };
    let mut out = Vec::new();
    d.handle(&reset.encode(), true, &mut out);
    assert_eq!(out, vec![NmtState::BootUp.encode_heartbeat(d.node())]);
    // Reset communication restores 0x1017 to 0: no more heartbeats.
    let mut beats = Vec::new();
    for ms in 100..300 {
        d.set_now_ms(f64::from(ms));
        d.poll(&mut beats);
    }
    assert!(beats.is_empty());
}

#[test]
fn garbled_frames_are_counted_not_fatal() {
    let mut d = drive();
    d.power_on(&mut Vec::new());
    let mut out = Vec::new();
    let node = u16::from(d.node().get());
    for (id, len) in [(0x600 + node, 3), (0x200 + node, 7), (0x000, 1)] {
        d.handle(
            &CanFrame::new(id, &[0xFF; 8][..len]).unwrap(),
            true,
            &mut out,
        );
    }
    assert_eq!(d.garbled_frames, 3);
}

/// A drive configured as the master configures it (RPDO1 synchronous), operational and
/// enabled in its profile's mode.
fn configured_drive(rpdo_transmission: u8) -> VirtualDrive {
    let s = example_bert2("mem").validate::<2>().unwrap();
    let mut d = VirtualDrive::new(s.joints[1], 1e-3, DriveFaults::default(), 1);
    d.power_on(&mut Vec::new());
    for write in epos::configuration_writes(&s.joints[1], &s.bus) {
        let data = if write.object == epos::RPDO1_TRANSMISSION {
            SdoData::from_u8(rpdo_transmission)
        } else {
            write.data
        };
        let req = SdoRequest::Download {
            index: write.object.index,
            sub: write.object.sub,
            data,
        };
        assert!(matches!(sdo(&mut d, req), SdoResponse::DownloadAck { .. }));
    }
    let start = Nmt {
        command: NmtCommand::Start,
        target: NmtTarget::All,
    };
    d.handle(&start.encode(), true, &mut Vec::new());
    for w in [
        controlword::SHUTDOWN,
        controlword::SWITCH_ON,
        controlword::ENABLE_OPERATION,
    ] {
        cw(&mut d, w);
    }
    assert!(d.enabled());
    d
}

fn rpdo(d: &mut VirtualDrive, command: i16) {
    let frame = RpdoCommand {
        controlword: controlword::ENABLE_OPERATION,
        command,
    }
    .encode(d.node());
    d.handle(&frame, true, &mut Vec::new());
}

#[test]
fn a_synchronous_rpdo_acts_from_the_next_sync() {
    let mut d = configured_drive(epos::TRANSMISSION_SYNC_EVERY);
    let per_mille = 0.128 * 160.0 / 1000.0;
    d.on_sync(0.0, &mut Vec::new());
    rpdo(&mut d, 500);
    assert_eq!(d.tau_nm(), 0.0, "received after SYNC k: not yet acting");
    d.on_sync(0.0, &mut Vec::new());
    assert!((d.tau_nm() - 500.0 * per_mille).abs() < 1e-9);
    rpdo(&mut d, -250);
    assert!(
        (d.tau_nm() - 500.0 * per_mille).abs() < 1e-9,
        "held to the SYNC"
    );
    d.on_sync(0.0, &mut Vec::new());
    assert!((d.tau_nm() + 250.0 * per_mille).abs() < 1e-9);
}

#[test]
fn an_asynchronous_rpdo_acts_on_reception() {
    let mut d = configured_drive(255);
    rpdo(&mut d, 500);
    assert!((d.tau_nm() - 500.0 * 0.128 * 160.0 / 1000.0).abs() < 1e-9);
}
