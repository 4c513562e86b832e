//! The GUI benchmark: whole-frame CPU time with 10 minutes of 1 kHz history, the area the
//! renderer has to shade per frame (overdraw), resident memory, and (with a display) the
//! frame-to-frame time of the real window against a bare window of the same size.
//!
//! The real-window run alternates blocks of frames of the app and of a bare window (one
//! label, nothing else) in the same window, so both see the same load, renderer and
//! surface; `ADAPTUNE_BENCH_SIZE=1280x800` picks another window size.

use super::median;
use adaptune::backend::{Command, EndAction, Pacing};
use adaptune::gui::session::TABLE2_PRESET;
use adaptune::gui::{AdaptuneApp, Session};
use eframe::egui;
use egui::epaint::{ClippedPrimitive, Primitive};
use egui::{Pos2, Rect};
use std::hint::black_box;
use std::time::Instant;

/// Resident memory of this process (MB), from /proc (Linux).
pub(crate) fn resident_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// The window size (points) from `ADAPTUNE_BENCH_SIZE=WxH`, default 1600×1000.
pub(crate) fn window_size() -> egui::Vec2 {
    std::env::var("ADAPTUNE_BENCH_SIZE")
        .ok()
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some(egui::vec2(w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or(egui::vec2(1600.0, 1000.0))
}

/// The area of a polygon (shoelace), px².
fn polygon_area(p: &[Pos2]) -> f32 {
    let n = p.len();
    let twice: f32 = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum();
    twice.abs() / 2.0
}

/// A triangle clipped to a rectangle (Sutherland–Hodgman against the four edges).
fn clip_to_rect(triangle: [Pos2; 3], r: Rect) -> Vec<Pos2> {
    let mut poly = triangle.to_vec();
    let edges: [fn(Pos2, Rect) -> f32; 4] = [
        |p, r| p.x - r.min.x,
        |p, r| r.max.x - p.x,
        |p, r| p.y - r.min.y,
        |p, r| r.max.y - p.y,
    ];
    for inside in edges {
        poly = clip_edge(&poly, r, inside);
        if poly.is_empty() {
            break;
        }
    }
    poly
}

/// One Sutherland–Hodgman step: the part of `poly` where `inside(p, r) >= 0`.
fn clip_edge(poly: &[Pos2], r: Rect, inside: fn(Pos2, Rect) -> f32) -> Vec<Pos2> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (da, db) = (inside(a, r), inside(b, r));
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

/// A software rasteriser (llvmpipe) shades whole blocks of 4×4 pixels: a thin line or a
/// glyph costs every block it touches, not just its area.
const BLOCK_PX: f32 = 4.0;

/// The 4×4 blocks a convex polygon touches: per block row, the span of its x extent.
fn blocks_touched(poly: &[Pos2]) -> f64 {
    let (y0, y1) = poly
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y), b.max(p.y))
        });
    if poly.len() < 3 || polygon_area(poly) <= 0.0 {
        return 0.0;
    }
    let mut blocks = 0.0;
    let mut row = (y0 / BLOCK_PX).floor();
    while row * BLOCK_PX < y1 {
        let band = Rect::from_min_max(
            egui::pos2(f32::NEG_INFINITY, row * BLOCK_PX),
            egui::pos2(f32::INFINITY, (row + 1.0) * BLOCK_PX),
        );
        let mut clipped = poly.to_vec();
        for inside in [
            |p: Pos2, r: Rect| p.y - r.min.y,
            |p: Pos2, r: Rect| r.max.y - p.y,
        ] {
            clipped = clip_edge(&clipped, band, inside);
        }
        if clipped.len() >= 3 && polygon_area(&clipped) > 1e-3 {
            let (x0, x1) = clipped
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.x), b.max(p.x))
                });
            blocks += f64::from((x1 / BLOCK_PX).ceil() - (x0 / BLOCK_PX).floor());
        }
        row += 1.0;
    }
    blocks
}

/// What a frame asks the renderer to do: the area of every triangle inside its clip
/// rectangle (px²), the 4×4 blocks they touch (counted once per triangle), and the
/// triangle count.
#[derive(Debug, Default, Clone, Copy)]
pub struct Overdraw {
    pub shaded_px: f64,
    pub blocks: f64,
    pub triangles: usize,
}

fn overdraw(primitives: &[ClippedPrimitive], pixels_per_point: f32) -> Overdraw {
    let mut out = Overdraw::default();
    let detail = std::env::var_os("ADAPTUNE_BENCH_DETAIL").is_some();
    for p in primitives {
        let Primitive::Mesh(mesh) = &p.primitive else {
            continue;
        };
        if detail {
            let (a, blocks) = mesh.indices.chunks_exact(3).fold((0.0, 0.0), |(a, b), t| {
                let v = |i: u32| mesh.vertices[i as usize].pos;
                let poly = clip_to_rect([v(t[0]), v(t[1]), v(t[2])], p.clip_rect);
                (a + polygon_area(&poly), b + blocks_touched(&poly))
            });
            println!(
                "    clip {:?}: {} tris, {:.0} px2, {:.0} blocks ({:.2}x clip)",
                p.clip_rect,
                mesh.indices.len() / 3,
                a,
                blocks,
                blocks * 16.0 / f64::from(p.clip_rect.area())
            );
        }
        for t in mesh.indices.chunks_exact(3) {
            let v = |i: u32| mesh.vertices[i as usize].pos;
            let s = pixels_per_point;
            let tri = [v(t[0]), v(t[1]), v(t[2])].map(|p| egui::pos2(p.x * s, p.y * s));
            let clip = Rect::from_min_max(
                egui::pos2(p.clip_rect.min.x * s, p.clip_rect.min.y * s),
                egui::pos2(p.clip_rect.max.x * s, p.clip_rect.max.y * s),
            );
            let poly = clip_to_rect(tri, clip);
            out.shaded_px += f64::from(polygon_area(&poly));
            out.blocks += blocks_touched(&poly);
            out.triangles += 1;
        }
    }
    out
}

/// A bare window's content: one label, as in eframe's hello world.
fn bare_ui(ui: &mut egui::Ui) {
    egui::CentralPanel::default().show(ui, |ui| ui.label("bare eframe window"));
}

/// CPU time of `frames` frames (layout and tessellation) and the last frame's overdraw.
fn frame_times_ms(
    ctx: &egui::Context,
    mut show: impl FnMut(&mut egui::Ui),
    frames: usize,
) -> ((f64, f64, f64), Overdraw) {
    let size = window_size();
    let mut times = Vec::with_capacity(frames);
    let mut last = Overdraw::default();
    for i in 0..frames + 5 {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
            time: Some(i as f64 / 30.0),
            ..Default::default()
        };
        let start = Instant::now();
        let out = ctx.run_ui(input, &mut show);
        let primitives = ctx.tessellate(out.shapes, out.pixels_per_point);
        if i >= 5 {
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        if i + 1 == frames + 5 || std::env::var_os("ADAPTUNE_BENCH_DETAIL").is_none() {
            last = overdraw(&primitives, out.pixels_per_point);
        }
        black_box(primitives);
    }
    times.sort_by(f64::total_cmp);
    let p95 = times[(times.len() * 95 / 100).min(times.len() - 1)];
    let max = times[times.len() - 1];
    ((median(times), p95, max), last)
}

const HISTORY_SAMPLES: u64 = 600_000;
/// Periods stepped between drains of the GUI's telemetry (its queue holds 2560 samples).
const FILL_CHUNK: u64 = 2000;

/// The GUI on a stepped backend after 10 minutes of the Table 2 run at 1 kHz (through the
/// backend and the session, as the window gets them); also the resident memory before
/// filling (MB).
fn filled_app() -> anyhow::Result<(AdaptuneApp, u64, f64)> {
    let scenario = adaptune::config::scenario_from_str(TABLE2_PRESET, "table2")?;
    let mut session = Session::spawn(scenario, Pacing::Stepped, EndAction::Continue, None)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let rss_empty = resident_mb().unwrap_or(0.0);
    // ADAPTUNE_BENCH_SAMPLES overrides the history length (to compare with an empty one).
    let samples = std::env::var("ADAPTUNE_BENCH_SAMPLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(HISTORY_SAMPLES);
    session.command(Command::Start, "start");
    let mut done = 0;
    while done < samples {
        let n = FILL_CHUNK.min(samples - done);
        session
            .step_backend(n)
            .map_err(|e| anyhow::anyhow!("filling the history: {e}"))?;
        done += n;
    }
    Ok((AdaptuneApp::new(session), samples, rss_empty))
}

/// What the real window shows in a block of frames.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Bare,
    Follow,
    All,
}

/// Blocks of frames, alternating so that load changes hit both alike.
const SCHEDULE: [Phase; 16] = [
    Phase::Bare,
    Phase::Follow,
    Phase::Bare,
    Phase::All,
    Phase::Bare,
    Phase::Follow,
    Phase::Bare,
    Phase::All,
    Phase::Bare,
    Phase::Follow,
    Phase::Bare,
    Phase::All,
    Phase::Bare,
    Phase::Follow,
    Phase::Bare,
    Phase::All,
];

/// CPU time of the whole process, every thread (the renderer's included), in ms.
fn process_cpu_ms() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut ru) };
    if rc != 0 {
        return f64::NAN;
    }
    let ms = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
    ms(ru.ru_utime) + ms(ru.ru_stime)
}
/// Frames per block, and how many at the start of a block are not timed.
const BLOCK_FRAMES: usize = 40;
const SETTLE_FRAMES: usize = 5;

/// Frame-to-frame times of the real window (ms) per phase, and the process's CPU time
/// per frame of each block (ms).
#[derive(Default)]
struct WindowTimes {
    bare_ms: Vec<f64>,
    follow_ms: Vec<f64>,
    all_ms: Vec<f64>,
    bare_cpu_ms: Vec<f64>,
    follow_cpu_ms: Vec<f64>,
    all_cpu_ms: Vec<f64>,
    rss_mb: f64,
}

struct WindowBench {
    app: AdaptuneApp,
    frame: usize,
    last: Option<Instant>,
    block_cpu_start_ms: f64,
    times: std::sync::Arc<std::sync::Mutex<WindowTimes>>,
}

impl eframe::App for WindowBench {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        eframe::App::clear_color(&self.app, visuals)
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        let block = self.frame / BLOCK_FRAMES;
        let in_block = self.frame % BLOCK_FRAMES;
        let Some(&phase) = SCHEDULE.get(block) else {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        };
        // The time since the previous frame belongs to the frame drawn then, of the same
        // block when `in_block > SETTLE_FRAMES`.
        if let (Some(last), Ok(mut t)) = (self.last, self.times.lock())
            && in_block > SETTLE_FRAMES
        {
            let ms = (now - last).as_secs_f64() * 1e3;
            match phase {
                Phase::Bare => t.bare_ms.push(ms),
                Phase::Follow => t.follow_ms.push(ms),
                Phase::All => t.all_ms.push(ms),
            }
            t.rss_mb = resident_mb().unwrap_or(0.0);
            if in_block == BLOCK_FRAMES - 1 {
                let per_frame = (process_cpu_ms() - self.block_cpu_start_ms)
                    / (BLOCK_FRAMES - 1 - SETTLE_FRAMES) as f64;
                match phase {
                    Phase::Bare => t.bare_cpu_ms.push(per_frame),
                    Phase::Follow => t.follow_cpu_ms.push(per_frame),
                    Phase::All => t.all_cpu_ms.push(per_frame),
                }
            }
        }
        if in_block == SETTLE_FRAMES {
            self.block_cpu_start_ms = process_cpu_ms();
        }
        self.last = Some(now);
        if in_block == 0 {
            match phase {
                Phase::All => self.app.plots.show_all(&self.app.session.history),
                Phase::Follow => self.app.plots.follow = true,
                Phase::Bare => {}
            }
        }
        match phase {
            Phase::Bare => bare_ui(ui),
            Phase::Follow | Phase::All => self.app.show(ui),
        }
        self.frame += 1;
        ui.ctx().request_repaint();
    }
}

fn stats(v: &[f64]) -> (f64, f64) {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let p95 = v.get(v.len() * 95 / 100).copied().unwrap_or(f64::NAN);
    (median(v), p95)
}

pub fn bench_gui_window() -> anyhow::Result<()> {
    let (app, samples, _) = filled_app()?;
    let times = std::sync::Arc::new(std::sync::Mutex::new(WindowTimes::default()));
    let shared = times.clone();
    let size = window_size();
    let mut options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size(size),
        ..Default::default()
    };
    // Time the frames themselves, not the display's refresh.
    options.wgpu_options.surface.present_mode = eframe::wgpu::PresentMode::AutoNoVsync;
    eframe::run_native(
        "adaptune-bench",
        options,
        Box::new(move |cc| {
            // As the window starts: no feathering on a software renderer.
            match adaptune::gui::renderer::configure(cc) {
                Some(name) => println!("software renderer ({name}): smooth lines off"),
                None => println!("GPU renderer: smooth lines on"),
            }
            Ok(Box::new(WindowBench {
                app,
                frame: 0,
                last: None,
                block_cpu_start_ms: 0.0,
                times: shared,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    let t = times
        .lock()
        .map_err(|_| anyhow::anyhow!("the timing lock was poisoned"))?;
    let (b50, b95) = stats(&t.bare_ms);
    let (f50, f95) = stats(&t.follow_ms);
    let (a50, a95) = stats(&t.all_ms);
    println!(
        "real window {}x{}, {samples} samples of 1 kHz history, frame to frame incl. rendering \
         (blocks of app and bare frames alternating in one window):",
        size.x, size.y
    );
    let (bc, _) = stats(&t.bare_cpu_ms);
    let (fc, _) = stats(&t.follow_cpu_ms);
    let (ac, _) = stats(&t.all_cpu_ms);
    println!("  bare window: median {b50:.1} ms, p95 {b95:.1} ms; CPU {bc:.1} ms per frame");
    println!(
        "  follow mode, 20 s window: median {f50:.1} ms, p95 {f95:.1} ms ({:.2}x the bare window); \
         CPU {fc:.1} ms per frame ({:.2}x)",
        f50 / b50,
        fc / bc
    );
    println!(
        "  zoomed out to all 10 min: median {a50:.1} ms, p95 {a95:.1} ms ({:.2}x the bare window); \
         CPU {ac:.1} ms per frame ({:.2}x)",
        a50 / b50,
        ac / bc
    );
    println!("resident memory with the window open: {:.0} MB", t.rss_mb);
    Ok(())
}

pub fn bench_gui() -> anyhow::Result<()> {
    let rss_start = resident_mb().unwrap_or(0.0);
    let (mut app, samples, rss_empty) = filled_app()?;
    let rss_full = resident_mb().unwrap_or(0.0);
    let size = window_size();
    let ctx = egui::Context::default();
    let ((f50, f95, fmax), follow_od) = frame_times_ms(&ctx, |ui| app.show(ui), 200);
    let follow_points = app.plots.last_points_drawn;
    app.plots.show_all(&app.session.history);
    let ((a50, a95, amax), all_od) = frame_times_ms(&ctx, |ui| app.show(ui), 200);
    let all_points = app.plots.last_points_drawn;
    let bare_ctx = egui::Context::default();
    let ((b50, _, _), bare_od) = frame_times_ms(&bare_ctx, bare_ui, 100);
    let rss_end = resident_mb().unwrap_or(0.0);
    let span_s = app.session.history.latest_t_s() - app.session.history.oldest_t_s();
    let window_px = f64::from(size.x * size.y);
    println!(
        "GUI frame, {}x{}, {samples} samples ({span_s:.0} s of 1 kHz history), CPU side \
         (egui layout + tessellation, no GPU):",
        size.x, size.y
    );
    println!(
        "  follow mode, 20 s window: median {f50:.2} ms, p95 {f95:.2} ms, max {fmax:.2} ms ({follow_points} points drawn)"
    );
    println!(
        "  zoomed out to all 10 min: median {a50:.2} ms, p95 {a95:.2} ms, max {amax:.2} ms ({all_points} points drawn)"
    );
    println!("  bare window: median {b50:.2} ms");
    println!(
        "what the renderer shades per frame, x the window: triangle area inside its clip, \
         and 4x4 blocks touched (llvmpipe shades whole blocks):"
    );
    let window_blocks = window_px / f64::from(BLOCK_PX * BLOCK_PX);
    for (what, od) in [
        ("follow mode", follow_od),
        ("all 10 min", all_od),
        ("bare window", bare_od),
    ] {
        println!(
            "  {what}: area {:.2}x, blocks {:.2}x ({} triangles)",
            od.shaded_px / window_px,
            od.blocks / window_blocks,
            od.triangles
        );
    }
    println!(
        "resident memory: {rss_start:.0} MB at start, {rss_empty:.0} MB with the empty history \
         allocated, {rss_full:.0} MB with 10 min stored, {rss_end:.0} MB after drawing"
    );
    Ok(())
}
