//! How many moving-mean points each trace gets per envelope column: enough to keep the
//! mean's window and a line's shape, and no more, since every extra point is a line
//! segment a software renderer shades.

use super::BAND_COLUMN_PX;
use super::defs::Style;

/// Mean points per envelope column: as few as keep the moving mean's window (a chattering
/// band's) or a smooth line's shape, at most one per pixel (bands) or per two (lines).
/// Zoomed out (columns over a second) so far that even that many cannot keep the window,
/// one per column: more would only cost the software renderer line segments (1.40× →
/// 1.19× the bare window's frame, 10 minutes in view), and the label says how wide the
/// mean then is.
pub fn mean_points_per_column(style: Style, column_s: f64, mean_window_s: f64) -> usize {
    let most = if style == Style::Band {
        BAND_COLUMN_PX as usize
    } else {
        BAND_COLUMN_PX as usize / 2
    };
    let window_s = if style == Style::Band {
        mean_window_s
    } else {
        0.0
    };
    if window_s <= 0.0 {
        // A smooth line: every other pixel while zoomed in, one per column zoomed out.
        return if column_s > ZOOMED_OUT_COLUMN_S {
            1
        } else {
            most
        };
    }
    let needed = (column_s / window_s).ceil();
    if needed <= most as f64 {
        (needed as usize).clamp(1, most)
    } else if column_s > ZOOMED_OUT_COLUMN_S {
        1
    } else {
        most
    }
}

/// A column wider than this (s) is a zoomed-out view (20 s in view at 1600 px: 0.24 s).
pub const ZOOMED_OUT_COLUMN_S: f64 = 1.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_window_is_kept_while_it_can_be_and_zoomed_out_one_point_per_column() {
        // 20 s over about 85 columns (0.24 s each), mean over 0.1 s: 3 points per column.
        assert_eq!(mean_points_per_column(Style::Band, 0.24, 0.1), 3);
        assert_eq!(mean_points_per_column(Style::Band, 0.05, 0.1), 1);
        // 46 s in view (0.48 s a column): as many as a pixel allows, mean over 0.12 s.
        assert_eq!(mean_points_per_column(Style::Band, 0.48, 0.1), 4);
        // 10 minutes in view (7 s a column): one point per column.
        assert_eq!(mean_points_per_column(Style::Band, 7.0, 0.1), 1);
        // Smooth lines: every other pixel, one per column zoomed out.
        assert_eq!(mean_points_per_column(Style::Line, 0.24, 0.1), 2);
        assert_eq!(mean_points_per_column(Style::Line, 7.0, 0.1), 1);
        // No mean asked for: a band's line is its column means, at most per pixel.
        assert_eq!(mean_points_per_column(Style::Band, 0.24, 0.0), 4);
    }
}
