//! The sweep CSV: `index`, one column per parameter, `status`, `error`, then the metric
//! columns of [`Metrics::columns`] and `diverged_at`.

use super::plan::SweepParam;
use crate::metrics::Metrics;
use crate::output::{csv_field, fmt_f64};

/// The metric columns of a sweep row, after `index`, the parameters, `status` and `error`:
/// [`Metrics::column_names`], then `diverged_at`.
pub fn metric_columns() -> impl Iterator<Item = &'static str> {
    Metrics::column_names().chain(std::iter::once("diverged_at"))
}

/// The metric fields of a row, matching [`metric_columns`] (empty for an undefined value).
pub(crate) fn metric_fields(m: &Metrics, diverged_at: Option<f64>) -> impl Iterator<Item = String> + '_ {
    m.columns().map(|c| c.value).chain(std::iter::once(diverged_at)).map(|v| v.map(fmt_f64).unwrap_or_default())
}

/// Text of a parameter value in the CSV.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => fmt_f64(*f),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The CSV header of a sweep.
pub fn header(params: &[SweepParam]) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(params.iter().map(|p| p.path.clone()));
    h.push("status".into());
    h.push("error".into());
    h.extend(metric_columns().map(str::to_string));
    h
}

/// One row of a sweep, as CSV fields.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// Run index.
    pub index: usize,
    /// Fields, matching [`header`].
    pub fields: Vec<String>,
}

/// CSV text of a header and rows.
pub fn to_csv(header: &[String], rows: &[SweepRow]) -> String {
    let mut s = header.iter().map(|h| csv_field(h)).collect::<Vec<_>>().join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.fields.iter().map(|f| csv_field(f)).collect::<Vec<_>>().join(","));
        s.push('\n');
    }
    s
}

/// Splits CSV text into records (quoted fields with `""` escapes).
///
/// # Errors
/// An unterminated quoted field (the message says so).
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut out = Vec::new();
    let mut rec = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if field.is_empty() => quoted = true,
            ',' => rec.push(std::mem::take(&mut field)),
            '\r' => {}
            '\n' => {
                rec.push(std::mem::take(&mut field));
                out.push(std::mem::take(&mut rec));
                any = false;
            }
            _ => field.push(c),
        }
    }
    if quoted {
        return Err("unterminated quoted field".into());
    }
    if any {
        rec.push(field);
        out.push(rec);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_quoted_fields() {
        let h = vec!["index".to_string(), "error".to_string()];
        let rows = vec![SweepRow { index: 0, fields: vec!["0".into(), "a, \"b\"".into()] }];
        let parsed = parse_csv(&to_csv(&h, &rows)).unwrap();
        assert_eq!(parsed, vec![h, rows[0].fields.clone()]);
    }

    #[test]
    fn the_header_has_every_metric_column_once() {
        let h = header(&[SweepParam::parse("a=1").unwrap()]);
        assert_eq!(h[..4], ["index", "a", "status", "error"]);
        assert_eq!(h.len(), 4 + Metrics::column_names().count() + 1);
        for (i, c) in h.iter().enumerate() {
            assert!(!h[..i].contains(c), "{c} twice");
        }
    }
}
