//! The adaptune binary: the GUI by default, `adaptune run ...` headless; errors become exit
//! codes here.

use adaptune::cli::{
    Cli, Command, exit_code, run_command, sweep_command, tune_command, virtual_drive_command,
};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.rt_priority.is_some() && cli.command.is_some() {
        eprintln!(
            "error: --rt-priority before a command is for the window; for `adaptune run`, give it after `run`"
        );
        return ExitCode::FAILURE;
    }
    if cli.command.is_some() {
        quiet_on_closed_stdout();
    }
    adaptune::backend::set_default_fifo_priority(cli.rt_priority);
    adaptune::gui::session::echo_events_to_stderr(cli.log_events);
    if let Some(bind) = cli.rerun_bind {
        adaptune::record::set_viewer_bind(bind);
    }
    match adaptune::record::viewer_bind() {
        Ok(bind) if !bind.is_loopback() && cli.command.is_none() => eprintln!(
            "warning: the Rerun viewer that Open in Rerun starts will listen on {}",
            adaptune::record::listen_text(bind)
        ),
        Ok(_) => {}
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    }
    let result = match cli.command {
        Some(Command::Run(args)) => run_command(&args),
        Some(Command::VirtualDrive(args)) => virtual_drive_command(&args),
        Some(Command::Sweep(args)) => sweep_command(&args),
        Some(Command::Tune(args)) => tune_command(&args),
        Some(Command::Replay(args)) => adaptune::cli::replay::replay_command(&args),
        Some(Command::Compare(args)) => adaptune::cli::compare::compare_command(&args),
        Some(Command::Identify(args)) => adaptune::cli::identify::identify_command(&args),
        None => adaptune::gui::run_window().map_err(|e| anyhow::anyhow!("the GUI: {e}")),
    };
    exit_code(result)
}

/// A headless command whose reader went away (`adaptune replay … | head -1`) ends as a
/// Unix tool does: quietly, by SIGPIPE (the shell shows status 141). Rust ignores SIGPIPE
/// by default, which turns every later `println!` into a panic with a backtrace. Sockets
/// are unaffected: the standard library sends on them with MSG_NOSIGNAL.
fn quiet_on_closed_stdout() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal, before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
