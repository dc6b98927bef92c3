//! Plots of a run (PNG and SVG, plotters): link and motor states against the reference, the
//! sliding variables, the adaptive estimates, the input, and the error norms on a log scale;
//! and overlays of several runs for `fjm compare`.
//!
//! Long records are reduced to at most [`MAX_BUCKETS`] time buckets; each bucket is drawn as
//! its min/max envelope (a filled band) with the bucket mean as a line, so chattering stays
//! visible however many samples fall on one pixel.
//!
//! Per-joint figures hold at most [`MAX_JOINTS_PER_FIGURE`] joints (more: `links_1`,
//! `links_2`, …). Axes never follow non-finite or absurd values (beyond 1e100); an input
//! panel's range is not set by a spike at the start (the title says when it is clipped); in
//! the compare overlays a diverged run is marked and the axes follow the others.
//!
//! Text needs a TrueType font (plotters' `ab_glyph` backend has none built in): fjm ships
//! DejaVu Sans (`assets/DejaVuSans.ttf`, its licence beside it) inside the binary, so labels
//! are drawn on a bare machine. `$FJM_FONT` names another `.ttf` to use instead; with
//! `FJM_FONT=none` the plots are drawn without captions, tick labels and legends, each panel
//! framed, with the zero line ([`fonts_available`] says which).
//!
//! This file holds the figures (`plot_run`, `plot_trace`, `plot_compare`) and the font;
//! `trace.rs` the envelopes ([`PlotTrace`], [`Envelope`]), `draw.rs` a figure's panels drawn
//! with plotters (axis ranges, palette).

mod draw;
mod trace;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::run::Record;
use draw::{draw_panels, log10_floor, robust_range, short, value_range, Panel, Series, ABSURD, PALETTE};
pub(crate) use trace::Channel;
pub use trace::{Envelope, PlotTrace, MAX_BUCKETS};

/// A plot that could not be drawn.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("plot `{}`: {message}", path.display())]
pub struct PlotError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

static FONT: OnceLock<bool> = OnceLock::new();

/// DejaVu Sans 2.37 (Bitstream Vera licence with the DejaVu changes: free to embed and
/// redistribute; `assets/DejaVuSans-LICENSE.txt`).
static EMBEDDED_FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers the font with plotters once (the embedded DejaVu Sans, or `$FJM_FONT`); false only
/// with `FJM_FONT=none`.
pub fn fonts_available() -> bool {
    *FONT.get_or_init(|| {
        let bytes: &'static [u8] = match std::env::var("FJM_FONT").ok().as_deref() {
            Some("none") => return false,
            Some(path) => match std::fs::read(path) {
                Ok(b) => Box::leak(b.into_boxed_slice()),
                Err(_) => EMBEDDED_FONT,
            },
            None => EMBEDDED_FONT,
        };
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            || plotters::style::register_font("sans-serif", FontStyle::Normal, EMBEDDED_FONT).is_ok()
    })
}

fn write_figure(dir: &Path, stem: &str, title: &str, panels: &[Panel], files: &mut Vec<PathBuf>) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Ok(());
    }
    let h = (260 * panels.len() as u32 + 40).max(320);
    let png = dir.join(format!("{stem}.png"));
    {
        let root = BitMapBackend::new(&png, (1100, h)).into_drawing_area();
        draw_panels(&root, title, panels, &png)?;
    }
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = SVGBackend::new(&svg, (1100, h)).into_drawing_area();
        draw_panels(&root, title, panels, &svg)?;
    }
    files.push(png);
    files.push(svg);
    Ok(())
}

/// At most this many joints per figure of per-joint panels (`links`, `motors`, `input`).
pub const MAX_JOINTS_PER_FIGURE: usize = 8;

/// The joints of each per-joint figure: one group up to [`MAX_JOINTS_PER_FIGURE`] joints,
/// else ⌈n / max⌉ groups of nearly equal size.
fn joint_groups(n: usize) -> Vec<std::ops::Range<usize>> {
    let k = n.div_ceil(MAX_JOINTS_PER_FIGURE).max(1);
    (0..k).map(|g| g * n / k..(g + 1) * n / k).collect()
}

/// Per-joint panels as one figure `stem` (up to [`MAX_JOINTS_PER_FIGURE`] joints) or several,
/// `stem_1`, `stem_2`, … (titled with their joints).
fn write_per_joint(dir: &Path, stem: &str, title: &str, panels: &[Panel], files: &mut Vec<PathBuf>) -> Result<(), PlotError> {
    let groups = joint_groups(panels.len());
    if groups.len() == 1 {
        return write_figure(dir, stem, title, panels, files);
    }
    let n = panels.len();
    for (g, r) in groups.iter().enumerate() {
        let t = format!("{title}, joints {}–{} of {n}", r.start + 1, r.end);
        write_figure(dir, &format!("{stem}_{}", g + 1), &t, &panels[r.clone()], files)?;
    }
    Ok(())
}

fn log_floor(vals: &[&[f64]]) -> f64 {
    let max = vals.iter().flat_map(|v| v.iter()).cloned().filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    let min_pos = vals.iter().flat_map(|v| v.iter()).cloned().filter(|v| v.is_finite() && *v > 0.0).fold(f64::INFINITY, f64::min);
    if max <= 0.0 {
        1e-16
    } else {
        min_pos.max(max * 1e-12).max(1e-300)
    }
}

/// Draws the plots of one run into `dir` (`links`, `motors`, `sliding`, `adaptive`, `input`,
/// `errors`, each `.png` and `.svg`); returns the files written. The per-joint figures
/// (`links`, `motors`, `input`) hold at most [`MAX_JOINTS_PER_FIGURE`] joints: with more, they
/// are `links_1`, `links_2`, …. An input panel's y range leaves out a spike at the start
/// (see `robust_range`) and says so in its title.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_run(dir: &Path, rec: &Record, title: &str) -> Result<Vec<PathBuf>, PlotError> {
    plot_trace(dir, &PlotTrace::from_record(rec), title)
}

/// The (time, value) points of an envelope's minima and maxima.
fn points(e: &Envelope) -> (Vec<f64>, Vec<f64>) {
    let t = e.t.iter().flat_map(|&t| [t, t]).collect();
    let v = e.lo.iter().zip(&e.hi).flat_map(|(&a, &b)| [a, b]).collect();
    (t, v)
}

/// [`plot_run`] from a [`PlotTrace`] (what `fjm run` builds while it runs).
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_trace(dir: &Path, tr: &PlotTrace, title: &str) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    if tr.is_empty() {
        return Ok(files);
    }
    let rec = tr.layout();
    let n = rec.n();
    let joint = |i: usize| rec.joint_names[i].clone();
    let links: Vec<Panel> = (0..n)
        .map(|i| Panel {
            title: format!("link angle {}", joint(i)),
            y_desc: "q [rad]".into(),
            log: false,
            series: vec![Series::new(format!("q_{}", joint(i)), PALETTE[0], tr.x(i)), Series::reference(tr.x_des(i))],
            y_range: None,
        })
        .collect();
    write_per_joint(dir, "links", &format!("{title}: link angles"), &links, &mut files)?;
    let motors: Vec<Panel> = (0..n)
        .map(|i| Panel {
            title: format!("motor angle {} (motor side, r = {})", joint(i), rec.reduction[i]),
            y_desc: "θm [rad]".into(),
            log: false,
            series: vec![Series::new(format!("thm_{}", joint(i)), PALETTE[1], tr.x(n + i)), Series::reference(tr.x_des(n + i))],
            y_range: None,
        })
        .collect();
    write_per_joint(dir, "motors", &format!("{title}: motor angles"), &motors, &mut files)?;
    let sl = rec.sliding_indices();
    if !sl.is_empty() {
        let panel = Panel {
            title: "sliding variables".into(),
            y_desc: "s [rad/s]".into(),
            log: false,
            series: sl
                .iter()
                .enumerate()
                .map(|(c, &j)| Series::new(rec.diagnostic_names[j].clone(), PALETTE[c % PALETTE.len()], tr.diag(j)))
                .collect(),
            y_range: None,
        };
        write_figure(dir, "sliding", &format!("{title}: sliding variables"), &[panel], &mut files)?;
    }
    let est: Vec<usize> = rec.estimate_indices().into_iter().map(|(j, _)| j).collect();
    if !est.is_empty() {
        let panel = Panel {
            title: "adaptive estimates".into(),
            y_desc: "estimate".into(),
            log: false,
            series: est
                .iter()
                .enumerate()
                .map(|(c, &j)| Series::new(rec.internal_names[j].clone(), PALETTE[(c + 2) % PALETTE.len()], tr.z(j)))
                .collect(),
            y_range: None,
        };
        write_figure(dir, "adaptive", &format!("{title}: adaptive estimates"), &[panel], &mut files)?;
    }
    let inputs: Vec<Panel> = (0..n)
        .map(|i| {
            let u = tr.u(i);
            let (t, v) = points(&u);
            let range = robust_range(&t, &v);
            let clip = range.and_then(|r| r.clipped).map(|(v, t)| format!(" (start clipped: {} at t = {} s)", short(v), short(t)));
            Panel {
                title: format!("input {}{}", joint(i), clip.unwrap_or_default()),
                y_desc: format!("U [{}]", rec.input_units.get(i).map_or("", String::as_str)),
                log: false,
                series: vec![Series::new(format!("u_{}", joint(i)), PALETTE[3], u)],
                y_range: range.map(|r| (r.lo, r.hi)),
            }
        })
        .collect();
    write_per_joint(dir, "input", &format!("{title}: control input (min/max envelope)"), &inputs, &mut files)?;
    let [eq, et, ed] = [tr.error_norm(0), tr.error_norm(1), tr.error_norm(2)];
    let floor = log_floor(&[&eq.lo, &eq.hi, &et.lo, &et.hi, &ed.lo, &ed.hi]);
    let lg = log10_floor(floor);
    let panel = Panel {
        title: "tracking errors (link side)".into(),
        y_desc: "error [rad], log10".into(),
        log: true,
        series: vec![
            Series::new("‖q − q_d‖", PALETTE[0], eq.map(&lg)),
            Series::new("‖r(θm − θm_d)‖", PALETTE[1], et.map(&lg)),
            Series::new("deflection error", PALETTE[2], ed.map(&lg)),
        ],
        y_range: None,
    };
    write_figure(dir, "errors", &format!("{title}: error norms"), &[panel], &mut files)?;
    Ok(files)
}

/// The buckets of an envelope whose values are all finite and not absurd.
fn sane(e: &Envelope) -> Envelope {
    let ok = |v: f64| v.abs() <= ABSURD;
    let mut out = Envelope { per_bucket: e.per_bucket, ..Default::default() };
    for (((&t, &lo), &hi), &mid) in e.t.iter().zip(&e.lo).zip(&e.hi).zip(&e.mid) {
        if ok(lo) && ok(hi) && ok(mid) {
            out.t.push(t);
            out.lo.push(lo);
            out.hi.push(hi);
            out.mid.push(mid);
        }
    }
    out
}

/// One run of [`plot_compare`].
#[derive(Clone, Copy, Debug)]
pub struct CompareRun<'a> {
    /// Legend label (the controller name).
    pub label: &'a str,
    /// Its samples (up to the divergence when it diverged), as envelopes.
    pub trace: &'a PlotTrace,
    /// When it diverged ([`crate::Divergence::time`]), if it did.
    pub diverged_at: Option<f64>,
}

/// Overlays of several runs (`compare_errors`, `compare_input`): the link and deflection
/// error norms on a log scale, and ‖U‖₂; returns the files written.
///
/// A diverged run is drawn up to its divergence, marked with a cross there and labelled
/// "(diverged at t = …)"; the axes are set by the runs that did not diverge (by all if every
/// run diverged), values beyond them are drawn at the edge. Non-finite values are skipped,
/// absurd ones (beyond 1e100) never set an axis. The input axis leaves out a spike at the
/// start, as in [`plot_run`].
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn plot_compare(dir: &Path, runs: &[CompareRun<'_>], title: &str) -> Result<Vec<PathBuf>, PlotError> {
    let mut files = Vec::new();
    let runs: Vec<&CompareRun> = runs.iter().filter(|r| !r.trace.is_empty()).collect();
    if runs.is_empty() {
        return Ok(files);
    }
    let all_diverged = runs.iter().all(|r| r.diverged_at.is_some());
    let ranging = |r: &CompareRun| all_diverged || r.diverged_at.is_none();
    let label = |r: &CompareRun| match r.diverged_at {
        Some(t) => format!("{} (diverged at t = {} s)", r.label, short(t)),
        None => r.label.to_string(),
    };
    let norms: Vec<[Envelope; 3]> =
        runs.iter().map(|r| [sane(&r.trace.error_norm(0)), sane(&r.trace.error_norm(1)), sane(&r.trace.error_norm(2))]).collect();
    let floor_of: Vec<&[f64]> = runs
        .iter()
        .zip(&norms)
        .filter(|(r, _)| ranging(r))
        .flat_map(|(_, a)| [a[0].lo.as_slice(), a[0].hi.as_slice(), a[2].lo.as_slice(), a[2].hi.as_slice()])
        .collect();
    let lg = log10_floor(log_floor(&floor_of));
    let mk = |which: usize, name: &str| Panel {
        title: name.into(),
        y_desc: "[rad], log10".into(),
        log: true,
        series: runs
            .iter()
            .zip(&norms)
            .enumerate()
            .map(|(c, (r, nm))| Series {
                ranging: ranging(r),
                diverged_at: r.diverged_at,
                ..Series::new(label(r), PALETTE[c % PALETTE.len()], nm[which].map(&lg))
            })
            .collect(),
        y_range: None,
    };
    write_figure(
        dir,
        "compare_errors",
        &format!("{title}: error norms"),
        &[mk(0, "link error ‖q − q_d‖"), mk(2, "deflection error")],
        &mut files,
    )?;
    let mut y_range: Option<(f64, f64)> = None;
    let series: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(c, r)| {
            let env = r.trace.input_norm();
            let (t, v) = points(&env);
            if ranging(r) {
                if let Some(rr) = robust_range(&t, &v) {
                    y_range = Some(y_range.map_or((rr.lo, rr.hi), |(lo, hi)| (lo.min(rr.lo), hi.max(rr.hi))));
                }
            }
            Series { ranging: ranging(r), diverged_at: r.diverged_at, ..Series::new(label(r), PALETTE[c % PALETTE.len()], env) }
        })
        .collect();
    let full = value_range(series.iter().map(|s| (&s.env, s.ranging)));
    let clipped = matches!((full, y_range), (Some((a, b)), Some((lo, hi))) if a < lo || b > hi);
    let input = Panel {
        title: if clipped { "‖U‖₂ (start clipped)".into() } else { "‖U‖₂".into() },
        y_desc: "‖U‖".into(),
        log: false,
        series,
        y_range,
    };
    write_figure(dir, "compare_input", &format!("{title}: input norm (min/max envelope)"), &[input], &mut files)?;
    Ok(files)
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_shipped_font_registers_without_any_system_font() {
        if std::env::var("FJM_FONT").is_err() {
            assert!(fonts_available(), "the embedded DejaVu Sans must register");
            assert!(EMBEDDED_FONT.len() > 100_000 && EMBEDDED_FONT[..4] == [0, 1, 0, 0], "a TrueType file");
        }
    }
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fjm-plot-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A record of n joints and `len` samples at 1 kHz: q = sin t, θm = 0, references 0,
    /// u = `u(k)` on every joint, errors scaled by `grow(k)`.
    fn record(n: usize, len: usize, u: impl Fn(usize) -> f64, grow: impl Fn(usize) -> f64) -> Record {
        let mut r = Record {
            controller: "test".into(),
            joint_names: (0..n).map(|i| format!("j{i}")).collect(),
            reduction: vec![1.0; n],
            input_limits: vec![f64::INFINITY; n],
            input_units: vec!["N·m".into(); n],
            ..Record::default()
        };
        for k in 0..len {
            let t = k as f64 * 1e-3;
            r.t.push(t);
            for c in 0..4 * n {
                r.x.push(if c < n { grow(k) * (1.0 + t.sin()) } else { 0.0 });
                r.x_des.push(0.0);
            }
            r.u.extend(std::iter::repeat_n(u(k), n));
        }
        r
    }

    /// Width and height of a PNG (its IHDR chunk).
    fn png_size(p: &Path) -> (u32, u32) {
        let b = std::fs::read(p).unwrap();
        let be = |o: usize| u32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        (be(16), be(20))
    }

    #[test]
    fn the_axis_range_comes_from_the_runs_that_did_not_diverge() {
        let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
        let ok = Envelope::new(&t, &t.iter().map(|x| x.sin()).collect::<Vec<_>>(), 50);
        let blown = Envelope::new(&t, &t.iter().map(|x| 10f64.powf(*x * 0.6)).collect::<Vec<_>>(), 50);
        let (lo, hi) = value_range([(&ok, true), (&blown, false)]).unwrap();
        assert!(lo >= -1.0 && hi <= 1.0 && hi > 0.9, "{lo} {hi}");
        // All diverged: from all, but absurd values (> 1e100) never set it.
        let (lo, hi) = value_range([(&ok, false), (&blown, false)]).unwrap();
        assert!(lo >= -1.0 && hi > 1e50 && hi <= ABSURD, "{lo} {hi}");
        // Non-finite values are skipped; nothing finite: no range.
        let nan = Envelope {
            t: vec![0.0, 1.0],
            lo: vec![f64::NAN, f64::NEG_INFINITY],
            hi: vec![f64::INFINITY, 1e300],
            mid: vec![0.0; 2],
            per_bucket: 1,
        };
        assert_eq!(value_range([(&nan, true)]), None);
        assert_eq!(value_range([(&nan, true), (&ok, false)]), None, "only the ranging series count");
    }

    #[test]
    fn many_joints_are_split_into_figures_of_bounded_height() {
        assert_eq!(joint_groups(2), vec![0..2]);
        assert_eq!(joint_groups(8), vec![0..8]);
        assert_eq!(joint_groups(20), vec![0..6, 6..13, 13..20]);
        assert_eq!(joint_groups(44).len(), 6);
        assert!(joint_groups(44).iter().all(|g| g.len() <= MAX_JOINTS_PER_FIGURE));
        let dir = scratch("many");
        let rec = record(20, 200, |k| if k == 0 { 1e3 } else { 1.0 }, |_| 1.0);
        let files = plot_run(&dir, &rec, "many").unwrap();
        for stem in ["links", "motors", "input"] {
            assert!(!dir.join(format!("{stem}.png")).exists(), "{stem}");
            for g in 1..=3 {
                let p = dir.join(format!("{stem}_{g}.png"));
                assert!(files.contains(&p) && dir.join(format!("{stem}_{g}.svg")).is_file(), "{}", p.display());
                let (w, h) = png_size(&p);
                assert!(w == 1100 && h <= 260 * MAX_JOINTS_PER_FIGURE as u32 + 40, "{stem}_{g}: {w}×{h}");
            }
            assert!(!dir.join(format!("{stem}_4.png")).exists());
        }
        // Few joints keep the single file names.
        let few = scratch("few");
        plot_run(&few, &record(2, 50, |_| 1.0, |_| 1.0), "few").unwrap();
        for f in ["links", "motors", "input", "errors"] {
            assert!(few.join(format!("{f}.png")).is_file() && few.join(format!("{f}.svg")).is_file(), "{f}");
        }
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_dir_all(&few).ok();
    }

    #[test]
    fn a_diverged_run_does_not_break_the_compare_plots() {
        let dir = scratch("diverged");
        let good = record(2, 300, |k| (k as f64 * 0.01).sin(), |k| 1e-3 / (1.0 + k as f64));
        // Grows to 1e56 and beyond, with an infinite and a NaN sample at the end.
        let mut bad = record(2, 120, |k| 10f64.powf(k as f64 * 0.5), |k| 10f64.powf(k as f64 * 0.5));
        let last = bad.x.len() - 8;
        bad.x[last] = f64::INFINITY;
        *bad.u.last_mut().unwrap() = f64::NAN;
        let runs = [
            CompareRun { label: "good", trace: &PlotTrace::from_record(&good), diverged_at: None },
            CompareRun { label: "bad", trace: &PlotTrace::from_record(&bad), diverged_at: Some(0.12) },
        ];
        let files = plot_compare(&dir, &runs, "cmp").unwrap();
        for f in ["compare_errors.png", "compare_errors.svg", "compare_input.png", "compare_input.svg"] {
            assert!(files.contains(&dir.join(f)) && dir.join(f).metadata().unwrap().len() > 1000, "{f}");
        }
        // Every run diverged: still drawn.
        let runs = [CompareRun { label: "bad", trace: &PlotTrace::from_record(&bad), diverged_at: Some(0.12) }];
        let all = dir.join("all");
        std::fs::create_dir_all(&all).unwrap();
        assert_eq!(plot_compare(&all, &runs, "cmp").unwrap().len(), 4);
        std::fs::remove_dir_all(&dir).ok();
    }
}
