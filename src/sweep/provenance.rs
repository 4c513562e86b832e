//! Where a sweep CSV's rows came from, in its first line, so that `--merge` can refuse
//! shards of different sweeps and name the difference: the scenario (its name and a
//! content hash), the rate, the law, the duration, the seeds and the objective.
//! `# adaptune sweep provenance: scenario=table4; scenario_hash=…; rate_hz=1000; …`.

pub use crate::files::output_plan::SWEEP_PROVENANCE_PREFIX as PREFIX;

/// A sweep's provenance.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    pub scenario: String,
    /// A hash of the scenario as run (its TOML text), 16 hex digits.
    pub scenario_hash: String,
    pub rate_hz: f64,
    pub algorithm: String,
    pub duration_s: f64,
    pub seeds: Vec<u64>,
    pub objective: String,
}

/// FNV-1a, 64 bits: a content hash to tell two scenarios apart (not a security hash).
pub fn content_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn seeds_text(seeds: &[u64]) -> String {
    seeds
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

impl Provenance {
    /// The CSV's first line (without its newline).
    pub fn line(&self) -> String {
        format!(
            "{PREFIX} scenario={}; scenario_hash={}; rate_hz={}; algorithm={}; duration_s={}; seeds={}; objective={}",
            self.scenario.replace(';', ","),
            self.scenario_hash,
            self.rate_hz,
            self.algorithm,
            self.duration_s,
            seeds_text(&self.seeds),
            self.objective.replace(';', ",")
        )
    }

    /// Reads a provenance line; the message names what is wrong.
    pub fn parse(line: &str) -> Result<Provenance, String> {
        let body = line
            .strip_prefix(PREFIX)
            .ok_or_else(|| format!("a provenance line starts with `{PREFIX}`"))?;
        let mut field = std::collections::HashMap::new();
        for part in body.split(';') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("`{}` is not KEY=VALUE", part.trim()))?;
            field.insert(k.trim(), v.trim());
        }
        let get = |k: &str| {
            field
                .get(k)
                .map(|v| v.to_string())
                .ok_or_else(|| format!("the provenance line lacks {k}"))
        };
        let number = |k: &str| -> Result<f64, String> {
            get(k)?
                .parse()
                .map_err(|_| format!("the provenance's {k} is not a number"))
        };
        let seeds = get("seeds")?
            .split(',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<u64>())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| "the provenance's seeds are not seeds".to_string())?;
        Ok(Provenance {
            scenario: get("scenario")?,
            scenario_hash: get("scenario_hash")?,
            rate_hz: number("rate_hz")?,
            algorithm: get("algorithm")?,
            duration_s: number("duration_s")?,
            seeds,
            objective: get("objective")?,
        })
    }

    /// What differs between two sweeps (`self` against `other`), as "scenario table4 vs
    /// table5", …; empty when they are one sweep.
    pub fn differences(&self, other: &Provenance) -> Vec<String> {
        // Rust's shortest form: 1000 and 0.05, as written in the line.
        let num = |x: f64| x.to_string();
        let mut d = Vec::new();
        if self.scenario != other.scenario {
            d.push(format!("scenario {} vs {}", self.scenario, other.scenario));
        }
        if self.rate_hz != other.rate_hz {
            d.push(format!(
                "rate {} Hz vs {} Hz",
                num(self.rate_hz),
                num(other.rate_hz)
            ));
        }
        if self.algorithm != other.algorithm {
            d.push(format!("law {} vs {}", self.algorithm, other.algorithm));
        }
        if self.duration_s != other.duration_s {
            d.push(format!(
                "duration {} s vs {} s",
                num(self.duration_s),
                num(other.duration_s)
            ));
        }
        if self.seeds != other.seeds {
            d.push(format!(
                "seeds {} vs {}",
                seeds_text(&self.seeds),
                seeds_text(&other.seeds)
            ));
        }
        if self.objective != other.objective {
            d.push(format!(
                "objective {} vs {}",
                self.objective, other.objective
            ));
        }
        // The hash covers the scenario as run, overrides included: named only when
        // nothing above explains it (the same name, edited between the shards).
        if d.is_empty() && self.scenario_hash != other.scenario_hash {
            d.push(format!(
                "the scenario {}'s contents (hash {} vs {})",
                self.scenario, self.scenario_hash, other.scenario_hash
            ));
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_reads_back_and_differences_are_named() {
        let p = Provenance {
            scenario: "table4".into(),
            scenario_hash: content_hash("x"),
            rate_hz: 1000.0,
            algorithm: "novel".into(),
            duration_s: 0.5,
            seeds: vec![1, 2],
            objective: "iae_m1_kg + iae_m2_kg".into(),
        };
        assert_eq!(Provenance::parse(&p.line()), Ok(p.clone()));
        let mut q = p.clone();
        q.duration_s = 0.3;
        q.algorithm = "gradient".into();
        assert_eq!(
            p.differences(&q),
            vec!["law novel vs gradient", "duration 0.5 s vs 0.3 s"]
        );
        assert!(p.differences(&p).is_empty());
        assert!(Provenance::parse("# adaptune sweep provenance: scenario=x").is_err());
    }
}
