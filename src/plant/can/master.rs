//! The CANopen master's acyclic services: expedited SDO client, NMT, the bring-up of a
//! drive (boot-up, device type, mode, PDO mapping, heartbeats, NMT start) and the CiA 402
//! state machine driven over SDO (fault reset, enable, disable, quick stop).
//!
//! Every error names the node and, where there is one, the object. The cyclic part (SYNC,
//! PDOs, watchdogs) is in [`super::cycle`].

use super::bus::{BusError, CanBus};
use super::epos::{self, Object, describe_write};
use super::frame::{CanFrame, Nmt, NmtCommand, NmtState, NmtTarget, NodeId};
use super::pdo::{Cia402State, RpdoCommand, controlword};
use super::sdo::{SdoAbortCode, SdoData, SdoRequest, SdoResponse};
use super::settings::{BusSettings, JointSettings, Profile};
use std::time::{Duration, Instant};

/// Why the master could not bring up, enable or disable a drive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MasterError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(
        "node {node}: no answer to the SDO {action} of 0x{index:04X}:{sub:02X} ({name}) within {timeout_ms} ms; check that a drive with node id {node} is powered and on the bus"
    )]
    SdoTimeout {
        node: NodeId,
        action: &'static str,
        index: u16,
        sub: u8,
        name: &'static str,
        timeout_ms: f64,
    },
    #[error("node {node}: the drive refused the SDO {action} of {what}: abort {code}")]
    SdoAbort {
        node: NodeId,
        action: &'static str,
        what: String,
        code: SdoAbortCode,
    },
    #[error(
        "node {node}: no boot-up message (COB-ID 0x{cob:03X}) within {timeout_ms} ms of NMT reset communication; check that a drive with node id {node} is powered and on the bus at the same bit rate"
    )]
    NoBootUp {
        node: NodeId,
        cob: u16,
        timeout_ms: f64,
    },
    #[error(
        "node {node}: answered NMT reset communication with heartbeats in state {state:?} but no boot-up message; it did not reset (check for another master on the bus)"
    )]
    WrongBootState { node: NodeId, state: NmtState },
    #[error(
        "node {node}: device type 0x1000 = 0x{value:08X} is not a CiA 402 servo drive (expected 0x{expected:08X})"
    )]
    WrongDeviceType {
        node: NodeId,
        value: u32,
        expected: u32,
    },
    #[error(
        "node {node}: motor rated torque 0x6076 = {drive_mnm} mN·m, but the settings say {settings_mnm:.0} mN·m (rated_torque_nm); fix the settings so per-mille commands mean what they should"
    )]
    RatedTorqueMismatch {
        node: NodeId,
        drive_mnm: u32,
        settings_mnm: f64,
    },
    #[error(
        "node {node}: CiA 402 state {state:?} (statusword 0x{statusword:04X}) did not become {target:?} after controlword 0x{controlword:04X} within {timeout_ms} ms"
    )]
    StateTimeout {
        node: NodeId,
        state: Cia402State,
        statusword: u16,
        target: Cia402State,
        controlword: u16,
        timeout_ms: f64,
    },
    #[error(
        "node {node}: unexpected SDO answer to the {action} of 0x{index:04X}:{sub:02X} ({name})"
    )]
    SdoProtocol {
        node: NodeId,
        action: &'static str,
        index: u16,
        sub: u8,
        name: &'static str,
    },
}

/// Waits up to `timeout` for a frame `pick` accepts; other frames are passed to `other`.
fn wait_for<T>(
    bus: &mut dyn CanBus,
    timeout: Duration,
    mut pick: impl FnMut(&CanFrame) -> Option<T>,
) -> Result<Option<T>, BusError> {
    let deadline = Instant::now() + timeout;
    loop {
        let remaining = deadline.saturating_duration_since(Instant::now());
        match bus.recv_timeout(remaining)? {
            None => return Ok(None),
            Some(f) => {
                if let Some(t) = pick(&f) {
                    return Ok(Some(t));
                }
            }
        }
    }
}

fn sdo_exchange(
    bus: &mut dyn CanBus,
    node: NodeId,
    request: SdoRequest,
    timeout: Duration,
) -> Result<Option<SdoResponse>, BusError> {
    bus.send(&request.encode(node))?;
    let object = request.object();
    wait_for(bus, timeout, |f| match SdoResponse::decode(f) {
        Ok((n, r)) if n == node && r.object() == object => Some(r),
        _ => None,
    })
}

/// Reads an object by expedited SDO upload.
pub fn sdo_read(
    bus: &mut dyn CanBus,
    node: NodeId,
    object: Object,
    timeout: Duration,
) -> Result<SdoData, MasterError> {
    let request = SdoRequest::Upload {
        index: object.index,
        sub: object.sub,
    };
    let timeout_err = || MasterError::SdoTimeout {
        node,
        action: "read",
        index: object.index,
        sub: object.sub,
        name: object.name,
        timeout_ms: timeout.as_secs_f64() * 1e3,
    };
    match sdo_exchange(bus, node, request, timeout)?.ok_or_else(timeout_err)? {
        SdoResponse::UploadData { data, .. } => Ok(data),
        SdoResponse::Abort { code, .. } => Err(MasterError::SdoAbort {
            node,
            action: "read",
            what: format!(
                "0x{:04X}:{:02X} ({})",
                object.index, object.sub, object.name
            ),
            code,
        }),
        SdoResponse::DownloadAck { .. } => Err(MasterError::SdoProtocol {
            node,
            action: "read",
            index: object.index,
            sub: object.sub,
            name: object.name,
        }),
    }
}

/// Writes an object by expedited SDO download and waits for the acknowledgement.
pub fn sdo_write(
    bus: &mut dyn CanBus,
    node: NodeId,
    object: Object,
    data: SdoData,
    timeout: Duration,
) -> Result<(), MasterError> {
    let request = SdoRequest::Download {
        index: object.index,
        sub: object.sub,
        data,
    };
    let timeout_err = || MasterError::SdoTimeout {
        node,
        action: "write",
        index: object.index,
        sub: object.sub,
        name: object.name,
        timeout_ms: timeout.as_secs_f64() * 1e3,
    };
    match sdo_exchange(bus, node, request, timeout)?.ok_or_else(timeout_err)? {
        SdoResponse::DownloadAck { .. } => Ok(()),
        SdoResponse::Abort { code, .. } => Err(MasterError::SdoAbort {
            node,
            action: "write",
            what: describe_write(object, &data),
            code,
        }),
        SdoResponse::UploadData { .. } => Err(MasterError::SdoProtocol {
            node,
            action: "write",
            index: object.index,
            sub: object.sub,
            name: object.name,
        }),
    }
}

/// Sends an NMT command to one node.
pub fn nmt(bus: &mut dyn CanBus, node: NodeId, command: NmtCommand) -> Result<(), BusError> {
    bus.send(
        &Nmt {
            command,
            target: NmtTarget::Node(node),
        }
        .encode(),
    )
}

/// Resets the communication of every node and waits for each one's boot-up message.
pub fn reset_and_await_boot(
    bus: &mut dyn CanBus,
    nodes: &[NodeId],
    settings: &BusSettings,
) -> Result<(), MasterError> {
    if nodes.is_empty() {
        return Ok(());
    }
    // Frames queued from before the reset say nothing about the boot.
    while bus.recv_timeout(Duration::ZERO)?.is_some() {}
    for &node in nodes {
        nmt(bus, node, NmtCommand::ResetCommunication)?;
    }
    let mut booted = vec![false; nodes.len()];
    let mut other_state: Vec<Option<NmtState>> = vec![None; nodes.len()];
    let timeout = Duration::from_secs_f64(settings.boot_timeout_secs);
    let all_booted = wait_for(bus, timeout, |f| {
        if let Ok((n, state)) = NmtState::decode_heartbeat(f)
            && let Some(i) = nodes.iter().position(|&x| x == n)
        {
            if state == NmtState::BootUp {
                booted[i] = true;
            } else {
                other_state[i] = Some(state);
            }
        }
        booted.iter().all(|&b| b).then_some(())
    })?;
    if all_booted.is_some() {
        return Ok(());
    }
    // Not all booted, so some node has not: `None` cannot happen, and would mean "all".
    let Some((i, &node)) = nodes.iter().enumerate().find(|(i, _)| !booted[*i]) else {
        return Ok(());
    };
    Err(match other_state[i] {
        Some(state) => MasterError::WrongBootState { node, state },
        None => MasterError::NoBootUp {
            node,
            cob: 0x700 + u16::from(node.get()),
            timeout_ms: settings.boot_timeout_secs * 1e3,
        },
    })
}

/// Configures one booted, pre-operational drive for the cycle. It is started (NMT start)
/// by the caller once every drive is configured, so a failure starts none.
pub fn configure_drive(
    bus: &mut dyn CanBus,
    joint: &JointSettings,
    settings: &BusSettings,
) -> Result<(), MasterError> {
    let node = joint.node;
    let timeout = Duration::from_secs_f64(settings.sdo_timeout_secs);
    let device_type = sdo_read(bus, node, epos::DEVICE_TYPE, timeout)?.to_u32();
    if device_type & 0xFFFF != epos::DEVICE_TYPE_CIA402 & 0xFFFF {
        return Err(MasterError::WrongDeviceType {
            node,
            value: device_type,
            expected: epos::DEVICE_TYPE_CIA402,
        });
    }
    if joint.profile == Profile::Epos4 {
        let drive_mnm = sdo_read(bus, node, epos::RATED_TORQUE, timeout)?.to_u32();
        let settings_mnm = joint.rated_torque_nm * 1e3;
        if (f64::from(drive_mnm) - settings_mnm).abs() > 0.01 * settings_mnm + 0.5 {
            return Err(MasterError::RatedTorqueMismatch {
                node,
                drive_mnm,
                settings_mnm,
            });
        }
    }
    for write in epos::configuration_writes(joint, settings) {
        sdo_write(bus, node, write.object, write.data, timeout)?;
    }
    Ok(())
}

/// The drive's CiA 402 state, read by SDO.
pub fn read_state(
    bus: &mut dyn CanBus,
    node: NodeId,
    timeout: Duration,
) -> Result<(Cia402State, u16), MasterError> {
    let sw = sdo_read(bus, node, epos::STATUSWORD, timeout)?.to_u32() as u16;
    Ok((Cia402State::from_statusword(sw), sw))
}

/// Writes a controlword and polls the statusword until the state is `target`.
fn transition(
    bus: &mut dyn CanBus,
    node: NodeId,
    cw: u16,
    target: Cia402State,
    settings: &BusSettings,
) -> Result<(), MasterError> {
    let timeout = Duration::from_secs_f64(settings.sdo_timeout_secs);
    sdo_write(bus, node, epos::CONTROLWORD, SdoData::from_u16(cw), timeout)?;
    // A real drive takes a few ms per transition; poll for up to 10 SDO timeouts.
    let deadline = Instant::now() + timeout * 10;
    loop {
        let (state, statusword) = read_state(bus, node, timeout)?;
        if state == target {
            return Ok(());
        }
        if Instant::now() >= deadline {
            return Err(MasterError::StateTimeout {
                node,
                state,
                statusword,
                target,
                controlword: cw,
                timeout_ms: timeout.as_secs_f64() * 1e4,
            });
        }
    }
}

/// Fault reset if needed, zero command, then shutdown → switch on → enable operation.
pub fn enable(
    bus: &mut dyn CanBus,
    joint: &JointSettings,
    settings: &BusSettings,
) -> Result<(), MasterError> {
    let node = joint.node;
    let timeout = Duration::from_secs_f64(settings.sdo_timeout_secs);
    let (state, _) = read_state(bus, node, timeout)?;
    if matches!(state, Cia402State::Fault | Cia402State::FaultReactionActive) {
        // Fault reset acts on a rising edge of bit 7.
        let cw = epos::CONTROLWORD;
        sdo_write(bus, node, cw, SdoData::from_u16(0), timeout)?;
        transition(
            bus,
            node,
            controlword::FAULT_RESET,
            Cia402State::SwitchOnDisabled,
            settings,
        )?;
    }
    if state == Cia402State::QuickStopActive {
        transition(
            bus,
            node,
            controlword::DISABLE_VOLTAGE,
            Cia402State::SwitchOnDisabled,
            settings,
        )?;
    }
    let command = epos::command_object(joint.profile);
    sdo_write(bus, node, command, SdoData::from_i16(0), timeout)?;
    let (state, _) = read_state(bus, node, timeout)?;
    if state == Cia402State::OperationEnabled {
        return Ok(());
    }
    if state != Cia402State::SwitchedOn {
        transition(
            bus,
            node,
            controlword::SHUTDOWN,
            Cia402State::ReadyToSwitchOn,
            settings,
        )?;
        transition(
            bus,
            node,
            controlword::SWITCH_ON,
            Cia402State::SwitchedOn,
            settings,
        )?;
    }
    transition(
        bus,
        node,
        controlword::ENABLE_OPERATION,
        Cia402State::OperationEnabled,
        settings,
    )
}

/// Zero command, then disable operation (→ switched on: no torque, ready to re-enable).
pub fn disable(
    bus: &mut dyn CanBus,
    joint: &JointSettings,
    settings: &BusSettings,
) -> Result<(), MasterError> {
    let node = joint.node;
    let timeout = Duration::from_secs_f64(settings.sdo_timeout_secs);
    let command = epos::command_object(joint.profile);
    sdo_write(bus, node, command, SdoData::from_i16(0), timeout)?;
    let (state, _) = read_state(bus, node, timeout)?;
    match state {
        Cia402State::OperationEnabled => {
            // Disable operation is controlword 0x07, the same bits as switch on.
            transition(
                bus,
                node,
                controlword::SWITCH_ON,
                Cia402State::SwitchedOn,
                settings,
            )
        }
        // After a quick stop: disable voltage (transition 12).
        Cia402State::QuickStopActive => transition(
            bus,
            node,
            controlword::DISABLE_VOLTAGE,
            Cia402State::SwitchOnDisabled,
            settings,
        ),
        _ => Ok(()),
    }
}

/// Quick stop now, without waiting: RPDO1 with the quick-stop controlword and zero command
/// (taken at the next SYNC) and the same controlword by SDO (taken at once). Errors are
/// returned for counting; the caller must not wait on them.
pub fn quick_stop_now(bus: &mut dyn CanBus, node: NodeId) -> Result<(), BusError> {
    let rpdo = RpdoCommand {
        controlword: controlword::QUICK_STOP,
        command: 0,
    };
    let r1 = bus.send(&rpdo.encode(node));
    let sdo = SdoRequest::Download {
        index: epos::CONTROLWORD.index,
        sub: 0,
        data: SdoData::from_u16(controlword::QUICK_STOP),
    };
    let r2 = bus.send(&sdo.encode(node));
    r1.and(r2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_node_and_object() {
        let node = NodeId::new(2).unwrap();
        let e = MasterError::SdoAbort {
            node,
            action: "write",
            what: describe_write(epos::MODES_OF_OPERATION, &SdoData::from_i8(-3)),
            code: SdoAbortCode::CANNOT_TRANSFER_DEVICE_STATE,
        };
        let text = e.to_string();
        assert!(text.starts_with("node 2: "), "{text}");
        assert!(
            text.contains("0x6060:00 (modes of operation) = -3"),
            "{text}"
        );
        assert!(text.contains("0x08000022"), "{text}");
    }
}
