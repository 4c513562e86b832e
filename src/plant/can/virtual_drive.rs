//! A virtual EPOS drive: the object-dictionary subset of [`super::epos`], an expedited SDO
//! server, NMT, the CiA 402 state machine, heartbeats (producer and consumer), EMCY, the
//! project's RPDO1/TPDO1 and fault injection ([`DriveFaults`]).
//!
//! It does not own the arm: [`super::virtual_bench`] integrates the shared simulated arm
//! and asks each drive for its joint torque ([`VirtualDrive::tau_nm`]) and hands it the
//! joint angle at each SYNC ([`VirtualDrive::on_sync`]). Pure apart from its seeded
//! generator: no clocks (the bench sets the time) and no I/O (frames go to `out`).

use super::epos::{self, OBJECTS, Object};
use super::frame::{CanFrame, Emcy, Nmt, NmtCommand, NmtState, NmtTarget, NodeId};
use super::pdo::{Cia402State, RpdoCommand, TpdoFeedback};
use super::sdo::{SdoAbortCode, SdoData, SdoRequest, SdoResponse};
use super::settings::JointSettings;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// EMCY error code sent when the master's heartbeat is lost (CiA 301 0x8130).
pub const EMCY_HEARTBEAT_LOST: u16 = 0x8130;
/// The EMCY error code an injected EMCY uses unless told otherwise (0x4210, excess
/// temperature of the device).
pub const EMCY_DEFAULT_INJECTED: u16 = 0x4210;

/// Faults to inject. Times are seconds of SYNC time (SYNCs seen × period).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DriveFaults {
    /// Fraction of TPDOs silently not sent, 0..=1 (seeded, so runs repeat).
    pub drop_tpdo_fraction: f64,
    /// Send every TPDO this late. In the synchronous in-memory bench any delay holds the
    /// TPDO until the next frame the drive sees (past the master's deadline).
    pub delay_tpdo_ms: f64,
    /// Send an EMCY and go to Fault at this time.
    pub emcy_at_secs: Option<f64>,
    pub emcy_code: Option<u16>,
    /// Stop producing heartbeats at this time.
    pub stop_heartbeat_at_secs: Option<f64>,
    /// Freeze the encoder at its value at this time.
    pub freeze_encoder_at_secs: Option<f64>,
    /// Refuse SDO writes to this object index (abort 0x08000022).
    pub reject_sdo_write_index: Option<u16>,
    /// Do not reset on NMT reset: answer with a heartbeat of the current state instead
    /// of the boot-up message.
    pub ignore_reset: bool,
}

/// A drive that does not match the master's settings, to rehearse the configuration
/// mistakes the sim twin must catch. Not a fault: the drive works, only wrongly scaled or
/// signed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveMismatch {
    /// The joint torque delivered per commanded torque (a mis-set torque constant): 1 is
    /// a matched drive.
    pub torque_scale: f64,
    /// The joint's direction inverted on the drive side (its encoder counts and its
    /// torque), as a motor and encoder mounted the other way round, or a wrong
    /// `direction` in the master's settings.
    pub direction_flipped: bool,
}

impl Default for DriveMismatch {
    /// A matched drive.
    fn default() -> Self {
        Self {
            torque_scale: 1.0,
            direction_flipped: false,
        }
    }
}

impl DriveMismatch {
    /// Whether the drive matches the master's settings.
    pub fn is_matched(&self) -> bool {
        *self == Self::default()
    }

    /// +1, or −1 when the direction is flipped.
    pub fn sign(&self) -> f64 {
        if self.direction_flipped { -1.0 } else { 1.0 }
    }
}

/// One virtual drive.
#[derive(Debug, Clone)]
pub struct VirtualDrive {
    joint: JointSettings,
    period_secs: f64,
    faults: DriveFaults,
    mismatch: DriveMismatch,
    rng: ChaCha8Rng,
    nmt: NmtState,
    state: Cia402State,
    last_controlword: u16,
    /// Object values (zero-extended), parallel to [`OBJECTS`].
    values: Vec<u32>,
    syncs: u64,
    now_ms: f64,
    last_heartbeat_ms: f64,
    /// When the master's heartbeat was last seen; monitoring starts at the first one.
    master_seen_ms: Option<f64>,
    heartbeat_stopped: bool,
    emcy_sent: bool,
    frozen_counts: Option<i32>,
    position_counts: i32,
    /// The command the motor acts on. With a synchronous RPDO (transmission type 1–240,
    /// what the master configures) the drive takes the received command at the next SYNC,
    /// as CiA 301 specifies; so a torque sent after SYNC k acts from SYNC k + 1.
    actuated_command: i16,
    /// A TPDO held back by the delay fault.
    held_tpdo: Option<CanFrame>,
    /// Frames the drive could not decode (counted, never a panic).
    pub garbled_frames: u64,
}

fn default_value(o: Object, joint: &JointSettings) -> u32 {
    let node = u32::from(joint.node.get());
    match (o.index, o.sub) {
        (0x1000, 0) => epos::DEVICE_TYPE_CIA402,
        (0x1400, 1) => 0x200 + node,
        (0x1400, 2) | (0x1800, 2) => 255,
        (0x1800, 1) => epos::PDO_DISABLED | (0x180 + node),
        (0x1801, 1) => epos::PDO_DISABLED | (0x280 + node),
        (0x1802, 1) => epos::PDO_DISABLED | (0x380 + node),
        (0x1803, 1) => epos::PDO_DISABLED | (0x480 + node),
        (0x6076, 0) => (joint.rated_torque_nm * 1e3).round() as u32,
        _ => 0,
    }
}

impl VirtualDrive {
    pub fn new(joint: JointSettings, period_secs: f64, faults: DriveFaults, seed: u64) -> Self {
        let values = OBJECTS.iter().map(|&o| default_value(o, &joint)).collect();
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed ^ u64::from(joint.node.get())),
            joint,
            period_secs,
            faults,
            mismatch: DriveMismatch::default(),
            nmt: NmtState::BootUp,
            state: Cia402State::SwitchOnDisabled,
            last_controlword: 0,
            values,
            syncs: 0,
            now_ms: 0.0,
            last_heartbeat_ms: 0.0,
            master_seen_ms: None,
            heartbeat_stopped: false,
            emcy_sent: false,
            frozen_counts: None,
            position_counts: 0,
            actuated_command: 0,
            held_tpdo: None,
            garbled_frames: 0,
        }
    }

    pub fn node(&self) -> NodeId {
        self.joint.node
    }
    pub fn joint(&self) -> &JointSettings {
        &self.joint
    }
    pub fn state(&self) -> Cia402State {
        self.state
    }
    pub fn nmt_state(&self) -> NmtState {
        self.nmt
    }
    pub fn faults_mut(&mut self) -> &mut DriveFaults {
        &mut self.faults
    }

    /// The drive with a deliberate mismatch (torque scale, direction) against the master.
    pub fn with_mismatch(mut self, mismatch: DriveMismatch) -> Self {
        self.mismatch = mismatch;
        self
    }

    pub fn mismatch(&self) -> DriveMismatch {
        self.mismatch
    }

    fn slot(o: Object) -> Option<usize> {
        OBJECTS
            .iter()
            .position(|x| x.index == o.index && x.sub == o.sub)
    }
    fn get(&self, o: Object) -> u32 {
        Self::slot(o)
            .and_then(|i| self.values.get(i).copied())
            .unwrap_or(0)
    }
    fn set(&mut self, o: Object, v: u32) {
        if let Some(slot) = Self::slot(o).and_then(|i| self.values.get_mut(i)) {
            *slot = v;
        }
    }

    /// The command in the drive's unit, as the last RPDO or SDO write left it.
    pub fn command(&self) -> i16 {
        self.get(epos::command_object(self.joint.profile)) as u16 as i16
    }

    /// Whether RPDO1 is synchronous (transmission type 1–240): its data act at the next
    /// SYNC. Asynchronous (254, 255) data act on reception.
    fn rpdo_is_synchronous(&self) -> bool {
        (1..=240).contains(&self.get(epos::RPDO1_TRANSMISSION))
    }

    /// The command the motor acts on now, in the drive's unit: the one taken at the last
    /// SYNC with a synchronous RPDO, else the last one received.
    pub fn actuated_command(&self) -> i16 {
        if self.rpdo_is_synchronous() {
            self.actuated_command
        } else {
            self.command()
        }
    }

    /// Whether this drive's motor is producing torque.
    pub fn enabled(&self) -> bool {
        self.state == Cia402State::OperationEnabled
            && self.get(epos::MODES_OF_OPERATION) as u8 as i8
                == self.joint.profile.mode_of_operation()
    }

    /// The joint torque the motor produces now: zero unless operation is enabled in the
    /// profile's mode. Quick stop and fault give zero torque. A [`DriveMismatch`] scales
    /// and signs it.
    pub fn tau_nm(&self) -> f64 {
        if self.enabled() {
            self.mismatch.sign()
                * self.mismatch.torque_scale
                * self.joint.tau_nm(self.actuated_command())
        } else {
            0.0
        }
    }

    /// Sets the drive's clock (ms) for heartbeats; the bench calls this.
    pub fn set_now_ms(&mut self, now_ms: f64) {
        self.now_ms = now_ms;
    }

    fn sync_time_secs(&self) -> f64 {
        self.syncs as f64 * self.period_secs
    }

    /// Power-on: the boot-up message; NMT pre-operational.
    pub fn power_on(&mut self, out: &mut Vec<CanFrame>) {
        self.reset_communication();
        out.push(NmtState::BootUp.encode_heartbeat(self.joint.node));
        self.nmt = NmtState::PreOperational;
    }

    fn reset_communication(&mut self) {
        for (i, o) in OBJECTS.iter().enumerate() {
            if o.index < 0x2000
                && let Some(v) = self.values.get_mut(i)
            {
                *v = default_value(*o, &self.joint);
            }
        }
        self.master_seen_ms = None;
        self.last_heartbeat_ms = self.now_ms;
    }

    fn enter_fault(&mut self, code: u16, out: &mut Vec<CanFrame>) {
        self.state = Cia402State::Fault;
        self.set(epos::ERROR_REGISTER, 0x01);
        let emcy = Emcy {
            error_code: code,
            error_register: 0x01,
            manufacturer_specific: [0; 5],
        };
        out.push(emcy.encode(self.joint.node));
    }

    /// Handles any frame but SYNC (the bench calls [`Self::on_sync`] for that).
    pub fn handle(&mut self, frame: &CanFrame, release_held: bool, out: &mut Vec<CanFrame>) {
        if release_held && let Some(f) = self.held_tpdo.take() {
            out.push(f);
        }
        let node = self.joint.node;
        match super::frame::classify(frame.id) {
            super::frame::CobKind::Nmt => match Nmt::decode(frame) {
                Ok(nmt) if nmt.target == NmtTarget::All || nmt.target == NmtTarget::Node(node) => {
                    self.on_nmt(nmt.command, out)
                }
                Ok(_) => {}
                Err(_) => self.garbled_frames += 1,
            },
            super::frame::CobKind::SdoRx(n) if n == node => match SdoRequest::decode(frame) {
                Ok((_, req)) => {
                    let resp = self.serve_sdo(req, out);
                    if let Some(r) = resp {
                        out.push(r.encode(node));
                    }
                }
                Err(_) => {
                    self.garbled_frames += 1;
                    let (index, sub) = (
                        u16::from_le_bytes([frame.data[1], frame.data[2]]),
                        frame.data[3],
                    );
                    let code = SdoAbortCode::COMMAND_SPECIFIER_INVALID;
                    out.push(SdoResponse::Abort { index, sub, code }.encode(node));
                }
            },
            super::frame::CobKind::Rpdo(1, n) if n == node => match RpdoCommand::decode(frame) {
                Ok((_, rpdo)) => self.on_rpdo(rpdo, out),
                Err(_) => self.garbled_frames += 1,
            },
            super::frame::CobKind::Heartbeat(n) => {
                let consumer = self.get(epos::CONSUMER_HEARTBEAT);
                if consumer != 0 && u32::from(n.get()) == consumer >> 16 {
                    self.master_seen_ms = Some(self.now_ms);
                }
            }
            _ => {}
        }
    }

    fn on_nmt(&mut self, command: NmtCommand, out: &mut Vec<CanFrame>) {
        match command {
            NmtCommand::ResetCommunication | NmtCommand::ResetNode => {
                if self.faults.ignore_reset {
                    out.push(self.nmt.encode_heartbeat(self.joint.node));
                    return;
                }
                if command == NmtCommand::ResetNode {
                    self.values = OBJECTS
                        .iter()
                        .map(|&o| default_value(o, &self.joint))
                        .collect();
                    self.state = Cia402State::SwitchOnDisabled;
                }
                self.reset_communication();
                out.push(NmtState::BootUp.encode_heartbeat(self.joint.node));
                self.nmt = NmtState::PreOperational;
            }
            NmtCommand::Start => self.nmt = NmtState::Operational,
            NmtCommand::Stop => self.nmt = NmtState::Stopped,
            NmtCommand::PreOperational => self.nmt = NmtState::PreOperational,
        }
    }

    fn serve_sdo(&mut self, req: SdoRequest, out: &mut Vec<CanFrame>) -> Option<SdoResponse> {
        if self.nmt == NmtState::Stopped {
            return None;
        }
        let (index, sub) = req.object();
        let abort = |code| Some(SdoResponse::Abort { index, sub, code });
        let found = OBJECTS
            .iter()
            .copied()
            .find(|o| o.index == index && o.sub == sub);
        let Some(o) = found else {
            return if OBJECTS.iter().any(|o| o.index == index) {
                abort(SdoAbortCode::SUBINDEX_DOES_NOT_EXIST)
            } else {
                abort(SdoAbortCode::OBJECT_DOES_NOT_EXIST)
            };
        };
        match req {
            SdoRequest::Upload { .. } => {
                let v = self.read_object(o);
                let bytes = v.to_le_bytes();
                let data = SdoData::from_le_bytes(&bytes[..usize::from(o.size_bytes)]).ok()?;
                Some(SdoResponse::UploadData { index, sub, data })
            }
            SdoRequest::Download { data, .. } => {
                if self.faults.reject_sdo_write_index == Some(index) {
                    return abort(SdoAbortCode::CANNOT_TRANSFER_DEVICE_STATE);
                }
                if !o.writable {
                    return abort(SdoAbortCode::READ_ONLY);
                }
                if data.size_bytes() != usize::from(o.size_bytes) {
                    return abort(SdoAbortCode::TYPE_LENGTH_MISMATCH);
                }
                let v = data.to_u32();
                if o == epos::CONTROLWORD {
                    self.on_controlword(v as u16, out);
                } else {
                    self.set(o, v);
                }
                Some(SdoResponse::DownloadAck { index, sub })
            }
            SdoRequest::Abort { .. } => None,
        }
    }

    fn read_object(&self, o: Object) -> u32 {
        match (o.index, o.sub) {
            (0x6041, 0) => u32::from(self.statusword()),
            (0x6061, 0) => self.get(epos::MODES_OF_OPERATION),
            (0x6064, 0) => self.reported_counts() as u32,
            (0x6077, 0) | (0x6078, 0) => u32::from(self.effort() as u16),
            _ => self.get(o),
        }
    }

    fn statusword(&self) -> u16 {
        // Bit 4 (voltage enabled) while powered, bit 9 (remote) always.
        let mut sw = self.state.statusword() | 0x0200;
        if matches!(
            self.state,
            Cia402State::SwitchedOn | Cia402State::OperationEnabled | Cia402State::QuickStopActive
        ) {
            sw |= 0x0010;
        }
        // Quick stop bit 5 is set when quick stop is not active (CiA 402).
        if matches!(
            self.state,
            Cia402State::ReadyToSwitchOn | Cia402State::SwitchedOn | Cia402State::OperationEnabled
        ) {
            sw |= 0x0020;
        }
        sw
    }

    fn effort(&self) -> i16 {
        if self.enabled() { self.command() } else { 0 }
    }

    fn reported_counts(&self) -> i32 {
        self.frozen_counts.unwrap_or(self.position_counts)
    }

    fn on_rpdo(&mut self, rpdo: RpdoCommand, out: &mut Vec<CanFrame>) {
        let mapped = self.get(epos::RPDO1_MAP_COUNT) == 2
            && self.get(epos::RPDO1_MAP_1) == epos::mapping_entry(epos::CONTROLWORD)
            && self.get(epos::RPDO1_MAP_2)
                == epos::mapping_entry(epos::command_object(self.joint.profile))
            && self.get(epos::RPDO1_COB_ID) & epos::PDO_DISABLED == 0;
        if self.nmt != NmtState::Operational || !mapped {
            return;
        }
        self.set(
            epos::command_object(self.joint.profile),
            u32::from(rpdo.command as u16),
        );
        self.on_controlword(rpdo.controlword, out);
    }

    /// The CiA 402 power state machine (transitions 2–12, 15, 16 off; quick stop ends in
    /// switch-on disabled at the next SYNC).
    fn on_controlword(&mut self, cw: u16, _out: &mut Vec<CanFrame>) {
        use Cia402State::*;
        let rising_reset = cw & 0x80 != 0 && self.last_controlword & 0x80 == 0;
        self.last_controlword = cw;
        self.set(epos::CONTROLWORD, u32::from(cw));
        let next = match self.state {
            Fault if rising_reset => SwitchOnDisabled,
            Fault | FaultReactionActive | NotReadyToSwitchOn | Unknown(_) => self.state,
            s if cw & 0x80 != 0 => s,
            // Disable voltage (bit 1 clear); enable operation does not leave quick stop.
            _ if cw & 0x02 == 0 => SwitchOnDisabled,
            QuickStopActive => self.state,
            // Quick stop (bit 1 set, bit 2 clear).
            OperationEnabled if cw & 0x06 == 0x02 => QuickStopActive,
            _ if cw & 0x06 == 0x02 => SwitchOnDisabled,
            // Shutdown.
            SwitchOnDisabled | SwitchedOn | OperationEnabled if cw & 0x0F == 0x06 => {
                ReadyToSwitchOn
            }
            // Switch on / disable operation.
            ReadyToSwitchOn | OperationEnabled if cw & 0x0F == 0x07 => SwitchedOn,
            // Enable operation.
            SwitchedOn if cw & 0x0F == 0x0F => OperationEnabled,
            s => s,
        };
        if next == OperationEnabled && self.state != OperationEnabled {
            // Enabling starts from zero command; the next RPDO sets it.
            self.set(epos::command_object(self.joint.profile), 0);
        }
        self.state = next;
    }

    /// At each SYNC: the command received since the last one is taken (a synchronous
    /// RPDO), time-triggered faults, then TPDO1 with the encoder count of `q_rad`
    /// (quantised as an incremental encoder: the count below).
    pub fn on_sync(&mut self, q_rad: f64, out: &mut Vec<CanFrame>) {
        self.actuated_command = self.command();
        self.syncs += 1;
        let t = self.sync_time_secs();
        if self.state == Cia402State::QuickStopActive {
            // The quick stop has completed (zero torque): switch-on disabled.
            self.state = Cia402State::SwitchOnDisabled;
        }
        self.position_counts = self.joint.counts(self.mismatch.sign() * q_rad);
        if let Some(at) = self.faults.freeze_encoder_at_secs
            && t >= at
            && self.frozen_counts.is_none()
        {
            self.frozen_counts = Some(self.position_counts);
        }
        if let Some(at) = self.faults.emcy_at_secs
            && t >= at
            && !self.emcy_sent
        {
            self.emcy_sent = true;
            let code = self.faults.emcy_code.unwrap_or(EMCY_DEFAULT_INJECTED);
            self.enter_fault(code, out);
        }
        if let Some(at) = self.faults.stop_heartbeat_at_secs {
            self.heartbeat_stopped = t >= at;
        }
        let mapped = self.get(epos::TPDO1_MAP_COUNT) == 3
            && self.get(epos::TPDO1_COB_ID) & epos::PDO_DISABLED == 0
            && self.get(epos::TPDO1_MAP_3)
                == epos::mapping_entry(epos::effort_object(self.joint.profile));
        if self.nmt != NmtState::Operational || !mapped {
            return;
        }
        if self.faults.drop_tpdo_fraction > 0.0
            && self
                .rng
                .random_bool(self.faults.drop_tpdo_fraction.clamp(0.0, 1.0))
        {
            return;
        }
        let tpdo = TpdoFeedback {
            statusword: self.statusword(),
            position_counts: self.reported_counts(),
            effort_actual: self.effort(),
        }
        .encode(self.joint.node);
        if self.faults.delay_tpdo_ms > 0.0 {
            self.held_tpdo = Some(tpdo);
        } else {
            out.push(tpdo);
        }
    }

    /// A TPDO the delay fault is holding, for a runner that delays in real time.
    pub fn take_held_tpdo(&mut self) -> Option<CanFrame> {
        self.held_tpdo.take()
    }

    /// Heartbeat production and the consumer check, at the drive's current clock.
    pub fn poll(&mut self, out: &mut Vec<CanFrame>) {
        let producer_ms = f64::from(self.get(epos::PRODUCER_HEARTBEAT) as u16);
        if producer_ms > 0.0
            && !self.heartbeat_stopped
            && self.nmt != NmtState::BootUp
            && self.now_ms - self.last_heartbeat_ms >= producer_ms - 1e-9
        {
            self.last_heartbeat_ms = self.now_ms;
            out.push(self.nmt.encode_heartbeat(self.joint.node));
        }
        let consumer = self.get(epos::CONSUMER_HEARTBEAT);
        let consumer_ms = f64::from(consumer & 0xFFFF);
        if let Some(seen) = self.master_seen_ms
            && consumer_ms > 0.0
            && self.now_ms - seen > consumer_ms
            && !matches!(self.state, Cia402State::Fault)
        {
            self.master_seen_ms = None;
            if matches!(
                self.state,
                Cia402State::OperationEnabled | Cia402State::QuickStopActive
            ) {
                self.enter_fault(EMCY_HEARTBEAT_LOST, out);
            }
        }
    }
}

#[cfg(test)]
#[path = "virtual_drive_tests.rs"]
mod tests;
