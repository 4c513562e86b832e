//! CAN bus and per-joint drive settings: the raw serde structs of a `[can]` section
//! (`deny_unknown_fields`), their `validate()` into typed settings with errors naming the
//! field and its allowed range, and the unit conversions a joint needs (counts ↔ rad,
//! joint torque ↔ drive command).
//!
//! Pure: no I/O. The master, the plant and the virtual drive all use the typed form.

use super::frame::NodeId;
use crate::scenario::twin_settings::{TwinError, TwinMasses, TwinSettings};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The drive family, which picks the mode of operation and the command unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// EPOS2 current mode (0x6060 = −3); command 0x2030 in mA.
    Epos2,
    /// EPOS4 cyclic synchronous torque (0x6060 = 10); command 0x6071 in per mille of the
    /// motor rated torque 0x6076.
    Epos4,
}

impl Profile {
    /// The value of mode of operation 0x6060.
    pub fn mode_of_operation(self) -> i8 {
        match self {
            Profile::Epos2 => -3,
            Profile::Epos4 => 10,
        }
    }
}

fn default_iface() -> String {
    "can0".into()
}
fn default_sync_period_ms() -> f64 {
    1.0
}
fn default_tpdo_deadline_ms() -> f64 {
    0.8
}
fn default_watchdog_cycles() -> u32 {
    3
}
fn default_drive_heartbeat_ms() -> u16 {
    50
}
fn default_heartbeat_timeout_ms() -> u16 {
    150
}
fn default_master_heartbeat_ms() -> u16 {
    50
}
fn default_master_node_id() -> u8 {
    127
}
fn default_sdo_timeout_ms() -> f64 {
    50.0
}
fn default_boot_timeout_ms() -> f64 {
    2000.0
}
fn default_velocity_cutoff_hz() -> f64 {
    100.0
}
fn default_frozen_encoder_cycles() -> u32 {
    200
}
fn default_frozen_encoder_command_fraction() -> f64 {
    0.15
}
fn default_counts_per_rev() -> u32 {
    2048
}
fn default_direction() -> i8 {
    1
}

/// `[can]`: the bus and one `[[can.joints]]` entry per driven joint, in joint order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CanFile {
    #[serde(default)]
    pub bus: BusFile,
    pub joints: Vec<JointFile>,
    /// The sim twin's horizon (s): every this long it is reset to the measured state.
    /// Absent: [`crate::scenario::twin_settings::DEFAULT_HORIZON_S`], or
    /// [`crate::scenario::twin_settings::DISTURBED_HORIZON_S`] where the scenario's disturbance is on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub twin_horizon_s: Option<f64>,
    /// The twin's masses: `nominal` (the scenario's `[arm]`) or `estimates` (the live Θ̂).
    #[serde(default)]
    pub twin_masses: TwinMasses,
}

/// `[can.bus]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BusFile {
    /// SocketCAN interface name.
    #[serde(default = "default_iface")]
    pub interface: String,
    #[serde(default = "default_sync_period_ms")]
    pub sync_period_ms: f64,
    /// How long after SYNC the master waits for every TPDO.
    #[serde(default = "default_tpdo_deadline_ms")]
    pub tpdo_deadline_ms: f64,
    /// Consecutive cycles without a drive's TPDO before the plant faults.
    #[serde(default = "default_watchdog_cycles")]
    pub watchdog_cycles: u32,
    /// Heartbeat producer time written to each drive's 0x1017.
    #[serde(default = "default_drive_heartbeat_ms")]
    pub drive_heartbeat_ms: u16,
    /// A drive whose heartbeat is silent this long faults the plant; also the drives'
    /// consumer time (0x1016) for the master's heartbeat.
    #[serde(default = "default_heartbeat_timeout_ms")]
    pub heartbeat_timeout_ms: u16,
    /// The master's own heartbeat period.
    #[serde(default = "default_master_heartbeat_ms")]
    pub master_heartbeat_ms: u16,
    /// The node id the master's heartbeat uses.
    #[serde(default = "default_master_node_id")]
    pub master_node_id: u8,
    #[serde(default = "default_sdo_timeout_ms")]
    pub sdo_timeout_ms: f64,
    /// How long to wait for a drive's boot-up after NMT reset communication.
    #[serde(default = "default_boot_timeout_ms")]
    pub boot_timeout_ms: f64,
    /// Cut-off of the first-order filter on the position difference that gives q̇.
    #[serde(default = "default_velocity_cutoff_hz")]
    pub velocity_cutoff_hz: f64,
    /// Cycles with an unchanged encoder count, while enabled and commanding on average at
    /// least `frozen_encoder_command_fraction` of the current limit, before the plant
    /// faults (0 = off).
    #[serde(default = "default_frozen_encoder_cycles")]
    pub frozen_encoder_cycles: u32,
    #[serde(default = "default_frozen_encoder_command_fraction")]
    pub frozen_encoder_command_fraction: f64,
}

impl Default for BusFile {
    fn default() -> Self {
        Self {
            interface: default_iface(),
            sync_period_ms: default_sync_period_ms(),
            tpdo_deadline_ms: default_tpdo_deadline_ms(),
            watchdog_cycles: default_watchdog_cycles(),
            drive_heartbeat_ms: default_drive_heartbeat_ms(),
            heartbeat_timeout_ms: default_heartbeat_timeout_ms(),
            master_heartbeat_ms: default_master_heartbeat_ms(),
            master_node_id: default_master_node_id(),
            sdo_timeout_ms: default_sdo_timeout_ms(),
            boot_timeout_ms: default_boot_timeout_ms(),
            velocity_cutoff_hz: default_velocity_cutoff_hz(),
            frozen_encoder_cycles: default_frozen_encoder_cycles(),
            frozen_encoder_command_fraction: default_frozen_encoder_command_fraction(),
        }
    }
}

/// `[[can.joints]]`: one EPOS drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointFile {
    pub node_id: u8,
    pub profile: Profile,
    /// Encoder counts per motor revolution (2048 = 512 cpr in quadrature).
    #[serde(default = "default_counts_per_rev")]
    pub counts_per_rev: u32,
    /// Motor revolutions per joint revolution.
    pub gear_ratio: f64,
    /// +1 or −1: the sign between motor and joint angle (and torque).
    #[serde(default = "default_direction")]
    pub direction: i8,
    /// The encoder count at q = 0 (give this or `zero_offset_deg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zero_offset_counts: Option<i64>,
    /// The joint angle at encoder count 0, in degrees (give this or `zero_offset_counts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zero_offset_deg: Option<f64>,
    /// Motor torque constant (N·m/A).
    pub torque_constant_nm_per_a: f64,
    /// Motor rated torque (N·m), the EPOS4 per-mille base; or give `rated_current_a`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rated_torque_nm: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rated_current_a: Option<f64>,
    /// The largest motor current ever commanded (A).
    pub max_current_a: f64,
}

/// Settings that cannot be used, naming the field and its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {message}")]
pub struct SettingsError {
    pub field: String,
    pub value: String,
    pub message: String,
}

fn err(field: String, value: impl ToString, message: impl ToString) -> SettingsError {
    SettingsError {
        field,
        value: value.to_string(),
        message: message.to_string(),
    }
}

fn in_range(field: String, v: f64, lo: f64, hi: f64) -> Result<f64, SettingsError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(err(
            field,
            crate::numfmt::num(v),
            format!(
                "must be in [{}, {}]",
                crate::numfmt::num(lo),
                crate::numfmt::num(hi)
            ),
        ))
    }
}

/// Validated bus settings (SI units inside).
#[derive(Debug, Clone, PartialEq)]
pub struct BusSettings {
    pub interface: String,
    pub sync_period_secs: f64,
    pub tpdo_deadline_secs: f64,
    pub watchdog_cycles: u32,
    pub drive_heartbeat_ms: u16,
    pub heartbeat_timeout_ms: u16,
    pub master_heartbeat_ms: u16,
    pub master_node: NodeId,
    pub sdo_timeout_secs: f64,
    pub boot_timeout_secs: f64,
    pub velocity_cutoff_hz: f64,
    pub frozen_encoder_cycles: u32,
    pub frozen_encoder_command_fraction: f64,
}

impl BusSettings {
    /// Cycles of silence after which a drive's heartbeat counts as lost.
    pub fn heartbeat_timeout_cycles(&self) -> u64 {
        cycles(f64::from(self.heartbeat_timeout_ms), self.sync_period_secs)
    }
    /// Cycles between two master heartbeats.
    pub fn master_heartbeat_cycles(&self) -> u64 {
        cycles(f64::from(self.master_heartbeat_ms), self.sync_period_secs).max(1)
    }

    /// The SYNC rate (Hz): the controller must run at exactly this rate.
    pub fn sync_rate_hz(&self) -> f64 {
        1.0 / self.sync_period_secs
    }

    /// Whether a controller at `rate_hz` can run on this bus; the error says what to change.
    pub fn check_controller_rate(&self, rate_hz: f64) -> Result<(), String> {
        let sync_hz = self.sync_rate_hz();
        if (rate_hz - sync_hz).abs() > 1e-6 * sync_hz {
            return Err(format!(
                "the controller rate {rate_hz} Hz does not match the CAN SYNC rate {sync_hz} Hz; set rate_hz = {sync_hz} or change can.bus.sync_period_ms"
            ));
        }
        Ok(())
    }
}

/// Whole periods in `ms` milliseconds (rounded up).
pub fn cycles(ms: f64, period_secs: f64) -> u64 {
    (ms * 1e-3 / period_secs - 1e-9).ceil().max(0.0) as u64
}

/// One validated joint: the drive and the conversions between its units and the joint's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSettings {
    pub node: NodeId,
    pub profile: Profile,
    pub counts_per_rev: u32,
    pub gear_ratio: f64,
    /// +1.0 or −1.0.
    pub direction: f64,
    /// The encoder count at q = 0.
    pub zero_offset_counts: f64,
    pub torque_constant_nm_per_a: f64,
    /// Motor rated torque (N·m).
    pub rated_torque_nm: f64,
    pub max_current_a: f64,
}

impl JointSettings {
    /// Joint radians per encoder count.
    pub fn rad_per_count(&self) -> f64 {
        TAU / (f64::from(self.counts_per_rev) * self.gear_ratio)
    }

    /// The joint angle of an encoder position.
    pub fn q_rad(&self, position_counts: i32) -> f64 {
        self.direction
            * (f64::from(position_counts) - self.zero_offset_counts)
            * self.rad_per_count()
    }

    /// The encoder position of a joint angle, quantised as an incremental encoder does
    /// (the count below, floor). For the virtual drive.
    pub fn counts(&self, q_rad: f64) -> i32 {
        let c = (self.direction * q_rad / self.rad_per_count() + self.zero_offset_counts).floor();
        c.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }

    /// The largest command value the limits allow, in the drive's unit.
    pub fn max_command(&self) -> i16 {
        let m = match self.profile {
            Profile::Epos2 => self.max_current_a * 1000.0,
            Profile::Epos4 => {
                self.max_current_a * self.torque_constant_nm_per_a / self.rated_torque_nm * 1000.0
            }
        };
        m.floor().clamp(0.0, f64::from(i16::MAX)) as i16
    }

    /// The drive command for a joint torque, clamped to the current limit; the bool says
    /// whether it was clamped. EPOS2: motor current in mA; EPOS4: motor torque in per
    /// mille of the rated torque. τ_motor = direction · τ_joint / gear ratio.
    pub fn command(&self, tau_nm: f64) -> (i16, bool) {
        let motor_nm = self.direction * tau_nm / self.gear_ratio;
        let raw = match self.profile {
            Profile::Epos2 => motor_nm / self.torque_constant_nm_per_a * 1000.0,
            Profile::Epos4 => motor_nm / self.rated_torque_nm * 1000.0,
        };
        let max = f64::from(self.max_command());
        if !raw.is_finite() {
            return (0, true);
        }
        let clamped = raw.round().clamp(-max, max);
        (clamped as i16, clamped != raw.round())
    }

    /// The joint torque a drive command produces (the virtual drive's motor model).
    pub fn tau_nm(&self, command: i16) -> f64 {
        let motor_nm = match self.profile {
            Profile::Epos2 => f64::from(command) * 1e-3 * self.torque_constant_nm_per_a,
            Profile::Epos4 => f64::from(command) * 1e-3 * self.rated_torque_nm,
        };
        self.direction * motor_nm * self.gear_ratio
    }

    /// The joint torque at the current limit (N·m).
    pub fn max_tau_nm(&self) -> f64 {
        self.tau_nm(self.max_command()).abs()
    }
}

/// The validated `[can]` section.
#[derive(Debug, Clone, PartialEq)]
pub struct CanSettings<const N: usize> {
    pub bus: BusSettings,
    pub joints: [JointSettings; N],
}

impl BusFile {
    pub fn validate(&self) -> Result<BusSettings, SettingsError> {
        let f = |name: &str| format!("can.bus.{name}");
        if self.interface.is_empty() || self.interface.len() > 15 {
            return Err(err(
                f("interface"),
                &self.interface,
                "must be an interface name of 1 to 15 characters, e.g. can0 or vcan0",
            ));
        }
        let period_ms = in_range(f("sync_period_ms"), self.sync_period_ms, 0.1, 100.0)?;
        let deadline_ms = in_range(
            f("tpdo_deadline_ms"),
            self.tpdo_deadline_ms,
            0.05,
            period_ms,
        )
        .map_err(|e| SettingsError {
            message: format!("{}, at most the SYNC period", e.message),
            ..e
        })?;
        if !(1..=100).contains(&self.watchdog_cycles) {
            return Err(err(
                f("watchdog_cycles"),
                self.watchdog_cycles,
                "must be in [1, 100]",
            ));
        }
        for (name, v) in [
            ("drive_heartbeat_ms", self.drive_heartbeat_ms),
            ("master_heartbeat_ms", self.master_heartbeat_ms),
        ] {
            if !(1..=10_000).contains(&v) {
                return Err(err(f(name), v, "must be in [1, 10000]"));
            }
        }
        let min_timeout = self.drive_heartbeat_ms.max(self.master_heartbeat_ms);
        if self.heartbeat_timeout_ms <= min_timeout || self.heartbeat_timeout_ms > 60_000 {
            return Err(err(
                f("heartbeat_timeout_ms"),
                self.heartbeat_timeout_ms,
                format!(
                    "must be in [{}, 60000], above both heartbeat periods",
                    min_timeout + 1
                ),
            ));
        }
        let master_node = NodeId::new(self.master_node_id).map_err(|_| {
            err(
                f("master_node_id"),
                self.master_node_id,
                "must be in [1, 127]",
            )
        })?;
        let sdo_ms = in_range(f("sdo_timeout_ms"), self.sdo_timeout_ms, 1.0, 10_000.0)?;
        let boot_ms = in_range(f("boot_timeout_ms"), self.boot_timeout_ms, 1.0, 60_000.0)?;
        let nyquist = 500.0 / period_ms;
        let cutoff = in_range(
            f("velocity_cutoff_hz"),
            self.velocity_cutoff_hz,
            0.1,
            nyquist,
        )?;
        if self.frozen_encoder_cycles > 100_000 {
            return Err(err(
                f("frozen_encoder_cycles"),
                self.frozen_encoder_cycles,
                "must be in [0, 100000] (0 = off)",
            ));
        }
        let frozen_fraction = in_range(
            f("frozen_encoder_command_fraction"),
            self.frozen_encoder_command_fraction,
            0.0,
            1.0,
        )?;
        Ok(BusSettings {
            interface: self.interface.clone(),
            sync_period_secs: period_ms * 1e-3,
            tpdo_deadline_secs: deadline_ms * 1e-3,
            watchdog_cycles: self.watchdog_cycles,
            drive_heartbeat_ms: self.drive_heartbeat_ms,
            heartbeat_timeout_ms: self.heartbeat_timeout_ms,
            master_heartbeat_ms: self.master_heartbeat_ms,
            master_node,
            sdo_timeout_secs: sdo_ms * 1e-3,
            boot_timeout_secs: boot_ms * 1e-3,
            velocity_cutoff_hz: cutoff,
            frozen_encoder_cycles: self.frozen_encoder_cycles,
            frozen_encoder_command_fraction: frozen_fraction,
        })
    }
}

impl JointFile {
    /// Validates joint `i` (its fields are named `can.joints[i].…`).
    pub fn validate(&self, i: usize) -> Result<JointSettings, SettingsError> {
        let f = |name: &str| format!("can.joints[{i}].{name}");
        let node = NodeId::new(self.node_id)
            .map_err(|_| err(f("node_id"), self.node_id, "must be in [1, 127]"))?;
        if !(4..=1 << 24).contains(&self.counts_per_rev) {
            return Err(err(
                f("counts_per_rev"),
                self.counts_per_rev,
                "must be in [4, 16777216]",
            ));
        }
        let gear_ratio = in_range(f("gear_ratio"), self.gear_ratio, 0.01, 10_000.0)?;
        let direction = match self.direction {
            1 => 1.0,
            -1 => -1.0,
            d => return Err(err(f("direction"), d, "must be 1 or -1")),
        };
        let counts_per_rad = f64::from(self.counts_per_rev) * gear_ratio / TAU;
        let zero_offset_counts = match (self.zero_offset_counts, self.zero_offset_deg) {
            (Some(_), Some(_)) => {
                return Err(err(
                    f("zero_offset_deg"),
                    "both given",
                    "give zero_offset_counts or zero_offset_deg, not both",
                ));
            }
            (Some(c), None) => {
                let limit = f64::from(i32::MAX);
                in_range(f("zero_offset_counts"), c as f64, -limit, limit)?
            }
            (None, Some(deg)) => {
                let deg = in_range(f("zero_offset_deg"), deg, -360.0, 360.0)?;
                -direction * deg.to_radians() * counts_per_rad
            }
            (None, None) => 0.0,
        };
        let kt = in_range(
            f("torque_constant_nm_per_a"),
            self.torque_constant_nm_per_a,
            1e-4,
            100.0,
        )?;
        let rated_torque_nm = match (self.rated_torque_nm, self.rated_current_a) {
            (Some(_), Some(_)) => {
                return Err(err(
                    f("rated_current_a"),
                    "both given",
                    "give rated_torque_nm or rated_current_a, not both",
                ));
            }
            (Some(t), None) => in_range(f("rated_torque_nm"), t, 1e-4, 1000.0)?,
            (None, Some(a)) => in_range(f("rated_current_a"), a, 1e-3, 1000.0)? * kt,
            (None, None) if self.profile == Profile::Epos4 => {
                return Err(err(
                    f("rated_torque_nm"),
                    "missing",
                    "an epos4 joint needs rated_torque_nm or rated_current_a (the per-mille base)",
                ));
            }
            (None, None) => self.max_current_a.abs() * kt,
        };
        let max_current_a = in_range(f("max_current_a"), self.max_current_a, 1e-3, 100.0)?;
        let joint = JointSettings {
            node,
            profile: self.profile,
            counts_per_rev: self.counts_per_rev,
            gear_ratio,
            direction,
            zero_offset_counts,
            torque_constant_nm_per_a: kt,
            rated_torque_nm,
            max_current_a,
        };
        let max_units = match self.profile {
            Profile::Epos2 => max_current_a * 1000.0,
            Profile::Epos4 => max_current_a * kt / rated_torque_nm * 1000.0,
        };
        if max_units > f64::from(i16::MAX) {
            return Err(err(
                f("max_current_a"),
                max_current_a,
                "the limit does not fit the 16-bit command (32767 mA or per mille)",
            ));
        }
        Ok(joint)
    }
}

impl CanFile {
    /// The sim twin's settings at the controller's rate (`can.twin_horizon_s`, or the
    /// default for an arm with or without the scenario's disturbance).
    pub fn twin_settings(&self, rate_hz: f64, disturbed: bool) -> Result<TwinSettings, TwinError> {
        TwinSettings::validate(
            self.twin_horizon_s
                .unwrap_or_else(|| crate::scenario::twin_settings::default_horizon_s(disturbed)),
            self.twin_masses,
            rate_hz,
            "can.twin_horizon_s",
        )
    }

    /// Validates the whole section for an N-joint arm.
    pub fn validate<const N: usize>(&self) -> Result<CanSettings<N>, SettingsError> {
        let bus = self.bus.validate()?;
        if self.joints.len() != N {
            return Err(err(
                "can.joints".into(),
                self.joints.len(),
                format!("the arm has {N} driven joints; give exactly {N} [[can.joints]] entries"),
            ));
        }
        let mut joints = Vec::with_capacity(N);
        for (i, j) in self.joints.iter().enumerate() {
            let joint = j.validate(i)?;
            if joint.node == bus.master_node {
                return Err(err(
                    format!("can.joints[{i}].node_id"),
                    j.node_id,
                    "is the master's node id (can.bus.master_node_id); pick another",
                ));
            }
            if joints.iter().any(|o: &JointSettings| o.node == joint.node) {
                return Err(err(
                    format!("can.joints[{i}].node_id"),
                    j.node_id,
                    "is used by another joint; node ids must be unique",
                ));
            }
            joints.push(joint);
        }
        let joints: [JointSettings; N] = joints
            .try_into()
            .map_err(|_| err("can.joints".into(), N, "internal: wrong joint count"))?;
        Ok(CanSettings { bus, joints })
    }
}

#[cfg(test)]
#[path = "settings_tests.rs"]
mod tests;

pub use super::settings_example::example_bert2;
