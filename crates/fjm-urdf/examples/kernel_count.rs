//! Runs one rigid-body algorithm over the states of a states file, `PASSES` times: a harness
//! for instruction counts (`valgrind --tool=callgrind`), where the difference between two
//! pass counts divided by the extra calls is the cost of one call (loading and parsing
//! cancel out). `scripts/count_peers.sh` drives it.
//!
//! ```text
//! cargo build --profile profiling -p fjm-urdf --example kernel_count
//! target/profiling/examples/kernel_count ROBOT.urdf STATES ALGORITHM PASSES [time]
//! ```
//!
//! With `time`: one untimed pass, then `PASSES` timed passes, and the median over the passes
//! of (pass time / states) in ns per call is printed — `fjm bench`'s method for one call.
//!
//! ALGORITHM: rnea, crba, aba, coriolis_matrix, gravity. STATES: the file
//! `fjm bench ROBOT.urdf --dump-states STATES` writes (header `fjm-states nv count`, a
//! `joints` line, then `state q q̇ q̈` lines). Prints a checksum of the results, so nothing
//! can be optimised away.

use std::hint::black_box;
use std::path::Path;
use std::process::ExitCode;

use fjm_dynamics::{aba, coriolis_matrix, crba, gravity, rnea, Workspace};
use nalgebra::DMatrix;

fn read_states(path: &str, nv: usize) -> Result<Vec<[Vec<f64>; 3]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    let mut out = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        if it.next() != Some("state") {
            continue;
        }
        let xs: Vec<f64> = it.map(|x| x.parse::<f64>().map_err(|e| format!("{path}: {e}"))).collect::<Result<_, _>>()?;
        if xs.len() != 3 * nv {
            return Err(format!("{path}: a state line has {} numbers, expected {}", xs.len(), 3 * nv));
        }
        out.push([xs[..nv].to_vec(), xs[nv..2 * nv].to_vec(), xs[2 * nv..].to_vec()]);
    }
    if out.is_empty() {
        return Err(format!("{path}: no state lines"));
    }
    Ok(out)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let timed = args.len() == 6 && args[5] == "time";
    if args.len() != 5 && !timed {
        eprintln!("usage: kernel_count ROBOT.urdf STATES ALGORITHM PASSES [time]");
        return ExitCode::from(2);
    }
    let robot = match fjm_urdf::load_urdf(Path::new(&args[1])) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(1);
        }
    };
    let model = &robot.model;
    let n = model.nv();
    let states = match read_states(&args[2], n) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(1);
        }
    };
    let Ok(passes) = args[4].parse::<usize>() else {
        eprintln!("PASSES must be a whole number, got `{}`", args[4]);
        return ExitCode::from(2);
    };
    let mut ws = Workspace::new(model);
    let mut out = vec![0.0; n];
    let mut mat = DMatrix::zeros(n, n);
    let mut sum = 0.0;
    let mut pass = |sum: &mut f64| -> Result<(), String> {
        for [q, qd, qdd] in &states {
            match args[3].as_str() {
                "rnea" => rnea(model, &mut ws, black_box(q), black_box(qd), black_box(qdd), black_box(&mut out)),
                "crba" => crba(model, &mut ws, black_box(q), black_box(&mut mat)),
                "aba" => aba(model, &mut ws, black_box(q), black_box(qd), black_box(qdd), black_box(&mut out)),
                "coriolis_matrix" => coriolis_matrix(model, &mut ws, black_box(q), black_box(qd), black_box(&mut mat)),
                "gravity" => gravity(model, &mut ws, black_box(q), black_box(&mut out)),
                other => return Err(format!("unknown algorithm `{other}`")),
            }
            *sum += out[0] + mat[(0, 0)];
        }
        Ok(())
    };
    let mut times = Vec::with_capacity(passes);
    for k in 0..passes + usize::from(timed) {
        let t0 = std::time::Instant::now();
        if let Err(e) = pass(&mut sum) {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
        if timed && k > 0 {
            times.push(t0.elapsed().as_secs_f64() * 1e9 / states.len() as f64);
        }
    }
    if timed {
        times.sort_by(f64::total_cmp);
        let m = times.len() / 2;
        let median = if times.len() % 2 == 1 { times[m] } else { 0.5 * (times[m - 1] + times[m]) };
        println!("{} ns per call (median of {} passes)", median, times.len());
    }
    println!("checksum {sum:e}");
    ExitCode::SUCCESS
}
