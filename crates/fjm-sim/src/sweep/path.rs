//! Dotted-path edits of the scenario TOML (`plant.perturbation.stiffness_scale`,
//! `initial.offset[1]`).

use super::plan::{SweepParam, SweepPoint};
use super::SweepError;
use crate::error::ScenarioError;
use crate::scenario::LoadedScenario;

/// One segment of a dotted path: a key and optional array indices.
fn segments(path: &str) -> Result<Vec<(String, Vec<usize>)>, SweepError> {
    let bad = |message: String| SweepError::BadPath { path: path.to_string(), message };
    path.split('.')
        .map(|seg| {
            let (key, rest) = seg.split_once('[').map_or((seg, ""), |(k, r)| (k, r));
            if key.is_empty() {
                return Err(bad("empty key".into()));
            }
            let mut idx = Vec::new();
            if !rest.is_empty() {
                for part in format!("[{rest}").split('[').skip(1) {
                    let i =
                        part.strip_suffix(']').and_then(|p| p.parse::<usize>().ok()).ok_or_else(|| bad(format!("bad index in `{seg}`")))?;
                    idx.push(i);
                }
            }
            Ok((key.to_string(), idx))
        })
        .collect()
}

/// Sets `path` in a TOML table to `value`, creating missing tables on the way.
///
/// # Errors
/// [`SweepError::BadPath`]: a path that goes through a non-table or an array index out of
/// range.
pub fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), SweepError> {
    let bad = |message: String| SweepError::BadPath { path: path.to_string(), message };
    let segs = segments(path)?;
    let mut cur = table;
    for (si, (key, idx)) in segs.iter().enumerate() {
        let last = si + 1 == segs.len();
        if last && idx.is_empty() {
            cur.insert(key.clone(), value);
            return Ok(());
        }
        let mut v = cur.entry(key.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        for (ii, &i) in idx.iter().enumerate() {
            let arr = v.as_array_mut().ok_or_else(|| bad(format!("`{key}` is not an array")))?;
            let len = arr.len();
            let el = arr.get_mut(i).ok_or_else(|| bad(format!("index {i} out of range (`{key}` has {len})")))?;
            if last && ii + 1 == idx.len() {
                *el = value;
                return Ok(());
            }
            v = el;
        }
        cur = v.as_table_mut().ok_or_else(|| bad(format!("`{key}` is not a table")))?;
    }
    Ok(())
}

/// The scenario of one sweep point.
///
/// # Errors
/// [`ScenarioError`] naming the key.
pub fn apply(base: &LoadedScenario, params: &[SweepParam], point: &SweepPoint) -> Result<LoadedScenario, ScenarioError> {
    let origin = format!("{} (sweep point {})", base.origin, point.index);
    let mut table = base.scenario.to_table();
    for (p, v) in params.iter().zip(&point.values) {
        set_path(&mut table, &p.path, v.clone()).map_err(|e| {
            let message = match e {
                SweepError::BadPath { message, .. } => message,
                other => other.to_string(),
            };
            ScenarioError::Invalid { origin: origin.clone(), key: p.path.clone(), message, location: None }
        })?;
    }
    let sc = base.scenario_from_table(table, &origin)?;
    Ok(base.with_scenario(sc))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_path_creates_tables_and_indexes_arrays() {
        let mut t: toml::Table = toml::from_str("[initial]\noffset = [0.1, 0.2]\n").unwrap();
        set_path(&mut t, "plant.perturbation.stiffness_scale", toml::Value::Float(1.2)).unwrap();
        set_path(&mut t, "initial.offset[1]", toml::Value::Float(0.3)).unwrap();
        assert_eq!(t["plant"]["perturbation"]["stiffness_scale"].as_float(), Some(1.2));
        assert_eq!(t["initial"]["offset"][1].as_float(), Some(0.3));
        assert!(set_path(&mut t, "initial.offset[5]", toml::Value::Float(0.3)).is_err());
        assert!(matches!(set_path(&mut t, "initial.offset.x", toml::Value::Float(0.3)), Err(SweepError::BadPath { .. })));
    }
}
