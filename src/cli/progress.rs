//! Progress on stderr (indicatif): a run's bar over simulated time, and a sweep's over its
//! runs with rate and ETA. Bars draw only when stderr is a terminal; a sweep whose stderr
//! is a file (a cluster job's log) gets a plain line every 10% instead.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A run's progress over its simulated time.
pub struct Progress {
    bar: ProgressBar,
    total_ms: u64,
}

fn target() -> ProgressDrawTarget {
    if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    }
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("#>-")
}

impl Progress {
    pub fn new(label: &str, total_s: f64) -> Self {
        let total_ms = (total_s.max(0.0) * 1000.0).round() as u64;
        let bar = ProgressBar::with_draw_target(Some(total_ms), target());
        bar.set_style(style(
            "{prefix:>9} [{bar:24}] {percent:>3}%  {msg} s  elapsed {elapsed}, ETA {eta}",
        ));
        bar.set_prefix(label.to_string());
        bar.set_message(format!("0.0 / {total_s:.1}"));
        Self { bar, total_ms }
    }

    /// Moves the bar to simulated time `t_s` (cheap; indicatif limits the redraws).
    pub fn update(&mut self, t_s: f64) {
        let ms = ((t_s.max(0.0) * 1000.0) as u64).min(self.total_ms);
        self.bar.set_position(ms);
        self.bar.set_message(format!(
            "{:.1} / {:.1}",
            ms as f64 / 1000.0,
            self.total_ms as f64 / 1000.0
        ));
    }

    pub fn finish(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// A sweep's progress over its runs: a bar with the rate and ETA on a terminal, a line
/// every 10% otherwise. Shared by the worker threads.
pub struct SweepProgress {
    bar: ProgressBar,
    total: u64,
    done: AtomicU64,
    started: Instant,
    /// The last 10% step printed, when stderr is not a terminal.
    lines: Option<Mutex<u64>>,
}

impl SweepProgress {
    pub fn new(total: usize) -> Self {
        let total = total as u64;
        let terminal = std::io::stderr().is_terminal();
        let bar = ProgressBar::with_draw_target(Some(total), target());
        bar.set_style(style(
            "sweep [{bar:30}] {pos}/{len} runs  {per_sec}  elapsed {elapsed}, ETA {eta}",
        ));
        bar.enable_steady_tick(Duration::from_millis(250));
        Self {
            bar,
            total,
            done: AtomicU64::new(0),
            started: Instant::now(),
            lines: (!terminal).then(|| Mutex::new(0)),
        }
    }

    /// One more run finished.
    pub fn inc(&self) {
        self.bar.inc(1);
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let Some(lines) = &self.lines else { return };
        let step = done * 10 / self.total.max(1);
        let Ok(mut last) = lines.lock() else { return };
        if step > *last {
            *last = step;
            let elapsed = self.started.elapsed().as_secs_f64();
            let eta = elapsed / done as f64 * (self.total - done.min(self.total)) as f64;
            eprintln!(
                "sweep: {}% ({done}/{} runs), {elapsed:.1} s, ETA {eta:.0} s",
                done * 100 / self.total.max(1),
                self.total
            );
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A tune's progress over its budget of evaluations, with the best feasible objective so
/// far (or the least violation while none is feasible): a bar on a terminal, a line
/// every 10% otherwise.
pub struct TuneProgress {
    bar: ProgressBar,
    total: usize,
    started: Instant,
    /// The last 10% step printed, when stderr is not a terminal.
    lines: Option<Mutex<usize>>,
}

impl TuneProgress {
    pub fn new(budget: usize) -> Self {
        let bar = ProgressBar::with_draw_target(Some(budget as u64), target());
        bar.set_style(style(
            "tune [{bar:24}] {pos}/{len} evaluations  {msg}  elapsed {elapsed}, ETA {eta}",
        ));
        bar.enable_steady_tick(Duration::from_millis(250));
        Self {
            bar,
            total: budget,
            started: Instant::now(),
            lines: (!std::io::stderr().is_terminal()).then(|| Mutex::new(0)),
        }
    }

    /// `done` evaluations so far; `best` is the best by the tune's ranking.
    pub fn update(&self, done: usize, best: Option<&crate::tune::Evaluation>) {
        let msg = match best {
            Some(b) if b.feasible() => format!("best feasible {:.6}", b.objective),
            Some(b) if b.violation.is_finite() => {
                format!("none feasible yet (least violation {:.3})", b.violation)
            }
            _ => "none feasible yet".into(),
        };
        self.bar.set_position(done as u64);
        self.bar.set_message(msg.clone());
        let Some(lines) = &self.lines else { return };
        let step = done * 10 / self.total.max(1);
        let Ok(mut last) = lines.lock() else { return };
        if step > *last {
            *last = step;
            eprintln!(
                "tune: {done}/{} evaluations, {msg}, {:.1} s",
                self.total,
                self.started.elapsed().as_secs_f64()
            );
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
