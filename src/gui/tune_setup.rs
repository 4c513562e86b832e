//! The Tune window's set-up as typed: the gains to vary (on/off, LO, HI, log), the
//! requirement rows, the objective, seeds, robust mode, budget, rng seed and run length;
//! each field's check (the message shown beside it, which disables Run), and the
//! [`Problem`] and [`TuneOptions`] a valid set-up makes from the live scenario and gains.

use crate::config::DURATION_RANGE_S;
use crate::control::{Algorithm, Gains};
use crate::numfmt::num;
use crate::scenario::Scenario;
use crate::sweep::row::{METRICS, MetricValues};
use crate::sweep::{DEFAULT_OBJECTIVE, Objective, parse_seeds};
use crate::tune::require::{Bound, Requirement};
use crate::tune::{DEFAULT_SIGMA0, Problem, Robust, TuneAxis, TuneOptions, default_axes};

/// The budget a new window offers (as `adaptune tune`'s default).
pub const DEFAULT_BUDGET: usize = 400;
/// The metrics the requirement rows are prefilled with (each `<=` the live figure).
pub const PREFILLED: [&str; 6] = [
    "iae_m1_kg",
    "iae_m2_kg",
    "iae_q1_rad",
    "iae_q2_rad",
    "chatter1_nm_s",
    "chatter2_nm_s",
];

/// One gain the tune may vary.
#[derive(Debug, Clone, PartialEq)]
pub struct GainRow {
    /// A `--vary` name (`gamma` for both entries).
    pub name: String,
    pub on: bool,
    pub lo_text: String,
    pub hi_text: String,
    pub log: bool,
}

/// One requirement row.
#[derive(Debug, Clone, PartialEq)]
pub struct RequirementRow {
    /// Index into [`METRICS`].
    pub metric: usize,
    pub bound: Bound,
    pub value_text: String,
}

/// The whole set-up.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSetup {
    /// The law the gain rows were made for.
    pub algorithm: Algorithm,
    pub gains: Vec<GainRow>,
    pub requirements: Vec<RequirementRow>,
    pub objective_text: String,
    /// Empty: the scenario's seed.
    pub seeds_text: String,
    pub robust: Robust,
    pub budget_text: String,
    pub rng_seed_text: String,
    pub duration_s: f64,
    /// How far the live run was when the requirement rows took its figures (s).
    pub filled_from_s: Option<f64>,
}

/// A finite number typed into `field`, or why not.
fn finite(field: &str, text: &str) -> Result<f64, String> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(format!("{field}: `{t}` is not a finite number")),
        Err(_) => Err(format!("{field}: `{t}` is not a number")),
    }
}

impl GainRow {
    /// The row of a default axis (the gain table's slider range and scale).
    pub fn of(axis: &TuneAxis) -> GainRow {
        GainRow {
            name: axis.name.clone(),
            on: true,
            lo_text: num(axis.lo),
            hi_text: num(axis.hi),
            log: axis.log,
        }
    }

    /// The axis, or what is wrong with LO, HI or log (names the field and the range).
    pub fn axis(&self) -> Result<TuneAxis, String> {
        let lo = finite("LO", &self.lo_text)?;
        let hi = finite("HI", &self.hi_text)?;
        if lo >= hi {
            return Err(format!("LO {} must be below HI {}", num(lo), num(hi)));
        }
        if self.log && lo <= 0.0 {
            return Err(format!("log: LO {} must be above 0", num(lo)));
        }
        let text = format!(
            "{}={lo}..{hi}{}",
            self.name,
            if self.log { ":log" } else { "" }
        );
        TuneAxis::parse(&text).map_err(|e| e.message)
    }
}

impl RequirementRow {
    /// The requirement, or why its value is refused.
    pub fn requirement(&self) -> Result<Requirement, String> {
        Ok(Requirement {
            metric: self.metric,
            bound: self.bound,
            value: finite("value", &self.value_text)?,
        })
    }
}

/// Every field's error, `None` where the field is fine.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SetupErrors {
    /// One per gain row (only rows that are on are checked).
    pub gains: Vec<Option<String>>,
    /// Set when no gain is on.
    pub no_gain: Option<String>,
    pub requirements: Vec<Option<String>>,
    pub objective: Option<String>,
    pub seeds: Option<String>,
    pub budget: Option<String>,
    pub rng_seed: Option<String>,
    pub duration: Option<String>,
}

impl SetupErrors {
    /// All the errors, in the window's order (empty: Run is enabled).
    pub fn all(&self) -> Vec<String> {
        let each = self.gains.iter().chain([&self.no_gain]);
        let each = each.chain(&self.requirements);
        let rest = [
            &self.objective,
            &self.seeds,
            &self.budget,
            &self.rng_seed,
            &self.duration,
        ];
        each.chain(rest).flatten().cloned().collect()
    }
}

impl TuneSetup {
    /// The default gain rows for `algorithm`, no requirements (see [`Self::fill_requirements`]).
    pub fn new(algorithm: Algorithm) -> TuneSetup {
        TuneSetup {
            algorithm,
            gains: default_axes(algorithm).iter().map(GainRow::of).collect(),
            requirements: Vec::new(),
            objective_text: DEFAULT_OBJECTIVE.into(),
            seeds_text: String::new(),
            robust: Robust::Worst,
            budget_text: DEFAULT_BUDGET.to_string(),
            rng_seed_text: "1".into(),
            duration_s: 60.0,
            filled_from_s: None,
        }
    }

    /// The requirement rows from the live run's figures: each [`PREFILLED`] metric `<=`
    /// its live value (a metric without a value yet is left out); `live_s` is how far the
    /// live run was.
    pub fn fill_requirements(&mut self, live: &MetricValues, live_s: f64) {
        self.filled_from_s = Some(live_s);
        self.requirements = PREFILLED
            .iter()
            .filter_map(|name| {
                let metric = METRICS.iter().position(|m| m == name)?;
                let value = live[metric].filter(|v| v.is_finite())?;
                Some(RequirementRow {
                    metric,
                    bound: Bound::AtMost,
                    value_text: num(value),
                })
            })
            .collect();
    }

    /// The axes of the gains that are on, in order.
    fn axes(&self) -> Vec<Result<TuneAxis, String>> {
        self.gains
            .iter()
            .filter(|g| g.on)
            .map(GainRow::axis)
            .collect()
    }

    /// The candidates per generation with `n` gains (as the tune computes it).
    fn population(n: usize) -> usize {
        crate::tune::cmaes::default_population(n.max(1))
    }

    /// Each field's check against the scenario (its seed for empty seeds).
    pub fn errors(&self) -> SetupErrors {
        let gains = self
            .gains
            .iter()
            .map(|g| if g.on { g.axis().err() } else { None })
            .collect();
        let on = self.gains.iter().filter(|g| g.on).count();
        let lambda = Self::population(on);
        let budget = match self.budget_text.trim().parse::<usize>() {
            Ok(b) if b > lambda => None,
            Ok(b) => Some(format!(
                "budget {b}: below one generation; give at least {} (the start point and {lambda} candidates)",
                lambda + 1
            )),
            Err(_) => Some(format!(
                "budget: `{}` is not a whole number of evaluations",
                self.budget_text.trim()
            )),
        };
        let (lo, hi) = DURATION_RANGE_S;
        SetupErrors {
            gains,
            no_gain: (on == 0).then(|| "no gain selected: tick at least one gain to vary".into()),
            requirements: self
                .requirements
                .iter()
                .map(|r| r.requirement().err())
                .collect(),
            objective: Objective::parse(&self.objective_text)
                .err()
                .map(|e| e.to_string()),
            seeds: match self.seeds_text.trim() {
                "" => None,
                t => parse_seeds(t).err().map(|e| e.to_string()),
            },
            budget,
            rng_seed: self.rng_seed_text.trim().parse::<u64>().err().map(|_| {
                format!(
                    "rng seed: `{}` is not a whole number from 0 to {}",
                    self.rng_seed_text.trim(),
                    u64::MAX
                )
            }),
            duration: (!(self.duration_s > lo && self.duration_s <= hi)).then(|| {
                format!(
                    "duration {} s: allowed range ({}, {}] s",
                    num(self.duration_s),
                    num(lo),
                    num(hi)
                )
            }),
        }
    }

    /// The problem and options from the live scenario and gains, or the first error.
    pub fn plan(
        &self,
        scenario: &Scenario<2>,
        live: &Gains<2>,
        jobs: usize,
    ) -> Result<(Problem, TuneOptions), String> {
        if let Some(e) = self.errors().all().into_iter().next() {
            return Err(e);
        }
        let axes = self.axes().into_iter().collect::<Result<Vec<_>, _>>()?;
        crate::tune::space::check_distinct(&axes).map_err(|e| e.message)?;
        let requirements = self
            .requirements
            .iter()
            .map(RequirementRow::requirement)
            .collect::<Result<Vec<_>, _>>()?;
        let objective = Objective::parse(&self.objective_text).map_err(|e| e.to_string())?;
        let mut base = scenario.clone();
        base.gains = *live;
        base.duration_s = self.duration_s;
        let seeds = match self.seeds_text.trim() {
            "" => vec![base.seed],
            t => parse_seeds(t).map_err(|e| e.to_string())?,
        };
        let budget: usize = self.budget_text.trim().parse().map_err(|_| "budget")?;
        let rng_seed: u64 = self.rng_seed_text.trim().parse().map_err(|_| "rng seed")?;
        let start = crate::tune::space::start_values(&axes, live);
        let problem = Problem {
            base,
            axes,
            requirements,
            objective,
            seeds,
            robust: self.robust,
            uncertain: Vec::new(),
            samples: crate::tune::uncertain::samples(&[], 1, rng_seed),
        };
        let options = TuneOptions {
            budget,
            jobs: jobs.max(1),
            rng_seed,
            population: None,
            sigma0: DEFAULT_SIGMA0,
            start,
            nice: Some(19),
            idle: true,
        };
        Ok((problem, options))
    }
}
