//! The replay view: a recorded session (.rrd or CSV) opened in the GUI, its estimator
//! re-run open loop ([`crate::replay`]) with the estimator gains set here, again on every
//! change, the replayed estimates drawn over the recorded ones with their metrics side by
//! side, and "Use these gains" to send them to the live run as one gain change.
//!
//! Reading a file and replaying it run on their own threads, so a 10-minute session never
//! stalls a frame; a change made while a replay runs is replayed as soon as it ends.

use super::gains_panel::{ERROR_RED, OK_GREEN, PENDING_AMBER, displayable};
use super::reference::Reference;
use super::replay_results::results;
use super::session::Session;
use crate::control::{Algorithm, GainId, Gains, Role, Scale};
use crate::metrics::Metrics;
use crate::numfmt::num;
use crate::recorded::{CsvScenario, Recorded, read_session};
use crate::replay::{ReplayOptions, Replayed, metrics_of, replay};
use crate::sample::Sample;
use crossbeam_channel::{Receiver, bounded};
use eframe::egui;
use egui::RichText;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// The window's title (tests find it by this name).
pub const REPLAY_TITLE: &str = "Replay a recording";
/// Points per estimate curve: each is the mean of its share of the samples, so a
/// chattering estimate draws as its trend, not as a solid band.
const CURVE_POINTS: usize = 800;

/// The estimates of a run as two curves of bucket means: (t s, m̂ kg).
pub(super) type Curves = [Vec<[f64; 2]>; 2];

/// One replay's result.
pub struct ReplayResult {
    pub metrics: Metrics,
    pub(super) curves: Curves,
    /// How long the replay took (ms), shown so the user sees what a change costs.
    pub compute_ms: f64,
    /// What it replayed differently from the recording, in words ("ω1 = 4").
    pub what: String,
    /// The largest |m̂ replayed − m̂ recorded| over the samples (kg): 0 for an exact
    /// replay as recorded.
    pub max_dev_kg: f64,
}

/// A session loaded in the view.
pub struct Loaded {
    pub rec: Arc<Recorded<2>>,
    /// The gains in force at the recording's end: the sliders start here, and an entry
    /// left at its value follows the recording (changes made during it included).
    pub recorded_gains: Gains<2>,
    pub recorded_algorithm: Algorithm,
    /// What the view replays with.
    pub gains: Gains<2>,
    pub algorithm: Algorithm,
    pub recorded_metrics: Metrics,
    pub(super) recorded_curves: Curves,
    pub result: Option<Result<ReplayResult, String>>,
    job: Option<Receiver<Result<ReplayResult, String>>>,
    /// A change arrived while a replay ran.
    dirty: bool,
    /// The recording as an A/B reference (its last epoch), or why it cannot be one.
    pub reference: Result<Reference, String>,
}

/// The gains and law in force at a recording's end (its last epoch's, with the changes
/// made during it).
fn end_settings(rec: &Recorded<2>) -> (Gains<2>, Algorithm) {
    let last = rec.epochs.last().expect("a session has an epoch");
    let mut gains = last.scenario.gains;
    let mut algorithm = last.scenario.algorithm;
    for (i, change) in &rec.changes {
        if *i >= last.first {
            match *change {
                crate::recorded::Change::Gain { id, value } => {
                    let _ = gains.set(id, value);
                }
                crate::recorded::Change::Algorithm(a) => algorithm = a,
            }
        }
    }
    (gains, algorithm)
}

/// What the reading thread hands over: the session and its A/B reference.
type ReadResult = Result<(Recorded<2>, Result<Reference, String>), String>;

impl Loaded {
    fn new(rec: Recorded<2>, reference: Result<Reference, String>) -> Self {
        let (gains, algorithm) = end_settings(&rec);
        let recorded_metrics = metrics_of(&rec, &rec.samples);
        let recorded_curves = curves(&rec.samples);
        let mut loaded = Self {
            rec: Arc::new(rec),
            recorded_gains: gains,
            recorded_algorithm: algorithm,
            gains,
            algorithm,
            recorded_metrics,
            recorded_curves,
            result: None,
            job: None,
            dirty: true,
            reference,
        };
        loaded.start_if_due();
        loaded
    }

    /// What differs from the recording.
    pub fn options(&self) -> ReplayOptions {
        let overrides = GainId::all::<2>()
            .into_iter()
            .filter_map(|id| {
                let v = self.gains.get(id)?;
                (Some(v) != self.recorded_gains.get(id)).then_some((id, v))
            })
            .collect();
        let algorithm = (self.algorithm != self.recorded_algorithm).then_some(self.algorithm);
        ReplayOptions {
            overrides,
            algorithm,
        }
    }

    /// Whether a replay is running or waiting to run.
    pub fn busy(&self) -> bool {
        self.job.is_some() || self.dirty
    }

    fn start_if_due(&mut self) {
        if !self.dirty || self.job.is_some() {
            return;
        }
        self.dirty = false;
        let (rec, options) = (Arc::clone(&self.rec), self.options());
        let (tx, rx) = bounded(1);
        let spawned = std::thread::Builder::new()
            .name("adaptune-replay".into())
            .spawn(move || {
                let started = Instant::now();
                let what = describe(&options);
                let out = replay(&rec, &options)
                    .and_then(Replayed::whole)
                    .map(|r| ReplayResult {
                        what,
                        max_dev_kg: super::replay_results::max_deviation_kg(
                            &rec.samples,
                            &r.samples,
                        ),
                        metrics: metrics_of(&rec, &r.samples),
                        curves: curves(&r.samples),
                        compute_ms: started.elapsed().as_secs_f64() * 1e3,
                    });
                let _ = tx.send(out.map_err(|e| e.to_string()));
            });
        match spawned {
            Ok(_) => self.job = Some(rx),
            Err(e) => self.result = Some(Err(format!("cannot start the replay: {e}"))),
        }
    }

    fn poll(&mut self) {
        if let Some(rx) = &self.job
            && let Ok(out) = rx.try_recv()
        {
            self.result = Some(out);
            self.job = None;
        }
        self.start_if_due();
    }

    /// Sets one estimator gain for the replay and replays; a tracking gain or a value out
    /// of range is refused with the reason.
    pub fn set_gain(&mut self, id: GainId, value: f64) -> Result<(), String> {
        if id.def().role == Role::Tracking {
            return Err(format!(
                "{id} is a tracking gain: it moves the arm, which a replay of the recorded \
                 motion cannot show"
            ));
        }
        self.gains.set(id, value).map_err(|e| e.to_string())?;
        self.changed();
        Ok(())
    }

    fn changed(&mut self) {
        self.dirty = true;
        self.start_if_due();
    }
}

/// The options in words: "ω1 = 4, law gradient", or "as recorded".
fn describe(options: &ReplayOptions) -> String {
    let mut parts: Vec<String> = options
        .overrides
        .iter()
        .map(|(id, v)| format!("{} = {}", id.symbol(), num(*v)))
        .collect();
    if let Some(a) = options.algorithm {
        parts.push(format!("the {a} law"));
    }
    if parts.is_empty() {
        "as recorded".into()
    } else {
        parts.join(", ")
    }
}

/// The estimates of `samples` as bucket means.
fn curves(samples: &[Sample<2>]) -> Curves {
    let per = samples.len().div_ceil(CURVE_POINTS).max(1);
    let mut out: Curves = [Vec::new(), Vec::new()];
    for chunk in samples.chunks(per) {
        let t = 0.5 * (chunk[0].t_s + chunk[chunk.len() - 1].t_s);
        for (i, curve) in out.iter_mut().enumerate() {
            let mean = chunk.iter().map(|s| s.theta_hat_kg[i]).sum::<f64>() / chunk.len() as f64;
            curve.push([t, mean]);
        }
    }
    out
}

/// The view's state: closed until "Replay…" opens it.
#[derive(Default)]
pub struct ReplayView {
    pub open: bool,
    /// The typed path.
    pub path: String,
    loading: Option<Receiver<ReadResult>>,
    browsing: Option<Receiver<Option<PathBuf>>>,
    pub loaded: Option<Loaded>,
    /// The last thing to tell the user: (text, is an error).
    pub message: Option<(String, bool)>,
    /// "Use these gains" on the CAN arm waits for a second click.
    confirm: bool,
    /// The recording last offered in the path field (the one just saved).
    offered: Option<PathBuf>,
    /// "Identify…": the loaded session's arm, in its own window.
    pub identify: super::identify_view::IdentifyView,
}

impl ReplayView {
    /// Offers `saved` (the recording just saved) in the path field, unless the user typed
    /// another path there since the last offer.
    pub fn offer(&mut self, saved: Option<&PathBuf>) {
        let Some(saved) = saved else { return };
        if self.offered.as_ref() == Some(saved) {
            return;
        }
        let untouched = self.path.trim().is_empty()
            || self
                .offered
                .as_ref()
                .is_some_and(|o| self.path.trim() == o.display().to_string());
        if untouched {
            self.path = saved.display().to_string();
        }
        self.offered = Some(saved.clone());
    }

    /// Starts reading `self.path` on a thread.
    pub fn load(&mut self) {
        let path = PathBuf::from(self.path.trim());
        if path.as_os_str().is_empty() {
            self.message = Some(("type the path of a .rrd or .csv recording".into(), true));
            return;
        }
        let (tx, rx) = bounded(1);
        let spawned = std::thread::Builder::new()
            .name("adaptune-read-session".into())
            .spawn(move || {
                let out = read_session(&path, CsvScenario::BesideOrDefaults)
                    .map_err(|e| e.to_string())
                    .map(|rec| {
                        let (_, algorithm) = end_settings(&rec);
                        let reference = Reference::from_recording(&rec, algorithm);
                        (rec, reference)
                    });
                let _ = tx.send(out);
            });
        match spawned {
            Ok(_) => {
                self.loading = Some(rx);
                self.message = Some((format!("reading {} …", self.path.trim()), false));
            }
            Err(e) => self.message = Some((format!("cannot start reading: {e}"), true)),
        }
    }

    /// The view closed: nothing it read stays in memory (a 10-minute session is some
    /// 300 MB with its replay and reference), and a read in flight is let go. The path
    /// stays, to open it again.
    fn release(&mut self) {
        if self.loaded.is_some() || self.loading.is_some() {
            self.loaded = None;
            self.loading = None;
            self.confirm = false;
            self.message = None;
            super::give_back::freed_memory();
        }
    }

    /// Whether a file is being read.
    pub fn is_loading(&self) -> bool {
        self.loading.is_some()
    }

    /// Takes what the reading and replay threads finished.
    pub fn poll(&mut self) {
        if let Some(rx) = &self.browsing
            && let Ok(picked) = rx.try_recv()
        {
            self.browsing = None;
            match picked {
                Some(p) => {
                    self.path = p.display().to_string();
                    self.load();
                }
                None => {
                    self.message = Some((
                        "no file chosen (if no dialog appeared, this desktop has no file \
                         dialog portal: type the path)"
                            .into(),
                        false,
                    ))
                }
            }
        }
        if let Some(rx) = &self.loading
            && let Ok(out) = rx.try_recv()
        {
            self.loading = None;
            match out {
                Ok((rec, reference)) => {
                    let mut text = format!(
                        "{}: {} samples, {} s, {} epoch(s), {} change(s)",
                        rec.path.display(),
                        rec.samples.len(),
                        num(rec.duration_s()),
                        rec.epochs.len(),
                        rec.changes.len()
                    );
                    if let Some(why) = &rec.truncated {
                        text.push_str(&format!("; truncated: {why}"));
                    }
                    self.message = Some((text, false));
                    // Pinned as the A/B reference only when asked ("Pin as A/B
                    // reference"), never behind the user's back.
                    self.loaded = Some(Loaded::new(rec, reference));
                }
                Err(e) => self.message = Some((e, true)),
            }
        }
        if let Some(l) = &mut self.loaded {
            l.poll();
        }
    }

    /// Whether anything runs that the window should keep drawing for.
    pub fn busy(&self) -> bool {
        self.loading.is_some()
            || self.browsing.is_some()
            || self.loaded.as_ref().is_some_and(Loaded::busy)
    }

    fn browse(&mut self) {
        let (tx, rx) = bounded(1);
        let spawned = std::thread::Builder::new()
            .name("adaptune-file-dialog".into())
            .spawn(move || {
                let picked = rfd::FileDialog::new()
                    .set_title("Open an adaptune recording")
                    .add_filter("adaptune session", &["rrd", "csv"])
                    .pick_file();
                let _ = tx.send(picked);
            });
        if spawned.is_ok() {
            self.browsing = Some(rx);
        }
    }

    /// The changes "Use these gains" sends: the view's gains that differ from the live
    /// run's.
    pub fn changes_for(&self, live: &Gains<2>) -> Vec<(GainId, f64)> {
        let Some(l) = &self.loaded else {
            return Vec::new();
        };
        GainId::all::<2>()
            .into_iter()
            .filter(|id| id.def().role == Role::Estimator)
            .filter_map(|id| {
                let v = l.gains.get(id)?;
                (Some(v) != live.get(id)).then_some((id, v))
            })
            .collect()
    }

    /// Sends the view's estimator gains to the live run as one change (one history
    /// entry). On the CAN arm the first call only asks for confirmation.
    pub fn use_gains(&mut self, session: &mut Session, can_arm: bool) {
        let changes = self.changes_for(&session.scenario.gains);
        if changes.is_empty() {
            self.message = Some(("the live run already has these gains".into(), false));
            return;
        }
        if can_arm && !self.confirm {
            self.confirm = true;
            return;
        }
        self.confirm = false;
        let n = changes.len();
        session.request_gains_from(changes, "from replay");
        self.message = Some((format!("sent {n} gain(s) to the live run"), false));
    }

    pub fn show(&mut self, ctx: &egui::Context, session: &mut Session, can_arm: bool) {
        if !self.open {
            self.release();
        }
        self.poll();
        self.identify.show(ctx, session, can_arm);
        if !self.open {
            return;
        }
        let mut open = self.open;
        // Below the toolbar and clear of the E-STOP, over the plots.
        let below_toolbar = ctx.content_rect().left_top() + egui::vec2(380.0, 90.0);
        egui::Window::new(REPLAY_TITLE)
            .open(&mut open)
            .default_pos(below_toolbar)
            .default_size([760.0, 620.0])
            .constrain_to(super::window::floating_area(ctx))
            .show(ctx, |ui| self.ui(ui, session, can_arm));
        self.open = open;
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, session: &mut Session, can_arm: bool) {
        ui.horizontal(|ui| {
            let field = ui.add(
                egui::TextEdit::singleline(&mut self.path)
                    .hint_text("path of a .rrd or .csv recording")
                    .desired_width(360.0),
            );
            let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if ui
                .add_enabled(!self.is_loading(), egui::Button::new("Open"))
                .clicked()
                || enter
            {
                self.load();
            }
            if ui
                .add_enabled(self.browsing.is_none(), egui::Button::new("Browse…"))
                .on_hover_text("A file dialog (the desktop's portal); or type the path")
                .clicked()
            {
                self.browse();
            }
        });
        if let Some((text, is_error)) = &self.message {
            let colour = if *is_error {
                ERROR_RED
            } else {
                ui.visuals().weak_text_color()
            };
            ui.label(RichText::new(displayable(text)).color(colour));
        }
        if self.loaded.is_none() {
            ui.label(
                "Open a session recorded by adaptune (the GUI's Record, or adaptune run \
                 --rrd/--csv) to see what other estimator gains would have done on it.",
            );
            return;
        }
        // The actions first, so they stay in reach when the window is short (1280×800).
        ui.separator();
        self.actions(ui, session, can_arm);
        ui.separator();
        if let Some(loaded) = &mut self.loaded {
            estimator_controls(ui, loaded);
            ui.separator();
            results(ui, loaded);
        }
    }

    /// "Use these gains", "Pin as A/B reference" and "Identify…".
    fn actions(&mut self, ui: &mut egui::Ui, session: &mut Session, can_arm: bool) {
        ui.horizontal(|ui| {
            let use_text = if self.confirm {
                "Send to the real arm?"
            } else {
                "Use these gains"
            };
            if ui
                .button(use_text)
                .on_hover_text("Send the estimator gains set here to the live run as one change")
                .clicked()
            {
                self.use_gains(session, can_arm);
            }
            if self.confirm && ui.button("Cancel").clicked() {
                self.confirm = false;
            }
            pin_button(ui, loaded_reference(&self.loaded), session);
            if ui
                .add_enabled(
                    !self.identify.busy(),
                    egui::Button::new(super::identify_view::IDENTIFY_LABEL),
                )
                .on_hover_text(
                    "Fit the arm (masses, friction, inertia, torque scale, delay) to this \
                     session, and offer it as the arm to run on",
                )
                .clicked()
                && let Some(l) = &self.loaded
            {
                let ctx = ui.ctx().clone();
                self.identify.start(Arc::clone(&l.rec), Some(&ctx));
            }
        });
    }
}

fn loaded_reference(loaded: &Option<Loaded>) -> Option<&Result<Reference, String>> {
    loaded.as_ref().map(|l| &l.reference)
}

/// "Pin as A/B reference": the recording's last epoch, to compare the live run with.
fn pin_button(
    ui: &mut egui::Ui,
    reference: Option<&Result<Reference, String>>,
    session: &mut Session,
) {
    match reference {
        Some(Ok(r)) => {
            let pinned = session
                .reference
                .as_ref()
                .is_some_and(|p| p.label == r.label);
            let text = if pinned {
                "Pinned as A/B reference"
            } else {
                "Pin as A/B reference"
            };
            if ui
                .add_enabled(!pinned, egui::Button::new(text))
                .on_hover_text(
                    "Compare the live run with this recording: ghost lines on the plots, \
                     its figures beside the live ones under Metrics",
                )
                .clicked()
            {
                session.pin(r.clone());
            }
        }
        Some(Err(e)) => {
            ui.label(RichText::new(format!("cannot be a reference: {e}")).weak());
        }
        None => {}
    }
}

/// The law and the estimator gains of the law, as sliders with typed fields.
fn estimator_controls(ui: &mut egui::Ui, l: &mut Loaded) {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(RichText::new("Replay with").strong());
        for a in Algorithm::ALL {
            if ui
                .selectable_label(l.algorithm == a, a.to_string())
                .clicked()
                && l.algorithm != a
            {
                l.algorithm = a;
                changed = true;
            }
        }
        if ui
            .button("as recorded")
            .on_hover_text("Every gain and the law back to the recording's")
            .clicked()
        {
            l.gains = l.recorded_gains;
            l.algorithm = l.recorded_algorithm;
            changed = true;
        }
    });
    ui.label(
        RichText::new(
            "Estimator gains only: the tracking gains (Kr1, Kr2, Λ) move the arm, which a \
             replay of the recorded motion cannot show (try them with adaptune sweep).",
        )
        .small()
        .color(ui.visuals().weak_text_color()),
    );
    egui::Grid::new("replay-gains")
        .num_columns(4)
        .spacing([8.0, 2.0])
        .show(ui, |ui| {
            for id in GainId::all::<2>() {
                let def = id.def();
                if def.role != Role::Estimator || !def.laws.contains(&l.algorithm) {
                    continue;
                }
                let Some(mut v) = l.gains.get(id) else {
                    continue;
                };
                ui.label(displayable(&id.symbol()));
                let mut typed = v;
                let slider = egui::Slider::new(&mut v, def.slider_min..=def.slider_max)
                    .logarithmic(def.scale == Scale::Log)
                    .clamping(egui::SliderClamping::Never)
                    .show_value(false);
                let r1 = ui.add(slider).on_hover_text(def.doc_line());
                let r2 = ui.add(
                    egui::DragValue::new(&mut typed)
                        .speed(0.0)
                        .custom_formatter(|x, _| num(x)),
                );
                if r2.changed() {
                    v = typed;
                }
                let recorded = l.recorded_gains.get(id);
                let marker = if recorded == Some(v) {
                    RichText::new("as recorded").small().color(OK_GREEN)
                } else {
                    RichText::new(format!("recorded {}", recorded.map_or("?".into(), num)))
                        .small()
                        .color(PENDING_AMBER)
                };
                ui.label(marker);
                ui.end_row();
                if (r1.changed() || r2.changed()) && def.contains(v) && l.gains.set(id, v).is_ok() {
                    changed = true;
                }
            }
        });
    if changed {
        l.changed();
    }
}
