//! Disturbance terms, their composition, serde, and how the channels enter the plant.

mod common;

use common::planar2;
use fjm_plant::{Channel, DisturbanceInputs, Disturbances, EvalContext, PlantError, PlantWorkspace, StateRef, Term, UserTerm};

const R: [f64; 2] = [0.01, 0.01];

fn ctx<'a>(t: f64, x: &'a [f64], x_hat: Option<&'a [f64]>) -> EvalContext<'a> {
    EvalContext::new(t, x, x_hat, &R)
}

#[test]
fn terms_evaluate_as_specified() {
    let x = [0.3, -0.2, 30.0, -20.0, 0.1, 0.2, 10.0, 20.0];
    let xh = [0.01, -0.02, 3.0, 4.0, 0.0, 0.0, 0.0, 0.0];
    let c = ctx(5.0, &x, Some(&xh));
    assert_eq!(Term::Zero.eval(&c, 0), 0.0);
    assert_eq!(Term::constant(2.5).eval(&c, 1), 2.5);
    assert_eq!(Term::step(4.0, 4.0, 9.0).eval(&c, 0), 4.0);
    assert_eq!(Term::step(4.0, 4.0, 9.0).eval(&ctx(9.0, &x, None), 0), 4.0, "window is closed");
    assert_eq!(Term::step(4.0, 4.0, 9.0).eval(&ctx(3.999, &x, None), 0), 0.0);
    assert_eq!(Term::step(4.0, 4.0, 9.0).eval(&ctx(9.001, &x, None), 0), 0.0);
    assert!((Term::sine(0.5, 0.3, 0.2).eval(&c, 0) - 0.5 * (0.3f64 * 5.0 + 0.2).sin()).abs() < 1e-15);
    assert_eq!(Term::SignOfLinkAngle { c: 0.7 }.eval(&c, 0), 0.7);
    assert_eq!(Term::SignOfLinkAngle { c: 0.7 }.eval(&c, 1), -0.7);
    let zero_q = [0.0; 8];
    assert_eq!(Term::SignOfLinkAngle { c: 0.7 }.eval(&ctx(0.0, &zero_q, None), 0), 0.0, "sign(0) = 0");
    let en = xh.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: false }.eval(&c, 0) - 2.0 * en).abs() < 1e-15);
    // T x̂ = [0.01, −0.02, 0.03, 0.04, 0, 0, 0, 0]
    let es = (0.01f64.powi(2) + 0.02f64.powi(2) + 0.03f64.powi(2) + 0.04f64.powi(2)).sqrt();
    assert!((Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: true }.eval(&c, 0) - 2.0 * es).abs() < 1e-15);
    let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((Term::StateNorm { c: 0.1 }.eval(&c, 0) - 0.1 * xn).abs() < 1e-14);
    // Without x̂ the error is the state itself (x_des = 0).
    assert!((Term::ErrorNorm { c: 1.0, scale_motor_by_reduction: false }.eval(&ctx(0.0, &x, None), 0) - xn).abs() < 1e-14);
}

#[test]
fn paper_eq_58() {
    // Δf = 0.5 sin(0.3t) + 0.7 sign(x1) + 2‖x̂‖, d = 4 on 4 ≤ t ≤ 9.
    let df = Term::sine(0.5, 0.3, 0.0) + Term::SignOfLinkAngle { c: 0.7 } + Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: false };
    let d = Term::step(4.0, 4.0, 9.0);
    let x = [-0.4, 1.0, 0.5, 0.0];
    let xh = [0.1, 0.2, -0.2, 0.4];
    let r = [1.0];
    for t in [0.0, 3.0, 4.0, 6.5, 9.0, 12.0] {
        let c = EvalContext::new(t, &x, Some(&xh), &r);
        let expected = 0.5 * (0.3 * t).sin() - 0.7 + 2.0 * (0.01f64 + 0.04 + 0.04 + 0.16).sqrt();
        assert!((df.eval(&c, 0) - expected).abs() < 1e-14);
        assert_eq!(d.eval(&c, 0), if (4.0..=9.0).contains(&t) { 4.0 } else { 0.0 });
    }
}

#[test]
fn sums_compose_and_flatten() {
    let a = Term::constant(1.0) + Term::constant(2.0);
    let b = a.clone() + (Term::sine(1.0, 1.0, 0.0) + Term::Zero);
    let Term::Sum { terms } = &b else { panic!() };
    assert_eq!(terms.len(), 3, "zeros dropped, sums flattened: {terms:?}");
    let nested = Term::Sum { terms: vec![Term::Sum { terms: vec![Term::constant(1.0), Term::constant(2.0)] }, Term::constant(3.0)] };
    let x = [0.0; 8];
    assert_eq!(nested.eval(&ctx(0.0, &x, None), 0), 6.0);
    assert!(Term::Sum { terms: vec![Term::Zero, Term::Sum { terms: vec![] }] }.is_zero());
    let mut d = Disturbances::none(2);
    d.add(Channel::LinkUncertainty, 1, Term::constant(1.0)).add(Channel::LinkUncertainty, 1, Term::constant(0.5));
    assert_eq!(d.link_uncertainty[1].eval(&ctx(0.0, &x, None), 1), 1.5);
}

#[test]
fn serde_round_trips_toml_and_json() {
    let text = r#"
link_uncertainty = [
    { kind = "sum", terms = [
        { kind = "sine", amplitude = 0.5, omega = 0.3 },
        { kind = "sign_of_link_angle", c = 0.7 },
        { kind = "error_norm", c = 2.0, scale_motor_by_reduction = true } ] },
    { kind = "zero" },
]
actuator_fault = [{ kind = "step", value = 4.0, t0 = 4.0, t1 = 9.0 }, { kind = "constant", value = -1.0 }]
motor_disturbance = [{ kind = "state_norm", c = 0.1 }, { kind = "step", value = 1.0, t0 = 2.0 }]
fault_matrix = [1.0, 0.5]
"#;
    let d: Disturbances = toml::from_str(text).unwrap();
    assert!(d.check(2).is_ok());
    assert_eq!(
        d.link_uncertainty[0],
        Term::sine(0.5, 0.3, 0.0) + Term::SignOfLinkAngle { c: 0.7 } + Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: true }
    );
    assert_eq!(d.motor_disturbance[1], Term::Step { value: 1.0, t0: 2.0, t1: f64::INFINITY });
    assert!(d.link_disturbance.is_empty());
    let back: Disturbances = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
    assert_eq!(back, d);
    let mut finite = d.clone();
    finite.motor_disturbance[1] = Term::step(1.0, 2.0, 3.0);
    let json = serde_json::to_string(&finite).unwrap();
    assert_eq!(serde_json::from_str::<Disturbances>(&json).unwrap(), finite);
}

#[test]
fn serde_rejects_unknown_fields_and_keeps_other_kinds_unbuilt() {
    assert!(toml::from_str::<Disturbances>("link_uncertainty = [{ kind = \"sine\", amplitude = 1.0, omega = 1.0, phse = 0.1 }]").is_err());
    assert!(toml::from_str::<Disturbances>("link_uncertainity = []").is_err());
    assert!(toml::from_str::<Disturbances>("link_uncertainty = [{ amplitude = 1.0 }]").is_err(), "a term needs a kind");
    assert!(toml::from_str::<Disturbances>("link_uncertainty = [{ kind = 3 }]").is_err(), "a kind is a name");
    // Another kind is a custom term's table, for a registry to read and build: until then
    // `check` refuses it (naming the kind) and the run would not start.
    let d: Disturbances = toml::from_str("link_uncertainty = [{ kind = \"cosine\", amplitude = 1.0 }]").unwrap();
    let Term::Custom(c) = &d.link_uncertainty[0] else { panic!("{:?}", d.link_uncertainty[0]) };
    assert_eq!(c.kind(), "cosine");
    assert_eq!(c.table().get("amplitude"), Some(&toml::Value::Float(1.0)));
    assert!(c.term().is_none());
    assert_eq!(d.unbuilt_kind(), Some("cosine"));
    let e = d.check(1).unwrap_err().to_string();
    assert!(e.contains("`cosine` is not built"), "{e}");
    // It writes back as it was read, inside a sum too.
    let text = "link_uncertainty = [{ kind = \"sum\", terms = [{ kind = \"sine\", amplitude = 1.0, omega = 2.0 }, { kind = \"cosine\", amplitude = 1.0 }] }]";
    let d: Disturbances = toml::from_str(text).unwrap();
    assert_eq!(d.unbuilt_kind(), Some("cosine"));
    let back: Disturbances = toml::from_str(&toml::to_string(&d).unwrap()).unwrap();
    assert_eq!(back, d);
    assert_eq!(serde_json::from_str::<Disturbances>(&serde_json::to_string(&d).unwrap()).unwrap(), d);
}

#[test]
fn every_builtin_kind_reads_as_a_builtin_term() {
    for kind in Term::BUILTIN_KINDS {
        let keys = match kind {
            "constant" => "value = 1.0",
            "step" => "value = 1.0, t0 = 0.0",
            "sine" => "amplitude = 1.0, omega = 1.0",
            "sum" => "terms = []",
            "zero" => "",
            _ => "c = 1.0",
        };
        let sep = if keys.is_empty() { "" } else { ", " };
        let t: Term =
            toml::from_str::<toml::Table>(&format!("t = {{ kind = \"{kind}\"{sep}{keys} }}")).unwrap()["t"].clone().try_into().unwrap();
        assert!(!matches!(t, Term::Custom(_)), "{kind}");
        let back = toml::Table::try_from(&t).unwrap();
        assert_eq!(back["kind"].as_str(), Some(kind));
    }
}

/// `c · q̇_i`, written outside the crate.
#[derive(Debug)]
struct Viscous(f64);

impl UserTerm for Viscous {
    fn eval(&self, ctx: &EvalContext<'_>, joint: usize) -> f64 {
        self.0 * StateRef::split(ctx.x, ctx.reduction.len()).qd[joint]
    }
    fn uses_tracking_error(&self) -> bool {
        false
    }
}

/// `c · ‖x̂‖` from the context's own `x_hat`.
#[derive(Debug)]
struct MyErrorNorm(f64);

impl UserTerm for MyErrorNorm {
    fn eval(&self, ctx: &EvalContext<'_>, _joint: usize) -> f64 {
        self.0 * ctx.x_hat.iter().map(|e| e * e).sum::<f64>().sqrt()
    }
}

#[test]
fn a_user_term_enters_the_right_hand_side_like_a_builtin_one() {
    let x = [0.3, -0.2, 30.0, -20.0, 0.1, 0.2, 10.0, 20.0];
    let xh = [0.01, -0.02, 3.0, 4.0, 0.0, 0.5, 0.0, 0.0];
    let c = ctx(5.0, &x, Some(&xh));
    assert_eq!(c.x, &x[..]);
    assert_eq!(c.x_hat, &xh[..]);
    assert_eq!(ctx(5.0, &x, None).x_hat, &x[..], "without x̂ the context's x_hat is x");
    let v = Term::custom("viscous", Viscous(0.5));
    assert_eq!(v.eval(&c, 0), 0.05);
    assert_eq!(v.eval(&c, 1), 0.1);
    assert!(!v.uses_tracking_error() && !v.is_zero() && v.check().is_ok() && v.unbuilt_kind().is_none());
    let e = Term::custom("my_error_norm", MyErrorNorm(2.0));
    assert!(e.uses_tracking_error(), "a user term reads x̂ unless it says otherwise");
    assert!((e.eval(&c, 0) - Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: false }.eval(&c, 0)).abs() < 1e-15);
    assert!((Term::sine(1.0, 1.0, 0.0) + e.clone()).uses_tracking_error());
    // In the plant: the same ẋ as the built-in term, on every channel.
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let u = [0.01, -0.02];
    for ch in Channel::ALL {
        let builtin = Disturbances::none(2).with(ch, 1, Term::ErrorNorm { c: 2.0, scale_motor_by_reduction: false });
        let mine = Disturbances::none(2).with(ch, 1, e.clone());
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        p.derivatives(&mut ws, 5.0, &x, &u, &DisturbanceInputs::new(&builtin, Some(&xh)), &mut a);
        p.derivatives(&mut ws, 5.0, &x, &u, &DisturbanceInputs::new(&mine, Some(&xh)), &mut b);
        assert_eq!(a, b, "{ch:?}");
        let mut none = [0.0; 8];
        p.derivatives(&mut ws, 5.0, &x, &u, &DisturbanceInputs::NONE, &mut none);
        assert_ne!(a, none, "{ch:?}: the term acts");
    }
}

#[test]
#[should_panic(expected = "`cosine` is not built")]
fn an_unbuilt_custom_term_is_not_evaluated() {
    let d: Disturbances = toml::from_str("link_uncertainty = [{ kind = \"cosine\" }]").unwrap();
    let x = [0.0; 4];
    d.link_uncertainty[0].eval(&EvalContext::new(0.0, &x, None, &[0.01]), 0);
}

#[test]
fn a_custom_term_costs_no_size() {
    // `Custom` is boxed: a channel's terms stay as compact as before it existed.
    assert!(std::mem::size_of::<Term>() <= 4 * std::mem::size_of::<f64>(), "{}", std::mem::size_of::<Term>());
}

#[test]
fn check_rejects_wrong_sizes_and_bad_terms() {
    let d = Disturbances::default().with(Channel::LinkDisturbance, 2, Term::constant(1.0));
    assert!(matches!(d.check(2), Err(PlantError::Disturbance { .. })));
    assert!(d.clone().padded(3).check(3).is_ok());
    let bad = Disturbances::none(1).with(Channel::MotorDisturbance, 0, Term::step(1.0, 5.0, 4.0));
    assert!(bad.check(1).is_err());
    let bad = Disturbances::none(1).with(Channel::MotorDisturbance, 0, Term::constant(f64::NAN));
    assert!(bad.check(1).is_err());
}

#[test]
fn channels_enter_the_plant_as_in_eq_7() {
    // Link side: d_s − Δf is a joint torque (through D⁻¹); motor side: (F_a f_a + d_m)/J.
    let p = planar2();
    let mut ws = PlantWorkspace::new(&p);
    let x = [0.3, -0.2, 30.5, -19.8, 0.1, 0.2, 10.0, 20.0];
    let u = [0.01, -0.02];
    let mut nominal = [0.0; 8];
    p.derivatives(&mut ws, 1.0, &x, &u, &DisturbanceInputs::NONE, &mut nominal);
    let d = Disturbances::none(2)
        .with(Channel::LinkDisturbance, 0, Term::constant(0.5))
        .with(Channel::LinkUncertainty, 1, Term::constant(0.2))
        .with(Channel::ActuatorFault, 0, Term::constant(0.003))
        .with(Channel::MotorDisturbance, 1, Term::constant(0.001))
        .with_fault_matrix(vec![2.0, 1.0]);
    let mut disturbed = [0.0; 8];
    p.derivatives(&mut ws, 1.0, &x, &u, &DisturbanceInputs::new(&d, None), &mut disturbed);
    // Motor block: Δθ̈m = (F_a f_a + d_m)/J.
    let j = p.rotor_inertia();
    assert!((disturbed[6] - nominal[6] - 2.0 * 0.003 / j[0]).abs() < 1e-9);
    assert!((disturbed[7] - nominal[7] - 0.001 / j[1]).abs() < 1e-9);
    // Link block: Δq̈ = D⁻¹ [0.5, −0.2].
    let mut dm = nalgebra::DMatrix::zeros(2, 2);
    fjm_dynamics::crba(p.rigid(), &mut fjm_dynamics::Workspace::new(p.rigid()), &x[..2], &mut dm);
    let dq = dm.lu().solve(&nalgebra::DVector::from_vec(vec![0.5, -0.2])).unwrap();
    assert!((disturbed[4] - nominal[4] - dq[0]).abs() < 1e-12);
    assert!((disturbed[5] - nominal[5] - dq[1]).abs() < 1e-12);
    assert_eq!(disturbed[..4], nominal[..4]);
}

#[test]
fn input_saturation_is_applied_in_derivatives() {
    let p = planar2();
    let limited = p.with_drives(p.drives().iter().map(|d| d.clone().with_input_limit(0.1)).collect()).unwrap();
    let mut ws = PlantWorkspace::new(&p);
    let x = [0.3, -0.2, 30.5, -19.8, 0.1, 0.2, 10.0, 20.0];
    let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
    limited.derivatives(&mut ws, 0.0, &x, &[5.0, -5.0], &DisturbanceInputs::NONE, &mut a);
    p.derivatives(&mut ws, 0.0, &x, &[0.1, -0.1], &DisturbanceInputs::NONE, &mut b);
    assert_eq!(a, b);
    let mut s = [0.0; 2];
    limited.saturate(&[5.0, 0.05], &mut s);
    assert_eq!(s, [0.1, 0.05]);
}
