//! The page's HTML text: the header (scenario, robot, controller and gains, status), the
//! metrics table, escaping.

use std::fmt::Write as _;

use serde_json::Value;

use super::{ReportRun, COMMIT};
use crate::metrics::{format_metric as num, format_optional_metric as opt, Metrics};
use crate::scenario::LoadedScenario;
use crate::summary::{Status, Summary};

/// HTML-escapes text.
pub(super) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

pub(super) fn status_text(s: &Summary) -> String {
    let word = serde_json::to_value(s.status).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_else(|| "?".into());
    match (&s.error, s.status) {
        (Some(e), _) => format!("{word}: {}", e.message),
        (None, Status::Ok) => word,
        (None, _) => format!("{word} (results up to t = {} s)", num(s.metrics.duration)),
    }
}

/// The controller's gains as `key = value` pairs (the scenario's `[controller]` table).
pub(super) fn gains_text(s: &Summary) -> String {
    match serde_json::to_value(&s.scenario.controller) {
        Ok(Value::Object(m)) => m
            .iter()
            .filter(|(k, _)| k.as_str() != "kind")
            .map(|(k, v)| format!("{k} = {}", v.to_string().replace(',', ", ")))
            .collect::<Vec<_>>()
            .join("; "),
        _ => String::new(),
    }
}

pub(super) fn header_html(loaded: &LoadedScenario, runs: &[ReportRun<'_>], notes: &[String]) -> String {
    let mut h = String::new();
    let sc = &loaded.scenario;
    let first = runs[0].summary;
    let _ = writeln!(h, "<h1>{} <span class=\"kind\">{}</span></h1>", esc(&sc.name), if runs.len() > 1 { "compare" } else { "run" });
    let _ = writeln!(h, "<table class=\"facts\">");
    let urdf = first.robot.urdf.file_name().map_or_else(|| first.robot.urdf.display().to_string(), |f| f.to_string_lossy().to_string());
    let _ = writeln!(
        h,
        "<tr><th>robot</th><td>{} ({} joints: {})</td></tr>",
        esc(&urdf),
        first.robot.joints.len(),
        esc(&first.robot.joints.join(", "))
    );
    let c = &first.clock;
    let _ = writeln!(
        h,
        "<tr><th>timing</th><td>{} s at {} Hz control, {} h = {:e} s, metrics after t ≥ {} s</td></tr>",
        num(c.intervals as f64 * c.ts),
        num(1.0 / c.ts),
        c.integrator.label(),
        c.h,
        first.metrics.transient
    );
    for r in runs {
        let s = r.summary;
        let cls = if s.status == Status::Ok { "ok" } else { "bad" };
        let gains = gains_text(s);
        let src = r.gains_source.map(|g| format!(" (gains: {})", esc(g))).unwrap_or_default();
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td><b>{}</b>{src}: {}<br><span class=\"status {cls}\">{}</span> · wall time {} s</td></tr>",
            if runs.len() > 1 { "run" } else { "controller" },
            esc(r.label),
            esc(&gains),
            esc(&status_text(s)),
            num(s.wall_time_s)
        );
        if let Some(col) = &s.collision {
            let text = match &col.first_contact {
                Some(f) => {
                    format!("first contact at t = {} s: {} – {}, depth {} m", num(f.t), f.links[0], f.links[1], num(f.penetration_depth))
                }
                None => format!("no contact in {} checks; min clearance {}", col.checks, opt(col.min_clearance)),
            };
            let _ = writeln!(h, "<tr><th>collision</th><td>{}</td></tr>", esc(&text));
        }
    }
    let _ = writeln!(h, "<tr><th>fjm</th><td>{} · commit {}</td></tr>", esc(&first.version), esc(COMMIT));
    if !notes.is_empty() {
        let _ = writeln!(
            h,
            "<tr><th>notes</th><td><ul>{}</ul></td></tr>",
            notes.iter().map(|n| format!("<li>{}</li>", esc(n))).collect::<String>()
        );
    }
    h.push_str("</table>\n");
    h
}

pub(super) fn metrics_html(runs: &[ReportRun<'_>]) -> String {
    let mut h = String::from("<table class=\"metrics\" id=\"metrics-table\">\n<thead><tr><th></th>");
    for r in runs {
        let _ = write!(h, "<th colspan=\"2\">{}</th>", esc(r.label));
    }
    h.push_str("</tr><tr><th></th>");
    for r in runs {
        let _ = write!(h, "<th>whole run</th><th>t ≥ {} s</th>", r.summary.metrics.transient);
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    type Row<'b> = (&'b str, Box<dyn Fn(&Summary) -> (String, String)>);
    let rows: Vec<Row<'_>> = vec![
        ("link error ‖q − q_d‖ RMS [rad]", Box::new(|s| (num(s.metrics.link_error.rms), opt(s.metrics.link_error.rms_after_transient)))),
        ("link error max [rad]", Box::new(|s| (num(s.metrics.link_error.max), opt(s.metrics.link_error.max_after_transient)))),
        (
            "motor error ‖r(θm − θm_d)‖ RMS [rad]",
            Box::new(|s| (num(s.metrics.motor_error_link_side.rms), opt(s.metrics.motor_error_link_side.rms_after_transient))),
        ),
        (
            "motor error max [rad]",
            Box::new(|s| (num(s.metrics.motor_error_link_side.max), opt(s.metrics.motor_error_link_side.max_after_transient))),
        ),
        (
            "deflection error RMS [rad]",
            Box::new(|s| (num(s.metrics.deflection_error.rms), opt(s.metrics.deflection_error.rms_after_transient))),
        ),
        (
            "deflection error max [rad]",
            Box::new(|s| (num(s.metrics.deflection_error.max), opt(s.metrics.deflection_error.max_after_transient))),
        ),
        ("input RMS", Box::new(|s| (num(s.metrics.input_rms), String::new()))),
        ("input peak", Box::new(|s| (num(s.metrics.input_peak), String::new()))),
        ("chattering index Σ|ΔU|/T [1/s]", Box::new(|s| (num(s.metrics.chattering_index), String::new()))),
        ("saturation fraction", Box::new(|s| (num(s.metrics.saturation_fraction), String::new()))),
        ("settling time [s]", Box::new(|s| (opt(s.metrics.settling_time), format!("(band {})", s.metrics.settling_band)))),
        ("samples", Box::new(|s| (s.metrics.samples.to_string(), String::new()))),
        ("duration [s]", Box::new(|s| (num(s.metrics.duration), String::new()))),
    ];
    // The reaching rows by their column (label and value from fjm_sim::Metrics::columns).
    let at = rows.iter().position(|(l, _)| l.starts_with("settling time")).unwrap_or(rows.len());
    let mut rows = rows;
    for (k, name) in ["reaching_time", "sliding_fraction", "staying_time"].into_iter().enumerate() {
        let label = Metrics::column_label(name).unwrap_or(name);
        rows.insert(at + k, (label, Box::new(move |s: &Summary| (opt(s.metrics.value(name)), String::new()))));
    }
    for (label, f) in &rows {
        let _ = write!(h, "<tr><th>{}</th>", esc(label));
        for r in runs {
            let (a, b) = f(r.summary);
            let _ = write!(h, "<td>{}</td><td>{}</td>", esc(&a), esc(&b));
        }
        h.push_str("</tr>\n");
    }
    let mut names: Vec<&String> = runs.iter().flat_map(|r| r.summary.metrics.estimates.keys()).collect();
    names.sort();
    names.dedup();
    for name in names {
        let _ = write!(h, "<tr><th>{} final / peak</th>", esc(name));
        for r in runs {
            match r.summary.metrics.estimates.get(name) {
                Some(e) => {
                    let _ = write!(h, "<td>{}</td><td>{}</td>", num(e.final_value), num(e.peak));
                }
                None => h.push_str("<td>–</td><td></td>"),
            }
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");
    h
}

/// Text for a `<script>` element: `</` written as `<\/` (the same string to JavaScript and
/// JSON, and no premature end of the element).
pub(super) fn script_text(s: &str) -> String {
    s.replace("</", "<\\/")
}
