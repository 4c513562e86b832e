//! Ctrl-C, SIGTERM and SIGHUP for long commands: the first one asks the command to stop at
//! its next clean boundary (a control period, a sweep point) and write what it has; a
//! second one exits at once, with the signal's conventional status ([`StopCause::exit_code`])
//! and a line saying what it leaves (whole CSV rows; an `.rrd` without its footer).
//!
//! Commands poll [`Interrupt::requested`]; nothing here blocks or allocates after install.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// What asked a run to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopCause {
    /// SIGINT, from Ctrl-C in the terminal.
    CtrlC,
    /// SIGTERM, from `kill` or a service manager.
    Sigterm,
    /// SIGHUP: the terminal closed or the SSH session dropped.
    Sighup,
    /// The program itself ([`Interrupt::request`]), with no signal.
    Request,
}

impl StopCause {
    /// The signals that stop a command, each with its cause.
    const SIGNALS: [(i32, StopCause); 3] = [
        (SIGINT, StopCause::CtrlC),
        (SIGTERM, StopCause::Sigterm),
        (SIGHUP, StopCause::Sighup),
    ];

    /// The exit status of a command stopped this way: the shell's 128 + the signal's
    /// number (130 for Ctrl-C, 143 for SIGTERM, 129 for SIGHUP); a stop the program asked
    /// for counts as Ctrl-C's.
    pub fn exit_code(self) -> u8 {
        match self {
            StopCause::CtrlC | StopCause::Request => 128 + SIGINT as u8,
            StopCause::Sigterm => 128 + SIGTERM as u8,
            StopCause::Sighup => 128 + SIGHUP as u8,
        }
    }

    fn of_signal(signal: i32) -> StopCause {
        Self::SIGNALS
            .iter()
            .find(|(s, _)| *s == signal)
            .map_or(StopCause::Request, |(_, cause)| *cause)
    }
}

impl std::fmt::Display for StopCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopCause::CtrlC => "Ctrl-C",
            StopCause::Sigterm => "SIGTERM",
            StopCause::Sighup => "SIGHUP",
            StopCause::Request => "a stop request",
        })
    }
}

/// The process's stop request, shared by whoever polls it.
#[derive(Debug, Clone)]
pub struct Interrupt {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl Interrupt {
    /// Installs the handlers for SIGINT, SIGTERM and SIGHUP. Call once, early in a command.
    pub fn install() -> std::io::Result<Self> {
        let requested = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicI32::new(0));
        for (sig, cause) in StopCause::SIGNALS {
            // Registered first, so it sees the flag as it was: set means a second signal.
            let first = Arc::clone(&requested);
            let code = i32::from(cause.exit_code());
            // SAFETY: the handler loads an atomic, writes a static message with write(2)
            // and calls _exit(2): all three are async-signal-safe.
            unsafe {
                signal_hook::low_level::register(sig, move || {
                    if first.load(Ordering::SeqCst) {
                        exit_now(code);
                    }
                })?;
            }
            signal_hook::flag::register(sig, Arc::clone(&requested))?;
            let which = Arc::clone(&signal);
            // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
            unsafe {
                signal_hook::low_level::register(sig, move || which.store(sig, Ordering::SeqCst))?;
            }
        }
        Ok(Self { requested, signal })
    }

    /// An interrupt that no signal sets (tests, library callers); [`Self::request`] sets it.
    pub fn never() -> Self {
        Self {
            requested: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicI32::new(0)),
        }
    }

    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.requested.load(Ordering::SeqCst)
    }

    /// Asks for a stop, as a signal would.
    pub fn request(&self) {
        self.requested.store(true, Ordering::SeqCst);
    }

    /// The flag itself, for code that takes an `AtomicBool`.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.requested)
    }

    /// What asked for the stop: a signal, or [`StopCause::Request`].
    pub fn cause(&self) -> StopCause {
        StopCause::of_signal(self.signal.load(Ordering::SeqCst))
    }
}

/// What a second signal prints on its way out: the CSV is whole to its last row (each row
/// reaches the file in one write, and sidecars are renamed into place whole), but an
/// `.rrd` being written lacks its footer.
const SECOND_SIGNAL_MESSAGE: &[u8] = b"\nadaptune: a second signal: exiting at once. A CSV being written ends on a whole row and its sidecar is whole; an .rrd being written lacks its footer (`adaptune replay` reads it up to the cut and says \"truncated\").\n";

/// The second signal's exit: the message, then `_exit` (no destructors, no buffered data).
fn exit_now(code: i32) -> ! {
    // SAFETY: write(2) of a static buffer and _exit(2) are async-signal-safe.
    unsafe {
        libc::write(
            2,
            SECOND_SIGNAL_MESSAGE.as_ptr().cast(),
            SECOND_SIGNAL_MESSAGE.len(),
        );
        libc::_exit(code)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_sigterm_asks_for_a_stop_and_names_itself() {
        let interrupt = Interrupt::install().expect("handlers");
        assert!(!interrupt.requested());
        // One signal only: a second one would exit the test process, as designed.
        signal_hook::low_level::raise(SIGTERM).expect("raise");
        assert!(interrupt.requested());
        assert_eq!(interrupt.cause().to_string(), "SIGTERM");
        assert!(!Interrupt::never().requested());
    }

    #[test]
    fn each_cause_exits_with_its_signals_conventional_status() {
        assert_eq!(StopCause::CtrlC.exit_code(), 130);
        assert_eq!(StopCause::Sigterm.exit_code(), 143);
        assert_eq!(StopCause::Sighup.exit_code(), 129);
        assert_eq!(StopCause::of_signal(SIGHUP), StopCause::Sighup);
        assert_eq!(StopCause::of_signal(0), StopCause::Request);
    }
}
