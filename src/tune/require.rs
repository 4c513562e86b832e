//! The requirements of a tune (`--require 'METRIC <= VALUE'`) are the sweep's: they live
//! in [`crate::sweep::require`] (the sweep ranks by them too, and tune builds on sweep);
//! this module keeps the `crate::tune::require::…` paths.

pub use crate::sweep::require::{Bound, MISSING_VIOLATION, RequireError, Requirement};
