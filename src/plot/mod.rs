//! Plots written as image files, for the CLI (and later the GUI's exports): the
//! identification's fit and validation ([`identify_png`]) and the per-pixel envelope
//! that keeps a long session's excursions visible ([`envelope`]). No terminal or window
//! code, no system fonts.

pub mod envelope;
pub mod identify_png;
