//! The injected clock of the real-time pacing: the system clock, and a manual one for tests.

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Monotonic time and sleeping, as the real-time loop sees them.
pub trait Clock: Send + Sync {
    /// Time since the clock's own epoch.
    fn now(&self) -> Duration;
    /// Returns at (or just after) `deadline`; returns at once if it has passed.
    fn sleep_until(&self, deadline: Duration);
}

impl std::fmt::Debug for dyn Clock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Clock(now = {:?})", self.now())
    }
}

/// The system's monotonic clock: sleeps until `spin` before the deadline, then spins.
#[derive(Debug)]
pub struct SystemClock {
    start: Instant,
    spin: Duration,
}

impl SystemClock {
    pub fn new(spin: Duration) -> Self {
        Self {
            start: Instant::now(),
            spin,
        }
    }
}

impl Default for SystemClock {
    /// Spins the last 50 µs before each deadline.
    fn default() -> Self {
        Self::new(Duration::from_micros(50))
    }
}

impl Clock for SystemClock {
    fn now(&self) -> Duration {
        self.start.elapsed()
    }

    fn sleep_until(&self, deadline: Duration) {
        let now = self.now();
        if deadline > now + self.spin {
            std::thread::sleep(deadline - now - self.spin);
        }
        while self.now() < deadline {
            std::hint::spin_loop();
        }
    }
}

/// A clock that only moves when told (or when slept on), for deterministic timing tests.
#[derive(Debug, Default)]
pub struct ManualClock {
    now: Mutex<Duration>,
}

impl ManualClock {
    /// Moves time forward, e.g. to model a step that took too long.
    pub fn advance(&self, by: Duration) {
        if let Ok(mut now) = self.now.lock() {
            *now += by;
        }
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Duration {
        self.now.lock().map(|n| *n).unwrap_or_default()
    }

    fn sleep_until(&self, deadline: Duration) {
        if let Ok(mut now) = self.now.lock()
            && *now < deadline
        {
            *now = deadline;
        }
    }
}
