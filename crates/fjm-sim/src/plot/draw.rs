//! A figure's panels drawn with plotters: series with their min/max bands, axis ranges that
//! ignore non-finite values, absurd values and a spike at the start, log axes, the palette.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::trace::Envelope;
use super::{fonts_available, PlotError};

/// One curve of a panel.
#[derive(Clone, Debug)]
pub(super) struct Series {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) env: Envelope,
    /// Thin line, no band (references).
    pub(super) thin: bool,
    /// Counts for the panel's y range (false for a diverged run among others).
    pub(super) ranging: bool,
    /// The run diverged at this time: drawn up to there and marked with a cross.
    pub(super) diverged_at: Option<f64>,
}

impl Series {
    pub(super) fn new(label: impl Into<String>, color: RGBColor, env: Envelope) -> Self {
        Series { label: label.into(), color, env, thin: false, ranging: true, diverged_at: None }
    }

    pub(super) fn reference(env: Envelope) -> Self {
        Series { thin: true, ..Series::new("reference", REF, env) }
    }
}

/// One chart.
#[derive(Clone, Debug)]
pub(super) struct Panel {
    pub(super) title: String,
    pub(super) y_desc: String,
    pub(super) log: bool,
    pub(super) series: Vec<Series>,
    /// The data range of the y axis (before padding) when not that of the series.
    pub(super) y_range: Option<(f64, f64)>,
}

/// Values beyond this magnitude are absurd (an overflowing run) and never set an axis.
pub(super) const ABSURD: f64 = 1e100;

/// The y range of envelopes: over those marked `true` (all if none is), finite values of
/// magnitude ≤ [`ABSURD`] only; `None` if there are none.
pub(super) fn value_range<'a>(envs: impl IntoIterator<Item = (&'a Envelope, bool)> + Clone) -> Option<(f64, f64)> {
    let any = envs.clone().into_iter().any(|(_, r)| r);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (e, r) in envs {
        if any && !r {
            continue;
        }
        for &v in e.lo.iter().chain(&e.hi) {
            if v.is_finite() && v.abs() <= ABSURD {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// A y range that leaves out a spike at the start of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct RobustRange {
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// The range leaves out values of the start: the farthest one and its time.
    pub(super) clipped: Option<(f64, f64)>,
}

/// The y range of `v(t)` that is not set by the start of the run alone: the hull of the
/// 0.5 % and 99.5 % quantiles over the run and the full range after its first 1 %. Values
/// of the start outside it (rarer than 0.5 % of the samples) are clipped, unless the full
/// range is at most 1.25 times as wide (then it is used as is). The range may be a single
/// value (an input constant after the spike); the drawing pads it. Non-finite and absurd values
/// are ignored; `None` without any other.
pub(super) fn robust_range(t: &[f64], v: &[f64]) -> Option<RobustRange> {
    let pts: Vec<(f64, f64)> = t.iter().zip(v).map(|(&t, &v)| (t, v)).filter(|(_, v)| v.is_finite() && v.abs() <= ABSURD).collect();
    let (t0, t1) = (pts.first()?.0, pts.last()?.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(_, v) in &pts {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let full = RobustRange { lo, hi, clipped: None };
    let mut sorted: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let m = sorted.len();
    let q = |sorted: &mut Vec<f64>, p: f64| {
        let k = ((p * (m - 1) as f64).round() as usize).min(m - 1);
        *sorted.select_nth_unstable_by(k, f64::total_cmp).1
    };
    let (mut rlo, mut rhi) = (q(&mut sorted, 0.005), q(&mut sorted, 0.995));
    let late = t0 + 0.01 * (t1 - t0);
    for &(_, v) in pts.iter().filter(|p| p.0 >= late) {
        rlo = rlo.min(v);
        rhi = rhi.max(v);
    }
    if hi - lo <= 1.25 * (rhi - rlo) {
        return Some(full);
    }
    let out = |v: f64| (rlo - v).max(v - rhi);
    let far = pts.iter().copied().max_by(|a, b| out(a.1).total_cmp(&out(b.1))).map(|(t, v)| (v, t));
    Some(RobustRange { lo: rlo, hi: rhi, clipped: far })
}

/// A short decimal for titles and legends.
pub(super) fn short(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e4).contains(&a) {
        format!("{v:.3e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];
pub(super) const REF: RGBColor = RGBColor(0, 0, 0);

pub(super) fn pe<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError { path: path.to_path_buf(), message: e.to_string() }
}

/// Log10 with a floor (for the log-scale panels).
pub(super) fn log10_floor(floor: f64) -> impl Fn(f64) -> f64 {
    move |v| v.max(floor).log10()
}

pub(super) fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
    path: &Path,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let text = fonts_available();
    root.fill(&WHITE).map_err(pe(path))?;
    let body = if text { root.titled(title, ("sans-serif", 22)).map_err(pe(path))? } else { root.clone() };
    let areas = body.split_evenly((panels.len(), 1));
    let t_max = panels.iter().flat_map(|p| p.series.iter()).filter_map(|s| s.env.t.last().copied()).fold(0.0f64, f64::max);
    let t_min = panels.iter().flat_map(|p| p.series.iter()).filter_map(|s| s.env.t.first().copied()).fold(t_max, f64::min);
    let t_range = if t_max > t_min { t_min..t_max } else { t_min..t_min + 1.0 };
    for (area, panel) in areas.iter().zip(panels) {
        let (mut lo, mut hi) =
            panel.y_range.or_else(|| value_range(panel.series.iter().map(|s| (&s.env, s.ranging)))).unwrap_or((0.0, 1.0));
        if panel.log {
            lo = lo.floor();
            hi = hi.ceil();
            if hi <= lo {
                hi = lo + 1.0;
            }
        } else {
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * hi.abs().max(1e-12) };
            lo -= pad;
            hi += pad;
        }
        if lo >= hi {
            hi = lo + 1.0;
        }
        let mut builder = ChartBuilder::on(area);
        builder.margin(8).margin_right(20);
        if text {
            builder.caption(&panel.title, ("sans-serif", 16)).x_label_area_size(40).y_label_area_size(78);
        }
        let mut chart = builder.build_cartesian_2d(t_range.clone(), lo..hi).map_err(pe(path))?;
        let log_fmt = |v: &f64| {
            if (v - v.round()).abs() < 1e-9 {
                format!("1e{}", v.round() as i64)
            } else {
                format!("{:.1e}", 10f64.powf(*v))
            }
        };
        let span = hi - lo;
        let lin_fmt = move |v: &f64| {
            let a = v.abs();
            if a <= 1e-9 * span {
                "0".to_string()
            } else if !(1e-2..1e4).contains(&a) {
                format!("{v:.1e}")
            } else {
                format!("{}", (v * 1e4).round() / 1e4)
            }
        };
        {
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(RGBColor(238, 238, 238)).max_light_lines(4);
            if text {
                mesh.x_desc("t [s]").y_desc(panel.y_desc.as_str()).label_style(("sans-serif", 13)).axis_desc_style(("sans-serif", 14));
                if panel.log {
                    mesh.y_labels(((hi - lo) as usize + 1).min(12)).y_label_formatter(&log_fmt);
                } else {
                    mesh.y_labels(6).y_label_formatter(&lin_fmt);
                }
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(pe(path))?;
        }
        if !text {
            // No tick labels: at least frame the panel and mark y = 0.
            let (t0, t1) = (t_range.start, t_range.end);
            chart
                .draw_series(std::iter::once(Rectangle::new([(t0, lo), (t1, hi)], RGBColor(120, 120, 120).stroke_width(1))))
                .map_err(pe(path))?;
            if !panel.log && lo < 0.0 && hi > 0.0 {
                chart
                    .draw_series(std::iter::once(PathElement::new(vec![(t0, 0.0), (t1, 0.0)], RGBColor(180, 180, 180).stroke_width(1))))
                    .map_err(pe(path))?;
            }
        }
        for s in &panel.series {
            // Values beyond the axis (a diverged run, a clipped start) are drawn at its edge.
            let env = &s.env.map(|v| v.clamp(lo, hi));
            if !s.thin && env.has_band() {
                let mut poly: Vec<(f64, f64)> = env.t.iter().copied().zip(env.hi.iter().copied()).collect();
                poly.extend(env.t.iter().copied().zip(env.lo.iter().copied()).rev());
                chart.draw_series(std::iter::once(Polygon::new(poly, s.color.mix(0.35).filled()))).map_err(pe(path))?;
            }
            let style = if s.thin { REF.stroke_width(1) } else { s.color.stroke_width(2) };
            let color = if s.thin { REF } else { s.color };
            let line = chart.draw_series(LineSeries::new(env.t.iter().copied().zip(env.mid.iter().copied()), style)).map_err(pe(path))?;
            if text {
                line.label(s.label.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            }
            if let (Some(td), Some(&last)) = (s.diverged_at, env.mid.last()) {
                let at = (td.clamp(t_range.start, t_range.end), last);
                chart.draw_series(std::iter::once(Cross::new(at, 7, color.stroke_width(3)))).map_err(pe(path))?;
            }
        }
        if text && panel.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(pe(path))?;
        }
    }
    root.present().map_err(pe(path))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_input_range_ignores_a_spike_at_the_start() {
        let t: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-3).collect();
        let mut u: Vec<f64> = t.iter().map(|x| (3.0 * x).sin()).collect();
        u[0] = 500.0;
        u[1] = -80.0;
        let r = robust_range(&t, &u).unwrap();
        assert!(r.lo >= -1.0 && r.hi <= 1.0 && r.hi > 0.99, "{r:?}");
        assert_eq!(r.clipped, Some((500.0, 0.0)));
        // Without a spike, or with one inside the range: the full range, nothing clipped.
        u[0] = 0.0;
        u[1] = 0.5;
        let r = robust_range(&t, &u).unwrap();
        assert_eq!((r.clipped, r.hi), (None, u.iter().cloned().fold(f64::MIN, f64::max)));
        // A late extreme (chattering, saturation) is never clipped.
        u[9000] = 40.0;
        assert_eq!(robust_range(&t, &u).unwrap().hi, 40.0);
        // Non-finite and absurd values are ignored.
        u[5] = f64::NAN;
        u[6] = 1e200;
        assert_eq!(robust_range(&t, &u).unwrap().hi, 40.0);
        assert_eq!(robust_range(&t[..2], &[f64::NAN, f64::INFINITY]), None);
        // Constant after the spike: the range is that constant (the drawing pads it).
        let mut c = vec![2.0; 1000];
        c[0] = -300.0;
        let r = robust_range(&t[..1000], &c).unwrap();
        assert_eq!((r.lo, r.hi, r.clipped), (2.0, 2.0, Some((-300.0, 0.0))));
    }
}
