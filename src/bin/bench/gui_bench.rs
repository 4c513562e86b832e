//! The GUI benchmark: whole-frame CPU time with 10 minutes of 1 kHz history, resident
//! memory, and (with a display) frame-to-frame time of the real window.

use super::median;
use adaptune::engine::sim_engine;
use eframe::egui;
use std::hint::black_box;
use std::time::Instant;

/// Resident memory of this process (MB), from /proc (Linux).
fn resident_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn frame_times_ms(
    ctx: &egui::Context,
    app: &mut adaptune::gui::AdaptuneApp,
    frames: usize,
) -> (f64, f64, f64) {
    let size = egui::vec2(1600.0, 1000.0);
    let mut times = Vec::with_capacity(frames);
    for i in 0..frames + 5 {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
            time: Some(i as f64 / 30.0),
            ..Default::default()
        };
        let start = Instant::now();
        let out = ctx.run_ui(input, |ui| app.show(ui));
        let primitives = ctx.tessellate(out.shapes, out.pixels_per_point);
        black_box(primitives);
        if i >= 5 {
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
    }
    times.sort_by(f64::total_cmp);
    let p95 = times[(times.len() * 95 / 100).min(times.len() - 1)];
    let max = times[times.len() - 1];
    (median(times), p95, max)
}

const HISTORY_SAMPLES: usize = 600_000;

/// The GUI on a stepped backend with 10 minutes of the real controller at 1 kHz in its
/// history (from the core simulation); also the resident memory before filling (MB).
fn filled_app() -> anyhow::Result<(adaptune::gui::AdaptuneApp, usize, f64)> {
    use adaptune::backend::{EndAction, Pacing};
    use adaptune::gui::session::TABLE2_PRESET;
    use adaptune::gui::{AdaptuneApp, Session};
    let scenario = adaptune::config::scenario_from_str(TABLE2_PRESET, "table2")?;
    let session = Session::spawn(scenario.clone(), Pacing::Stepped, EndAction::Continue, None)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut app = AdaptuneApp::new(session);
    let rss_empty = resident_mb().unwrap_or(0.0);
    let (mut sim, _) = sim_engine(&scenario)?;
    // ADAPTUNE_BENCH_SAMPLES overrides the history length (to compare with an empty one).
    let samples = std::env::var("ADAPTUNE_BENCH_SAMPLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(HISTORY_SAMPLES);
    for _ in 0..samples {
        let s = sim.period()?;
        app.session.history.push(0, scenario.dt_secs(), &s);
        app.session.metrics.push(&s);
        app.session.latest = Some(s);
    }
    Ok((app, samples, rss_empty))
}

/// Frame-to-frame times of a real window (ms): follow mode, then zoomed out.
#[derive(Default)]
struct WindowTimes {
    follow_ms: Vec<f64>,
    all_ms: Vec<f64>,
    rss_mb: f64,
}

struct WindowBench {
    app: adaptune::gui::AdaptuneApp,
    frame: usize,
    last: Option<Instant>,
    times: std::sync::Arc<std::sync::Mutex<WindowTimes>>,
}

const WINDOW_FRAMES: usize = 150;

impl eframe::App for WindowBench {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        let n = WINDOW_FRAMES;
        if let (Some(last), Ok(mut t)) = (self.last, self.times.lock()) {
            let ms = (now - last).as_secs_f64() * 1e3;
            match self.frame {
                f if (20..20 + n).contains(&f) => t.follow_ms.push(ms),
                f if (40 + n..40 + 2 * n).contains(&f) => t.all_ms.push(ms),
                _ => {}
            }
            t.rss_mb = resident_mb().unwrap_or(0.0);
        }
        self.last = Some(now);
        if self.frame == 30 + n {
            self.app.plots.show_all(&self.app.session.history);
        }
        self.app.show(ui);
        self.frame += 1;
        if self.frame > 45 + 2 * n {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ui.ctx().request_repaint();
    }
}

pub fn bench_gui_window() -> anyhow::Result<()> {
    let (app, samples, _) = filled_app()?;
    let times = std::sync::Arc::new(std::sync::Mutex::new(WindowTimes::default()));
    let shared = times.clone();
    let mut options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([1600.0, 1000.0]),
        ..Default::default()
    };
    // Time the frames themselves, not the display's refresh.
    options.wgpu_options.surface.present_mode = eframe::wgpu::PresentMode::AutoNoVsync;
    eframe::run_native(
        "adaptune-bench",
        options,
        Box::new(move |_cc| {
            Ok(Box::new(WindowBench {
                app,
                frame: 0,
                last: None,
                times: shared,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    let t = times
        .lock()
        .map_err(|_| anyhow::anyhow!("the timing lock was poisoned"))?;
    let stats = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        let p95 = v.get(v.len() * 95 / 100).copied().unwrap_or(f64::NAN);
        (median(v), p95)
    };
    let (f50, f95) = stats(&t.follow_ms);
    let (a50, a95) = stats(&t.all_ms);
    println!(
        "real window 1600x1000, {samples} samples of 1 kHz history, frame to frame incl. rendering:"
    );
    println!("  follow mode, 20 s window: median {f50:.1} ms, p95 {f95:.1} ms");
    println!("  zoomed out to all 10 min: median {a50:.1} ms, p95 {a95:.1} ms");
    println!("resident memory with the window open: {:.0} MB", t.rss_mb);
    Ok(())
}

pub fn bench_gui() -> anyhow::Result<()> {
    let rss_start = resident_mb().unwrap_or(0.0);
    let (mut app, samples, rss_empty) = filled_app()?;
    let rss_full = resident_mb().unwrap_or(0.0);
    let ctx = egui::Context::default();
    let (f50, f95, fmax) = frame_times_ms(&ctx, &mut app, 200);
    let follow_points = app.plots.last_points_drawn;
    app.plots.show_all(&app.session.history);
    let (a50, a95, amax) = frame_times_ms(&ctx, &mut app, 200);
    let all_points = app.plots.last_points_drawn;
    let rss_end = resident_mb().unwrap_or(0.0);
    let span_s = app.session.history.latest_t_s() - app.session.history.oldest_t_s();
    println!(
        "GUI frame, 1600x1000, {samples} samples ({span_s:.0} s of 1 kHz history), CPU side \
         (egui layout + tessellation, no GPU):"
    );
    println!(
        "  follow mode, 20 s window: median {f50:.2} ms, p95 {f95:.2} ms, max {fmax:.2} ms ({follow_points} points drawn)"
    );
    println!(
        "  zoomed out to all 10 min: median {a50:.2} ms, p95 {a95:.2} ms, max {amax:.2} ms ({all_points} points drawn)"
    );
    println!(
        "resident memory: {rss_start:.0} MB at start, {rss_empty:.0} MB with the empty history \
         allocated, {rss_full:.0} MB with 10 min stored, {rss_end:.0} MB after drawing"
    );
    Ok(())
}
