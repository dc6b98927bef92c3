//! numpy in and out: one vector `(w,)` or a batch `(N, w)` per argument, row-major data.

use std::borrow::Cow;
use std::sync::atomic::{AtomicUsize, Ordering};

use numpy::prelude::*;
use numpy::{AllowTypeChange, PyArray1, PyArrayDyn, PyArrayLikeDyn};
use pyo3::prelude::*;

use crate::errors::value;

/// An array argument as numpy gave it (any real dtype, converted to float64).
pub type ArrayArg<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// One argument's rows: a single vector (used for every row of a batch) or `N` rows.
pub struct Rows<'a> {
    data: Cow<'a, [f64]>,
    width: usize,
    /// `Some(N)` for an `(N, width)` array.
    pub batch: Option<usize>,
}

impl Rows<'_> {
    /// Row `k` (the vector itself when not batched).
    #[inline]
    pub fn row(&self, k: usize) -> &[f64] {
        match self.batch {
            Some(_) => &self.data[k * self.width..(k + 1) * self.width],
            None => &self.data,
        }
    }

    /// The whole data (one vector, or the rows one after another).
    pub fn all(&self) -> &[f64] {
        &self.data
    }
}

/// Checks `a` is `(width,)` or `(N, width)`, every entry finite, and returns its rows.
pub fn rows<'a>(name: &str, a: &'a ArrayArg<'_>, width: usize) -> PyResult<Rows<'a>> {
    let shape = a.shape();
    let batch = match *shape {
        [w] if w == width => None,
        [n, w] if w == width => Some(n),
        _ => {
            return Err(value(format!("{name}: expected shape ({width},) or (N, {width}), got {shape:?}")));
        }
    };
    let data = match a.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
    };
    if let Some(k) = data.iter().position(|v| !v.is_finite()) {
        return Err(value(format!("{name}: entry {k} is not finite ({})", data[k])));
    }
    Ok(Rows { data, width, batch })
}

/// The common batch size of several arguments (1-D arguments broadcast).
pub fn batch_of(args: &[(&str, &Rows<'_>)]) -> PyResult<Option<usize>> {
    let mut out: Option<(usize, &str)> = None;
    for (name, r) in args {
        if let Some(n) = r.batch {
            match out {
                Some((m, first)) if m != n => {
                    return Err(value(format!("{name}: batch of {n} rows, but {first} has {m}")));
                }
                _ => out = Some((n, name)),
            }
        }
    }
    Ok(out.map(|(n, _)| n))
}

/// A float64 array of `shape` from row-major `data`.
pub fn to_array<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, data).reshape(shape)
}

/// A 1-D float64 array.
pub fn vec1<'py>(py: Python<'py>, data: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, data)
}

/// A matrix (column-major nalgebra) as a C-ordered numpy array.
pub fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let (r, c) = m.shape();
    let mut data = Vec::with_capacity(r * c);
    for i in 0..r {
        data.extend(m.row(i).iter().copied());
    }
    to_array(py, data, &[r, c])
}

/// Output shape: `[n]` for a single call, `[N, n]` for a batch (with the extra trailing `dims`).
pub fn out_shape(batch: Option<usize>, dims: &[usize]) -> Vec<usize> {
    batch.into_iter().chain(dims.iter().copied()).collect()
}

/// Rows per thread below which a batch runs on one thread.
const ROWS_PER_THREAD: usize = 64;

/// Threads a batch may use; 0 until first asked (then `FJM_THREADS` or one per core).
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// The most threads one batch uses: what [`set_threads`] set, else `FJM_THREADS` (read once),
/// else one per core (at most 16).
pub fn threads() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => {
            let env = std::env::var("FJM_THREADS").ok().and_then(|v| v.trim().parse::<usize>().ok()).filter(|&t| t > 0);
            let t = env.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |c| c.get()).min(16));
            // A concurrent set_threads wins over the default.
            match THREADS.compare_exchange(0, t, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => t,
                Err(set) => set,
            }
        }
        t => t,
    }
}

/// Sets the most threads one batch uses (at least 1).
pub fn set_threads(n: usize) -> PyResult<()> {
    if n == 0 {
        return Err(value("set_threads: the number of threads must be at least 1, got 0".to_string()));
    }
    THREADS.store(n, Ordering::Relaxed);
    Ok(())
}

/// Threads for a batch of `n` rows: at most [`threads`], at least [`ROWS_PER_THREAD`] rows each.
fn threads_for(n: usize) -> usize {
    threads().min(n / ROWS_PER_THREAD).max(1)
}

/// Evaluates `f` on one input set or on a batch, then builds the result array.
///
/// `args` are (name, array, width); 1-D arguments broadcast over a batch. `dims` is the shape
/// of one result and `f` writes one result (row-major) with a scratch state: `s` for a single
/// call and the first thread, `make()` for every further thread. A batch runs without the
/// GIL, split into contiguous blocks of rows over the cores; an `Err` from `f` (a message)
/// names the first failing row.
pub fn eval<'py, S, M, F>(
    py: Python<'py>,
    args: &[(&str, &ArrayArg<'py>, usize)],
    dims: &[usize],
    s: &mut S,
    make: M,
    f: F,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
where
    S: Send,
    M: Fn() -> S + Sync,
    F: Fn(&mut S, &[&[f64]], &mut [f64]) -> Result<(), String> + Sync,
{
    let rs = args.iter().map(|(name, a, w)| rows(name, a, *w)).collect::<PyResult<Vec<Rows<'_>>>>()?;
    let named: Vec<(&str, &Rows<'_>)> = args.iter().map(|(n, _, _)| *n).zip(rs.iter()).collect();
    let batch = batch_of(&named)?;
    let size: usize = dims.iter().product();
    let out = match batch {
        None => {
            let ins: Vec<&[f64]> = rs.iter().map(|r| r.row(0)).collect();
            let mut out = vec![0.0; size];
            f(s, &ins, &mut out).map_err(crate::errors::Error::new_err)?;
            out
        }
        Some(n) => py
            .detach(|| {
                let mut out = vec![0.0; n * size];
                // rows [start, start + len) into `block`
                let run = |s: &mut S, start: usize, block: &mut [f64]| -> Result<(), String> {
                    let mut ins: Vec<&[f64]> = Vec::with_capacity(rs.len());
                    for (i, o) in block.chunks_exact_mut(size.max(1)).enumerate() {
                        let k = start + i;
                        ins.clear();
                        ins.extend(rs.iter().map(|r| r.row(k)));
                        f(s, &ins, &mut o[..size]).map_err(|e| format!("row {k}: {e}"))?;
                    }
                    Ok(())
                };
                let threads = if size == 0 { 1 } else { threads_for(n) };
                if threads == 1 {
                    if size == 0 {
                        return Ok(out);
                    }
                    run(s, 0, &mut out)?;
                    return Ok(out);
                }
                let per = n.div_ceil(threads);
                let results: Vec<Result<(), String>> = std::thread::scope(|scope| {
                    let mut blocks = out.chunks_mut(per * size).enumerate();
                    let (_, first) = blocks.next().expect("n > 0 rows");
                    let handles: Vec<_> = blocks
                        .map(|(b, block)| {
                            let (run, make) = (&run, &make);
                            scope.spawn(move || run(&mut make(), b * per, block))
                        })
                        .collect();
                    let mut results = vec![run(s, 0, first)];
                    results.extend(handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err("a worker thread panicked".into()))));
                    results
                });
                results.into_iter().collect::<Result<Vec<()>, String>>()?;
                Ok::<_, String>(out)
            })
            .map_err(crate::errors::Error::new_err)?,
    };
    to_array(py, out, &out_shape(batch, dims))
}
