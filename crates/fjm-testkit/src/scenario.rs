//! The short planar2 scenario the scenario loader and the CLI are tested with.

use std::path::{Path, PathBuf};

use crate::fixtures::repo;

/// A short planar2 run (RAFSMC on the consistent reference, 0.2 s at 2 kHz, no plots) with
/// absolute robot paths, so the text works from any directory. Each `(from, to)` of `replace`
/// is applied once (and must match); `extra` is appended (more tables).
pub fn short_planar2(replace: &[(&str, &str)], extra: &str) -> String {
    let robots = repo().join("robots/planar2");
    let mut s = format!(
        r#"name = "short"
[robot]
urdf = "{u}"
drives = "{d}"
[reference]
kind = "consistent"
trajectory = {{ kind = "signals", joints = [{{ kind = "sine", amplitude = 0.5, omega = 1.0 }}, {{ kind = "sine", amplitude = 0.4, omega = 1.3, phase = 0.5 }}] }}
[initial]
offset = [0.05, 0.05]
[controller]
kind = "rafsmc"
[timing]
duration = 0.2
control_rate = 2000.0
plant_step = 5e-4
[output]
decimate = 4
plots = false
transient = 0.1
"#,
        u = robots.join("planar2.urdf").display(),
        d = robots.join("planar2.drives.toml").display()
    );
    for (a, b) in replace {
        assert!(s.contains(a), "the short planar2 scenario has no `{a}`");
        s = s.replacen(a, b, 1);
    }
    s.push_str(extra);
    s
}

/// [`short_planar2`] written to `dir/name`; its path.
pub fn write_short_planar2(dir: &Path, name: &str, replace: &[(&str, &str)], extra: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, short_planar2(replace, extra)).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    p
}

/// planar2 swinging down into an obstacle (the `[collision]` tests): started on the reference
/// q1_d = −0.8 sin t, q2_d = 0 (arm straight), RAFSMC at 2 kHz for 1 s, no plots, absolute
/// robot paths; `collision` (the `[collision]` table, or anything) is appended.
pub fn planar2_swing(collision: &str) -> String {
    let robots = repo().join("robots/planar2");
    format!(
        r#"name = "swing"
[robot]
urdf = "{u}"
drives = "{d}"
[reference]
kind = "consistent"
trajectory = {{ kind = "signals", joints = [{{ kind = "sine", amplitude = -0.8, omega = 1.0 }}, {{ kind = "constant", value = 0.0 }}] }}
[controller]
kind = "rafsmc"
[timing]
duration = 1.0
control_rate = 2000.0
plant_step = 1e-4
[output]
plots = false
{collision}"#,
        u = robots.join("planar2.urdf").display(),
        d = robots.join("planar2.drives.toml").display()
    )
}
