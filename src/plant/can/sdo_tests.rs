//! Tests for `sdo.rs`: golden expedited SDO frames, garbled frames and abort codes.

use super::*;
use crate::plant::can::test_support::*;

// ---------------------------------------------------------------- SDO requests

fn check_request(id: u16, bytes: [u8; 8], request: SdoRequest) {
    let f = frame(id, &bytes);
    let n = node((id - 0x600) as u8);
    assert_eq!(request.encode(n), f, "encode {request:?}");
    assert_eq!(
        SdoRequest::decode(&f),
        Ok((n, request)),
        "decode {bytes:02X?}"
    );
}

#[test]
fn sdo_download_request_golden() {
    let download = |index, sub, data| SdoRequest::Download { index, sub, data };
    // Modes of operation 0x6060:00 = -3 (i8) to node 1.
    let req = download(0x6060, 0x00, SdoData::from_i8(-3));
    check_request(0x601, [0x2F, 0x60, 0x60, 0x00, 0xFD, 0, 0, 0], req);
    // Controlword 0x6040:00 = 0x000F (u16).
    let req = download(0x6040, 0x00, SdoData::from_u16(0x000F));
    check_request(0x601, [0x2B, 0x40, 0x60, 0x00, 0x0F, 0x00, 0, 0], req);
    // Profile velocity 0x6081:00 = 100000 (u32) to node 3.
    let req = download(0x6081, 0x00, SdoData::from_u32(100_000));
    check_request(0x603, [0x23, 0x81, 0x60, 0x00, 0xA0, 0x86, 0x01, 0x00], req);
    // 0x607A:00 = -1000 (i32) to node 127.
    let req = download(0x607A, 0x00, SdoData::from_i32(-1000));
    check_request(0x67F, [0x23, 0x7A, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF], req);
    // 3 bytes (n=1) to 0x2000:05.
    let req = download(0x2000, 0x05, SdoData::from_le_bytes(&[1, 2, 3]).unwrap());
    check_request(0x601, [0x27, 0x00, 0x20, 0x05, 0x01, 0x02, 0x03, 0x00], req);
}

#[test]
fn sdo_download_request_size_not_indicated_is_four_bytes() {
    let f = frame(0x601, &[0x22, 0x40, 0x60, 0x00, 0x06, 0x00, 0x00, 0x00]);
    let (n, req) = SdoRequest::decode(&f).unwrap();
    assert_eq!(n, node(1));
    let data = SdoData::from_u32(6);
    assert_eq!(
        req,
        SdoRequest::Download {
            index: 0x6040,
            sub: 0,
            data
        }
    );
}

#[test]
fn sdo_upload_and_abort_request_golden() {
    let req = SdoRequest::Upload {
        index: 0x6064,
        sub: 0x00,
    };
    check_request(0x601, [0x40, 0x64, 0x60, 0x00, 0, 0, 0, 0], req);
    assert_eq!(req.object(), (0x6064, 0));
    let req = SdoRequest::Abort {
        index: 0x6064,
        sub: 0x00,
        code: SdoAbortCode::SDO_PROTOCOL_TIMED_OUT,
    };
    check_request(0x601, [0x80, 0x64, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05], req);
    assert_eq!(req.object(), (0x6064, 0));
}

// ---------------------------------------------------------------- SDO responses

fn check_response(id: u16, bytes: [u8; 8], response: SdoResponse) {
    let f = frame(id, &bytes);
    let n = node((id - 0x580) as u8);
    assert_eq!(response.encode(n), f, "encode {response:?}");
    assert_eq!(
        SdoResponse::decode(&f),
        Ok((n, response)),
        "decode {bytes:02X?}"
    );
}

#[test]
fn sdo_response_golden() {
    let upload = |index, sub, data| SdoResponse::UploadData { index, sub, data };
    let ack = SdoResponse::DownloadAck {
        index: 0x6040,
        sub: 0,
    };
    check_response(0x581, [0x60, 0x40, 0x60, 0x00, 0, 0, 0, 0], ack);
    assert_eq!(ack.object(), (0x6040, 0));
    // Modes of operation display 0x6061:00 = 10 (CST), 1 byte.
    let resp = upload(0x6061, 0, SdoData::from_i8(10));
    check_response(0x581, [0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0], resp);
    // Statusword 0x6041:00 = 0x0237, 2 bytes.
    let resp = upload(0x6041, 0, SdoData::from_u16(0x0237));
    check_response(0x581, [0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0], resp);
    // 3 bytes from 0x2000:01.
    let resp = upload(
        0x2000,
        1,
        SdoData::from_le_bytes(&[0xAA, 0xBB, 0xCC]).unwrap(),
    );
    check_response(0x582, [0x47, 0x00, 0x20, 0x01, 0xAA, 0xBB, 0xCC, 0], resp);
    // Position actual 0x6064:00 = -1000 counts, 4 bytes, node 127.
    let resp = upload(0x6064, 0, SdoData::from_i32(-1000));
    check_response(
        0x5FF,
        [0x43, 0x64, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF],
        resp,
    );
    assert_eq!(resp.object(), (0x6064, 0));
    // Abort: 0x2030:00 does not exist (e.g. EPOS4 asked for the EPOS2 current setpoint).
    let resp = SdoResponse::Abort {
        index: 0x2030,
        sub: 0,
        code: SdoAbortCode::OBJECT_DOES_NOT_EXIST,
    };
    check_response(
        0x581,
        [0x80, 0x30, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06],
        resp,
    );
}

#[test]
fn sdo_upload_response_size_not_indicated_is_four_bytes() {
    // Device type 0x1000:00 = 0x00020192 with command 0x42 (e=1, s=0).
    let f = frame(0x581, &[0x42, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00]);
    let (n, resp) = SdoResponse::decode(&f).unwrap();
    assert_eq!(n, node(1));
    let SdoResponse::UploadData { index, sub, data } = resp else {
        panic!("expected upload data, got {resp:?}");
    };
    assert_eq!((index, sub), (0x1000, 0));
    assert_eq!(data.size_bytes(), 4);
    assert_eq!(data.as_u32(), Ok(0x0002_0192));
}

#[test]
fn sdo_segmented_and_block_transfers_are_unsupported() {
    let tail = [0x00, 0x10, 0x00, 0x10, 0, 0, 0];
    let with = |id: u16, command: u8| {
        let mut bytes = [command; 8];
        bytes[1..].copy_from_slice(&tail);
        frame(id, &bytes)
    };
    // Requests: segmented initiate (0x20, 0x21), download segment (0x00), upload
    // segment (0x60, 0x70), block upload (0xA0), block download (0xC0, 0xC6).
    for command in [0x20, 0x21, 0x00, 0x01, 0x60, 0x70, 0xA0, 0xC0, 0xC6] {
        let got = SdoRequest::decode(&with(0x601, command));
        assert!(
            matches!(got, Err(FrameError::Unsupported(_))),
            "{command:#04X}: {got:?}"
        );
    }
    // Responses: segmented upload initiate (0x41, 0x40), segment responses (0x00,
    // 0x20, 0x30), block (0xA0, 0xC4).
    for command in [0x41, 0x40, 0x00, 0x20, 0x30, 0xA0, 0xC4] {
        let got = SdoResponse::decode(&with(0x581, command));
        assert!(
            matches!(got, Err(FrameError::Unsupported(_))),
            "{command:#04X}: {got:?}"
        );
    }
    let segmented = SdoResponse::decode(&with(0x581, 0x41));
    assert_eq!(
        segmented,
        Err(FrameError::Unsupported("segmented SDO upload (e=0)"))
    );
}

#[test]
fn sdo_garbled_frames() {
    let bytes = [0x40, 0x64, 0x60, 0x00, 0, 0, 0, 0];
    // Short: SDO frames are always 8 bytes.
    assert_eq!(
        SdoRequest::decode(&frame(0x601, &bytes[..4])),
        Err(wrong_len("SDO request", 8, 4))
    );
    assert_eq!(
        SdoResponse::decode(&frame(0x581, &[])),
        Err(wrong_len("SDO response", 8, 0))
    );
    // Wrong direction.
    let err = FrameError::WrongCobId {
        what: "SDO request",
        id: 0x581,
    };
    assert_eq!(SdoRequest::decode(&frame(0x581, &bytes)), Err(err));
    let err = FrameError::WrongCobId {
        what: "SDO response",
        id: 0x601,
    };
    assert_eq!(SdoResponse::decode(&frame(0x601, &bytes)), Err(err));
    // Base id without node.
    let err = FrameError::WrongCobId {
        what: "SDO request",
        id: 0x600,
    };
    assert_eq!(SdoRequest::decode(&frame(0x600, &bytes)), Err(err));
    // Command specifier 7 is not defined.
    let err = FrameError::UnknownCommand {
        what: "SDO client command specifier",
        byte: 0xE0,
    };
    assert_eq!(
        SdoRequest::decode(&frame(0x601, &[0xE0, 0, 0, 0, 0, 0, 0, 0])),
        Err(err)
    );
    let err = FrameError::UnknownCommand {
        what: "SDO server command specifier",
        byte: 0xFF,
    };
    assert_eq!(SdoResponse::decode(&frame(0x581, &[0xFF; 8])), Err(err));
}

#[test]
fn sdo_abort_codes_describe_and_format() {
    let named = [
        (SdoAbortCode::TOGGLE_BIT_NOT_ALTERNATED, 0x0503_0000),
        (SdoAbortCode::SDO_PROTOCOL_TIMED_OUT, 0x0504_0000),
        (SdoAbortCode::COMMAND_SPECIFIER_INVALID, 0x0504_0001),
        (SdoAbortCode::UNSUPPORTED_ACCESS, 0x0601_0000),
        (SdoAbortCode::WRITE_ONLY, 0x0601_0001),
        (SdoAbortCode::READ_ONLY, 0x0601_0002),
        (SdoAbortCode::OBJECT_DOES_NOT_EXIST, 0x0602_0000),
        (SdoAbortCode::CANNOT_MAP_TO_PDO, 0x0604_0041),
        (SdoAbortCode::PDO_LENGTH_EXCEEDED, 0x0604_0042),
        (SdoAbortCode::TYPE_LENGTH_MISMATCH, 0x0607_0010),
        (SdoAbortCode::SUBINDEX_DOES_NOT_EXIST, 0x0609_0011),
        (SdoAbortCode::VALUE_RANGE_EXCEEDED, 0x0609_0030),
        (SdoAbortCode::GENERAL_ERROR, 0x0800_0000),
        (SdoAbortCode::CANNOT_TRANSFER, 0x0800_0020),
        (SdoAbortCode::CANNOT_TRANSFER_DEVICE_STATE, 0x0800_0022),
    ];
    for (code, raw) in named {
        assert_eq!(code.0, raw);
        assert_ne!(code.describe(), "unknown abort code", "{raw:#010X}");
    }
    let known = SdoAbortCode::KNOWN;
    assert_eq!(known.len(), 21);
    for (i, a) in known.iter().enumerate() {
        assert_ne!(a.describe(), "unknown abort code");
        assert!(!known[i + 1..].contains(a), "duplicate abort code {a}");
    }
    assert_eq!(
        SdoAbortCode::READ_ONLY.describe(),
        "attempt to write a read-only object"
    );
    assert_eq!(
        SdoAbortCode::OBJECT_DOES_NOT_EXIST.to_string(),
        "0x06020000 (object does not exist in the object dictionary)"
    );
    let unknown = SdoAbortCode(0x1234_ABCD);
    assert_eq!(unknown.describe(), "unknown abort code");
    assert_eq!(unknown.to_string(), "0x1234ABCD (unknown abort code)");
}

// ---------------------------------------------------------------- SdoData

#[test]
fn sdo_data_accessors() {
    let d = SdoData::from_i8(-3);
    assert_eq!((d.size_bytes(), d.as_bytes()), (1, &[0xFD][..]));
    assert_eq!((d.as_i8(), d.as_u8()), (Ok(-3), Ok(0xFD)));
    assert_eq!((d.to_i32(), d.to_u32()), (-3, 0xFD));
    assert_eq!(d.as_u16(), Err(wrong_len("expedited SDO data", 2, 1)));
    assert_eq!(d.as_i32(), Err(wrong_len("expedited SDO data", 4, 1)));

    let d = SdoData::from(-2i16);
    assert_eq!(
        (d.as_i16(), d.as_u16(), d.to_i32(), d.to_u32()),
        (Ok(-2), Ok(0xFFFE), -2, 0xFFFE)
    );
    assert_eq!(d.as_u8(), Err(wrong_len("expedited SDO data", 1, 2)));

    let d = SdoData::from(0x8000_0001u32);
    assert_eq!(
        (d.as_u32(), d.as_i32()),
        (Ok(0x8000_0001), Ok(i32::MIN + 1))
    );
    assert_eq!(d.to_i32(), i32::MIN + 1);
    assert_eq!(d.as_bytes(), &[0x01, 0x00, 0x00, 0x80]);

    let d = SdoData::from_le_bytes(&[0x00, 0x00, 0x80]).unwrap();
    assert_eq!(
        (d.size_bytes(), d.to_u32(), d.to_i32()),
        (3, 0x80_0000, -0x80_0000)
    );
    assert_eq!(SdoData::from(7u8), SdoData::from_u8(7));
    assert_eq!(SdoData::from(7i8), SdoData::from_u8(7));
    assert_eq!(SdoData::from(7i32), SdoData::from_u32(7));
    assert_ne!(
        SdoData::from_u8(7),
        SdoData::from_u16(7),
        "size is part of equality"
    );

    assert_eq!(
        SdoData::from_le_bytes(&[]),
        Err(wrong_len("expedited SDO data", 4, 0))
    );
    assert_eq!(
        SdoData::from_le_bytes(&[0; 5]),
        Err(wrong_len("expedited SDO data", 4, 5))
    );
}
