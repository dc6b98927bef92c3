//! The manifest beside every sweep CSV (`sweep.shard-1-of-4.csv` →
//! `sweep.shard-1-of-4.manifest.json`): which sweep the rows belong to, so that a merge can
//! refuse shards of another sweep, missing or repeated shards and incomplete files.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::plan::{ParamValues, Shard, SweepMode, SweepPlan};
use super::{value_text, SweepError};
use crate::scenario::Scenario;

/// The `format` of a manifest this version writes and reads.
pub const MANIFEST_FORMAT: &str = "fjm-sweep-manifest/1";

/// One swept parameter as the manifest records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ManifestParam {
    /// Dotted path.
    pub path: String,
    /// The listed values, as written in the CSV.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<String>>,
    /// A Monte Carlo range `[lo, hi]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
}

/// Which slice of the sweep a file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManifestShard {
    /// Shard index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// What a sweep CSV is part of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// Version of fjm that wrote it.
    pub fjm_version: String,
    /// Scenario name.
    pub scenario: String,
    /// [`scenario_hash`] of the base scenario (before the parameters are applied).
    pub scenario_hash: String,
    /// The parameter grid, in column order.
    pub params: Vec<ManifestParam>,
    /// `grid` or `monte_carlo`.
    pub mode: String,
    /// Monte Carlo: number of samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
    /// Monte Carlo: seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Runs of the whole sweep.
    pub runs: usize,
    /// This file's shard (`0 of 1` for a whole sweep).
    pub shard: ManifestShard,
    /// Rows written to the CSV.
    pub rows: usize,
    /// The CSV's file name.
    pub csv: String,
    /// SIGINT/SIGTERM stopped the sweep: the CSV holds the rows finished (or `interrupted`)
    /// by then, and `fjm merge` refuses it. Absent when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
}

/// A hash of a scenario as it reads (`fnv1a64:` and 16 hex digits of its canonical TOML): the
/// same scenario file gives the same hash on every machine.
pub fn scenario_hash(sc: &Scenario) -> String {
    let text = toml::to_string(&sc.to_table()).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

impl Manifest {
    /// The manifest of a sweep (or shard) of `plan` over `scenario`, for a CSV named `csv`.
    ///
    /// # Errors
    /// As [`SweepPlan::total`].
    pub fn new(scenario: &Scenario, plan: &SweepPlan, shard: Shard, rows: usize, csv: &str) -> Result<Self, SweepError> {
        let (mode, samples, seed) = match plan.mode {
            SweepMode::Grid => ("grid", None, None),
            SweepMode::MonteCarlo { samples, seed } => ("monte_carlo", Some(samples), Some(seed)),
        };
        Ok(Self {
            format: MANIFEST_FORMAT.to_string(),
            fjm_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario.name.clone(),
            scenario_hash: scenario_hash(scenario),
            params: plan
                .params
                .iter()
                .map(|p| match &p.values {
                    ParamValues::List(v) => {
                        ManifestParam { path: p.path.clone(), values: Some(v.iter().map(value_text).collect()), range: None }
                    }
                    ParamValues::Range { lo, hi } => ManifestParam { path: p.path.clone(), values: None, range: Some([*lo, *hi]) },
                })
                .collect(),
            mode: mode.to_string(),
            samples,
            seed,
            runs: plan.total()?,
            shard: ManifestShard { index: shard.index, count: shard.count },
            rows,
            csv: csv.to_string(),
            interrupted: false,
        })
    }

    /// The shard of this file.
    pub fn shard(&self) -> Shard {
        Shard { index: self.shard.index, count: self.shard.count }
    }

    /// Where the manifest of a CSV is: `x.csv` → `x.manifest.json`.
    pub fn path_for(csv: &Path) -> PathBuf {
        let name = csv.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let stem = name.strip_suffix(".csv").unwrap_or(&name);
        csv.with_file_name(format!("{stem}.manifest.json"))
    }

    /// Reads the manifest of a CSV.
    ///
    /// # Errors
    /// [`SweepError::NoManifest`] when there is none, [`SweepError::Malformed`] when it does
    /// not parse or has another format.
    pub fn read_for(csv: &Path) -> Result<Self, SweepError> {
        let path = Self::path_for(csv);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(SweepError::NoManifest { csv: csv.to_path_buf(), manifest: path })
            }
            Err(e) => return Err(SweepError::Io { path, message: e.to_string() }),
        };
        let m: Manifest = serde_json::from_str(&text).map_err(|e| SweepError::Malformed {
            path: path.clone(),
            line: Some(e.line()),
            message: e.to_string(),
        })?;
        if m.format != MANIFEST_FORMAT {
            return Err(SweepError::Malformed {
                path,
                line: None,
                message: format!("format `{}`, this fjm reads `{MANIFEST_FORMAT}`", m.format),
            });
        }
        if m.shard.count == 0 || m.shard.index >= m.shard.count {
            return Err(SweepError::Malformed { path, line: None, message: format!("shard {} of {}", m.shard.index, m.shard.count) });
        }
        Ok(m)
    }

    /// The first field in which `self` and `other` describe different sweeps: what, and the
    /// two values (`None`: the same sweep).
    pub fn differs_from(&self, other: &Manifest) -> Option<(&'static str, String, String)> {
        let s = |v: &dyn std::fmt::Debug| format!("{v:?}");
        let pairs: [(&'static str, String, String); 7] = [
            ("fjm version", self.fjm_version.clone(), other.fjm_version.clone()),
            ("scenario", format!("{} {}", self.scenario, self.scenario_hash), format!("{} {}", other.scenario, other.scenario_hash)),
            ("parameter grid", s(&self.params), s(&other.params)),
            ("mode", self.mode.clone(), other.mode.clone()),
            ("Monte Carlo samples and seed", s(&(self.samples, self.seed)), s(&(other.samples, other.seed))),
            ("number of runs", self.runs.to_string(), other.runs.to_string()),
            ("shard count", self.shard.count.to_string(), other.shard.count.to_string()),
        ];
        pairs.into_iter().find(|(_, a, b)| a != b)
    }
}
