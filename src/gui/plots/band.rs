//! The envelope of a chattering series as one plot item: a single triangle mesh, two
//! triangles per pixel column, no outline and no feathering.
//!
//! Drawn as a line, a signal that chatters every sample becomes a zig-zag of segments
//! from min to max in every column, each shaded over the whole band height with
//! anti-aliased edges: several times the band's area per trace, and tens of thousands of
//! triangles per frame for a software renderer. As a mesh the band is shaded once.

use super::super::history::BandPoint;
use eframe::egui;
use egui::{Color32, Mesh, Shape, Ui};
use egui_plot::{PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoint, PlotTransform};
use std::ops::RangeInclusive;
use std::sync::Arc;

/// Column positions snap to multiples of this (physical pixels, at 1 point per pixel).
const SNAP_PX: f32 = 4.0;
/// Columns whose edges stay within this of a run's first column join its quad (px).
const FLAT_PX: f32 = 1.0;

/// A min/max envelope over borrowed columns.
pub struct Band<'a> {
    base: PlotItemBase,
    points: &'a [BandPoint],
    fill: Color32,
    /// Whether the envelope counts for the automatic y-range.
    in_bounds: bool,
    /// Columns thinner than this are widened about their middle (px), so that a smooth
    /// trace drawn as its envelope keeps its flat stretches.
    min_px: f32,
}

impl<'a> Band<'a> {
    /// `fill` should be translucent (it is drawn under the traces' lines).
    pub fn new(name: &str, points: &'a [BandPoint], fill: Color32, in_bounds: bool) -> Self {
        Self {
            base: PlotItemBase::new(format!("{name} envelope")),
            points,
            fill,
            in_bounds,
            min_px: 0.0,
        }
    }

    /// Draws every column at least `px` tall.
    pub fn min_thickness(mut self, px: f32) -> Self {
        self.min_px = px;
        self
    }
}

impl PlotItem for Band<'_> {
    fn shapes(&self, _ui: &Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        if self.points.len() < 2 {
            return;
        }
        let mut mesh = Mesh::default();
        let to_screen = |p: &BandPoint| {
            // Columns on the 4-pixel grid a software rasteriser shades in.
            let x = (transform.position_from_point_x(p.t_s) / SNAP_PX).round() * SNAP_PX;
            let lo = transform.position_from_point_y(f64::from(p.lo));
            let hi = transform.position_from_point_y(f64::from(p.hi));
            // Screen y grows downwards: `lo` is below `hi`.
            let grow = 0.5 * (self.min_px - (lo - hi)).max(0.0);
            (x, lo + grow, hi - grow)
        };
        let push = |mesh: &mut Mesh, (x, lo, hi): (f32, f32, f32)| {
            let v = mesh.vertices.len() as u32;
            mesh.colored_vertex(egui::pos2(x, lo), self.fill);
            mesh.colored_vertex(egui::pos2(x, hi), self.fill);
            if v > 0 {
                mesh.add_triangle(v - 2, v - 1, v);
                mesh.add_triangle(v - 1, v + 1, v);
            }
        };
        // Runs where both edges stay within a pixel become one quad.
        let mut run = to_screen(&self.points[0]);
        push(&mut mesh, run);
        let mut last = run;
        for p in &self.points[1..] {
            let c = to_screen(p);
            if (c.1 - run.1).abs() > FLAT_PX || (c.2 - run.2).abs() > FLAT_PX {
                if last.0 > run.0 {
                    push(&mut mesh, last);
                }
                push(&mut mesh, c);
                run = c;
            }
            last = c;
        }
        if last.0 > run.0 {
            push(&mut mesh, last);
        }
        shapes.push(Shape::Mesh(Arc::new(mesh)));
    }

    fn initialize(&mut self, _x_range: RangeInclusive<f64>) {}

    fn color(&self) -> Color32 {
        self.fill
    }

    fn allow_hover(&self) -> bool {
        false
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::None
    }

    fn bounds(&self) -> PlotBounds {
        let mut b = PlotBounds::NOTHING;
        if self.in_bounds {
            for p in self.points {
                b.extend_with(&PlotPoint::new(p.t_s, f64::from(p.lo)));
                b.extend_with(&PlotPoint::new(p.t_s, f64::from(p.hi)));
            }
        }
        b
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}
