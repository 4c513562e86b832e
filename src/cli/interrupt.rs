//! Ctrl-C and SIGTERM for long commands: the first one asks the command to stop at its
//! next clean boundary (a control period, a sweep point) and write what it has; a second
//! one exits at once (exit code 130 for Ctrl-C, 143 for SIGTERM).
//!
//! Commands poll [`Interrupt::requested`]; nothing here blocks or allocates after install.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

/// The process's stop request, shared by whoever polls it.
#[derive(Debug, Clone)]
pub struct Interrupt {
    requested: Arc<AtomicBool>,
    signal: Arc<AtomicI32>,
}

impl Interrupt {
    /// Installs the handlers for SIGINT and SIGTERM. Call once, early in a command.
    pub fn install() -> std::io::Result<Self> {
        let requested = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicI32::new(0));
        for (sig, code) in [(SIGINT, 130), (SIGTERM, 143)] {
            // Registered first, so it sees the flag as it was: set means a second signal.
            signal_hook::flag::register_conditional_shutdown(sig, code, Arc::clone(&requested))?;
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

    /// What asked for the stop, for messages: `Ctrl-C`, `SIGTERM`, or `a stop request`.
    pub fn cause(&self) -> &'static str {
        match self.signal.load(Ordering::SeqCst) {
            SIGINT => "Ctrl-C",
            SIGTERM => "SIGTERM",
            _ => "a stop request",
        }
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
        assert_eq!(interrupt.cause(), "SIGTERM");
        assert!(!Interrupt::never().requested());
    }
}
