//! The adaptune binary: dispatches to the headless command; errors become exit codes here.

use adaptune::cli::{Cli, Command, RunArgs, run_command, virtual_drive_command};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run_command(&args),
        Some(Command::VirtualDrive(args)) => virtual_drive_command(&args),
        // Until the GUI lands, the default is the paper's Table 4 with all three laws.
        None => run_command(&RunArgs {
            scenario: "table4".into(),
            algo: Some(adaptune::cli::AlgoChoice::All),
            seed: None,
            rate_hz: None,
            duration: None,
            csv: None,
            json: false,
            rrd: None,
            rerun_connect: None,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
