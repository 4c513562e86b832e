//! `adaptune virtual-drive`: the virtual EPOS drives and the simulated BERT II arm on a
//! real SocketCAN interface (e.g. `vcan0`), as a separate process, so an engineer can
//! rehearse the CAN plant without hardware. Fault flags inject the documented faults.

use crate::config::load_scenario_file;
use crate::plant::SimArm;
use crate::plant::can::settings::{CanFile, example_bert2};
use crate::plant::can::{DriveFaults, SocketCanBus, VirtualBench, VirtualDrive, spawn_bench};
use crate::run::{Interrupt, RunError};
use anyhow::Context;
use std::time::{Duration, Instant};

/// Arguments of `adaptune virtual-drive`.
#[derive(Debug, Clone, clap::Args)]
pub struct VirtualDriveArgs {
    /// The SocketCAN interface to answer on (overrides the preset's).
    #[arg(long, default_value = "vcan0")]
    pub iface: String,
    /// A scenario file with a [can] section (drives) and the arm's start; default: the
    /// shipped BERT II example (assets/can/bert2-vcan.toml) starting on Table 4's demand.
    #[arg(long)]
    pub preset: Option<String>,
    /// Stop after this many seconds (0 = run until killed).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub duration_s: f64,
    /// Apply the fault flags to this node only (default: every drive).
    #[arg(long)]
    pub fault_node: Option<u8>,
    /// Drop this fraction (0..1) of TPDOs.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub drop_tpdo: f64,
    /// Send every TPDO this many ms late.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delay_tpdo_ms: f64,
    /// Send an EMCY (and go to Fault) this many seconds after the first SYNC.
    #[arg(long, allow_negative_numbers = true)]
    pub emcy_at_s: Option<f64>,
    /// The EMCY error code, hex (default 4210: excess temperature).
    #[arg(long, value_parser = parse_hex_u16)]
    pub emcy_code: Option<u16>,
    /// Stop the drive heartbeat this many seconds after the first SYNC.
    #[arg(long, allow_negative_numbers = true)]
    pub stop_heartbeat_at_s: Option<f64>,
    /// Freeze the encoder this many seconds after the first SYNC.
    #[arg(long, allow_negative_numbers = true)]
    pub freeze_encoder_at_s: Option<f64>,
    /// Refuse SDO writes to this object index, hex (e.g. 6060).
    #[arg(long, value_parser = parse_hex_u16)]
    pub reject_sdo_write: Option<u16>,
    /// Ignore NMT reset (answer with a heartbeat, not a boot-up).
    #[arg(long)]
    pub ignore_reset: bool,
}

fn parse_hex_u16(s: &str) -> Result<u16, String> {
    let digits = s.trim_start_matches("0x").trim_start_matches("0X");
    u16::from_str_radix(digits, 16).map_err(|e| format!("'{s}' is not a hex u16: {e}"))
}

impl VirtualDriveArgs {
    fn faults(&self) -> anyhow::Result<DriveFaults> {
        if !(0.0..=1.0).contains(&self.drop_tpdo) {
            anyhow::bail!("--drop-tpdo {} must be in [0, 1]", self.drop_tpdo);
        }
        if !(self.delay_tpdo_ms.is_finite() && self.delay_tpdo_ms >= 0.0) {
            anyhow::bail!("--delay-tpdo-ms {} must be 0 or more", self.delay_tpdo_ms);
        }
        for (flag, v) in [
            ("--duration-s", Some(self.duration_s)),
            ("--emcy-at-s", self.emcy_at_s),
            ("--stop-heartbeat-at-s", self.stop_heartbeat_at_s),
            ("--freeze-encoder-at-s", self.freeze_encoder_at_s),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                anyhow::bail!("{flag} {v} must be 0 or more seconds");
            }
        }
        Ok(DriveFaults {
            drop_tpdo_fraction: self.drop_tpdo,
            delay_tpdo_ms: self.delay_tpdo_ms,
            emcy_at_secs: self.emcy_at_s,
            emcy_code: self.emcy_code,
            stop_heartbeat_at_secs: self.stop_heartbeat_at_s,
            freeze_encoder_at_secs: self.freeze_encoder_at_s,
            reject_sdo_write_index: self.reject_sdo_write,
            ignore_reset: self.ignore_reset,
        })
    }
}

/// Runs the virtual drives until `duration_s` has passed (or forever).
pub fn virtual_drive_command(args: &VirtualDriveArgs) -> anyhow::Result<()> {
    let (file, origin) = match &args.preset {
        Some(p) => load_scenario_file(p)?,
        None => {
            let (mut f, _) = load_scenario_file("table4")?;
            f.disturbance.enabled = false;
            f.can = Some(example_bert2(&args.iface));
            (f, "the BERT II example".to_string())
        }
    };
    let mut can: CanFile = file.can.clone().with_context(|| {
        format!("{origin} has no [can] section; add one (see assets/can/bert2-vcan.toml)")
    })?;
    can.bus.interface = args.iface.clone();
    let settings = can
        .validate::<2>()
        .with_context(|| format!("{origin}: the [can] section"))?;
    let scenario = file.validate::<2>(&origin)?;
    let faults = args.faults()?;
    let period = settings.bus.sync_period_secs;
    let drives = settings
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let mine = args.fault_node.is_none_or(|n| n == joint.node.get());
            let f = if mine {
                faults.clone()
            } else {
                DriveFaults::default()
            };
            (j, VirtualDrive::new(*joint, period, f, scenario.seed))
        })
        .collect();
    let bench = VirtualBench::new(SimArm::from_scenario(&scenario), drives, period)
        .with_drive_effects(scenario.effects.drive);
    let bus = SocketCanBus::open(&args.iface)?;
    let thread = spawn_bench(bench, Box::new(bus), faults.delay_tpdo_ms)
        .context("cannot start the virtual bench thread")?;
    let nodes: Vec<String> = settings
        .joints
        .iter()
        .map(|j| format!("node {} ({:?})", j.node, j.profile).to_lowercase())
        .collect();
    eprintln!(
        "virtual EPOS drives on {}: {}; simulated BERT II arm from {origin}{}{}",
        args.iface,
        nodes.join(", "),
        if scenario.effects.joints.is_ideal() && scenario.effects.drive.is_ideal() {
            ""
        } else {
            ", with its [arm_effects] (friction, inertia, torque scale, lag, delay)"
        },
        if args.duration_s > 0.0 {
            format!("; stopping after {} s", args.duration_s)
        } else {
            "; stop with Ctrl-C (or SIGTERM)".into()
        }
    );
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let start = Instant::now();
    let mut last_syncs = 0;
    loop {
        std::thread::sleep(Duration::from_millis(50));
        if thread.is_finished() {
            break;
        }
        if interrupt.requested() {
            let syncs = thread.bench().lock().map_or(0, |b| b.syncs());
            thread
                .stop()
                .context("the virtual bench stopped on a bus error")?;
            eprintln!(
                "stopped by {} after {} s and {syncs} SYNCs; the virtual drives are off the bus",
                interrupt.cause(),
                crate::numfmt::num(start.elapsed().as_secs_f64())
            );
            return Err(RunError::Interrupted(interrupt.cause()).into());
        }
        if let Ok(b) = thread.bench().lock() {
            let syncs = b.syncs();
            if syncs != last_syncs && syncs / 1000 != last_syncs / 1000 {
                let states: Vec<String> = (0..2)
                    .filter_map(|j| {
                        b.drive(j)
                            .map(|d| format!("node {}: {:?}", d.node(), d.state()))
                    })
                    .collect();
                eprintln!("{syncs} SYNCs; {}", states.join(", "));
            }
            last_syncs = syncs;
        }
        if args.duration_s > 0.0 && start.elapsed().as_secs_f64() >= args.duration_s {
            break;
        }
    }
    thread
        .stop()
        .context("the virtual bench stopped on a bus error")?;
    Ok(())
}
