//! Your own disturbance/fault term in `[disturbances]`: `{ kind = "my_uncertainty", … }`,
//! read strictly into your configuration type and evaluated in the plant's right-hand side —
//! a [`fjm_sim::Registry`] value, no global state.
//!
//! ```text
//! cargo run --example user_disturbance                           # the self-check below
//! cargo run --example user_disturbance -- run my_scenario.toml   # your binary, fjm's commands
//! ```
//!
//! `my_uncertainty` is the paper's uncertainty class written from scratch,
//! `Δf_i = amplitude sin(ω t) + sign_gain sign(q_i) + error_gain ‖T x̂‖` (docs/math.md §5),
//! which the built-in terms express as a `sum` of `sine`, `sign_of_link_angle` and
//! `error_norm` (with `scale_motor_by_reduction`). Without arguments the example checks
//! itself (out/example-user-disturbance):
//! - the shipped `scenarios/planar2_disturbed.toml` with every `link_uncertainty` sum replaced
//!   by the same `my_uncertainty` gives the built-in run sample for sample, to 1e-12;
//! - an unknown key in a `my_uncertainty` table is refused with the key and its line, a value
//!   out of range naming the key;
//! - `sweep --param disturbances.link_uncertainty[0].error_gain=0,2` gives one row per value.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use fjm_control::ControlError;
use fjm_plant::{link_side_scale, EvalContext, FjmModel, Term, UserTerm};
use fjm_sim::{LoadedScenario, Registry, TermConfig};
use serde::{Deserialize, Serialize};

/// The configuration of `kind = "my_uncertainty"` (every key required, no others), which is
/// also the term itself.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MyUncertainty {
    /// Amplitude of the sinusoid \[N·m\].
    amplitude: f64,
    /// Its angular frequency \[rad/s\].
    omega: f64,
    /// Gain of `sign(q_i)` \[N·m\].
    sign_gain: f64,
    /// Gain of the error norm `‖T x̂‖` (≥ 0).
    error_gain: f64,
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl UserTerm for MyUncertainty {
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        // ‖T x̂‖ with T = diag(I, r, I, r): the motor entries of the error in link units.
        let mut norm2 = 0.0;
        for (k, e) in ctx.x_hat.iter().enumerate() {
            let s = link_side_scale(ctx.reduction, k) * e;
            norm2 += s * s;
        }
        let mut v = self.amplitude * (self.omega * ctx.t).sin();
        v += self.sign_gain * sign(ctx.q[joint]);
        v += self.error_gain * norm2.sqrt();
        v
    }

    fn uses_tracking_error(&self) -> bool {
        true
    }
}

impl TermConfig for MyUncertainty {
    fn validate(&self) -> Result<(), ControlError> {
        if self.error_gain < 0.0 {
            return Err(ControlError::InvalidParameter {
                name: "error_gain".into(),
                reason: format!("must be ≥ 0, got {}", self.error_gain),
            });
        }
        Ok(())
    }

    fn build(&self, _plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ControlError> {
        Ok(Arc::new(self.clone()))
    }
}

/// The kinds this program adds.
fn registry() -> Result<Registry, fjm_sim::RegistryError> {
    Registry::new().with_term::<MyUncertainty>("my_uncertainty")
}

/// The `my_uncertainty` table equal to a built-in `sum` of `sine` (phase 0), `sign_of_link_angle`
/// and `error_norm` with `scale_motor_by_reduction`.
fn as_my_uncertainty(term: &Term) -> Result<toml::Value, Box<dyn Error>> {
    let Term::Sum { terms } = term else { return Err(format!("expected a sum, got {term:?}").into()) };
    let [Term::Sine { amplitude, omega, phase }, Term::SignOfLinkAngle { c: sign_gain }, Term::ErrorNorm { c: error_gain, scale_motor_by_reduction: true }] =
        terms.as_slice()
    else {
        return Err(format!("expected sine + sign_of_link_angle + error_norm, got {terms:?}").into());
    };
    assert_eq!(*phase, 0.0, "my_uncertainty has no phase");
    let mut t = toml::Table::new();
    t.insert("kind".into(), "my_uncertainty".into());
    let mine = MyUncertainty { amplitude: *amplitude, omega: *omega, sign_gain: *sign_gain, error_gain: *error_gain };
    t.extend(toml::Table::try_from(mine)?);
    Ok(toml::Value::Table(t))
}

/// The shipped disturbed scenario (5 s) with built-in terms and with `my_uncertainty`: the
/// same samples.
fn equals_the_builtin_terms(root: &Path) -> Result<(), Box<dyn Error>> {
    let loaded = LoadedScenario::from_path_in(root.join("scenarios/planar2_disturbed.toml"), None, Arc::new(registry()?))?;
    let mut table = loaded.scenario.to_table();
    table["timing"]["duration"] = toml::Value::Float(5.0);
    let builtin = loaded.with_scenario(loaded.scenario_from_table(table.clone(), "built-in terms")?);
    let mine: Vec<toml::Value> = loaded.scenario.disturbances.link_uncertainty.iter().map(as_my_uncertainty).collect::<Result<_, _>>()?;
    table["disturbances"]["link_uncertainty"] = toml::Value::Array(mine);
    let custom = loaded.with_scenario(loaded.scenario_from_table(table, "my_uncertainty")?);
    assert!(matches!(custom.scenario.disturbances.link_uncertainty[0], Term::Custom(_)));

    let a = builtin.build()?.run().into_result().map_err(|d| format!("built-in run diverged: {d:?}"))?;
    let b = custom.build()?.run().into_result().map_err(|d| format!("my_uncertainty run diverged: {d:?}"))?;
    assert_eq!(a.len(), b.len(), "sample counts differ");
    let worst = [(&a.x, &b.x), (&a.u, &b.u), (&a.z, &b.z), (&a.diag, &b.diag)]
        .iter()
        .flat_map(|(p, q)| p.iter().zip(q.iter()).map(|(u, v)| (u - v).abs()))
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-12, "my_uncertainty differs from the built-in sum by {worst:e}");
    println!(
        "{}: my_uncertainty equals the built-in sum (sine + sign_of_link_angle + error_norm): max |difference| {worst:e} over {} samples",
        loaded.scenario.name,
        a.len()
    );
    Ok(())
}

/// A short planar2 scenario with `my_uncertainty` on joint 0; `extra` goes into its table
/// (the entry on line 19).
fn scenario_text(root: &Path, extra: &str) -> String {
    let robots = root.join("robots/planar2");
    format!(
        r#"name = "my_uncertainty"
[robot]
urdf = "{urdf}"
drives = "{drives}"
[reference]
kind = "consistent"
trajectory = {{ kind = "signals", joints = [ {{ kind = "sine", amplitude = 0.5, omega = 1.0 }}, {{ kind = "sine", amplitude = 0.4, omega = 1.3 }} ] }}
[controller]
kind = "rafsmc"
[timing]
duration = 1.0
control_rate = 10000.0
[output]
plots = false
report = false
transient = 0.5
[disturbances]
link_uncertainty = [
    {{ kind = "my_uncertainty", amplitude = 0.445, omega = 0.3, sign_gain = 0.623, error_gain = 1.78{extra} }},
    {{ kind = "sum", terms = [ {{ kind = "sine", amplitude = 0.085, omega = 0.3 }}, {{ kind = "my_uncertainty", amplitude = 0.0, omega = 0.0, sign_gain = 0.119, error_gain = 0.34 }} ] }},
]
"#,
        urdf = robots.join("planar2.urdf").display(),
        drives = robots.join("planar2.drives.toml").display(),
    )
}

fn cli(args: &[&str]) -> Result<(), fjm::CliError> {
    let registry = registry().expect("the kind registers");
    fjm::run_with(registry, std::iter::once("my-fjm").chain(args.iter().copied()))
}

fn from_the_command_line(root: &Path, out: &Path) -> Result<(), Box<dyn Error>> {
    let s = |p: &Path| p.to_str().map(str::to_string).ok_or("path");
    let path = out.join("my_uncertainty.toml");
    std::fs::write(&path, scenario_text(root, ""))?;

    // fjm run: the summary echoes the term's table.
    let run_dir = out.join("run");
    cli(&["run", &s(&path)?, "--out", &s(&run_dir)?, "--quiet"])?;
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json"))?)?;
    assert_eq!(summary["status"], "ok", "{summary}");
    let echo = &summary["scenario"]["disturbances"]["link_uncertainty"];
    assert_eq!(echo[0]["kind"], "my_uncertainty", "{echo}");
    assert_eq!(echo[0]["error_gain"], 1.78, "{echo}");
    assert_eq!(echo[1]["terms"][1]["kind"], "my_uncertainty", "{echo}");
    println!("run: ok, link RMS after the transient {} rad", summary["metrics"]["link_error"]["rms_after_transient"]);

    // An unknown key, on line 19: refused with the key and its line.
    let bad = out.join("bad_key.toml");
    std::fs::write(&bad, scenario_text(root, ", sign_gian = 1.0"))?;
    let e = cli(&["run", &s(&bad)?, "--out", &s(&out.join("bad"))?]).unwrap_err();
    assert_eq!(e.code, 2, "{e}");
    assert!(e.message.contains("unknown key `disturbances.link_uncertainty[0].sign_gian`") && e.message.contains("line 19,"), "{e}");
    assert!(e.message.contains("did you mean `sign_gain`"), "{e}");
    println!("unknown key: {e}");
    // A value the type's validate refuses: named, before any run.
    std::fs::write(&bad, scenario_text(root, "").replace("sign_gain = 0.119, error_gain = 0.34", "sign_gain = 0.119, error_gain = -1"))?;
    let e = cli(&["run", &s(&bad)?, "--out", &s(&out.join("bad"))?]).unwrap_err();
    assert!(
        e.message.contains("`disturbances.link_uncertainty[1].terms[1].error_gain`: must be ≥ 0") && e.message.contains("line 20,"),
        "{e}"
    );
    println!("out of range: {e}");

    // fjm sweep over the term's key: one row per value.
    let sweep_dir = out.join("sweep");
    let param = "disturbances.link_uncertainty[0].error_gain";
    cli(&["sweep", &s(&path)?, "--param", &format!("{param}=0,2"), "--out", &s(&sweep_dir)?, "--quiet"])?;
    let csv = std::fs::read_to_string(sweep_dir.join("sweep.csv"))?;
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().ok_or("empty sweep.csv")?.split(',').collect();
    let col = head.iter().position(|h| *h == param).ok_or("no parameter column")?;
    let status = head.iter().position(|h| *h == "status").ok_or("no status column")?;
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for (row, want) in rows.iter().zip([0.0, 2.0]) {
        assert_eq!(row[col].parse::<f64>()?, want, "{csv}");
        assert_eq!(row[status], "ok", "{csv}");
    }
    println!("sweep: {} rows, one per value of {param} → {}", rows.len(), sweep_dir.display());
    Ok(())
}

fn self_check() -> Result<(), Box<dyn Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = PathBuf::from("out/example-user-disturbance");
    std::fs::create_dir_all(&out)?;
    equals_the_builtin_terms(&root)?;
    from_the_command_line(&root, &out)
}

fn main() -> ExitCode {
    if std::env::args().len() > 1 {
        return match registry() {
            Ok(r) => fjm::main_with(r),
            Err(e) => {
                eprintln!("my-fjm: {e}");
                ExitCode::from(2)
            }
        };
    }
    match self_check() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("user_disturbance: {e}");
            ExitCode::FAILURE
        }
    }
}
