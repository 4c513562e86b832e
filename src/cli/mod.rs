//! The command line: argument definitions, the headless `adaptune run` command and
//! `adaptune sweep` and `adaptune tune`.
//!
//! Owns argument parsing, the printed tables, `--csv` and `--json` output and progress on
//! stderr. It calls the library ([`crate::run`], [`crate::sweep`], [`crate::replay`]) for
//! everything it decides; `main.rs` only dispatches, and [`exit_code`] maps every
//! command's error to the process's status.

mod can_run;
pub mod compare;
pub mod identify;
mod outputs;
mod progress;
pub mod replay;
mod run;
pub mod side_by_side;
mod sweep;
mod sweep_best;
mod sweep_merge;
mod sweep_report;
mod sweep_select;
mod table;
mod tune;
mod tune_report;
mod virtual_drive;

pub use can_run::{CanRunArgs, TwinMassesArg};
pub use run::{run_command, scenario_for};
pub use sweep::{SweepAlgo, SweepArgs, plan_for, sweep_command};
pub use table::format_report;
pub use tune::{TuneArgs, plan_for as tune_plan, tune_command};
pub use virtual_drive::{VirtualDriveArgs, virtual_drive_command};

use crate::run::RunError;
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// The process's status for a command's result, the one place that maps errors to exit
/// codes: 0 on success; a stop by a signal gets the signal's conventional status (130 for
/// Ctrl-C, 143 for SIGTERM, 129 for SIGHUP) and prints nothing more (the command said
/// what it wrote); any other error is printed and is 1.
pub fn exit_code(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.downcast_ref::<RunError>() {
            Some(RunError::Interrupted(cause)) => ExitCode::from(cause.exit_code()),
            _ => {
                eprintln!("error: {e:#}");
                ExitCode::FAILURE
            }
        },
    }
}

/// adaptune: tune the finite-time robust adaptive arm controller at the bench.
#[derive(Debug, Parser)]
#[command(name = "adaptune", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The GUI: the address the Rerun viewer that "Open in Rerun" starts listens on.
    /// Default 127.0.0.1 (this machine only); 0.0.0.0 exposes it to every network
    /// interface, deliberately. Also settable as ADAPTUNE_RERUN_BIND.
    #[arg(long, value_name = "IP")]
    pub rerun_bind: Option<std::net::IpAddr>,
    /// The GUI: run the control thread in SCHED_FIFO at this priority (1–99). Needs root
    /// or an rtprio limit; when refused, it runs in the normal class and says so.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(i32).range(1..=99))]
    pub rt_priority: Option<i32>,
    /// The GUI: print each line of the event log (gain changes, faults, the E-STOP) to
    /// stderr as it is logged, with its run-clock time.
    #[arg(long)]
    pub log_events: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario headless and print the paper's E_IAE table with extra metrics.
    Run(RunArgs),
    /// Run virtual EPOS drives with the simulated arm on a SocketCAN interface (vcan0), to
    /// rehearse the CAN plant without hardware.
    VirtualDrive(VirtualDriveArgs),
    /// Vary gains over a grid or a Latin hypercube, run every point headless on all cores,
    /// and rank the points (CSV, best preset, Pareto front); --shard/--merge for clusters.
    Sweep(SweepArgs),
    /// Tune gains to requirements: CMA-ES over the varied gains, feasible points first,
    /// robust to seeds and uncertain arm parameters; the best feasible point and its
    /// worst-case figures, a history and a preset.
    Tune(TuneArgs),
    /// Re-run the estimator on a recorded session (.rrd or .csv) with other estimator
    /// gains or another law, and print it against the recording.
    Replay(replay::ReplayArgs),
    /// Two sessions' metrics side by side (.rrd or .csv), with the gains and settings
    /// that differ.
    Compare(compare::CompareArgs),
    /// Identify the arm from a recorded session (.rrd or .csv): masses, friction, inertia,
    /// torque scale and delay with ±2σ, validated on held-out data; --out writes an arm
    /// file for `--arm`.
    Identify(identify::IdentifyArgs),
}

/// Which algorithms `run` simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AlgoChoice {
    Novel,
    Gradient,
    Ls,
    /// All three, side by side.
    All,
}

/// Which plant `run` drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum PlantChoice {
    /// The simulated arm, as fast as possible.
    #[default]
    Sim,
    /// The real arm over CANopen (SocketCAN), in real time at the SYNC rate.
    Can,
    /// The CAN plant over an in-memory bus against in-process virtual EPOS drives (no
    /// vcan needed), as fast as they answer or with --real-time at the SYNC rate.
    VirtualCan,
}

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// A shipped scenario (table3, table4, table5) or a scenario/preset .toml file.
    #[arg(long, visible_alias = "preset", default_value = "table4")]
    pub scenario: String,
    /// The plant: the simulated arm, or the real arm over CAN (needs the file's [can]
    /// section).
    #[arg(long, value_enum, default_value_t = PlantChoice::Sim)]
    pub plant: PlantChoice,
    /// With --plant can: the SocketCAN interface, overriding can.bus.interface.
    #[arg(long)]
    pub iface: Option<String>,
    /// In real time (--plant can): fault when more deadlines than this are missed in one
    /// second (default: 10% of the rate; 0 turns the check off, for emulated machines).
    #[arg(long, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub overrun_storm_per_s: Option<u64>,
    /// The adaptation law(s) to run; defaults to the scenario's own.
    #[arg(long, value_enum)]
    pub algo: Option<AlgoChoice>,
    /// The arm from an arm file (`adaptune identify --out`): its [arm] and [arm_effects]
    /// replace the scenario's.
    #[arg(long, value_name = "FILE")]
    pub arm: Option<PathBuf>,
    /// Override the disturbance seed.
    #[arg(long, allow_negative_numbers = true, value_parser = whole_number::<u64>)]
    pub seed: Option<u64>,
    /// Override the controller rate (Hz).
    #[arg(long, allow_negative_numbers = true)]
    pub rate_hz: Option<f64>,
    /// Override the run length (s).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Run in real time at the controller rate instead of as fast as possible: the
    /// simulated arm as the GUI runs it (to rehearse a bench session or stream it live),
    /// or the virtual CAN arm at its SYNC rate. The real arm always runs in real time.
    #[arg(long)]
    pub real_time: bool,
    /// In real time (--real-time or --plant can): run the control thread in SCHED_FIFO at
    /// this priority (1–99). Needs root or an rtprio limit; when refused, the run goes on
    /// in the normal class and says so.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(i32).range(1..=99))]
    pub rt_priority: Option<i32>,
    /// Write one CSV row per control sample here (with several algorithms, one file each,
    /// named PATH-<algo>.csv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print the metrics as JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Record the run to a Rerun .rrd file (with several algorithms, one file each, named
    /// PATH-<algo>.rrd). Open it with `rerun PATH`.
    #[arg(long, value_name = "PATH")]
    pub rrd: Option<PathBuf>,
    /// The virtual CAN arm's mismatches, pacing, and the sim twin beside a CAN plant.
    #[command(flatten)]
    pub can: CanRunArgs,
    /// Stream the run live to a Rerun viewer, at URL or by default at
    /// rerun+http://127.0.0.1:9876/proxy (start the viewer first with `rerun`).
    #[arg(
        long,
        value_name = "URL",
        num_args = 0..=1,
        default_missing_value = crate::record::DEFAULT_VIEWER_URL
    )]
    pub rerun_connect: Option<String>,
}

/// A flag's whole number (a seed, a count): a negative one reaches this check, which says
/// the range, instead of clap's "unexpected argument '-1'".
pub fn whole_number<T: std::str::FromStr>(text: &str) -> Result<T, String> {
    let max = u64::MAX;
    let range = || format!("give a whole number from 0 to {max}");
    if text.trim_start().starts_with('-') {
        return Err(format!("{text} is negative; {}", range()));
    }
    text.trim()
        .parse::<T>()
        .map_err(|_| format!("{text} is not a whole number; {}", range()))
}

#[cfg(test)]
mod tests {
    /// clap's own consistency checks: two flags with one id (as when two features each
    /// added a `--real-time`) make every command line fail, so catch it here.
    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
