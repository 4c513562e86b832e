//! `adaptune run --plant can`: the real arm from the scenario's `[can]` section over
//! SocketCAN, checked before anything is sent on the bus.

use super::RunArgs;
use crate::config::load_scenario_file;
use crate::plant::can::{CanPlant, SocketCanBus};
use crate::scenario::Scenario;
use anyhow::Context;

/// Opens the interface and builds the CAN plant; the drives are brought up (configured,
/// not enabled) when the backend starts, and enabled only by its Start.
pub fn connect(args: &RunArgs, scenario: &Scenario<2>) -> anyhow::Result<CanPlant<2>> {
    let (file, origin) = load_scenario_file(&args.scenario)?;
    let mut can = file.can.with_context(|| {
        format!(
            "{origin} has no [can] section, so there is no CAN arm to drive; start from assets/can/bert2-vcan.toml"
        )
    })?;
    if let Some(iface) = &args.iface {
        can.bus.interface = iface.clone();
    }
    let settings = can
        .validate::<2>()
        .map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
    let sync_hz = 1.0 / settings.bus.sync_period_secs;
    if (scenario.rate_hz - sync_hz).abs() > 1e-6 * sync_hz {
        anyhow::bail!(
            "rate_hz = {} does not match the CAN SYNC rate {sync_hz} Hz (can.bus.sync_period_ms); the controller runs once per SYNC",
            scenario.rate_hz
        );
    }
    let iface = settings.bus.interface.clone();
    let bus = SocketCanBus::open(&iface)
        .map_err(|e| anyhow::anyhow!("cannot open the CAN interface {iface}: {e}"))?;
    eprintln!(
        "connected to {iface}; bringing up the drives (nothing is enabled until the run starts)"
    );
    Ok(CanPlant::new(Box::new(bus), settings))
}
