//! How a metric is printed in the run and compare tables and in `report.html`.

/// A metric as the run table, the compare table and `report.html` print it: 4 decimals for
/// magnitudes in [1e-2, 1e4) and for 0, 3 significant decimals in exponent form otherwise,
/// non-finite values as Rust prints them.
pub fn format_metric(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// [`format_metric`], with `–` for a metric that has no value (e.g. no sample after the
/// transient).
pub fn format_optional_metric(v: Option<f64>) -> String {
    v.map_or_else(|| "–".to_string(), format_metric)
}
