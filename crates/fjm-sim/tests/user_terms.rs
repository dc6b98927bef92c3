//! Disturbance terms of a registry's kinds (`Registry::with_term`): read strictly with the key
//! and its line, validated, built, evaluated in the run like a built-in term, swept, excluded
//! from the pre-run check's linearization; without the registry, refused.

use std::sync::Arc;

use fjm_control::ControlError;
use fjm_plant::{EvalContext, FjmModel, StateRef, Term, UserTerm};
use fjm_sim::sweep::apply;
use fjm_sim::{precheck, LoadedScenario, Registry, RegistryError, ScenarioError, SweepMode, SweepParam, SweepPlan, TermConfig};
use serde::{Deserialize, Serialize};

/// `{ kind = "viscous", c = … }`: `c · q̇_i` (c ≥ 0).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Viscous {
    c: f64,
}

impl UserTerm for Viscous {
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        self.c * StateRef::split(ctx.x, ctx.reduction.len()).qd[joint]
    }
    fn uses_tracking_error(&self) -> bool {
        false
    }
}

impl TermConfig for Viscous {
    fn validate(&self) -> Result<(), ControlError> {
        if self.c < 0.0 {
            return Err(ControlError::InvalidParameter { name: "c".into(), reason: format!("must be ≥ 0, got {}", self.c) });
        }
        Ok(())
    }
    fn build(&self, plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ControlError> {
        assert_eq!(plant.n(), 2, "built on the scenario's plant");
        Ok(Arc::new(self.clone()))
    }
}

/// `{ kind = "my_sine", amplitude, omega }`: the built-in `sine` (phase 0) written again.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MySine {
    amplitude: f64,
    omega: f64,
}

impl UserTerm for MySine {
    fn eval(&self, ctx: &EvalContext<'_>, _joint: usize) -> f64 {
        self.amplitude * (self.omega * ctx.t).sin()
    }
}

impl TermConfig for MySine {
    fn build(&self, _plant: &FjmModel) -> Result<Arc<dyn UserTerm>, ControlError> {
        Ok(Arc::new(self.clone()))
    }
}

fn registry() -> Arc<Registry> {
    Arc::new(Registry::new().with_term::<Viscous>("viscous").unwrap().with_term::<MySine>("my_sine").unwrap())
}

/// The short planar2 scenario with `disturbances` appended from line 20 (`[disturbances]`;
/// the first channel on line 21).
fn text(disturbances: &str) -> String {
    fjm_testkit::scenario::short_planar2(&[], &format!("[disturbances]\n{disturbances}\n"))
}

fn load(disturbances: &str) -> Result<LoadedScenario, ScenarioError> {
    LoadedScenario::from_toml_str_in(&text(disturbances), "short.toml", fjm_testkit::fixtures::repo(), None, registry())
}

fn assert_error(e: &ScenarioError, key: &str, line: usize, needle: &str) {
    let msg = e.to_string();
    assert_eq!(e.key(), key, "{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert_eq!(e.location().map(|l| l.line), Some(line), "{msg}");
    assert!(msg.contains(&format!("short.toml: line {line}, column")) && msg.contains(needle), "{msg}");
}

#[test]
fn registering_refuses_builtin_repeated_and_malformed_names() {
    assert_eq!(
        Registry::new().with_term::<Viscous>("sine").unwrap_err(),
        RegistryError::BuiltIn { kind: "sine".into(), what: "disturbance term" }
    );
    assert!(matches!(Registry::new().with_term::<Viscous>("v").unwrap().with_term::<MySine>("v"), Err(RegistryError::Duplicate { .. })));
    assert!(matches!(Registry::new().with_term::<Viscous>("my-term"), Err(RegistryError::BadName { .. })));
    assert_eq!(registry().term_names(), ["my_sine", "viscous"]);
}

#[test]
fn a_registered_term_table_is_read_strictly_with_the_key_and_line() {
    let e = load("link_uncertainty = [{ kind = \"viscous\", cc = 0.5 }, { kind = \"zero\" }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[0].cc", 21, "unknown key `disturbances.link_uncertainty[0].cc`, did you mean `c`?");
    // Inside a sum, on another line.
    let e = load("motor_disturbance = [\n  { kind = \"zero\" },\n  { kind = \"sum\", terms = [{ kind = \"constant\", value = 1e-3 }, { kind = \"viscous\", c = -1.0 }] },\n]")
        .unwrap_err();
    assert_error(
        &e,
        "disturbances.motor_disturbance[1].terms[1].c",
        23,
        "`disturbances.motor_disturbance[1].terms[1].c`: must be ≥ 0, got -1",
    );
    let e = load("link_uncertainty = [{ kind = \"viscous\" }, { kind = \"zero\" }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[0].c", 21, "missing key");
    let e = load("link_uncertainty = [{ kind = \"viscous\", c = \"x\" }, { kind = \"zero\" }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[0].c", 21, "wrong type");
}

#[test]
fn an_unknown_kind_is_refused_with_the_known_ones() {
    let e = load("link_uncertainty = [{ kind = \"zero\" }, { kind = \"viscus\", c = 0.5 }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[1].kind", 21, "unknown disturbance term kind `viscus`, did you mean `viscous`?");
    assert!(e.to_string().contains("`sum`, `my_sine`, `viscous`)"), "{e}");
    // A built-in kind misspelt: the same suggestion as before there were custom kinds.
    let e = load("link_uncertainty = [{ kind = \"zero\" }, { kind = \"stepp\", value = 1.0, t0 = 0.0 }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[1].kind", 21, "did you mean `step`?");
    // Without the registry, a registered kind is unknown.
    let e = LoadedScenario::from_toml_str(
        &text("link_uncertainty = [{ kind = \"viscous\", c = 0.5 }, { kind = \"zero\" }]"),
        "short.toml",
        ".",
    )
    .unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[0].kind", 21, "unknown disturbance term kind `viscous`");
    // A built-in term's own errors keep their key and line.
    let e = load("link_uncertainty = [{ kind = \"zero\" }, { kind = \"sine\", amplitude = 1.0, omega = 1.0, phse = 0.0 }]").unwrap_err();
    assert_error(&e, "disturbances.link_uncertainty[1].phse", 21, "did you mean `phase`?");
}

/// Both runs' samples, the largest difference.
fn max_difference(a: &LoadedScenario, b: &LoadedScenario) -> f64 {
    let ra = a.build().unwrap().run().into_result().unwrap();
    let rb = b.build().unwrap().run().into_result().unwrap();
    assert_eq!(ra.len(), rb.len());
    [(&ra.x, &rb.x), (&ra.u, &rb.u), (&ra.z, &rb.z)]
        .iter()
        .flat_map(|(p, q)| p.iter().zip(q.iter()).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn a_registered_term_acts_in_the_run_like_the_builtin_one() {
    let builtin = load("link_disturbance = [{ kind = \"sine\", amplitude = 0.3, omega = 7.0 }, { kind = \"zero\" }]").unwrap();
    let mine = load("link_disturbance = [{ kind = \"my_sine\", amplitude = 0.3, omega = 7.0 }, { kind = \"zero\" }]").unwrap();
    let Term::Custom(c) = &mine.scenario.disturbances.link_disturbance[0] else { panic!("a custom term") };
    assert!(c.term().is_none(), "read, not built");
    let sim = mine.build().unwrap();
    assert!(sim.disturbances.as_ref().unwrap().unbuilt_kind().is_none(), "built with the scenario");
    assert_eq!(max_difference(&builtin, &mine), 0.0);
    // And it acts: without it the run differs.
    let none = load("link_disturbance = [{ kind = \"zero\" }, { kind = \"zero\" }]").unwrap();
    assert!(max_difference(&none, &mine) > 1e-6);
}

#[test]
fn the_pre_run_check_linearizes_without_any_disturbance_term() {
    // A strong viscous term would move the closed-loop poles if it entered the Jacobian; the
    // check's report is the same with and without it (and without any term at all).
    let with = load("link_uncertainty = [{ kind = \"viscous\", c = 50.0 }, { kind = \"viscous\", c = 50.0 }]").unwrap();
    let without = load("link_uncertainty = [{ kind = \"zero\" }, { kind = \"zero\" }]").unwrap();
    let (a, b) = (precheck(&with).unwrap(), precheck(&without).unwrap());
    assert_eq!(a.report.spectral_radius, b.report.spectral_radius);
    assert_eq!(a.report.verdict, b.report.verdict);
    assert_eq!(a.line(), b.line());
    assert!(max_difference(&with, &without) > 1e-6, "the term acts in the run");
}

#[test]
fn sweeps_edit_a_registered_terms_keys() {
    let base = load("link_uncertainty = [{ kind = \"viscous\", c = 0.5 }, { kind = \"zero\" }]").unwrap();
    // The scenario writes the term's table back (sweeps, the summary's echo).
    let table = base.scenario.to_table();
    assert_eq!(table["disturbances"]["link_uncertainty"][0]["kind"].as_str(), Some("viscous"));
    assert_eq!(table["disturbances"]["link_uncertainty"][0]["c"].as_float(), Some(0.5));
    let params = vec![SweepParam::parse("disturbances.link_uncertainty[0].c=0,2").unwrap()];
    let plan = SweepPlan { params: params.clone(), mode: SweepMode::Grid };
    let points = plan.points().unwrap();
    assert_eq!(points.len(), 2);
    for (p, want) in points.iter().zip([0.0, 2.0]) {
        let s = apply(&base, &params, p).unwrap();
        let Term::Custom(c) = &s.scenario.disturbances.link_uncertainty[0] else { panic!("a custom term") };
        let c = &c.table()["c"];
        assert_eq!(c.as_float().or(c.as_integer().map(|i| i as f64)), Some(want), "{c:?}");
        s.build().unwrap();
    }
    // A value its type refuses is named like any sweep error.
    let params = vec![SweepParam::parse("disturbances.link_uncertainty[0].c=-1").unwrap()];
    let plan = SweepPlan { params: params.clone(), mode: SweepMode::Grid };
    let e = apply(&base, &params, &plan.points().unwrap()[0]).unwrap_err();
    assert_eq!(e.key(), "disturbances.link_uncertainty[0].c", "{e}");
}
