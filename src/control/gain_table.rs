//! The one gain table: every gain of every law is declared here once, with its file key
//! (which is also its field name), symbol, unit, range, default (Table 2), slider span and
//! scale, role and a one-line doc. The `Gains` struct, the `Gain` enum, the rows of
//! `GAINS` and the get/set accessors are all generated from this table; the GUI rows, the
//! TOML schema, validation, Rerun names, error messages and `--vary NAME` read the rows.

use super::Algorithm::{Gradient, Ls, Novel};
use super::gains::{GainDef, GainId, Role, Scale, Shape};

macro_rules! gain_table {
    ($(
        #[doc = $doc:literal]
        $variant:ident $field:ident: $shape:ident, $symbol:literal, $unit:literal,
        $lo_kind:ident $lo:literal ..= $hi:literal, default $default:literal,
        slider $slo:literal ..= $shi:literal $scale:ident, $role:ident, [$($law:ident)*];
    )*) => {
        /// Every gain of every law, in SI units. `Default` is the paper's Table 2 (SPEC
        /// §6–7) and the project's defaults for what the paper leaves open.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Gains<const N: usize> {
            $(#[doc = $doc] pub $field: gain_table!(@type $shape),)*
        }

        /// Which gain (without an element index); its row is [`Gain::def`].
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Gain {
            $(#[doc = $doc] $variant,)*
        }

        /// The rows of the table, in display order.
        pub const GAINS: &[GainDef] = &[$(GainDef {
            gain: Gain::$variant,
            key: stringify!($field),
            symbol: $symbol,
            unit: $unit,
            shape: Shape::$shape,
            min: $lo,
            min_exclusive: gain_table!(@exclusive $lo_kind),
            max: $hi,
            default: $default,
            slider_min: $slo,
            slider_max: $shi,
            scale: Scale::$scale,
            role: Role::$role,
            laws: &[$($law),*],
            doc: $doc,
        },)*];

        impl<const N: usize> Default for Gains<N> {
            fn default() -> Self {
                Self { $($field: gain_table!(@default $shape $default),)* }
            }
        }

        impl<const N: usize> Gains<N> {
            /// The stored value of one entry (a switch reads 0 or 1), unchecked.
            pub(super) fn raw_get(&self, id: GainId) -> Option<f64> {
                match id.gain {
                    $(Gain::$variant => gain_table!(@get $shape, self.$field, id.index),)*
                }
            }

            /// Stores one entry without checking its range; false for an index past `N`.
            pub(super) fn raw_set(&mut self, id: GainId, value: f64) -> bool {
                match id.gain {
                    $(Gain::$variant => gain_table!(@set $shape, [self.$field], id.index, value),)*
                }
            }
        }
    };
    (@type Scalar) => { f64 };
    (@type PerLink) => { [f64; N] };
    (@type PerJoint) => { [f64; N] };
    (@type Switch) => { bool };
    (@exclusive above) => { true };
    (@exclusive from) => { false };
    (@default Switch $d:literal) => { $d != 0.0 };
    (@default Scalar $d:literal) => { $d };
    (@default $vector:ident $d:literal) => { [$d; N] };
    (@get Scalar, $v:expr, $i:expr) => { ($i == 0).then_some($v) };
    (@get Switch, $v:expr, $i:expr) => { ($i == 0).then_some(if $v { 1.0 } else { 0.0 }) };
    (@get $vector:ident, $v:expr, $i:expr) => { $v.get($i).copied() };
    (@set Scalar, [$($v:tt)+], $i:expr, $x:expr) => {{
        let ok = $i == 0;
        if ok { $($v)+ = $x; }
        ok
    }};
    (@set Switch, [$($v:tt)+], $i:expr, $x:expr) => {{
        let ok = $i == 0;
        if ok { $($v)+ = $x != 0.0; }
        ok
    }};
    (@set $vector:ident, [$($v:tt)+], $i:expr, $x:expr) => {
        match $($v)+.get_mut($i) {
            Some(slot) => { *slot = $x; true }
            None => false,
        }
    };
}

gain_table! {
    /// Γ = diag(γ): parameter adaptation weights, per link mass.
    Gamma gamma: PerLink, "γ", "",
        above 0.0 ..= 1e4, default 15.0, slider 0.1 ..= 1e4 Log, Estimator, [Novel Gradient];
    /// kFF: forgetting factor of W and N (1/s).
    KFf k_ff: Scalar, "kFF", "1/s",
        above 0.0 ..= 100.0, default 0.1, slider 1e-3 ..= 100.0 Log, Estimator, [Novel];
    /// κ: time constant of the regressor and torque filters (s).
    Kappa kappa_s: Scalar, "κ", "s",
        above 0.0 ..= 10.0, default 0.02, slider 1e-4 ..= 10.0 Log, Estimator, [Novel];
    /// ω1: weight of the normalised sliding adaptation term (WΘ̂−N)/‖WΘ̂−N‖.
    Omega1 omega1: Scalar, "ω1", "",
        from 0.0 ..= 1e4, default 40.0, slider 0.0 ..= 200.0 Lin, Estimator, [Novel];
    /// ω2: weight of the linear sliding adaptation term WΘ̂−N.
    Omega2 omega2: Scalar, "ω2", "",
        from 0.0 ..= 1e4, default 1.0, slider 0.0 ..= 20.0 Lin, Estimator, [Novel];
    /// Kr1: sliding-mode tracking gain on r/‖r‖ (N·m).
    Kr1 kr1: Scalar, "Kr1", "N·m",
        from 0.0 ..= 1e3, default 10.0, slider 0.0 ..= 100.0 Lin, Tracking, [Novel Gradient Ls];
    /// Kr2: linear tracking gain on r (N·m·s/rad).
    Kr2 kr2: Scalar, "Kr2", "N·m·s/rad",
        from 0.0 ..= 1e4, default 5.0, slider 0.1 ..= 1000.0 Log, Tracking, [Novel Gradient Ls];
    /// Λ = diag(λ): sliding-surface gains, per joint (1/s).
    Lambda lambda: PerJoint, "λ", "1/s",
        above 0.0 ..= 1e3, default 0.5, slider 1e-2 ..= 1e3 Log, Tracking, [Novel Gradient Ls];
    /// k in W(0) = k·I, the auxiliary matrix's start.
    W0K w0_k: Scalar, "k (W0)", "",
        above 0.0 ..= 1e3, default 0.01, slider 1e-4 ..= 1e3 Log, Estimator, [Novel];
    /// LS forgetting β (1/s).
    LsBeta ls_beta: Scalar, "LS β", "1/s",
        from 0.0 ..= 100.0, default 1.0, slider 0.0 ..= 20.0 Lin, Estimator, [Ls];
    /// LS P(0) = P0·I.
    LsP0 ls_p0: Scalar, "LS P0", "",
        above 0.0 ..= 1e6, default 15.0, slider 1e-2 ..= 1e6 Log, Estimator, [Ls];
    /// Boundary layer ε of r/‖r‖ (rad/s); 0 is the paper's discontinuous law.
    EpsR eps_r: Scalar, "ε r", "rad/s",
        from 0.0 ..= 100.0, default 0.0, slider 0.0 ..= 1.0 Lin, Tracking, [Novel Gradient Ls];
    /// Boundary layer ε of (WΘ̂−N)/‖WΘ̂−N‖; 0 is the paper's discontinuous law.
    EpsW eps_w: Scalar, "ε WΘ−N", "",
        from 0.0 ..= 1e4, default 0.0, slider 0.0 ..= 10.0 Lin, Estimator, [Novel];
    /// Whether the gradient and LS baselines also use the Kr1 sliding term (off by default).
    BaselineKr1 baseline_kr1: Switch, "baseline Kr1", "",
        from 0.0 ..= 1.0, default 0.0, slider 0.0 ..= 1.0 Lin, Tracking, [Gradient Ls];
}
