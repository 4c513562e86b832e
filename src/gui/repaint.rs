//! When the window repaints. A software-rendered frame costs about 100 ms of CPU on a
//! bench PC without a GPU, so the window draws only frames somebody needs:
//!
//! - while telemetry arrives, at most [`max_hz`] frames per second (30 by default,
//!   settable in the plots' toolbar): the backend's telemetry callback and the frame
//!   that drew new data both ask for the next frame one interval later;
//! - a backend event (a state change, a fault, a confirmed gain) asks for a frame at
//!   once, through the session's event forwarder, so a click's effect shows in the next
//!   frame;
//! - otherwise (paused, stopped, faulted, idle) only input repaints: no timer, no
//!   polling, and the process sleeps.
//!
//! One setting per process (one window), kept in an atomic so the backend's thread can
//! read it.

use eframe::egui;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

/// The default cap on frames per second while data arrive.
pub const DEFAULT_MAX_HZ: u32 = 30;
/// The range the setting takes.
pub const MAX_HZ_RANGE: std::ops::RangeInclusive<u32> = 1..=120;

static MAX_HZ: AtomicU32 = AtomicU32::new(DEFAULT_MAX_HZ);

/// The cap on frames per second while data arrive.
pub fn max_hz() -> u32 {
    MAX_HZ.load(Ordering::Relaxed)
}

/// Sets the cap (clamped to [`MAX_HZ_RANGE`]).
pub fn set_max_hz(hz: u32) {
    MAX_HZ.store(
        hz.clamp(*MAX_HZ_RANGE.start(), *MAX_HZ_RANGE.end()),
        Ordering::Relaxed,
    );
}

/// The time between frames at the cap.
pub fn interval() -> Duration {
    Duration::from_secs_f64(1.0 / f64::from(max_hz().max(1)))
}

/// The backend's telemetry callback: the next frame, at most one interval from now.
pub fn telemetry_waker(ctx: &egui::Context) -> Arc<dyn Fn() + Send + Sync> {
    let ctx = ctx.clone();
    Arc::new(move || ctx.request_repaint_after(interval()))
}

/// The session's event callback: a frame at once.
pub fn event_waker(ctx: &egui::Context) -> Arc<dyn Fn() + Send + Sync> {
    let ctx = ctx.clone();
    Arc::new(move || ctx.request_repaint())
}
