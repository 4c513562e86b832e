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

#[test]
fn cia402_masks_are_disjoint_and_total() {
    use Cia402State::*;
    for sw in 0..=u16::MAX {
        let matches = [
            (sw & 0x4F == 0x00, NotReadyToSwitchOn),
            (sw & 0x4F == 0x40, SwitchOnDisabled),
            (sw & 0x6F == 0x21, ReadyToSwitchOn),
            (sw & 0x6F == 0x23, SwitchedOn),
            (sw & 0x6F == 0x27, OperationEnabled),
            (sw & 0x6F == 0x07, QuickStopActive),
            (sw & 0x4F == 0x0F, FaultReactionActive),
            (sw & 0x4F == 0x08, Fault),
        ];
        let hits: Vec<Cia402State> = matches.iter().filter(|m| m.0).map(|m| m.1).collect();
        let expected = match hits.as_slice() {
            [] => Unknown(sw),
            [one] => *one,
            many => panic!("{sw:#06X} matches {many:?}"),
        };
        assert_eq!(Cia402State::from_statusword(sw), expected);
    }
}
