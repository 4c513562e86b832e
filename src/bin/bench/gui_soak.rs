//! `adaptune-bench gui-window --soak [--minutes M]`: issue 19 §3's memory soak of the real
//! window. The real app on the simulated arm runs in real time for M minutes (default 20)
//! while a scripted user, every minute: presses Reset (and Start), pastes 1 MB of text
//! into every gain's typed field and clears it again, runs a small sweep from the sweep
//! window, and opens and closes a 10-minute recording in the replay view. It prints the
//! resident memory and the dropped telemetry count every minute, and the verdict against
//! the goal at the end: at most 300 MB at the end, under 5 MB of growth over the last 10
//! minutes.
//!
//! Real input events (injected through `eframe::App::raw_input_hook`, as the OS would
//! deliver them): the paste, Ctrl+A, Backspace, the retyped text and Enter in each field.
//! API calls (what the buttons call): focusing a field by its id (egui's memory), Reset,
//! Start, the sweep's setup and start, the replay view's path, Open and close.

use crate::gui_bench::resident_mb;
use adaptune::backend::RunState;
use adaptune::control::{GainId, Shape};
use adaptune::gui::{AdaptuneApp, Session};
use eframe::egui;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The goal (issue 19 §3): resident memory at the end, and growth over the last minutes.
const GOAL_END_MB: f64 = 300.0;
const GOAL_GROWTH_MB: f64 = 5.0;
const GOAL_FLAT_MINUTES: usize = 10;
/// What each paste holds: 1 MB of text.
const PASTE_BYTES: usize = 1 << 20;
/// The most a field may hold after the paste (issue 19 §3: "about 32").
const FIELD_MAX_CHARS: usize = 32;
/// Longest a sweep or a replay load may take before the script gives up on it.
const STEP_TIMEOUT: Duration = Duration::from_secs(50);

/// One minute's figures.
#[derive(Debug, Clone, Default)]
struct Minute {
    minute: usize,
    /// When the line was taken (s since the start): the minute mark, or later if the
    /// minute's cycle ran over it.
    at_s: f64,
    rss_mb: f64,
    /// The plot history's fill (its ring is allocated whole but touched as it fills, so
    /// resident memory grows with it until it is full): samples held and its capacity.
    history: (usize, usize),
    dropped: u64,
    frames: u64,
    /// Fields pasted into and cleared, and the most characters one held after its paste.
    fields_ok: usize,
    fields_bad: Vec<String>,
    max_chars: usize,
    sweep_s: Option<f64>,
    replay_s: Option<f64>,
}

/// What the scripted user does next.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step {
    /// Waiting for the next minute.
    Idle,
    Focus(usize),
    Paste(usize),
    Clear(usize),
    Check(usize),
    SweepStart,
    SweepWait(Instant),
    ReplayOpen,
    ReplayWait(Instant),
    /// The frame in which the closed view gives its recording back.
    ReplayClosed,
}

struct Soak {
    app: AdaptuneApp,
    started: Instant,
    minutes: usize,
    rrd: PathBuf,
    /// The typed gain fields (switches have none).
    fields: Vec<GainId>,
    paste: String,
    /// Events for the next frame's raw input.
    queued: Vec<egui::Event>,
    step: Step,
    /// The text a field held before its paste (typed back to leave it as it was).
    before: String,
    minute: Minute,
    next_minute: usize,
    start_wanted: bool,
    cycle_wanted: bool,
    line_due: bool,
    closing: bool,
    report: Arc<Mutex<Vec<Minute>>>,
}

fn key(key: egui::Key, pressed: bool, modifiers: egui::Modifiers) -> egui::Event {
    egui::Event::Key {
        key,
        physical_key: Some(key),
        pressed,
        repeat: false,
        modifiers,
    }
}

/// A key pressed and released.
fn tap(k: egui::Key, modifiers: egui::Modifiers) -> [egui::Event; 2] {
    [key(k, true, modifiers), key(k, false, modifiers)]
}

impl Soak {
    fn elapsed_min(&self) -> f64 {
        self.started.elapsed().as_secs_f64() / 60.0
    }

    /// At each minute mark: Reset (and Start), and a new cycle and the last minute's line
    /// once the running cycle has ended; at the last mark, the line and the close.
    fn minute_mark(&mut self) {
        if self.elapsed_min() < self.next_minute as f64 || self.closing {
            return;
        }
        self.line_due = self.next_minute > 0;
        if self.next_minute >= self.minutes {
            self.closing = true;
            return;
        }
        self.next_minute += 1;
        self.app
            .session
            .command(adaptune::backend::Command::Reset, "reset");
        self.start_wanted = true;
        self.cycle_wanted = true;
    }

    /// With the cycle ended: the minute's line (the memory then has nothing open), then the
    /// next cycle or the close.
    fn between_cycles(&mut self, ctx: &egui::Context) {
        if self.step != Step::Idle {
            return;
        }
        if self.line_due {
            self.line_due = false;
            self.minute.at_s = self.started.elapsed().as_secs_f64();
            self.minute.rss_mb = resident_mb().unwrap_or(f64::NAN);
            self.minute.dropped = self.app.session.dropped_samples_total;
            let history = &self.app.session.history;
            self.minute.history = (history.len(), history.capacity());
            print_minute(&self.minute);
            if let Ok(mut r) = self.report.lock() {
                r.push(self.minute.clone());
            }
        }
        if self.closing {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        } else if self.cycle_wanted {
            self.cycle_wanted = false;
            self.minute = Minute {
                minute: self.next_minute,
                ..Default::default()
            };
            self.step = Step::Focus(0);
        }
    }

    /// One step of the scripted user, after the frame that showed the last one's effect.
    fn advance(&mut self, ctx: &egui::Context) {
        if self.start_wanted && self.app.session.state != RunState::Running {
            self.app
                .session
                .command(adaptune::backend::Command::Start, "start");
        }
        self.start_wanted = false;
        self.step = match self.step {
            Step::Idle => Step::Idle,
            Step::Focus(i) => self.focus(ctx, i),
            Step::Paste(i) => self.paste(ctx, i),
            Step::Clear(i) => self.clear(i),
            Step::Check(i) => self.check(ctx, i),
            Step::SweepStart => self.sweep_start(ctx),
            Step::SweepWait(t0) => self.sweep_wait(t0),
            Step::ReplayOpen => self.replay_open(),
            Step::ReplayWait(t0) => self.replay_wait(t0),
            Step::ReplayClosed => Step::Idle,
        };
    }

    fn focus(&mut self, ctx: &egui::Context, i: usize) -> Step {
        let Some(&id) = self.fields.get(i) else {
            return Step::SweepStart;
        };
        match self.app.gains.field_edit_id(id) {
            Some(edit) => {
                self.before = self.app.gains.field_text(id).unwrap_or("").to_string();
                ctx.memory_mut(|m| m.request_focus(edit));
                Step::Paste(i)
            }
            None => {
                self.minute.fields_bad.push(format!("{id}: never drawn"));
                self.focus(ctx, i + 1)
            }
        }
    }

    fn paste(&mut self, ctx: &egui::Context, i: usize) -> Step {
        let edit = self.app.gains.field_edit_id(self.fields[i]);
        if edit.is_none() || ctx.memory(|m| m.focused()) != edit {
            let id = self.fields[i];
            self.minute
                .fields_bad
                .push(format!("{id}: did not take the focus"));
            return self.focus(ctx, i + 1);
        }
        self.queued.push(egui::Event::Paste(self.paste.clone()));
        Step::Clear(i)
    }

    /// (A field takes two frames: its paste arrives in the frame after its focus, its
    /// clearing in the next, after which it is checked and the next field takes the focus.)
    fn clear(&mut self, i: usize) -> Step {
        let id = self.fields[i];
        let chars = self
            .app
            .gains
            .field_text(id)
            .map_or(0, |t| t.chars().count());
        self.minute.max_chars = self.minute.max_chars.max(chars);
        if chars == 0 || chars > FIELD_MAX_CHARS {
            self.minute
                .fields_bad
                .push(format!("{id}: {chars} characters after the paste"));
        }
        // Select all, delete, type back what it showed and press Enter: the text is the
        // value in force again, so nothing is sent (no Escape: that is the E-STOP).
        let ctrl = egui::Modifiers::COMMAND;
        self.queued.extend(tap(egui::Key::A, ctrl));
        self.queued
            .extend(tap(egui::Key::Backspace, egui::Modifiers::NONE));
        self.queued.push(egui::Event::Text(self.before.clone()));
        self.queued
            .extend(tap(egui::Key::Enter, egui::Modifiers::NONE));
        Step::Check(i)
    }

    fn check(&mut self, ctx: &egui::Context, i: usize) -> Step {
        let id = self.fields[i];
        let focused = ctx.memory(|m| m.focused()) == self.app.gains.field_edit_id(id);
        match self.app.gains.unsent_edit(id) {
            None if !focused => self.minute.fields_ok += 1,
            other => self.minute.fields_bad.push(format!(
                "{id}: not cleared (unsent {:?}, focused {focused})",
                other.map(|t| t.chars().count())
            )),
        }
        // The next field takes the focus now, so its paste comes in the next frame.
        self.focus(ctx, i + 1)
    }

    fn sweep_start(&mut self, ctx: &egui::Context) -> Step {
        let sweep = &mut self.app.sweep;
        sweep.open = true;
        sweep.two_gains = true;
        sweep.axes[0].count = 2;
        sweep.axes[1].count = 2;
        match sweep.start(&self.app.session, Some(ctx)) {
            Ok(()) => Step::SweepWait(Instant::now()),
            Err(e) => {
                println!("  sweep did not start: {e}");
                Step::ReplayOpen
            }
        }
    }

    fn sweep_wait(&mut self, t0: Instant) -> Step {
        let sweep = &mut self.app.sweep;
        if sweep.job.is_some() && t0.elapsed() < STEP_TIMEOUT {
            return Step::SweepWait(t0);
        }
        if sweep.job.is_none() && sweep.result.is_some() {
            self.minute.sweep_s = Some(t0.elapsed().as_secs_f64());
        } else {
            println!("  sweep: no result ({:?})", sweep.error);
        }
        sweep.open = false;
        Step::ReplayOpen
    }

    fn replay_open(&mut self) -> Step {
        let replay = &mut self.app.replay;
        replay.open = true;
        replay.path = self.rrd.display().to_string();
        replay.load();
        Step::ReplayWait(Instant::now())
    }

    /// Closes the view once the recording is read and replayed (the next frame's view
    /// then lets it go: the memory is measured in the frame after).
    fn replay_wait(&mut self, t0: Instant) -> Step {
        let replay = &mut self.app.replay;
        let done = replay.loaded.is_some() && !replay.busy();
        if !done && t0.elapsed() < STEP_TIMEOUT {
            return Step::ReplayWait(t0);
        }
        if done {
            self.minute.replay_s = Some(t0.elapsed().as_secs_f64());
        } else {
            println!("  replay: not loaded ({:?})", replay.message);
        }
        replay.open = false;
        Step::ReplayClosed
    }
}

impl eframe::App for Soak {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        eframe::App::clear_color(&self.app, visuals)
    }

    fn raw_input_hook(&mut self, _ctx: &egui::Context, raw_input: &mut egui::RawInput) {
        raw_input.events.append(&mut self.queued);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.minute_mark();
        self.app.show(ui);
        self.minute.frames += 1;
        self.advance(&ctx);
        self.between_cycles(&ctx);
        ctx.request_repaint();
    }
}

fn print_minute(m: &Minute) {
    let opt = |v: Option<f64>| v.map_or("-".into(), |s| format!("{s:.1}"));
    println!(
        "minute {:2} (at {:6.1} s): RSS {:6.1} MB, history {:3.0}% full, telemetry dropped {}, \
         {} frames; fields pasted and cleared {} (max {} chars held); sweep {} s; replay \
         read+replayed {} s{}",
        m.minute,
        m.at_s,
        m.rss_mb,
        100.0 * m.history.0 as f64 / m.history.1.max(1) as f64,
        m.dropped,
        m.frames,
        m.fields_ok,
        m.max_chars,
        opt(m.sweep_s),
        opt(m.replay_s),
        if m.fields_bad.is_empty() {
            String::new()
        } else {
            format!("; FIELD PROBLEMS: {}", m.fields_bad.join("; "))
        }
    );
}

fn minutes_arg(args: &[String]) -> anyhow::Result<usize> {
    match args {
        [] => Ok(20),
        [flag, m] if flag == "--minutes" => {
            let m: usize = m.parse().map_err(|_| {
                anyhow::anyhow!("--minutes takes a whole number of minutes (1 to 600), not '{m}'")
            })?;
            anyhow::ensure!(
                (1..=600).contains(&m),
                "--minutes {m} is out of range; allowed range 1 to 600"
            );
            Ok(m)
        }
        _ => anyhow::bail!("usage: adaptune-bench gui-window --soak [--minutes M]"),
    }
}

/// The verdict against issue 19 §3's goal.
fn verdict(report: &[Minute]) {
    let (Some(last), Some(first)) = (report.last(), report.first()) else {
        println!("no minute completed");
        return;
    };
    let end_ok = last.rss_mb <= GOAL_END_MB;
    println!(
        "end: {:.1} MB (goal <= {GOAL_END_MB} MB): {}; first minute {:.1} MB",
        last.rss_mb,
        if end_ok { "met" } else { "NOT met" },
        first.rss_mb
    );
    if report.len() > GOAL_FLAT_MINUTES {
        let from = &report[report.len() - 1 - GOAL_FLAT_MINUTES];
        let growth = last.rss_mb - from.rss_mb;
        println!(
            "growth over the last {GOAL_FLAT_MINUTES} minutes (minute {} to {}): {growth:+.1} MB \
             (goal < {GOAL_GROWTH_MB} MB): {}",
            from.minute,
            last.minute,
            if growth < GOAL_GROWTH_MB {
                "met"
            } else {
                "NOT met"
            }
        );
        let full = |m: &Minute| 100.0 * m.history.0 as f64 / m.history.1.max(1) as f64;
        println!(
            "  the plot history was {:.0}% full at minute {} and {:.0}% at minute {} (its ring, \
             about 80 bytes per stored sample, is resident from the start)",
            full(from),
            from.minute,
            full(last),
            last.minute
        );
    } else {
        println!("(the flatness goal needs more than {GOAL_FLAT_MINUTES} minutes)");
    }
    let bad: usize = report.iter().map(|m| m.fields_bad.len()).sum();
    let max_chars = report.iter().map(|m| m.max_chars).max().unwrap_or(0);
    println!(
        "fields: the most characters any held after a 1 MB paste: {max_chars} (goal <= \
         {FIELD_MAX_CHARS}); problems: {bad}; telemetry dropped in all: {}",
        last.dropped
    );
}

pub fn bench_soak(args: &[String]) -> anyhow::Result<()> {
    let minutes = minutes_arg(args)?;
    let rrd = crate::replay_bench::session_file(
        &[],
        "gui-window --soak",
        "adaptune-bench-10min.rrd",
        crate::replay_bench::record_ten_minutes,
    )?;
    println!(
        "soak: {minutes} min of the real window on the simulated arm in real time; every \
         minute Reset (+Start), a 1 MB paste into each gain field, a 2x2 sweep, {} opened \
         and closed in the replay view",
        rrd.display()
    );
    println!(
        "  real input events: the paste, Ctrl+A, Backspace, the retyped value and Enter; \
         API calls: focus by id, Reset, Start, the sweep's setup/start/close, the replay \
         path/Open/close"
    );
    let report = Arc::new(Mutex::new(Vec::new()));
    let shared = report.clone();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size(crate::gui_bench::window_size()),
        ..Default::default()
    };
    eframe::run_native(
        "adaptune-soak",
        options,
        Box::new(move |cc| {
            adaptune::gui::style::install(&cc.egui_ctx);
            if let Some(name) = adaptune::gui::renderer::configure(cc) {
                println!("software renderer ({name})");
            }
            let waker = adaptune::gui::repaint::telemetry_waker(&cc.egui_ctx);
            let session = Session::bench_default(Some(waker))?;
            let fields = GainId::all::<2>()
                .into_iter()
                .filter(|id| id.def().shape != Shape::Switch)
                .collect();
            println!(
                "rss at the start: {:.1} MB",
                resident_mb().unwrap_or(f64::NAN)
            );
            Ok(Box::new(Soak {
                app: AdaptuneApp::new(session),
                started: Instant::now(),
                minutes,
                rrd,
                fields,
                paste: "0123456789".repeat(PASTE_BYTES / 10),
                queued: Vec::new(),
                step: Step::Idle,
                before: String::new(),
                minute: Minute::default(),
                next_minute: 0,
                start_wanted: false,
                cycle_wanted: false,
                line_due: false,
                closing: false,
                report: shared,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    let report = report
        .lock()
        .map_err(|_| anyhow::anyhow!("the report lock was poisoned"))?;
    verdict(&report);
    Ok(())
}
