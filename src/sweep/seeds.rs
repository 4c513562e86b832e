//! A sweep's disturbance seeds from text (`--seeds`, the GUI's seeds field): numbers and
//! inclusive ranges, comma separated (`1,2,5..8`), each seed once, at most [`MAX_SEEDS`].

/// The most seeds one sweep takes.
pub const MAX_SEEDS: usize = 10_000;

/// Why a seed list is refused; each names the whole list as given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SeedsError {
    #[error("--seeds {text}: `{item}` is neither a seed nor a range A..B (e.g. 1,2,3 or 1..8)")]
    NotASeed { text: String, item: String },
    #[error(
        "--seeds {text}: the range `{item}` runs backwards; give A..B with A <= B (e.g. {hi}..{lo})"
    )]
    Backwards {
        text: String,
        item: String,
        lo: u64,
        hi: u64,
    },
    #[error("--seeds {text}: the range `{item}` holds {count} seeds; at most {MAX_SEEDS}")]
    RangeTooLong {
        text: String,
        item: String,
        count: u128,
    },
    #[error("--seeds {text}: seed {seed} is given twice")]
    Twice { text: String, seed: u64 },
    #[error("--seeds {text}: at most {MAX_SEEDS} seeds")]
    TooMany { text: String },
}

/// Parses `--seeds`: numbers and inclusive ranges, comma separated (`1,2,5..8`).
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, SeedsError> {
    let bad = |item: &str| SeedsError::NotASeed {
        text: text.to_string(),
        item: item.to_string(),
    };
    let mut seeds = Vec::new();
    for item in text.split(',').map(str::trim) {
        let (lo, hi) = match item.split_once("..") {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (item, item),
        };
        let lo: u64 = lo.parse().map_err(|_| bad(item))?;
        let hi: u64 = hi.parse().map_err(|_| bad(item))?;
        if hi < lo {
            return Err(SeedsError::Backwards {
                text: text.to_string(),
                item: item.to_string(),
                lo,
                hi,
            });
        }
        if hi - lo >= MAX_SEEDS as u64 {
            return Err(SeedsError::RangeTooLong {
                text: text.to_string(),
                item: item.to_string(),
                count: u128::from(hi - lo) + 1,
            });
        }
        for s in lo..=hi {
            if seeds.contains(&s) {
                return Err(SeedsError::Twice {
                    text: text.to_string(),
                    seed: s,
                });
            }
            seeds.push(s);
        }
    }
    if seeds.len() > MAX_SEEDS {
        return Err(SeedsError::TooMany {
            text: text.to_string(),
        });
    }
    Ok(seeds)
}
