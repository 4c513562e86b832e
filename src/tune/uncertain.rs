//! `--uncertain 'NAME=LO..HI'`: arm and actuator parameters the tuned gains must survive
//! (the true link masses, the drive's torque scale, the joints' friction and reflected
//! inertia), and the K seeded Latin-hypercube samples of them that every candidate runs
//! on. The controller never sees these: they change the simulated plant only (the masses
//! are what the estimator has to find, so E_IAE is measured against the sample's masses).

use crate::scenario::Scenario;
use crate::sweep::latin_hypercube;
use crate::sweep::vary::{Values, Vary};

/// Which plant parameter an `--uncertain` sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    /// The true mass of link i (kg).
    Mass(usize),
    /// Every true mass times this factor.
    MassScale,
    /// The drive's real over commanded torque on joint i, or on every joint.
    TorqueScale(Option<usize>),
    /// Viscous friction b of joint i (N·m·s/rad).
    Viscous(usize),
    /// Coulomb friction of joint i (N·m).
    Coulomb(usize),
    /// The reflected rotor inertia of joint i (kg·m²).
    RotorInertia(usize),
}

/// One uncertain parameter and its range.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertain {
    pub name: String,
    pub param: Param,
    pub lo: f64,
    pub hi: f64,
}

/// Why an `--uncertain` is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--uncertain {text}: {message}")]
pub struct UncertainError {
    pub text: String,
    pub message: String,
}

/// The names `--uncertain` takes on an arm of `joints` joints.
pub fn valid_names(joints: usize) -> Vec<String> {
    let mut names = vec!["masses_scale".to_string(), "torque_scale".to_string()];
    for i in 1..=joints {
        for stem in [
            "mass{}_kg",
            "torque_scale{}",
            "viscous{}_nm_s_per_rad",
            "coulomb{}_nm",
            "rotor_inertia{}_kg_m2",
        ] {
            names.push(stem.replace("{}", &i.to_string()));
        }
    }
    names
}

/// The parameter a name sets and its allowed range, or `None` for an unknown name; a
/// joint index past the arm is `Err` with the arm's joint count.
fn param_of(name: &str, joints: usize) -> Option<Result<(Param, f64, f64, bool), usize>> {
    let indexed = |prefix: &str, suffix: &str| -> Option<Result<usize, usize>> {
        let digits = name.strip_prefix(prefix)?.strip_suffix(suffix)?;
        let i: usize = digits.parse().ok()?;
        Some(if (1..=joints).contains(&i) {
            Ok(i - 1)
        } else {
            Err(joints)
        })
    };
    // (param, lo, hi, lo exclusive)
    let out = match name {
        "masses_scale" => Ok((Param::MassScale, 0.0, 10.0, true)),
        "torque_scale" => Ok((Param::TorqueScale(None), 0.0, 10.0, true)),
        _ => {
            if let Some(i) = indexed("mass", "_kg") {
                i.map(|i| (Param::Mass(i), 0.0, 1e3, true))
            } else if let Some(i) = indexed("torque_scale", "") {
                i.map(|i| (Param::TorqueScale(Some(i)), 0.0, 10.0, true))
            } else if let Some(i) = indexed("viscous", "_nm_s_per_rad") {
                i.map(|i| (Param::Viscous(i), 0.0, 100.0, false))
            } else if let Some(i) = indexed("coulomb", "_nm") {
                i.map(|i| (Param::Coulomb(i), 0.0, 100.0, false))
            } else if let Some(i) = indexed("rotor_inertia", "_kg_m2") {
                i.map(|i| (Param::RotorInertia(i), 0.0, 100.0, false))
            } else {
                return None;
            }
        }
    };
    Some(out)
}

impl Uncertain {
    /// Parses `NAME=LO..HI` for an arm of `joints` joints.
    pub fn parse(text: &str, joints: usize) -> Result<Uncertain, UncertainError> {
        let err = |message: String| UncertainError {
            text: format!("'{text}'"),
            message,
        };
        let (name, range) = text
            .split_once('=')
            .ok_or_else(|| err("expected NAME=LO..HI, e.g. mass1_kg=1.88..2.82".into()))?;
        let name = name.trim();
        let (param, min, max, min_open) = match param_of(name, joints) {
            None => {
                return Err(err(format!(
                    "the arm has no parameter `{name}`; the uncertain parameters are {}",
                    valid_names(joints).join(", ")
                )));
            }
            Some(Err(n)) => {
                return Err(err(format!(
                    "the arm has no parameter `{name}`: it has {n} joints and links, numbered from 1"
                )));
            }
            Some(Ok(p)) => p,
        };
        let (lo, hi) = range
            .split_once("..")
            .ok_or_else(|| err("expected a range LO..HI after `=`".into()))?;
        let number = |s: &str, what: &str| -> Result<f64, UncertainError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(format!("{what} `{}` is not a finite number", s.trim())))
        };
        let (lo, hi) = (
            number(lo, "the range's start")?,
            number(hi, "the range's end")?,
        );
        if hi <= lo {
            return Err(err(format!(
                "the range {lo}..{hi} is empty: its end must be above its start"
            )));
        }
        let below = if min_open { lo <= min } else { lo < min };
        if below || hi > max {
            let open = if min_open { '(' } else { '[' };
            return Err(err(format!(
                "{name} takes values in {open}{min}, {max}], not {lo}..{hi}"
            )));
        }
        Ok(Uncertain {
            name: name.to_string(),
            param,
            lo,
            hi,
        })
    }

    /// Sets this parameter to `value` in the scenario's plant (the nominal masses times
    /// `value` for `masses_scale`).
    pub fn apply(&self, scenario: &mut Scenario<2>, nominal: &Scenario<2>, value: f64) {
        let drive = &mut scenario.effects.drive;
        let joints = &mut scenario.effects.joints;
        match self.param {
            Param::Mass(i) => scenario.arm.masses_kg[i] = value,
            Param::MassScale => scenario.arm.masses_kg = nominal.arm.masses_kg * value,
            Param::TorqueScale(Some(i)) => drive.torque_scale[i] = value,
            Param::TorqueScale(None) => drive.torque_scale = [value; 2],
            Param::Viscous(i) => joints.friction[i].viscous_nm_s_per_rad = value,
            Param::Coulomb(i) => joints.friction[i].coulomb_nm = value,
            Param::RotorInertia(i) => joints.rotor_inertia_kg_m2[i] = value,
        }
    }
}

/// Refuses a parameter given twice.
pub fn check_distinct(params: &[Uncertain]) -> Result<(), UncertainError> {
    for (i, p) in params.iter().enumerate() {
        let clash = params[..i].iter().find(|q| {
            q.param == p.param
                || matches!(
                    (q.param, p.param),
                    (Param::MassScale, Param::Mass(_))
                        | (Param::Mass(_), Param::MassScale)
                        | (Param::TorqueScale(None), Param::TorqueScale(_))
                        | (Param::TorqueScale(_), Param::TorqueScale(None))
                )
        });
        if let Some(q) = clash {
            return Err(UncertainError {
                text: format!("'{}={}..{}'", p.name, p.lo, p.hi),
                message: format!("{} is already set by --uncertain {}", p.name, q.name),
            });
        }
    }
    Ok(())
}

/// One plant sample: a value per uncertain parameter (none for the nominal plant).
pub type Sample = Vec<f64>;

/// `k` seeded Latin-hypercube samples of the parameters, or the one nominal plant when
/// there are none.
pub fn samples(params: &[Uncertain], k: usize, seed: u64) -> Vec<Sample> {
    if params.is_empty() {
        return vec![Vec::new()];
    }
    let axes: Vec<Vary> = params
        .iter()
        .map(|p| Vary {
            name: p.name.clone(),
            targets: Vec::new(),
            values: Values::Range {
                lo: p.lo,
                hi: p.hi,
                count: None,
                log: false,
            },
        })
        .collect();
    latin_hypercube(&axes, k, seed)
}

/// The plant samples `adaptune tune --rng-seed S --uncertain-samples K` runs every
/// candidate on (their draw is seeded apart from the optimiser's).
pub fn tune_samples(params: &[Uncertain], k: usize, rng_seed: u64) -> Vec<Sample> {
    samples(params, k, rng_seed ^ 0x5EED_0F5A_3B1E)
}

/// The scenario of one plant sample.
pub fn sample_scenario(base: &Scenario<2>, params: &[Uncertain], sample: &Sample) -> Scenario<2> {
    let mut s = base.clone();
    for (p, &v) in params.iter().zip(sample) {
        p.apply(&mut s, base, v);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_parse_and_set_the_plant() {
        let base = crate::config::load_scenario("table4").expect("table4");
        let m = Uncertain::parse("mass2_kg=2.4..3.6", 2).expect("mass");
        let t = Uncertain::parse("torque_scale=0.9..1.1", 2).expect("torque");
        let params = vec![m, t];
        check_distinct(&params).expect("distinct");
        let samples = samples(&params, 5, 3);
        assert_eq!(samples.len(), 5);
        assert_eq!(samples, super::samples(&params, 5, 3), "seeded");
        let s = sample_scenario(&base, &params, &samples[0]);
        assert_eq!(s.arm.masses_kg[1], samples[0][0]);
        assert_eq!(s.effects.drive.torque_scale, [samples[0][1]; 2]);
        assert_eq!(s.arm.masses_kg[0], base.arm.masses_kg[0]);
        assert!(samples.iter().all(|x| (2.4..=3.6).contains(&x[0])));
    }

    #[test]
    fn a_parameter_the_arm_lacks_is_refused_naming_the_flag() {
        for (text, needle) in [
            ("mass3_kg=1..2", "has 2 joints"),
            ("stiffness=1..2", "no parameter `stiffness`"),
            ("mass1_kg=0..2", "takes values in (0"),
            ("torque_scale=1.1..0.9", "is empty"),
            ("mass1_kg", "expected NAME=LO..HI"),
        ] {
            let e = Uncertain::parse(text, 2).expect_err(text).to_string();
            assert!(e.starts_with("--uncertain"), "{e}");
            assert!(e.contains(needle), "{text}: {e}");
        }
        let twice = vec![
            Uncertain::parse("masses_scale=0.8..1.2", 2).expect("scale"),
            Uncertain::parse("mass1_kg=2..3", 2).expect("mass"),
        ];
        assert!(check_distinct(&twice).is_err());
    }
}
