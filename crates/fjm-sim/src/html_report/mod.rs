//! `report.html`: one self-contained page per run (and per compare) that opens from disk
//! with no network: the header (scenario, robot, controller and gains, status, wall time,
//! fjm version and commit), the metrics table, interactive plots (uPlot) and a 3-D replay
//! (three.js) of the robot's URDF geometry posed by [`fjm_dynamics::forward_kinematics`]
//! from the recorded link angles, with the desired motion as a translucent ghost, the
//! obstacles and the joint deflections. `docs/report.md` describes the page.
//!
//! The libraries are vendored in `crates/fjm-sim/assets/vendor/` (version in the folder name,
//! licence beside them) and embedded in the binary; the page's own script and style are
//! `assets/report/`. Numbers travel as base64 of little-endian floats: f64 for the replay's
//! poses (the page draws exactly fjm's poses), f32 for the plots.
//!
//! Size: plots are reduced to at most [`PLOT_BUCKETS`] time buckets (mean line, min/max band
//! when a bucket holds more than one sample), merged from a run's [`PlotTrace`], so the band
//! holds every sample's extremes (chattering that flips sign every sample shows as a band);
//! in a compare the runs share the buckets of the longest run. The replay keeps at most
//! [`scene::REPLAY_FPS`] frames per simulated second ([`scene::replay_frames`]); meshes are
//! embedded up to [`scene::MESH_BUDGET_BYTES`].
//!
//! This file holds the entry points and the page's skeleton ([`render`]); `data.rs` the
//! page's JSON ([`page_data`]), `html.rs` the header and metrics table, `scene.rs` the 3-D
//! scene and replay frames, `b64.rs` the number encoding.

mod b64;
mod data;
mod html;
pub mod scene;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::output::atomic_write;
use crate::plot::PlotTrace;
use crate::run::Record;
use crate::scenario::LoadedScenario;
use crate::summary::{RunReport, Summary};
pub use data::page_data;
use html::{esc, header_html, metrics_html, script_text};

/// At most this many time buckets per plotted series.
pub const PLOT_BUCKETS: usize = 2000;

/// The report's file name.
pub const FILE_NAME: &str = "report.html";

/// The commit fjm was built from (`unknown` outside a git checkout).
pub const COMMIT: &str = env!("FJM_COMMIT");

const THREE_CORE: &str = include_str!("../../assets/vendor/three-0.176.0/three.core.min.js");
const THREE_MODULE: &str = include_str!("../../assets/vendor/three-0.176.0/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../../assets/vendor/three-0.176.0/OrbitControls.js");
const THREE_LICENSE: &str = include_str!("../../assets/vendor/three-0.176.0/LICENSE");
const UPLOT_JS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.min.css");
const UPLOT_LICENSE: &str = include_str!("../../assets/vendor/uplot-1.6.32/LICENSE");
const REPORT_JS: &str = include_str!("../../assets/report/report.js");
const REPORT_CSS: &str = include_str!("../../assets/report/report.css");

/// The vendored libraries: name, version.
pub const LIBRARIES: [(&str, &str); 2] = [("three.js", "0.176.0"), ("uPlot", "1.6.32")];

/// Why `report.html` could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HtmlReportError {
    /// The robot could not be loaded for its geometry.
    #[error("report.html: cannot load the robot `{}`: {message}", path.display())]
    Robot {
        /// The URDF.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The runs given do not fit the robot (another number of joints).
    #[error("report.html: run `{run}` has {got} joints, the robot {expected}")]
    Joints {
        /// The run's label.
        run: String,
        /// Joints of the run.
        got: usize,
        /// Joints of the robot.
        expected: usize,
    },
    /// The file could not be written.
    #[error("report.html: {0}")]
    Io(#[from] std::io::Error),
}

/// One run on the page.
#[derive(Clone, Copy, Debug)]
pub struct ReportRun<'a> {
    /// Its name on the page (the controller).
    pub label: &'a str,
    /// Its summary.
    pub summary: &'a Summary,
    /// Its samples for the replay (e.g. the [`Thinned`](crate::run::Thinned) record: the
    /// replay takes at most [`scene::REPLAY_FPS`] frames per simulated second of it).
    pub record: &'a Record,
    /// The min/max/mean envelopes of every sample, which the plots show.
    pub trace: &'a PlotTrace,
    /// Where its gains come from (`scenario`, `[controllers.<name>]`, `defaults`), for compare.
    pub gains_source: Option<&'a str>,
}

impl<'a> ReportRun<'a> {
    /// A run of `fjm run`, labelled with its controller.
    pub fn new(summary: &'a Summary, record: &'a Record, trace: &'a PlotTrace) -> Self {
        Self { label: &summary.controller, summary, record, trace, gains_source: None }
    }

    /// [`ReportRun::new`] of a finished run.
    pub fn of(report: &'a RunReport) -> Self {
        Self::new(&report.summary, &report.record, &report.trace)
    }
}

/// Writes `dir/report.html` for one run (`fjm run`); returns its path.
///
/// # Errors
/// [`HtmlReportError`].
pub fn write_run(dir: &Path, loaded: &LoadedScenario, run: ReportRun<'_>) -> Result<PathBuf, HtmlReportError> {
    write(dir, loaded, &[run], false)
}

/// Writes `dir/report.html` for the runs of `fjm compare` side by side; returns its path.
///
/// # Errors
/// [`HtmlReportError`].
pub fn write_compare(dir: &Path, loaded: &LoadedScenario, runs: &[ReportRun<'_>]) -> Result<PathBuf, HtmlReportError> {
    write(dir, loaded, runs, true)
}

fn write(dir: &Path, loaded: &LoadedScenario, runs: &[ReportRun<'_>], compare: bool) -> Result<PathBuf, HtmlReportError> {
    let html = render(loaded, runs, compare)?;
    let path = dir.join(FILE_NAME);
    atomic_write(&path, html.as_bytes())?;
    Ok(path)
}

/// The whole page.
///
/// # Errors
/// As [`page_data`].
pub fn render(loaded: &LoadedScenario, runs: &[ReportRun<'_>], compare: bool) -> Result<String, HtmlReportError> {
    if runs.is_empty() {
        return Err(HtmlReportError::Joints { run: "(none)".into(), got: 0, expected: 0 });
    }
    let data = page_data(loaded, runs, compare)?;
    let notes: Vec<String> =
        data["scene"]["notes"].as_array().map(|a| a.iter().filter_map(|v| v.as_str().map(str::to_string)).collect()).unwrap_or_default();
    let mut h = String::with_capacity(4_000_000);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(h, "<title>fjm report: {}</title>", esc(&loaded.scenario.name));
    let _ = writeln!(h, "<meta name=\"generator\" content=\"fjm {} ({})\">", esc(&runs[0].summary.version), esc(COMMIT));
    let _ = writeln!(h, "<style>\n{UPLOT_CSS}\n{REPORT_CSS}\n</style>\n</head>\n<body>");
    // Collects errors before anything else runs, so a test can read them.
    h.push_str("<script>window.fjmErrors=[];addEventListener('error',e=>fjmErrors.push(String(e.message||e)));addEventListener('unhandledrejection',e=>fjmErrors.push(String(e.reason)));{const ce=console.error.bind(console);console.error=(...a)=>{fjmErrors.push(a.map(String).join(' '));ce(...a);};}</script>\n");
    let _ = writeln!(h, "<header>\n{}</header>", header_html(loaded, runs, &notes));
    let _ = writeln!(h, "<section id=\"replay\"><h2>3-D replay</h2><div id=\"replay-ui\"></div><div id=\"views\"></div><div id=\"deflection\"></div><noscript>The replay and the plots need JavaScript.</noscript></section>");
    let _ = writeln!(h, "<section id=\"metrics\"><h2>Metrics</h2>\n{}</section>", metrics_html(runs));
    h.push_str("<section id=\"plots\"><h2>Plots</h2><p class=\"hint\">Drag to zoom, shift-drag to pan, double-click to reset, click a legend entry to hide it; click a plot to move the replay there.</p><div id=\"charts\"></div></section>\n");
    let libs: String = LIBRARIES.iter().map(|(n, v)| format!("{n} {v}")).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        h,
        "<footer>Written by fjm. Embedded libraries: {}. <details><summary>Licences</summary><h3>three.js</h3><pre>{}</pre><h3>uPlot</h3><pre>{}</pre></details></footer>",
        esc(&libs),
        esc(THREE_LICENSE),
        esc(UPLOT_LICENSE)
    );
    let json = serde_json::to_string(&data).map_err(std::io::Error::other)?;
    let _ = writeln!(h, "<script type=\"application/json\" id=\"fjm-data\">{}</script>", script_text(&json));
    for (id, src) in [("three-core", THREE_CORE), ("three-module", THREE_MODULE), ("three-orbit", ORBIT_CONTROLS)] {
        let _ = writeln!(h, "<script type=\"text/plain\" id=\"{id}\">{}</script>", script_text(src));
    }
    let _ = writeln!(h, "<script>{}</script>", script_text(UPLOT_JS));
    let _ = writeln!(h, "<script type=\"module\">{}</script>", script_text(REPORT_JS));
    h.push_str("</body>\n</html>\n");
    Ok(h)
}
