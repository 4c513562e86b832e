//! Tests for `frame.rs`: golden byte fixtures, seeded round-trip properties over every
//! message (core, SDO and PDO), and never-panic fuzzing of every decoder.

use super::*;
use crate::plant::can::pdo::*;
use crate::plant::can::sdo::*;
use crate::plant::can::test_support::*;
use rand::Rng;

const CASES: usize = 10_000;

// ---------------------------------------------------------------- CanFrame

#[test]
fn can_frame_new_validates_and_zero_pads() {
    let f = frame(0x7FF, &[1, 2, 3]);
    assert_eq!((f.id, f.len, f.data), (0x7FF, 3, [1, 2, 3, 0, 0, 0, 0, 0]));
    assert_eq!(f.payload(), &[1, 2, 3]);
    assert_eq!(frame(0x123, &[]).payload(), &[] as &[u8]);
    assert_eq!(frame(0, &[9; 8]).payload(), &[9; 8]);
    assert_eq!(
        CanFrame::new(0x800, &[]),
        Err(FrameError::BadId { id: 0x800 })
    );
    assert_eq!(
        CanFrame::new(0x100, &[0; 9]),
        Err(FrameError::PayloadTooLong { got: 9 })
    );
}

#[test]
fn can_frame_payload_clamps_out_of_range_len() {
    let f = CanFrame {
        id: 0x181,
        len: 200,
        data: [7; 8],
    };
    assert_eq!(f.payload(), &[7; 8]);
}

// ---------------------------------------------------------------- ids

#[test]
fn node_id_range() {
    assert_eq!(NodeId::new(0), Err(FrameError::BadNode { node: 0 }));
    assert_eq!(NodeId::new(128), Err(FrameError::BadNode { node: 128 }));
    assert_eq!(NodeId::new(255), Err(FrameError::BadNode { node: 255 }));
    assert_eq!(NodeId::new(1).map(NodeId::get), Ok(1));
    assert_eq!(NodeId::new(127).map(NodeId::get), Ok(127));
    assert_eq!(node(42).to_string(), "42");
}

#[test]
fn cob_id_helpers_golden() {
    let n1 = node(1);
    let n127 = node(127);
    assert_eq!((COB_NMT, COB_SYNC), (0x000, 0x080));
    assert_eq!(emcy_id(n1), 0x081);
    assert_eq!(emcy_id(n127), 0x0FF);
    let tpdo: Vec<u16> = (1..=4).map(|p| tpdo_id(p, n1).unwrap()).collect();
    let rpdo: Vec<u16> = (1..=4).map(|p| rpdo_id(p, n1).unwrap()).collect();
    assert_eq!(tpdo, [0x181, 0x281, 0x381, 0x481]);
    assert_eq!(rpdo, [0x201, 0x301, 0x401, 0x501]);
    assert_eq!(tpdo_id(4, n127), Ok(0x4FF));
    assert_eq!(rpdo_id(4, n127), Ok(0x57F));
    assert_eq!(sdo_tx_id(n1), 0x581);
    assert_eq!(sdo_rx_id(n1), 0x601);
    assert_eq!(sdo_rx_id(n127), 0x67F);
    assert_eq!(heartbeat_id(n1), 0x701);
    assert_eq!(heartbeat_id(n127), 0x77F);
    for bad in [0, 5, 255] {
        let err = Err(FrameError::BadPdoNumber { pdo_number: bad });
        assert_eq!(tpdo_id(bad, n1), err);
        assert_eq!(rpdo_id(bad, n1), err);
    }
}

#[test]
fn classify_golden() {
    use CobKind::*;
    let table = [
        (0x000, Nmt),
        (0x080, Sync),
        (0x081, Emcy(node(1))),
        (0x0FF, Emcy(node(127))),
        (0x181, Tpdo(1, node(1))),
        (0x201, Rpdo(1, node(1))),
        (0x2FF, Tpdo(2, node(127))),
        (0x37F, Rpdo(2, node(127))),
        (0x385, Tpdo(3, node(5))),
        (0x405, Rpdo(3, node(5))),
        (0x481, Tpdo(4, node(1))),
        (0x501, Rpdo(4, node(1))),
        (0x581, SdoTx(node(1))),
        (0x601, SdoRx(node(1))),
        (0x67F, SdoRx(node(127))),
        (0x702, Heartbeat(node(2))),
        (0x001, Unknown(0x001)),
        (0x07F, Unknown(0x07F)),
        (0x100, Unknown(0x100)),
        (0x17F, Unknown(0x17F)),
        (0x180, Unknown(0x180)),
        (0x580, Unknown(0x580)),
        (0x681, Unknown(0x681)),
        (0x700, Unknown(0x700)),
        (0x7E5, Unknown(0x7E5)),
        (0x800, Unknown(0x800)),
        (0xFFFF, Unknown(0xFFFF)),
    ];
    for (id, kind) in table {
        assert_eq!(classify(id), kind, "id {id:#05X}");
    }
}

#[test]
fn classify_is_consistent_with_id_helpers_for_every_id() {
    let mut known = 0;
    for id in 0..=u16::MAX {
        let rebuilt = match classify(id) {
            CobKind::Nmt => COB_NMT,
            CobKind::Sync => COB_SYNC,
            CobKind::Emcy(n) => emcy_id(n),
            CobKind::Tpdo(p, n) => tpdo_id(p, n).unwrap(),
            CobKind::Rpdo(p, n) => rpdo_id(p, n).unwrap(),
            CobKind::SdoTx(n) => sdo_tx_id(n),
            CobKind::SdoRx(n) => sdo_rx_id(n),
            CobKind::Heartbeat(n) => heartbeat_id(n),
            CobKind::Unknown(raw) => {
                assert_eq!(raw, id);
                continue;
            }
        };
        assert_eq!(rebuilt, id);
        known += 1;
    }
    // NMT + SYNC + 127 nodes x (EMCY, 4 TPDO, 4 RPDO, 2 SDO, heartbeat).
    assert_eq!(known, 2 + 127 * 12);
}

// ---------------------------------------------------------------- NMT

#[test]
fn nmt_golden() {
    let cases = [
        (NmtCommand::Start, NmtTarget::All, [0x01, 0x00]),
        (NmtCommand::Stop, NmtTarget::Node(node(5)), [0x02, 0x05]),
        (NmtCommand::PreOperational, NmtTarget::All, [0x80, 0x00]),
        (
            NmtCommand::ResetNode,
            NmtTarget::Node(node(1)),
            [0x81, 0x01],
        ),
        (
            NmtCommand::ResetCommunication,
            NmtTarget::Node(node(127)),
            [0x82, 0x7F],
        ),
    ];
    for (command, target, bytes) in cases {
        let nmt = Nmt { command, target };
        let f = frame(0x000, &bytes);
        assert_eq!(nmt.encode(), f);
        assert_eq!(Nmt::decode(&f), Ok(nmt));
    }
}

#[test]
fn nmt_errors() {
    assert_eq!(
        Nmt::decode(&frame(0x001, &[1, 0])),
        Err(FrameError::WrongCobId { what: "NMT", id: 1 })
    );
    assert_eq!(Nmt::decode(&frame(0, &[1])), Err(wrong_len("NMT", 2, 1)));
    assert_eq!(
        Nmt::decode(&frame(0, &[1, 0, 0])),
        Err(wrong_len("NMT", 2, 3))
    );
    let unknown = FrameError::UnknownCommand {
        what: "NMT command",
        byte: 0x03,
    };
    assert_eq!(Nmt::decode(&frame(0, &[0x03, 0])), Err(unknown));
    assert_eq!(
        Nmt::decode(&frame(0, &[0x01, 0x80])),
        Err(FrameError::BadNode { node: 0x80 })
    );
}

// ---------------------------------------------------------------- SYNC

#[test]
fn sync_golden_and_errors() {
    assert_eq!(encode_sync(None), frame(0x080, &[]));
    assert_eq!(encode_sync(Some(5)), frame(0x080, &[0x05]));
    assert_eq!(decode_sync(&frame(0x080, &[])), Ok(None));
    assert_eq!(decode_sync(&frame(0x080, &[0xF0])), Ok(Some(240)));
    assert_eq!(
        decode_sync(&frame(0x080, &[1, 2])),
        Err(wrong_len("SYNC", 1, 2))
    );
    let err = FrameError::WrongCobId {
        what: "SYNC",
        id: 0x081,
    };
    assert_eq!(decode_sync(&frame(0x081, &[])), Err(err));
}

// ---------------------------------------------------------------- heartbeat

#[test]
fn heartbeat_golden() {
    let cases = [
        (NmtState::BootUp, 2, 0x702, 0x00),
        (NmtState::Stopped, 1, 0x701, 0x04),
        (NmtState::Operational, 1, 0x701, 0x05),
        (NmtState::PreOperational, 127, 0x77F, 0x7F),
    ];
    for (state, raw_node, id, byte) in cases {
        let f = frame(id, &[byte]);
        assert_eq!(state.encode_heartbeat(node(raw_node)), f);
        assert_eq!(NmtState::decode_heartbeat(&f), Ok((node(raw_node), state)));
        assert_eq!(NmtState::from_byte(byte), Ok(state));
        assert_eq!(state.as_byte(), byte);
    }
}

#[test]
fn heartbeat_errors() {
    let unknown = |byte| FrameError::UnknownCommand {
        what: "NMT state",
        byte,
    };
    // 0x85 is "operational" with the node-guarding toggle bit set.
    assert_eq!(
        NmtState::decode_heartbeat(&frame(0x701, &[0x85])),
        Err(unknown(0x85))
    );
    assert_eq!(
        NmtState::decode_heartbeat(&frame(0x701, &[0x01])),
        Err(unknown(0x01))
    );
    assert_eq!(
        NmtState::decode_heartbeat(&frame(0x701, &[])),
        Err(wrong_len("heartbeat", 1, 0))
    );
    assert_eq!(
        NmtState::decode_heartbeat(&frame(0x701, &[5, 0])),
        Err(wrong_len("heartbeat", 1, 2))
    );
    for id in [0x700, 0x601, 0x000] {
        let err = FrameError::WrongCobId {
            what: "heartbeat",
            id,
        };
        assert_eq!(NmtState::decode_heartbeat(&frame(id, &[0])), Err(err));
    }
}

// ---------------------------------------------------------------- EMCY

#[test]
fn emcy_golden() {
    // Following error 0x8611, error register 0x20, manufacturer bytes 1..=5, node 1.
    let emcy = Emcy {
        error_code: 0x8611,
        error_register: 0x20,
        manufacturer_specific: [1, 2, 3, 4, 5],
    };
    let f = frame(0x081, &[0x11, 0x86, 0x20, 0x01, 0x02, 0x03, 0x04, 0x05]);
    assert_eq!(emcy.encode(node(1)), f);
    assert_eq!(Emcy::decode(&f), Ok((node(1), emcy)));
    assert!(!emcy.is_error_reset());

    // Error reset from node 127.
    let reset = frame(0x0FF, &[0; 8]);
    let (n, decoded) = Emcy::decode(&reset).unwrap();
    assert_eq!(n, node(127));
    assert!(decoded.is_error_reset());
    assert_eq!(decoded.encode(n), reset);
}

#[test]
fn emcy_errors() {
    assert_eq!(
        Emcy::decode(&frame(0x081, &[0x11, 0x86, 0x20])),
        Err(wrong_len("EMCY", 8, 3))
    );
    assert_eq!(
        Emcy::decode(&frame(0x081, &[0; 7])),
        Err(wrong_len("EMCY", 8, 7))
    );
    assert_eq!(
        Emcy::decode(&frame(0x081, &[])),
        Err(wrong_len("EMCY", 8, 0))
    );
    // 0x080 is SYNC, not EMCY of a node 0.
    let err = FrameError::WrongCobId {
        what: "EMCY",
        id: 0x080,
    };
    assert_eq!(Emcy::decode(&frame(0x080, &[0; 8])), Err(err));
}

// ---------------------------------------------------------------- properties

#[test]
fn prop_round_trip_every_message() {
    let mut rng = rng(0xADA7_0001);
    let commands = [
        NmtCommand::Start,
        NmtCommand::Stop,
        NmtCommand::PreOperational,
        NmtCommand::ResetNode,
        NmtCommand::ResetCommunication,
    ];
    let states = [
        NmtState::BootUp,
        NmtState::Stopped,
        NmtState::Operational,
        NmtState::PreOperational,
    ];
    for _ in 0..CASES {
        let n = random_node(&mut rng);

        let target = if rng.random_bool(0.2) {
            NmtTarget::All
        } else {
            NmtTarget::Node(n)
        };
        let nmt = Nmt {
            command: commands[rng.random_range(0..commands.len())],
            target,
        };
        assert_eq!(Nmt::decode(&nmt.encode()), Ok(nmt));

        let counter = if rng.random_bool(0.5) {
            Some(rng.random())
        } else {
            None
        };
        assert_eq!(decode_sync(&encode_sync(counter)), Ok(counter));

        let state = states[rng.random_range(0..states.len())];
        assert_eq!(
            NmtState::decode_heartbeat(&state.encode_heartbeat(n)),
            Ok((n, state))
        );

        let emcy = Emcy {
            error_code: rng.random(),
            error_register: rng.random(),
            manufacturer_specific: rng.random(),
        };
        assert_eq!(Emcy::decode(&emcy.encode(n)), Ok((n, emcy)));

        let rpdo = RpdoCommand {
            controlword: rng.random(),
            command: rng.random(),
        };
        assert_eq!(RpdoCommand::decode(&rpdo.encode(n)), Ok((n, rpdo)));

        let tpdo = TpdoFeedback {
            statusword: rng.random(),
            position_counts: rng.random(),
            effort_actual: rng.random(),
        };
        assert_eq!(TpdoFeedback::decode(&tpdo.encode(n)), Ok((n, tpdo)));
    }
}

#[test]
fn prop_round_trip_sdo() {
    let mut rng = rng(0xADA7_0002);
    for _ in 0..CASES {
        let n = random_node(&mut rng);
        let (index, sub) = (rng.random(), rng.random());
        let code = SdoAbortCode(rng.random());
        let data = random_sdo_data(&mut rng);

        let request = match rng.random_range(0..3) {
            0 => SdoRequest::Download { index, sub, data },
            1 => SdoRequest::Upload { index, sub },
            _ => SdoRequest::Abort { index, sub, code },
        };
        let f = request.encode(n);
        assert_eq!((f.id, f.len), (0x600 + u16::from(n.get()), 8));
        assert_eq!(SdoRequest::decode(&f), Ok((n, request)));

        let response = match rng.random_range(0..3) {
            0 => SdoResponse::DownloadAck { index, sub },
            1 => SdoResponse::UploadData { index, sub, data },
            _ => SdoResponse::Abort { index, sub, code },
        };
        let f = response.encode(n);
        assert_eq!((f.id, f.len), (0x580 + u16::from(n.get()), 8));
        assert_eq!(SdoResponse::decode(&f), Ok((n, response)));
    }
}

#[test]
fn prop_round_trip_values() {
    let mut rng = rng(0xADA7_0003);
    for _ in 0..CASES {
        let (a, b, c): (u8, u16, u32) = (rng.random(), rng.random(), rng.random());
        assert_eq!(SdoData::from_u8(a).as_u8(), Ok(a));
        assert_eq!(SdoData::from_i8(a as i8).to_i32(), i32::from(a as i8));
        assert_eq!(SdoData::from_u16(b).as_u16(), Ok(b));
        assert_eq!(SdoData::from_i16(b as i16).to_i32(), i32::from(b as i16));
        assert_eq!(SdoData::from_u32(c).as_u32(), Ok(c));
        assert_eq!(SdoData::from_i32(c as i32).as_i32(), Ok(c as i32));

        let data = random_sdo_data(&mut rng);
        assert_eq!(SdoData::from_le_bytes(data.as_bytes()), Ok(data));

        let id = rng.random_range(0..=MAX_STANDARD_ID);
        let len = rng.random_range(0..=8usize);
        let bytes: [u8; 8] = rng.random();
        let f = frame(id, &bytes[..len]);
        assert_eq!((f.id, f.payload()), (id, &bytes[..len]));
    }
}

/// Runs every decoder; checks that any successful decode re-encodes consistently.
fn decode_everything(f: &CanFrame) {
    let _ = classify(f.id);
    let _ = f.payload();
    let exact = |encoded: CanFrame| {
        encoded.id == f.id && encoded.len == f.len && encoded.payload() == f.payload()
    };
    if let Ok(nmt) = Nmt::decode(f) {
        assert!(exact(nmt.encode()), "{f:?}");
    }
    if let Ok(counter) = decode_sync(f) {
        assert!(exact(encode_sync(counter)), "{f:?}");
    }
    if let Ok((n, state)) = NmtState::decode_heartbeat(f) {
        assert!(exact(state.encode_heartbeat(n)), "{f:?}");
    }
    if let Ok((n, emcy)) = Emcy::decode(f) {
        assert!(exact(emcy.encode(n)), "{f:?}");
    }
    if let Ok((n, rpdo)) = RpdoCommand::decode(f) {
        assert!(exact(rpdo.encode(n)), "{f:?}");
    }
    if let Ok((n, tpdo)) = TpdoFeedback::decode(f) {
        assert!(exact(tpdo.encode(n)), "{f:?}");
    }
    // SDO decoding ignores unused bits, so check idempotence instead of exactness.
    if let Ok((n, req)) = SdoRequest::decode(f) {
        assert_eq!(SdoRequest::decode(&req.encode(n)), Ok((n, req)));
    }
    if let Ok((n, resp)) = SdoResponse::decode(f) {
        assert_eq!(SdoResponse::decode(&resp.encode(n)), Ok((n, resp)));
    }
}

#[test]
fn prop_random_frames_never_panic() {
    let mut rng = rng(0xADA7_0004);
    for _ in 0..50_000 {
        let id = rng.random_range(0..0x800);
        let len = rng.random_range(0..=8usize);
        let bytes: [u8; 8] = rng.random();
        decode_everything(&frame(id, &bytes[..len]));
    }
}

#[test]
fn prop_random_sdo_and_pdo_frames_never_panic() {
    // Bias ids toward the interesting function codes so decoders get past the id check.
    let mut rng = rng(0xADA7_0005);
    let bases = [0x000, 0x080, 0x180, 0x200, 0x580, 0x600, 0x700];
    for _ in 0..50_000 {
        let id = bases[rng.random_range(0..bases.len())] + rng.random_range(0..0x80);
        let len = if rng.random_bool(0.7) {
            8
        } else {
            rng.random_range(0..=8usize)
        };
        let bytes: [u8; 8] = rng.random();
        decode_everything(&frame(id, &bytes[..len]));
    }
}

#[test]
fn prop_hand_built_out_of_range_frames_never_panic() {
    // Fields are public, so len > 8 and id > 0x7FF can reach decoders.
    let mut rng = rng(0xADA7_0006);
    for _ in 0..CASES {
        let f = CanFrame {
            id: rng.random(),
            len: rng.random(),
            data: rng.random(),
        };
        decode_everything(&f);
        assert!(f.payload().len() <= 8);
    }
}

#[test]
fn error_messages_are_readable() {
    let e = wrong_len("EMCY", 8, 3);
    assert_eq!(e.to_string(), "EMCY: expected 8 bytes, got 3");
    assert_eq!(
        FrameError::BadId { id: 0x800 }.to_string(),
        "CAN id 0x800 is not an 11-bit standard id"
    );
    let e = FrameError::UnknownCommand {
        what: "NMT state",
        byte: 0x85,
    };
    assert_eq!(e.to_string(), "NMT state: unknown byte 0x85");
    let e = FrameError::WrongCobId {
        what: "SDO response",
        id: 0x601,
    };
    assert_eq!(
        e.to_string(),
        "SDO response: COB-ID 0x601 is not this message type"
    );
}
