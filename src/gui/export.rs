//! Export from the plots: a CSV of the current epoch or of the visible window (from the
//! plot history, so at most 1 kHz and the last 10 minutes), and a PNG of the plot area
//! (egui's screenshot viewport command, cropped to where the plots were).
//!
//! Every file gets a fresh name (`adaptune-epoch3-YYYYmmdd-HHMMSS.csv`, …, with `-2`, …
//! if that exists) in [`ExportPanel::dir`]; nothing is ever overwritten. Reads the
//! [`Session`]'s history only.

use super::files::{absolute, unique_path};
use super::history::{History, HistoryRow, Series};
use super::session::Session;
use crossbeam_channel::{Receiver, bounded};
use eframe::egui;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::SystemTime;

/// The menu's entries (tests click them by these names).
pub const CSV_EPOCH_LABEL: &str = "CSV of this epoch";
pub const CSV_VIEW_LABEL: &str = "CSV of the visible window";
pub const PNG_LABEL: &str = "PNG of the plots";

/// The CSV's columns, in order: SI units, angles in degrees as plotted.
pub const CSV_HEADER: &str = "epoch,t_s,session_t_s,q1_deg,q2_deg,qd1_deg,qd2_deg,e1_deg,e2_deg,\
m_hat1_kg,m_hat2_kg,cond_w,lambda_min_w_nm2_per_kg2,R1_nm_per_kg_s,R2_nm_per_kg_s,\
wtheta_n1_nm2_per_kg,wtheta_n2_nm2_per_kg,tau1_nm,tau2_nm";

/// The series behind each value column of [`CSV_HEADER`], and whether it is stored as
/// log10.
const COLUMNS: [(Series, bool); 16] = [
    (Series::Q1Deg, false),
    (Series::Q2Deg, false),
    (Series::Qd1Deg, false),
    (Series::Qd2Deg, false),
    (Series::E1Deg, false),
    (Series::E2Deg, false),
    (Series::M1Kg, false),
    (Series::M2Kg, false),
    (Series::Log10CondW, true),
    (Series::Log10LambdaMinW, true),
    (Series::R1, false),
    (Series::R2, false),
    (Series::WErr1, false),
    (Series::WErr2, false),
    (Series::Tau1Nm, false),
    (Series::Tau2Nm, false),
];

/// Writes `rows` as CSV to `path`; returns how many rows.
pub fn write_csv(path: &Path, rows: impl Iterator<Item = HistoryRow>) -> std::io::Result<usize> {
    let mut out = std::io::BufWriter::new(std::fs::File::create_new(path)?);
    writeln!(out, "{CSV_HEADER}")?;
    let mut n = 0;
    for r in rows {
        write!(out, "{},{},{}", r.epoch, r.t_epoch_s, r.t_session_s)?;
        for (series, log) in COLUMNS {
            let v = f64::from(r.values[series as usize]);
            let v = if log { 10f64.powf(v) } else { v };
            write!(out, ",{v}")?;
        }
        writeln!(out)?;
        n += 1;
    }
    out.flush()?;
    Ok(n)
}

/// The export menu and its outcome.
pub struct ExportPanel {
    /// Where exports go (relative paths are against the current directory).
    pub dir: PathBuf,
    /// The last outcome: the text and whether it is an error.
    pub message: Option<(String, bool)>,
    /// A PNG whose screenshot is on its way.
    png: Option<Receiver<Result<PathBuf, String>>>,
    /// The clock for file names (tests pin it).
    pub now: fn() -> SystemTime,
}

impl Default for ExportPanel {
    fn default() -> Self {
        Self {
            dir: PathBuf::from("."),
            message: None,
            png: None,
            now: SystemTime::now,
        }
    }
}

impl ExportPanel {
    /// Writes the current epoch's samples.
    pub fn csv_epoch(&mut self, session: &Session) -> Result<PathBuf, String> {
        let epoch = session.epoch;
        let stem = format!("adaptune-epoch{epoch}");
        self.csv(
            &session.history,
            &stem,
            (f64::NEG_INFINITY, f64::INFINITY),
            Some(epoch),
        )
    }

    /// Writes the samples in the plots' time range (session time, s).
    pub fn csv_view(&mut self, session: &Session, view_s: (f64, f64)) -> Result<PathBuf, String> {
        self.csv(&session.history, "adaptune-view", view_s, None)
    }

    fn csv(
        &mut self,
        history: &History,
        stem: &str,
        range: (f64, f64),
        epoch: Option<u32>,
    ) -> Result<PathBuf, String> {
        let path = unique_path(&self.dir, stem, "csv", (self.now)());
        let result = write_csv(&path, history.rows(range, epoch))
            .map_err(|e| format!("cannot write {}: {e}", absolute(&path).display()));
        self.message = Some(match &result {
            Ok(n) => (
                format!("exported {n} samples to {}", absolute(&path).display()),
                false,
            ),
            Err(e) => (e.clone(), true),
        });
        result.map(|_| path)
    }

    /// Asks for a screenshot of the next frame; it is cropped to `plots` (points) and
    /// written when it arrives.
    pub fn png(&mut self, ctx: &egui::Context, plots: egui::Rect) {
        let path = unique_path(&self.dir, "adaptune-plots", "png", (self.now)());
        let (tx, rx) = bounded(1);
        let wake = ctx.clone();
        let ppp = ctx.pixels_per_point();
        ctx.request_screenshot(move |image: Arc<egui::ColorImage>| {
            let _ = tx.send(write_png(&path, &image, plots, ppp).map(|()| path));
            wake.request_repaint();
        });
        self.png = Some(rx);
        self.message = Some(("taking a screenshot of the plots…".into(), false));
    }

    /// Whether a PNG is on its way.
    pub fn png_pending(&self) -> bool {
        self.png.is_some()
    }

    /// Per frame: notices a finished PNG.
    pub fn poll(&mut self) {
        if let Some(rx) = &self.png
            && let Ok(result) = rx.try_recv()
        {
            self.png = None;
            self.message = Some(match result {
                Ok(path) => (format!("saved {}", absolute(&path).display()), false),
                Err(e) => (e, true),
            });
        }
    }

    /// The Export menu's entries.
    pub fn menu(
        &mut self,
        ui: &mut egui::Ui,
        session: &Session,
        view_s: (f64, f64),
        plots: Option<egui::Rect>,
    ) {
        if ui
            .button(CSV_EPOCH_LABEL)
            .on_hover_text(
                "Every stored sample of the current epoch (at most 1 kHz, the last 10 min)",
            )
            .clicked()
        {
            let _ = self.csv_epoch(session);
            ui.close();
        }
        if ui
            .button(CSV_VIEW_LABEL)
            .on_hover_text("The samples in the time range the plots show")
            .clicked()
        {
            let _ = self.csv_view(session, view_s);
            ui.close();
        }
        if ui
            .add_enabled(plots.is_some(), egui::Button::new(PNG_LABEL))
            .on_hover_text("A screenshot of the plot area, as on screen")
            .clicked()
            && let Some(rect) = plots
        {
            self.png(ui.ctx(), rect);
            ui.close();
        }
        ui.label(
            egui::RichText::new(format!("to {}", absolute(&self.dir).display()))
                .small()
                .weak(),
        );
    }
}

/// Crops `image` to `rect` (points at `ppp` pixels per point) and writes it as a PNG.
pub fn write_png(
    path: &Path,
    image: &egui::ColorImage,
    rect: egui::Rect,
    ppp: f32,
) -> Result<(), String> {
    let crop = image.region(&rect, Some(ppp));
    let [w, h] = crop.size;
    if w == 0 || h == 0 {
        return Err("the plot area was empty".into());
    }
    let file = std::fs::File::create_new(path)
        .map_err(|e| format!("cannot write {}: {e}", absolute(path).display()))?;
    let rgba: Vec<u8> = crop
        .pixels
        .iter()
        .flat_map(|c| {
            let [r, g, b, _] = c.to_srgba_unmultiplied();
            [r, g, b, 255]
        })
        .collect();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(std::io::BufWriter::new(file)),
        &rgba,
        w as u32,
        h as u32,
        image::ExtendedColorType::Rgba8,
    )
    .map_err(|e| format!("cannot encode {}: {e}", absolute(path).display()))
}
