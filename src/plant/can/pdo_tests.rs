//! Tests for `pdo.rs`: golden RPDO1/TPDO1 frames and the CiA 402 words.

use super::*;
use crate::plant::can::frame::wrong_len;
use crate::plant::can::test_support::*;

// ---------------------------------------------------------------- PDOs

#[test]
fn rpdo1_golden_and_errors() {
    let cmd = RpdoCommand {
        controlword: controlword::ENABLE_OPERATION,
        command: -1000,
    };
    let f = frame(0x201, &[0x0F, 0x00, 0x18, 0xFC]);
    assert_eq!(cmd.encode(node(1)), f);
    assert_eq!(RpdoCommand::decode(&f), Ok((node(1), cmd)));

    assert_eq!(
        RpdoCommand::decode(&frame(0x201, &[0x0F, 0, 0x18])),
        Err(wrong_len("RPDO1", 4, 3))
    );
    assert_eq!(
        RpdoCommand::decode(&frame(0x201, &[0; 8])),
        Err(wrong_len("RPDO1", 4, 8))
    );
    let err = FrameError::WrongCobId {
        what: "RPDO1",
        id: 0x301,
    };
    assert_eq!(RpdoCommand::decode(&frame(0x301, &[0; 4])), Err(err));
}

#[test]
fn tpdo1_golden_and_errors() {
    let fb = TpdoFeedback {
        statusword: 0x0237,
        position_counts: 123_456,
        effort_actual: 300,
    };
    let f = frame(0x181, &[0x37, 0x02, 0x40, 0xE2, 0x01, 0x00, 0x2C, 0x01]);
    assert_eq!(fb.encode(node(1)), f);
    assert_eq!(TpdoFeedback::decode(&f), Ok((node(1), fb)));

    let fb = TpdoFeedback {
        statusword: 0x0008,
        position_counts: -2,
        effort_actual: -1,
    };
    let f = frame(0x1FF, &[0x08, 0x00, 0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]);
    assert_eq!(fb.encode(node(127)), f);
    assert_eq!(TpdoFeedback::decode(&f), Ok((node(127), fb)));

    assert_eq!(
        TpdoFeedback::decode(&frame(0x181, &[0; 7])),
        Err(wrong_len("TPDO1", 8, 7))
    );
    assert_eq!(
        TpdoFeedback::decode(&frame(0x181, &[0; 4])),
        Err(wrong_len("TPDO1", 8, 4))
    );
    let err = FrameError::WrongCobId {
        what: "TPDO1",
        id: 0x281,
    };
    assert_eq!(TpdoFeedback::decode(&frame(0x281, &[0; 8])), Err(err));
}

// ---------------------------------------------------------------- CiA 402

#[test]
fn controlword_constants() {
    use controlword::*;
    let values = [
        DISABLE_VOLTAGE,
        QUICK_STOP,
        SHUTDOWN,
        SWITCH_ON,
        ENABLE_OPERATION,
        FAULT_RESET,
    ];
    assert_eq!(values, [0x00, 0x02, 0x06, 0x07, 0x0F, 0x80]);
}

#[test]
fn cia402_state_golden() {
    use Cia402State::*;
    // Typical EPOS statuswords (bit 4 voltage enabled, bit 9 remote, bit 10 target reached).
    let table = [
        (0x0000, NotReadyToSwitchOn),
        (0x0100, NotReadyToSwitchOn),
        (0x0240, SwitchOnDisabled),
        (0x0250, SwitchOnDisabled),
        (0x0221, ReadyToSwitchOn),
        (0x0231, ReadyToSwitchOn),
        (0x0233, SwitchedOn),
        (0x0237, OperationEnabled),
        (0x0437, OperationEnabled),
        (0x0217, QuickStopActive),
        (0x021F, FaultReactionActive),
        (0x0208, Fault),
        (0x0218, Fault),
        (0x0001, Unknown(0x0001)),
        (0x0061, Unknown(0x0061)),
    ];
    for (sw, state) in table {
        assert_eq!(Cia402State::from_statusword(sw), state, "{sw:#06X}");
    }
    let states = [
        NotReadyToSwitchOn,
        SwitchOnDisabled,
        ReadyToSwitchOn,
        SwitchedOn,
        OperationEnabled,
        QuickStopActive,
        FaultReactionActive,
        Fault,
    ];
    for state in states {
        assert_eq!(Cia402State::from_statusword(state.statusword()), state);
    }
    assert_eq!(Unknown(0x0061).statusword(), 0x0061);
}

/// The state patterns of SPEC §8 (and CiA 402 for the two states it leaves out):
/// `statusword & mask == value`.
const SPEC_PATTERNS: [(Cia402State, u16, u16); 8] = [
    (Cia402State::NotReadyToSwitchOn, 0x4F, 0x00),
    (Cia402State::SwitchOnDisabled, 0x4F, 0x40),
    (Cia402State::ReadyToSwitchOn, 0x6F, 0x21),
    (Cia402State::SwitchedOn, 0x6F, 0x23),
    (Cia402State::OperationEnabled, 0x6F, 0x27),
    (Cia402State::QuickStopActive, 0x6F, 0x07),
    (Cia402State::FaultReactionActive, 0x4F, 0x0F),
    (Cia402State::Fault, 0x4F, 0x08),
];

#[test]
fn cia402_masks_are_disjoint_and_total() {
    // What the codec decodes each of the 65536 statuswords to.
    let mut decoded_count = std::collections::HashMap::new();
    for sw in 0..=u16::MAX {
        let state = Cia402State::from_statusword(sw);
        let matching: Vec<Cia402State> = SPEC_PATTERNS
            .iter()
            .filter(|(_, mask, value)| sw & mask == *value)
            .map(|(s, _, _)| *s)
            .collect();
        match state {
            // Unknown only where no pattern applies, and it carries the word back.
            Cia402State::Unknown(w) => {
                assert_eq!(w, sw, "Unknown carries its statusword");
                assert!(
                    matching.is_empty(),
                    "{sw:#06X} decoded as Unknown but matches {matching:?}"
                );
                *decoded_count.entry(None).or_insert(0u32) += 1;
            }
            // A state only where its own pattern applies, and no other pattern does.
            s => {
                assert_eq!(
                    matching,
                    vec![s],
                    "{sw:#06X} decoded as {s:?}; the spec patterns it matches: {matching:?}"
                );
                *decoded_count.entry(Some(s)).or_insert(0u32) += 1;
            }
        }
        // Only the state bits (0..3, 5, 6) decide the state.
        let state_bits = sw & 0x6F;
        match (state, Cia402State::from_statusword(state_bits)) {
            (Cia402State::Unknown(_), Cia402State::Unknown(_)) => {}
            (a, b) => assert_eq!(a, b, "{sw:#06X} vs its state bits {state_bits:#06X}"),
        }
    }
    // The codec's output partitions the words exactly as the masks say: a pattern of
    // b mask bits covers 2^(16 − b) words, and together the patterns cover the rest.
    let mut covered = 0u32;
    for (state, mask, _) in SPEC_PATTERNS {
        let want = 1u32 << (16 - mask.count_ones());
        let got = decoded_count.get(&Some(state)).copied().unwrap_or(0);
        assert_eq!(got, want, "{state:?}: {got} statuswords decode to it");
        covered += got;
    }
    assert_eq!(
        decoded_count.get(&None).copied().unwrap_or(0),
        65536 - covered,
        "Unknown covers exactly the words no pattern matches"
    );
}
