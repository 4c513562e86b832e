//! `adaptune run --plant can | virtual-can`: the arm over CANopen with the sim twin beside
//! it. `can` is the real arm from the scenario's `[can]` section over SocketCAN, checked
//! before anything is sent on the bus; `virtual-can` is the same [`CanPlant`] over the
//! in-memory bus against in-process virtual EPOS drives ([`VirtualCanArm`]), optionally
//! with deliberate drive mismatches. The report says which plant ran, the mismatches, the
//! twin's figures and the joints the model does not predict.

use super::{PlantChoice, RunArgs};
use crate::backend::{BackendConfig, EndAction, Pacing};
use crate::config::load_scenario_file;
use crate::plant::can::settings::example_bert2;
use crate::plant::can::virtual_can::{joint_label, mismatch_text};
use crate::plant::can::{CanFile, CanPlant, DriveMismatch, SocketCanBus, VirtualCanArm};
use crate::record::RecordOptions;
use crate::run::{Interrupt, Recording, RunOutcome, SinkResult, run_with_config_until};
use crate::sample::Sample;
use crate::scenario::Scenario;
use crate::twin::allowance::TwinAllowance;
use crate::twin::{TwinMasses, TwinSettings, check};
use std::fmt::Write;

/// The driven joints of the CLI's arm (BERT II).
const JOINTS: usize = 2;

/// The virtual CAN arm's and the twin's flags of `adaptune run`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct CanRunArgs {
    /// With --plant virtual-can: joint J's virtual drive delivers F times its torque
    /// command, like a mis-set torque constant (J from 1, F > 0), e.g. 2=1.3. Repeatable.
    #[arg(long, value_name = "J=F")]
    pub virtual_torque_scale: Vec<String>,
    /// With --plant virtual-can: joint J's direction inverted on the drive side (encoder
    /// and torque), like a motor and encoder wired backwards (J from 1). Repeatable.
    #[arg(long, value_name = "J")]
    pub virtual_sign_flip: Vec<String>,
    /// With --plant can or virtual-can: the sim twin's horizon in seconds, overriding
    /// can.twin_horizon_s (default 1).
    #[arg(long, value_name = "S")]
    pub twin_horizon_s: Option<f64>,
    /// With --plant can or virtual-can: the twin's masses, nominal (the scenario's) or
    /// estimates (the live Θ̂), overriding can.twin_masses.
    #[arg(long, value_enum, value_name = "MASSES")]
    pub twin_masses: Option<TwinMassesArg>,
}

/// `--twin-masses`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TwinMassesArg {
    Nominal,
    Estimates,
}

impl From<TwinMassesArg> for TwinMasses {
    fn from(m: TwinMassesArg) -> Self {
        match m {
            TwinMassesArg::Nominal => TwinMasses::Nominal,
            TwinMassesArg::Estimates => TwinMasses::Estimates,
        }
    }
}

/// A joint number from a flag: 1 to [`JOINTS`].
fn joint_index(flag: &str, text: &str) -> anyhow::Result<usize> {
    match text.trim().parse::<usize>() {
        Ok(j) if (1..=JOINTS).contains(&j) => Ok(j - 1),
        _ => anyhow::bail!(
            "{flag} {text}: the joint must be a number from 1 to {JOINTS} (1 = shoulder, 2 = elbow)"
        ),
    }
}

impl CanRunArgs {
    /// The drive mismatches the flags ask for, one per joint.
    pub fn mismatch(&self) -> anyhow::Result<[DriveMismatch; JOINTS]> {
        let mut out = [DriveMismatch::default(); JOINTS];
        let mut scaled = [false; JOINTS];
        for entry in &self.virtual_torque_scale {
            let flag = "--virtual-torque-scale";
            let Some((j, f)) = entry.split_once('=') else {
                anyhow::bail!(
                    "{flag} {entry}: give J=F, the joint (from 1) and the torque factor, e.g. 2=1.3"
                );
            };
            let j = joint_index(flag, j)?;
            let factor: f64 = f.trim().parse().map_err(|_| {
                anyhow::anyhow!("{flag} {entry}: the factor `{f}` is not a number; give a finite factor > 0, e.g. 1.3")
            })?;
            if !(factor.is_finite() && factor > 0.0) {
                anyhow::bail!(
                    "{flag} {entry}: the factor must be finite and > 0 (1 = a matched drive)"
                );
            }
            if std::mem::replace(&mut scaled[j], true) {
                anyhow::bail!("{flag}: joint {} is given twice", j + 1);
            }
            out[j].torque_scale = factor;
        }
        for entry in &self.virtual_sign_flip {
            let j = joint_index("--virtual-sign-flip", entry)?;
            if std::mem::replace(&mut out[j].direction_flipped, true) {
                anyhow::bail!("--virtual-sign-flip: joint {} is given twice", j + 1);
            }
        }
        Ok(out)
    }

    fn virtual_flags(&self) -> Option<&'static str> {
        if !self.virtual_torque_scale.is_empty() {
            Some("--virtual-torque-scale")
        } else if !self.virtual_sign_flip.is_empty() {
            Some("--virtual-sign-flip")
        } else {
            None
        }
    }
}

/// Refuses flags that do not fit the plant, before anything runs.
pub fn check_flags(args: &RunArgs) -> anyhow::Result<()> {
    let can = &args.can;
    match args.plant {
        PlantChoice::Sim => {
            if let Some(flag) = can.virtual_flags() {
                anyhow::bail!(
                    "{flag} is for the virtual CAN arm: add --plant virtual-can (the simulated arm runs as fast as possible and has no drives)"
                );
            }
            if can.twin_horizon_s.is_some() || can.twin_masses.is_some() {
                anyhow::bail!(
                    "the sim twin runs beside a CAN plant: add --plant can or --plant virtual-can"
                );
            }
        }
        PlantChoice::Can => {
            if let Some(flag) = can.virtual_flags() {
                anyhow::bail!(
                    "{flag} changes the virtual drives; on the real arm check the drives' settings instead (use --plant virtual-can to rehearse)"
                );
            }
        }
        PlantChoice::VirtualCan => {
            can.mismatch()?;
        }
    }
    Ok(())
}

/// The `[can]` section and where it came from: the scenario file's, or for the virtual
/// arm the shipped BERT II example when the file has none.
fn can_section(args: &RunArgs) -> anyhow::Result<(CanFile, String)> {
    let (file, origin) = load_scenario_file(&args.scenario)?;
    match (file.can, args.plant) {
        (Some(can), _) => Ok((can, format!("the [can] section of {origin}"))),
        (None, PlantChoice::VirtualCan) => Ok((
            example_bert2("virtual"),
            format!("the BERT II example drives ({origin} has no [can] section)"),
        )),
        (None, _) => anyhow::bail!(
            "{origin} has no [can] section, so there is no CAN arm to drive; start from assets/can/bert2-vcan.toml"
        ),
    }
}

/// The twin's settings from the `[can]` section and the flags.
fn twin_settings(
    args: &RunArgs,
    can: &CanFile,
    rate_hz: f64,
    disturbed: bool,
) -> anyhow::Result<TwinSettings> {
    let masses = args.can.twin_masses.map_or(can.twin_masses, Into::into);
    let settings = match args.can.twin_horizon_s {
        Some(h) => TwinSettings::validate(h, masses, rate_hz, "--twin-horizon-s")?,
        None => {
            let mut file = can.clone();
            file.twin_masses = masses;
            file.twin_settings(rate_hz, disturbed)?
        }
    };
    Ok(settings)
}

/// Runs one algorithm on the CAN plant the flags name, with the twin beside it.
pub fn run(
    args: &RunArgs,
    scenario: &Scenario<JOINTS>,
    record: Option<RecordOptions>,
    interrupt: &Interrupt,
    sink: impl FnMut(&Sample<JOINTS>) -> SinkResult,
) -> anyhow::Result<(RunOutcome, Recording)> {
    let (mut can, origin) = can_section(args)?;
    if let Some(iface) = &args.iface {
        can.bus.interface = iface.clone();
    }
    let settings = can
        .validate::<JOINTS>()
        .map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
    let sync_hz = settings.bus.sync_rate_hz();
    if (scenario.rate_hz - sync_hz).abs() > 1e-6 * sync_hz {
        anyhow::bail!(
            "rate_hz = {} does not match the CAN SYNC rate {sync_hz} Hz (can.bus.sync_period_ms of {origin}); the controller runs once per SYNC: add --rate-hz {sync_hz}",
            scenario.rate_hz
        );
    }
    let twin = twin_settings(args, &can, scenario.rate_hz, scenario.disturbance.enabled)?;
    let mut config = BackendConfig::new(scenario.clone()).with_end_action(EndAction::Stop);
    config.twin = Some(twin);
    if let Some(limit) = args.overrun_storm_per_s {
        config.overrun_storm_per_s = (limit > 0).then_some(limit);
    }
    match args.plant {
        PlantChoice::VirtualCan => {
            let mismatch = args.can.mismatch()?;
            let plant = VirtualCanArm::new(scenario, settings, mismatch);
            config.pacing = if args.real_time {
                Pacing::RealTime
            } else {
                Pacing::AsFastAsPossible
            };
            if let Some(m) = mismatch_text(&mismatch) {
                eprintln!("virtual CAN arm with a REHEARSAL MISMATCH (not a clean run): {m}");
            }
            Ok(run_with_config_until(
                config, plant, record, interrupt, sink,
            )?)
        }
        _ => {
            let iface = settings.bus.interface.clone();
            let bus = SocketCanBus::open(&iface)
                .map_err(|e| anyhow::anyhow!("cannot open the CAN interface {iface}: {e}"))?;
            eprintln!(
                "connected to {iface}; bringing up the drives (nothing is enabled until the run starts)"
            );
            config.pacing = Pacing::RealTime;
            Ok(run_with_config_until(
                config,
                CanPlant::new(Box::new(bus), settings),
                record,
                interrupt,
                sink,
            )?)
        }
    }
}

/// Whether the run has the twin's columns in its CSV.
pub fn has_twin(args: &RunArgs) -> bool {
    args.plant != PlantChoice::Sim
}

/// The plant's part of the printed report: which plant, the mismatches, the twin's figures
/// per joint and the joints the model does not predict. Empty for the simulated arm.
pub fn plant_report(
    args: &RunArgs,
    scenario: &Scenario<JOINTS>,
    outcomes: &[RunOutcome],
) -> String {
    let mut o = String::new();
    if args.plant == PlantChoice::Sim {
        return o;
    }
    let _ = writeln!(o);
    let plant = match args.plant {
        PlantChoice::VirtualCan => {
            "virtual CAN arm (CanPlant, in-memory bus, in-process virtual EPOS drives)"
        }
        _ => "the arm over CAN",
    };
    let _ = writeln!(o, "plant: {plant}");
    if args.plant == PlantChoice::VirtualCan {
        match args.can.mismatch().ok().as_ref().and_then(mismatch_text) {
            Some(m) => {
                let _ = writeln!(o, "REHEARSAL MISMATCH, not a clean run: {m}");
            }
            None => {
                let _ = writeln!(o, "drives matched to the [can] settings");
            }
        }
        if scenario.disturbance.enabled {
            let _ = writeln!(
                o,
                "the virtual arm has the scenario's disturbance (σ = {} N·m), which no model predicts: the twin's error includes it",
                crate::numfmt::num(scenario.disturbance.sigma_nm())
            );
        }
    }
    let allowance = twin_allowance(args, scenario);
    if let Some(a) = &allowance {
        let _ = writeln!(
            o,
            "the twin allows for it: {}; a joint is named only beyond that",
            a.describe()
        );
    }
    for out in outcomes {
        let m = &out.metrics;
        let horizon = match twin_horizon(args, scenario) {
            Some(t) => t.describe(),
            None => "twin".into(),
        };
        let _ = writeln!(o, "sim twin ({}, {horizon}):", out.algorithm);
        for line in check::summary_lines::<JOINTS>(m) {
            let _ = writeln!(o, "  {line}");
        }
        let findings = check::findings::<JOINTS>(m, allowance.as_ref());
        if findings.is_empty() {
            let _ = writeln!(
                o,
                "  the model predicts every joint (twin error within {}× its tracking error, below {}°{})",
                check::RATIO,
                crate::numfmt::num(check::FLOOR_RAD.to_degrees()),
                if allowance.is_some() {
                    ", or within the disturbance's allowance"
                } else {
                    ""
                }
            );
        }
        for f in &findings {
            let _ = writeln!(o, "  CHECK {}", f.message);
        }
        if let Some(note) = check::coupling_note(&findings) {
            let _ = writeln!(o, "  note: {note}");
        }
    }
    o
}

/// The twin settings the run used, for the report (`None` if they do not validate, which
/// the run itself reported).
fn twin_horizon(args: &RunArgs, scenario: &Scenario<JOINTS>) -> Option<TwinSettings> {
    let (can, _) = can_section(args).ok()?;
    twin_settings(args, &can, scenario.rate_hz, scenario.disturbance.enabled).ok()
}

/// What the scenario's disturbance alone puts between the arm and its twin, measured on
/// the simulated arm (`None` with the disturbance off, or if the twin settings or the
/// calibration runs fail, which the run itself reports).
fn twin_allowance(args: &RunArgs, scenario: &Scenario<JOINTS>) -> Option<TwinAllowance> {
    let settings = twin_horizon(args, scenario)?;
    crate::twin::allowance::calibrate(scenario, settings)
        .ok()
        .flatten()
}

/// The JSON report with the plant's part added: `plant`, `mismatch` and per run
/// `twin_findings` (joint numbers from 1).
pub fn json_with_plant(
    args: &RunArgs,
    scenario: &Scenario<JOINTS>,
    outcomes: &[RunOutcome],
    json: String,
) -> String {
    if args.plant == PlantChoice::Sim {
        return json;
    }
    let Ok(mut doc) = serde_json::from_str::<serde_json::Value>(&json) else {
        return json;
    };
    let mismatch: Vec<serde_json::Value> = args
        .can
        .mismatch()
        .unwrap_or_default()
        .iter()
        .enumerate()
        .filter(|(_, m)| !m.is_matched())
        .map(|(i, m)| {
            serde_json::json!({
                "joint": i + 1,
                "torque_scale": m.torque_scale,
                "direction_flipped": m.direction_flipped,
            })
        })
        .collect();
    if let Some(obj) = doc.as_object_mut() {
        let plant = match args.plant {
            PlantChoice::VirtualCan => "virtual-can",
            _ => "can",
        };
        obj.insert("plant".into(), plant.into());
        obj.insert("mismatch".into(), mismatch.into());
        if let Some(t) = twin_horizon(args, scenario) {
            obj.insert(
                "twin".into(),
                serde_json::json!({ "horizon_s": t.horizon_s, "masses": t.masses.name() }),
            );
        }
        let allowance = twin_allowance(args, scenario);
        if let Some(a) = &allowance {
            obj.insert(
                "twin_disturbance_allowance".into(),
                serde_json::to_value(a).unwrap_or_default(),
            );
        }
        if let Some(runs) = obj.get_mut("runs").and_then(|r| r.as_array_mut()) {
            for (run, out) in runs.iter_mut().zip(outcomes) {
                let findings: Vec<serde_json::Value> =
                    check::findings::<JOINTS>(&out.metrics, allowance.as_ref())
                        .into_iter()
                        .map(|f| {
                            serde_json::json!({
                                "joint": f.joint + 1,
                                "name": joint_label::<JOINTS>(f.joint),
                                "twin_rms_rad": f.twin_rms_rad,
                                "tracking_rms_rad": f.tracking_rms_rad,
                                "message": f.message,
                            })
                        })
                        .collect();
                if let Some(r) = run.as_object_mut() {
                    r.insert("twin_findings".into(), findings.into());
                }
            }
        }
    }
    serde_json::to_string_pretty(&doc).unwrap_or(json)
}
