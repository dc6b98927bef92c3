//! The runs of a sweep, in parallel (rayon), each isolated: a run that cannot be built,
//! diverges or panics is a row with its status and message, never the end of the sweep.

use std::any::Any;
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use rayon::prelude::*;

use super::csv::{metric_columns, metric_fields, value_text, SweepRow};
use super::path::apply;
use super::plan::{SweepParam, SweepPoint};
use super::SweepError;
use crate::precheck::Precheck;
use crate::report::evaluate_metrics_until;
use crate::scenario::LoadedScenario;

/// The `status` of a sweep row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// The run reached its end.
    Ok,
    /// It stopped on a non-finite value (its metrics are those up to then).
    Diverged,
    /// It could not be built.
    Invalid,
    /// It stopped on an internal error (a panic, caught; the message is in `error`).
    Failed,
    /// It was running when the sweep was interrupted (SIGINT/SIGTERM): its metrics are those
    /// up to then.
    Interrupted,
}

impl Status {
    /// The text in the CSV.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
            Status::Interrupted => "interrupted",
        }
    }
}

thread_local! {
    /// Set while this thread runs an isolated sweep step: its panics are caught and reported
    /// as a row, so the panic hook stays silent.
    static ISOLATED: Cell<bool> = const { Cell::new(false) };
}

/// Installs (once) a panic hook that is silent on threads inside [`isolated`] and prints as
/// before everywhere else.
fn install_quiet_hook() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !ISOLATED.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Runs `f`, turning a panic into `Err(message)` without printing it.
fn isolated<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_quiet_hook();
    let was = ISOLATED.with(|c| c.replace(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    ISOLATED.with(|c| c.set(was));
    r.map_err(|p| panic_message(p.as_ref()).replace('\n', " "))
}

fn row(p: &SweepPoint, status: Status, error: String, metrics: Option<Vec<String>>) -> SweepRow {
    let mut fields = vec![p.index.to_string()];
    fields.extend(p.values.iter().map(value_text));
    fields.push(status.as_str().into());
    fields.push(error);
    match metrics {
        Some(m) => fields.extend(m),
        None => fields.extend(metric_columns().map(|_| String::new())),
    }
    SweepRow { index: p.index, fields }
}

/// Debug builds only: `FJM_TEST_PANIC_IN_RUN=<index>` makes that run panic inside its
/// isolation, so the end-to-end test of a panicking run inside `fjm sweep` has one (every
/// known panic on bad input is fixed by validation).
fn test_panic(index: usize) {
    if cfg!(debug_assertions) && std::env::var("FJM_TEST_PANIC_IN_RUN").ok().and_then(|v| v.parse::<usize>().ok()) == Some(index) {
        panic!("FJM_TEST_PANIC_IN_RUN: run {index} panics on purpose");
    }
}

fn run_one(p: &SweepPoint, sc: &LoadedScenario, stop: Option<&AtomicBool>) -> SweepRow {
    match isolated(|| {
        test_panic(p.index);
        evaluate_metrics_until(sc, stop)
    }) {
        Ok(Ok((m, div, interrupted))) => {
            let status = match (&div, interrupted) {
                (Some(_), _) => Status::Diverged,
                (None, true) => Status::Interrupted,
                (None, false) => Status::Ok,
            };
            let fields = metric_fields(&m, div.as_ref().map(|d| d.time())).collect();
            row(p, status, div.map(|d| d.to_string()).unwrap_or_default(), Some(fields))
        }
        Ok(Err(e)) => row(p, Status::Invalid, e.to_string(), None),
        Err(msg) => row(p, Status::Failed, format!("internal error: {msg}"), None),
    }
}

/// Runs the given points in parallel (rayon), with a progress bar unless `quiet`.
/// A run that cannot be built gets status `invalid` and the message in `error`; a diverged
/// run gets `diverged` and its metrics up to the failure; a run (or its pre-run check) that
/// panics gets `failed` and the panic's message (nothing is printed).
///
/// # Errors
/// The first point whose scenario does not validate, or (without `force`) whose design the
/// pre-run check refuses ([`SweepError::Refused`]): nothing runs then.
pub fn run_points(
    base: &LoadedScenario,
    params: &[SweepParam],
    points: &[SweepPoint],
    quiet: bool,
    force: bool,
) -> Result<Vec<SweepRow>, SweepError> {
    run_points_until(base, params, points, quiet, force, None)
}

/// [`run_points`] that stops once `stop` is set (by a SIGINT/SIGTERM handler): points not
/// started by then get no row, the runs in progress stop at their next sample and get status
/// `interrupted` (metrics up to then), the finished rows are kept, in index order.
///
/// # Errors
/// As [`run_points`].
pub fn run_points_until(
    base: &LoadedScenario,
    params: &[SweepParam],
    points: &[SweepPoint],
    quiet: bool,
    force: bool,
    stop: Option<&AtomicBool>,
) -> Result<Vec<SweepRow>, SweepError> {
    let scenarios: Vec<LoadedScenario> = points.iter().map(|p| apply(base, params, p)).collect::<Result<_, _>>()?;
    // The pre-run check of every point before any runs (crate::precheck); a check that panics
    // makes its point a `failed` row.
    let mut failed: Vec<Option<String>> = vec![None; points.len()];
    if !force {
        let checks: Vec<Result<Result<Precheck, _>, String>> =
            scenarios.par_iter().map(|sc| isolated(|| crate::precheck::precheck(sc))).collect();
        for ((p, check), slot) in points.iter().zip(checks).zip(&mut failed) {
            match check {
                Ok(Ok(pre)) if !pre.passed() => return Err(SweepError::Refused { index: p.index, precheck: Box::new(pre) }),
                Ok(Ok(_)) => {}
                Ok(Err(e)) => return Err(e.into()),
                Err(msg) => *slot = Some(format!("internal error in the pre-run check: {msg}")),
            }
        }
    }
    let bar = if quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(points.len() as u64) };
    if let Ok(style) = indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}") {
        bar.set_style(style.progress_chars("=> "));
    }
    let rows: Vec<SweepRow> = points
        .par_iter()
        .zip(scenarios.par_iter())
        .zip(failed.par_iter())
        .filter_map(|((p, sc), failed)| {
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return None;
            }
            let r = match failed {
                Some(msg) => row(p, Status::Failed, msg.clone(), None),
                None => run_one(p, sc, stop),
            };
            bar.inc(1);
            Some(r)
        })
        .collect();
    bar.finish_and_clear();
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_isolated_is_a_message_and_the_hook_is_restored_per_thread() {
        let r: Result<(), String> = isolated(|| panic!("boom {}", 7));
        assert_eq!(r, Err("boom 7".to_string()));
        assert!(!ISOLATED.with(Cell::get));
        assert_eq!(isolated(|| 3), Ok(3));
    }
}
