//! The adaptune binary: the GUI by default, `adaptune run ...` headless; errors become exit
//! codes here.

use adaptune::cli::{Cli, Command, run_command, virtual_drive_command};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => run_command(&args),
        Some(Command::VirtualDrive(args)) => virtual_drive_command(&args),
        Some(Command::Replay(args)) => adaptune::cli::replay::replay_command(&args),
        Some(Command::Compare(args)) => adaptune::cli::compare::compare_command(&args),
        None => adaptune::gui::run_window().map_err(|e| anyhow::anyhow!("the GUI: {e}")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
