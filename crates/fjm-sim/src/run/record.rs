//! What a run hands out and keeps: one [`Sample`] per control sample, the [`SampleSink`]s that
//! take them, the whole [`Record`] and the bounded [`Thinned`] record of the 3-D replay.

use fjm_control::{Controller, EstimateKind, SignalLayout};
use fjm_plant::FjmModel;

/// Everything recorded at the control samples, row-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// Controller name.
    pub controller: String,
    /// Joint names (n).
    pub joint_names: Vec<String>,
    /// Diagnostic names (e.g. `s_0`, `K`).
    pub diagnostic_names: Vec<String>,
    /// Internal-state names (e.g. `z_0`, `alpha_hat`).
    pub internal_names: Vec<String>,
    /// What the diagnostics and internal states mean ([`Controller::layout`]).
    pub signals: SignalLayout,
    /// The plant's gear reductions r (n).
    pub reduction: Vec<f64>,
    /// The plant's input limits (n; +∞ without a limit).
    pub input_limits: Vec<f64>,
    /// Unit of each input (`N·m` for torque, `V` for voltage).
    pub input_units: Vec<String>,
    /// Sample times \[s\].
    pub t: Vec<f64>,
    /// States (4n per sample).
    pub x: Vec<f64>,
    /// Desired states (4n per sample).
    pub x_des: Vec<f64>,
    /// Applied (saturated) inputs (n per sample), held until the next sample.
    pub u: Vec<f64>,
    /// Diagnostics (per sample).
    pub diag: Vec<f64>,
    /// Internal states at the sample, before the update (per sample).
    pub z: Vec<f64>,
}

impl Record {
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.joint_names.len()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// State of sample k.
    pub fn x(&self, k: usize) -> &[f64] {
        let nx = 4 * self.n();
        &self.x[k * nx..(k + 1) * nx]
    }

    /// Desired state of sample k.
    pub fn x_des(&self, k: usize) -> &[f64] {
        let nx = 4 * self.n();
        &self.x_des[k * nx..(k + 1) * nx]
    }

    /// Input of sample k.
    pub fn u(&self, k: usize) -> &[f64] {
        let n = self.n();
        &self.u[k * n..(k + 1) * n]
    }

    /// Diagnostics of sample k.
    pub fn diag(&self, k: usize) -> &[f64] {
        let m = self.diagnostic_names.len();
        &self.diag[k * m..(k + 1) * m]
    }

    /// Internal states of sample k.
    pub fn z(&self, k: usize) -> &[f64] {
        let m = self.internal_names.len();
        &self.z[k * m..(k + 1) * m]
    }

    /// The state column names: `q_<joint>`, `thm_<joint>`, `qd_<joint>`, `thmd_<joint>`.
    pub fn state_names(&self) -> Vec<String> {
        ["q", "thm", "qd", "thmd"].iter().flat_map(|p| self.joint_names.iter().map(move |j| format!("{p}_{j}"))).collect()
    }

    /// Indices of the diagnostics that are the sliding variables, in order
    /// ([`SignalLayout::sliding`]).
    pub fn sliding_indices(&self) -> Vec<usize> {
        self.signals.sliding.clone().collect()
    }

    /// The adaptive estimates among the internal states: (index into z, name), in
    /// [`EstimateKind::ALL`] order ([`SignalLayout::estimates`]).
    pub fn estimate_indices(&self) -> Vec<(usize, &'static str)> {
        EstimateKind::ALL.iter().filter_map(|k| self.signals.estimate(*k).map(|j| (j, k.name()))).collect()
    }

    /// Reserves room for `samples` more samples (so that recording them does not allocate).
    pub fn reserve(&mut self, samples: usize) {
        let (n, m, nz) = (self.n(), self.diagnostic_names.len(), self.internal_names.len());
        self.t.reserve(samples);
        self.x.reserve(samples * 4 * n);
        self.x_des.reserve(samples * 4 * n);
        self.u.reserve(samples * n);
        self.diag.reserve(samples * m);
        self.z.reserve(samples * nz);
    }

    /// A record without samples: the names and plant constants of a run of `controller` on
    /// `plant` (what the streaming sinks need to know).
    pub fn layout(controller: &dyn Controller, plant: &FjmModel) -> Self {
        Self::with_capacity(0, controller, plant)
    }

    pub(super) fn with_capacity(samples: usize, controller: &dyn Controller, plant: &FjmModel) -> Self {
        let n = plant.n();
        let diagnostic_names = controller.diagnostic_names();
        let internal_names = controller.internal_names();
        let signals = controller.layout();
        if let Err(e) = signals.check(diagnostic_names.len(), internal_names.len()) {
            panic!("controller `{}`: its signal layout does not fit its names: {e}", controller.name());
        }
        Self {
            signals,
            controller: controller.name().to_string(),
            joint_names: plant.joint_names().to_vec(),
            reduction: plant.reduction().to_vec(),
            input_limits: plant.input_limits().to_vec(),
            input_units: plant.drives().iter().map(|d| d.input.unit().to_string()).collect(),
            t: Vec::with_capacity(samples),
            x: Vec::with_capacity(samples * 4 * n),
            x_des: Vec::with_capacity(samples * 4 * n),
            u: Vec::with_capacity(samples * n),
            diag: Vec::with_capacity(samples * diagnostic_names.len()),
            z: Vec::with_capacity(samples * internal_names.len()),
            diagnostic_names,
            internal_names,
        }
    }
}

/// One control sample, as a [`SampleSink`] receives it.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Sample index k.
    pub k: usize,
    /// Time t_k \[s\].
    pub t: f64,
    /// State x(t_k) (4n).
    pub x: &'a [f64],
    /// Desired state (4n).
    pub x_des: &'a [f64],
    /// Applied (saturated) input (n).
    pub u: &'a [f64],
    /// Controller diagnostics (NaN before the controller has computed them).
    pub diag: &'a [f64],
    /// Controller internal states before the update.
    pub z: &'a [f64],
}

/// Where the samples of a run go, one at a time, as they are computed.
pub trait SampleSink {
    /// Takes one sample. Called from the loop: should not allocate.
    fn sample(&mut self, s: &Sample<'_>);
}

impl SampleSink for Record {
    fn sample(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        self.x.extend_from_slice(s.x);
        self.x_des.extend_from_slice(s.x_des);
        self.u.extend_from_slice(s.u);
        self.diag.extend_from_slice(s.diag);
        self.z.extend_from_slice(s.z);
    }
}

impl<A: SampleSink + ?Sized, B: SampleSink + ?Sized> SampleSink for (&mut A, &mut B) {
    fn sample(&mut self, s: &Sample<'_>) {
        self.0.sample(s);
        self.1.sample(s);
    }
}

/// An optional sink: `None` takes nothing.
impl<S: SampleSink> SampleSink for Option<S> {
    fn sample(&mut self, s: &Sample<'_>) {
        if let Some(sink) = self {
            sink.sample(s);
        }
    }
}

/// The most samples a [`Thinned`] record keeps.
pub const THINNED_SAMPLES: usize = 1 << 14;

/// A [`Record`] of every 2^j-th sample, j growing so that it never holds more than
/// [`THINNED_SAMPLES`] (when full, every other sample is dropped and the stride doubles):
/// bounded memory for what needs samples rather than envelopes (the 3-D replay of
/// `report.html`; its plots come from the [`PlotTrace`](crate::plot::PlotTrace)).
#[derive(Clone, Debug)]
pub struct Thinned {
    /// The samples kept.
    pub record: Record,
    stride: usize,
}

/// Keeps the even rows (of `w` values each) of `v`.
fn keep_even_rows(v: &mut Vec<f64>, w: usize) {
    let rows = v.len().checked_div(w).unwrap_or(0);
    for r in (0..rows).step_by(2) {
        let (dst, src) = ((r / 2) * w, r * w);
        v.copy_within(src..src + w, dst);
    }
    v.truncate(rows.div_ceil(2) * w);
}

impl Thinned {
    /// An empty thinned record with the names of `layout`.
    pub fn new(layout: Record) -> Self {
        let mut record = layout;
        let (n, m, nz) = (record.n(), record.diagnostic_names.len(), record.internal_names.len());
        let cap = THINNED_SAMPLES;
        record.t = Vec::with_capacity(cap);
        record.x = Vec::with_capacity(cap * 4 * n);
        record.x_des = Vec::with_capacity(cap * 4 * n);
        record.u = Vec::with_capacity(cap * n);
        record.diag = Vec::with_capacity(cap * m);
        record.z = Vec::with_capacity(cap * nz);
        Self { record, stride: 1 }
    }
}

impl SampleSink for Thinned {
    fn sample(&mut self, s: &Sample<'_>) {
        if !s.k.is_multiple_of(self.stride) {
            return;
        }
        if self.record.len() == THINNED_SAMPLES {
            let (n, m, nz) = (self.record.n(), self.record.diagnostic_names.len(), self.record.internal_names.len());
            let r = &mut self.record;
            keep_even_rows(&mut r.t, 1);
            keep_even_rows(&mut r.x, 4 * n);
            keep_even_rows(&mut r.x_des, 4 * n);
            keep_even_rows(&mut r.u, n);
            keep_even_rows(&mut r.diag, m);
            keep_even_rows(&mut r.z, nz);
            self.stride *= 2;
            if !s.k.is_multiple_of(self.stride) {
                return;
            }
        }
        self.record.sample(s);
    }
}
