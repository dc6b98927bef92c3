//! Parameters, grid and Monte Carlo points, shards.

use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::SweepError;

/// The largest number of points of one sweep (grid or Monte Carlo).
pub const MAX_POINTS: usize = 10_000_000;

/// The values of one swept parameter.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValues {
    /// Explicit values (numbers, booleans or strings).
    List(Vec<toml::Value>),
    /// A uniform range [lo, hi) (Monte Carlo only).
    Range {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// One swept parameter: a dotted path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepParam {
    /// Dotted path into the scenario (`a.b[2].c`).
    pub path: String,
    /// Values.
    pub values: ParamValues,
}

fn parse_scalar(s: &str) -> toml::Value {
    let s = s.trim();
    if let Ok(i) = s.parse::<i64>() {
        return toml::Value::Integer(i);
    }
    if let Ok(f) = s.parse::<f64>() {
        return toml::Value::Float(f);
    }
    match s {
        "true" => toml::Value::Boolean(true),
        "false" => toml::Value::Boolean(false),
        _ => toml::Value::String(s.trim_matches('"').to_string()),
    }
}

impl SweepParam {
    /// Parses `PATH=v1,v2,…` or `PATH=lo..hi`.
    ///
    /// # Errors
    /// [`SweepError::BadParam`] naming the argument.
    pub fn parse(arg: &str) -> Result<Self, SweepError> {
        let bad = |message: String| SweepError::BadParam { arg: arg.to_string(), message };
        let (path, vals) = arg.split_once('=').ok_or_else(|| bad("expected PATH=v1,v2,… or PATH=lo..hi".into()))?;
        let path = path.trim();
        if path.is_empty() || path.starts_with('.') || path.ends_with('.') || path.contains("..") {
            return Err(bad(format!("`{path}` is not a dotted path")));
        }
        if let Some((lo, hi)) = vals.split_once("..") {
            let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad(format!("`{}` is not a number", s.trim())));
            let (lo, hi) = (num(lo)?, num(hi)?);
            for x in [lo, hi] {
                if let Some(why) = crate::scenario::number_problem(path, x) {
                    return Err(bad(format!("`{x:e}` {why}")));
                }
            }
            if lo > hi {
                return Err(bad("a range needs lo ≤ hi".into()));
            }
            return Ok(Self { path: path.to_string(), values: ParamValues::Range { lo, hi } });
        }
        let list: Vec<toml::Value> = vals.split(',').map(str::trim).filter(|s| !s.is_empty()).map(parse_scalar).collect();
        if list.is_empty() {
            return Err(bad("no values".into()));
        }
        for f in list.iter().filter_map(|v| v.as_float().or(v.as_integer().map(|i| i as f64))) {
            if let Some(why) = crate::scenario::number_problem(path, f) {
                return Err(bad(format!("`{f:e}` {why}")));
            }
        }
        Ok(Self { path: path.to_string(), values: ParamValues::List(list) })
    }
}

/// Grid or Monte Carlo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepMode {
    /// The Cartesian product of the lists.
    Grid,
    /// `samples` random draws.
    MonteCarlo {
        /// Number of runs.
        samples: usize,
        /// Seed.
        seed: u64,
    },
}

/// A sweep: parameters and mode.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPlan {
    /// The parameters, in column order.
    pub params: Vec<SweepParam>,
    /// Grid or Monte Carlo.
    pub mode: SweepMode,
}

/// One run of a sweep: its index and the value of each parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// Position in the sweep.
    pub index: usize,
    /// One value per parameter.
    pub values: Vec<toml::Value>,
}

/// A deterministic slice `index/count` of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep as one shard, `0/1`.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/N`.
    ///
    /// # Errors
    /// [`SweepError::BadShard`].
    pub fn parse(s: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::BadShard { text: s.to_string() };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse::<usize>().map_err(|_| bad())?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Does run `k` belong to this shard?
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// Number of the runs `0 … total − 1` in this shard.
    pub fn runs_of(&self, total: usize) -> usize {
        if self.index >= total {
            0
        } else {
            (total - self.index).div_ceil(self.count)
        }
    }

    /// File-name suffix, `.shard-<i>-of-<N>` (empty for [`Shard::WHOLE`]).
    pub fn suffix(&self) -> String {
        if *self == Self::WHOLE {
            String::new()
        } else {
            format!(".shard-{}-of-{}", self.index, self.count)
        }
    }
}

impl SweepPlan {
    /// Checks the plan: at least one parameter, each path once, ranges only in Monte Carlo,
    /// at most [`MAX_POINTS`] points; returns the number of points.
    ///
    /// # Errors
    /// The first problem.
    pub fn total(&self) -> Result<usize, SweepError> {
        if self.params.is_empty() {
            return Err(SweepError::NoParams);
        }
        for (i, p) in self.params.iter().enumerate() {
            if self.params[..i].iter().any(|q| q.path == p.path) {
                return Err(SweepError::DuplicateParam { path: p.path.clone() });
            }
        }
        match self.mode {
            SweepMode::Grid => {
                let mut total = 1usize;
                for p in &self.params {
                    match &p.values {
                        ParamValues::List(v) => total = total.checked_mul(v.len()).ok_or(SweepError::TooManyPoints)?,
                        ParamValues::Range { .. } => return Err(SweepError::RangeInGrid { path: p.path.clone() }),
                    }
                }
                if total > MAX_POINTS {
                    return Err(SweepError::TooManyPoints);
                }
                Ok(total)
            }
            SweepMode::MonteCarlo { samples, .. } => {
                if samples == 0 || samples > MAX_POINTS {
                    return Err(SweepError::Samples { samples });
                }
                Ok(samples)
            }
        }
    }

    /// Every point of the sweep, in index order.
    ///
    /// # Errors
    /// As [`SweepPlan::total`].
    pub fn points(&self) -> Result<Vec<SweepPoint>, SweepError> {
        let total = self.total()?;
        Ok((0..total).map(|index| self.point(index)).collect())
    }

    /// Point `index` (of a plan that passed [`SweepPlan::total`]).
    fn point(&self, index: usize) -> SweepPoint {
        match self.mode {
            SweepMode::Grid => {
                let mut rem = index;
                let mut values = vec![toml::Value::Integer(0); self.params.len()];
                for (j, p) in self.params.iter().enumerate().rev() {
                    if let ParamValues::List(l) = &p.values {
                        values[j] = l[rem % l.len()].clone();
                        rem /= l.len();
                    }
                }
                SweepPoint { index, values }
            }
            SweepMode::MonteCarlo { seed, .. } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(index as u64);
                let values = self
                    .params
                    .iter()
                    .map(|p| match &p.values {
                        ParamValues::Range { lo, hi } => toml::Value::Float(lo + (hi - lo) * rng.random::<f64>()),
                        ParamValues::List(v) => v[rng.random_range(0..v.len())].clone(),
                    })
                    .collect();
                SweepPoint { index, values }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_order_is_first_parameter_slowest() {
        let plan = SweepPlan {
            params: vec![SweepParam::parse("a=1,2").unwrap(), SweepParam::parse("b.c=0.5,0.6,0.7").unwrap()],
            mode: SweepMode::Grid,
        };
        let pts = plan.points().unwrap();
        assert_eq!(pts.len(), 6);
        assert_eq!(pts[4].values, vec![toml::Value::Integer(2), toml::Value::Float(0.6)]);
    }

    #[test]
    fn monte_carlo_draws_depend_on_seed_and_index_only() {
        let plan = SweepPlan {
            params: vec![SweepParam::parse("x=0.8..1.2").unwrap(), SweepParam::parse("y=1,2,3").unwrap()],
            mode: SweepMode::MonteCarlo { samples: 50, seed: 7 },
        };
        let a = plan.points().unwrap();
        let b = SweepPlan { mode: SweepMode::MonteCarlo { samples: 20, seed: 7 }, ..plan.clone() }.points().unwrap();
        assert_eq!(&a[..20], &b[..]);
        for p in &a {
            let x = p.values[0].as_float().unwrap();
            assert!((0.8..1.2).contains(&x));
        }
        assert!(a.windows(2).any(|w| w[0].values != w[1].values));
    }

    #[test]
    fn shards_partition_the_indices() {
        let s: Vec<Shard> = (0..3).map(|i| Shard::parse(&format!("{i}/3")).unwrap()).collect();
        for k in 0..30 {
            assert_eq!(s.iter().filter(|s| s.contains(k)).count(), 1);
        }
        for total in 0..10 {
            for sh in &s {
                assert_eq!(sh.runs_of(total), (0..total).filter(|&k| sh.contains(k)).count(), "{sh:?} of {total}");
            }
        }
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("1").is_err());
        assert_eq!(Shard::WHOLE.suffix(), "");
    }

    #[test]
    fn bad_and_duplicate_params_are_rejected() {
        assert!(SweepParam::parse("novalue").is_err());
        assert!(SweepParam::parse("a=2..1").is_err());
        assert!(SweepParam::parse("a=").is_err());
        assert!(SweepParam::parse("a=1,nan").is_err());
        assert!(matches!(
            SweepPlan { params: vec![SweepParam::parse("a=0..1").unwrap()], mode: SweepMode::Grid }.points(),
            Err(SweepError::RangeInGrid { .. })
        ));
        let dup = SweepPlan { params: vec![SweepParam::parse("a=1").unwrap(), SweepParam::parse("a=2").unwrap()], mode: SweepMode::Grid };
        assert!(matches!(dup.total(), Err(SweepError::DuplicateParam { path }) if path == "a"));
        let mc = SweepPlan { params: vec![SweepParam::parse("a=1").unwrap()], mode: SweepMode::MonteCarlo { samples: 0, seed: 0 } };
        assert!(matches!(mc.total(), Err(SweepError::Samples { samples: 0 })));
    }
}
