//! The PNG of `adaptune identify --plot`: per joint, the recorded against the fitted
//! commanded torque over the fit range, and the held-out validation's q (recorded,
//! identified arm, nominal arm) with its prediction error. Each series is drawn as its
//! envelope per pixel column ([`super::envelope`]), so a 10-minute session shows every
//! excursion. The text is drawn with the DejaVu Sans font built into the binary
//! (`assets/fonts/`), so no system font is needed. Owns the layout, not the figures:
//! those come from [`crate::identify::Identified`].

use super::envelope::envelope;
use crate::identify::{Identified, Validation};
use crate::numfmt::num;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The image's size (pixels).
pub const WIDTH_PX: u32 = 1920;
pub const HEIGHT_PX: u32 = 1080;

/// The value of the PNG's `Software` text chunk, by which the output plan knows a plot it
/// may replace ([`crate::files::output_plan::PLOT_SOFTWARE`]).
pub use crate::files::output_plan::PLOT_SOFTWARE;

const FONT: &str = "sans-serif";
const RECORDED: RGBColor = RGBColor(40, 40, 40);
const IDENTIFIED: RGBColor = RGBColor(31, 119, 180);
const NOMINAL: RGBColor = RGBColor(230, 97, 1);

/// Why the plot could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw the plot: {0}")]
pub struct PlotError(String);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type Drawn = Result<(), Box<dyn std::error::Error>>;

/// One line of a panel: its legend text, colour, line width (px) and (x, y) points. The
/// recording is drawn wide and first, so a model that matches it exactly still lets it
/// show at the edges.
struct Series {
    label: String,
    color: RGBColor,
    width_px: u32,
    points: Vec<(f64, f64)>,
}

impl Series {
    fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        let width_px = if color == RECORDED { 2 } else { 1 };
        Series {
            label: label.into(),
            color,
            width_px,
            points,
        }
    }
}

/// The font, registered with plotters once per process.
fn register_font() -> Result<(), PlotError> {
    static DONE: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes)
            .map_err(|_| "the built-in font does not load".to_string())
    })
    .clone()
    .map_err(PlotError)
}

/// The PNG of an identification of `session`, with its text (every title and note, one
/// a line) in an iTXt `Description` chunk and [`PLOT_SOFTWARE`] in a tEXt `Software`.
pub fn identify_png(session: &Path, ident: &Identified) -> Result<Vec<u8>, PlotError> {
    register_font()?;
    let mut rgb = vec![255u8; (WIDTH_PX * HEIGHT_PX * 3) as usize];
    let mut text = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH_PX, HEIGHT_PX)).into_drawing_area();
        draw(&root, session, ident, &mut text).map_err(|e| PlotError(e.to_string()))?;
        root.present().map_err(|e| PlotError(e.to_string()))?;
    }
    encode(&rgb, &text.join("\n")).map_err(|e| PlotError(format!("PNG encoding: {e}")))
}

fn encode(rgb: &[u8], description: &str) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, WIDTH_PX, HEIGHT_PX);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.add_text_chunk("Software".into(), PLOT_SOFTWARE.into())?;
    enc.add_itxt_chunk("Description".into(), description.into())?;
    let mut writer = enc.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

fn draw(root: &Area, session: &Path, ident: &Identified, text: &mut Vec<String>) -> Drawn {
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(70);
    let title = format!("adaptune identify {}", session.display());
    let mut sub = format!(
        "fitted over t = {} s to {} s ({} windows of {} s) · condition number {} · delay {} period(s)",
        num(ident.fit_from_s),
        num(ident.fit_to_s),
        ident.windows,
        num(ident.window_s),
        num(ident.condition),
        ident.delay.periods
    );
    if let Some(v) = &ident.validation {
        sub += &format!(
            " · validated on t = {} s to {} s",
            num(v.from_s),
            num(v.to_s)
        );
    }
    head.draw(&Text::new(title.as_str(), (20, 8), (FONT, 28).into_font()))?;
    head.draw(&Text::new(sub.as_str(), (20, 42), (FONT, 19).into_font()))?;
    text.extend([title, sub]);
    let panels = body.split_evenly((2, 3));
    for joint in 0..2 {
        let row = &panels[3 * joint..3 * joint + 3];
        torque_panel(&row[0], ident, joint, text)?;
        match &ident.validation {
            Some(v) => {
                q_panel(&row[1], v, joint, text)?;
                error_panel(&row[2], v, joint, text)?;
            }
            None => {
                let note = ident
                    .notes
                    .iter()
                    .find(|n| n.starts_with("no held-out validation"))
                    .cloned()
                    .unwrap_or_else(|| "no held-out validation".into());
                let title = format!("Joint {}: no held-out validation", joint + 1);
                message_panel(&row[1], &title, &note, text)?;
                let advice = "give --validate-split below 1 (default 0.7) to hold out the end of the session and validate the identified arm on it";
                message_panel(&row[2], &title, advice, text)?;
            }
        }
    }
    Ok(())
}

fn torque_panel(area: &Area, ident: &Identified, joint: usize, text: &mut Vec<String>) -> Drawn {
    let pts = &ident.torque.points[joint];
    let Some(fit) = ident.joints.iter().find(|j| j.joint == joint) else {
        let title = format!("Joint {}: torque not fitted", joint + 1);
        return message_panel(area, &title, "this joint is not in --joints", text);
    };
    let title = format!(
        "Joint {}: commanded torque, R² = {}, residual RMS {} N·m",
        joint + 1,
        num(fit.r2),
        num(fit.residual_rms_nm)
    );
    let window_ms = num(ident.window_s * 1e3);
    let series = [
        Series::new(
            format!("recorded (mean per {window_ms} ms window)"),
            RECORDED,
            pts.iter().map(|p| (p.0, p.1)).collect(),
        ),
        Series::new(
            "fitted (identified arm)",
            IDENTIFIED,
            pts.iter().map(|p| (p.0, p.2)).collect(),
        ),
    ];
    text.push(title.clone());
    let note = "gaps: windows near zero velocity, left out of the fit";
    chart_panel(area, &title, Some(note), "τ (N·m)", &series)
}

fn q_panel(area: &Area, v: &Validation, joint: usize, text: &mut Vec<String>) -> Drawn {
    let pts = &v.trace.points[joint];
    let title = format!(
        "Joint {}: held-out q, RMS error identified {}°, nominal {}°",
        joint + 1,
        num(v.identified_rms_deg[joint]),
        num(v.nominal_rms_deg[joint])
    );
    let series = [
        Series::new(
            "recorded",
            RECORDED,
            pts.iter().map(|p| (p.0, p.1)).collect(),
        ),
        Series::new(
            "nominal arm",
            NOMINAL,
            pts.iter().map(|p| (p.0, p.3)).collect(),
        ),
        Series::new(
            "identified arm",
            IDENTIFIED,
            pts.iter().map(|p| (p.0, p.2)).collect(),
        ),
    ];
    text.push(title.clone());
    chart_panel(area, &title, None, "q (°)", &series)
}

fn error_panel(area: &Area, v: &Validation, joint: usize, text: &mut Vec<String>) -> Drawn {
    let pts = &v.trace.points[joint];
    let title = format!(
        "Joint {}: q predicted − recorded, {} s horizons",
        joint + 1,
        num(v.horizon_s)
    );
    let series = [
        Series::new(
            "nominal arm",
            NOMINAL,
            pts.iter().map(|p| (p.0, p.3 - p.1)).collect(),
        ),
        Series::new(
            "identified arm",
            IDENTIFIED,
            pts.iter().map(|p| (p.0, p.2 - p.1)).collect(),
        ),
    ];
    text.push(title.clone());
    chart_panel(area, &title, None, "q error (°)", &series)
}

/// A panel with only its title and a message (no data to draw).
fn message_panel(area: &Area, title: &str, message: &str, text: &mut Vec<String>) -> Drawn {
    area.draw(&Text::new(title, (20, 12), (FONT, 21).into_font()))?;
    let (w, h) = area.dim_in_pixel();
    area.draw(&Rectangle::new(
        [(10, 45), (w as i32 - 10, h as i32 - 10)],
        RGBColor(200, 200, 200),
    ))?;
    for (i, line) in wrap(message, 52).iter().enumerate() {
        let y = h as i32 / 2 - 20 + 26 * i as i32;
        area.draw(&Text::new(line.as_str(), (30, y), (FONT, 19).into_font()))?;
    }
    text.extend([title.to_string(), message.to_string()]);
    Ok(())
}

/// `s` broken at spaces into lines of at most about `width` characters.
fn wrap(s: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in s.split(' ') {
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The x and y ranges of `series`, with a margin around y (and a unit range around a
/// constant).
fn ranges(series: &[Series]) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let finite = |f: fn(&(f64, f64)) -> f64| {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for v in series.iter().flat_map(|s| s.points.iter().map(f)) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if lo > hi {
            (0.0, 1.0)
        } else if lo == hi {
            (lo - 1.0, hi + 1.0)
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = finite(|p| p.0);
    let (y0, y1) = finite(|p| p.1);
    let pad = 0.06 * (y1 - y0);
    (x0..x1, (y0 - pad)..(y1 + pad))
}

/// A panel: its title, a legend row (and an optional note) above the chart, then the
/// series, each as its envelope per pixel column when it has more points than columns.
fn chart_panel(
    area: &Area,
    title: &str,
    note: Option<&str>,
    y_desc: &str,
    series: &[Series],
) -> Drawn {
    let (head, body) = area.split_vertically(if note.is_some() { 76 } else { 58 });
    head.draw(&Text::new(title, (16, 6), (FONT, 21).into_font()))?;
    let label_font: TextStyle = (FONT, 15).into_font().into();
    let mut x = 80;
    for s in series {
        let y = 40;
        head.draw(&PathElement::new(
            vec![(x, y), (x + 26, y)],
            s.color.stroke_width(3),
        ))?;
        head.draw(&Text::new(
            s.label.as_str(),
            (x + 32, y - 8),
            label_font.clone(),
        ))?;
        let (w, _) = head.estimate_text_size(&s.label, &label_font)?;
        x += 32 + w as i32 + 28;
    }
    if let Some(note) = note {
        let style = (FONT, 14).into_font().color(&RGBColor(110, 110, 110));
        head.draw(&Text::new(note, (80, 56), style))?;
    }
    let (xr, yr) = ranges(series);
    let mut chart = ChartBuilder::on(&body)
        .margin_left(12)
        .margin_right(16)
        .margin_bottom(10)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(xr.clone(), yr)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(8)
        .y_labels(8)
        .draw()?;
    let columns = chart.plotting_area().dim_in_pixel().0.max(1) as usize;
    for s in series {
        let stroke = s.color.stroke_width(s.width_px);
        if s.points.len() <= columns {
            chart.draw_series(LineSeries::new(s.points.iter().copied(), stroke))?;
            continue;
        }
        // The band: each pixel column filled from its least to its greatest value (a
        // vertical line per column, which never strays as a thin polygon's fill can),
        // then the band's upper and lower edges.
        let fill = s.color.mix(0.3).stroke_width(1);
        for run in envelope(s.points.iter().copied(), xr.start, xr.end, columns) {
            chart.draw_series(
                run.iter()
                    .map(|c| PathElement::new(vec![(c.x, c.min), (c.x, c.max)], fill)),
            )?;
            let upper: Vec<(f64, f64)> = run.iter().map(|c| (c.x, c.max)).collect();
            let lower: Vec<(f64, f64)> = run.iter().map(|c| (c.x, c.min)).collect();
            chart.draw_series([upper, lower].map(|edge| PathElement::new(edge, stroke)))?;
        }
    }
    Ok(())
}
