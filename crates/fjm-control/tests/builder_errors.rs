//! Every invalid RAFSMC configuration is a clear error at construction, never a panic.

mod common;

use common::{drives, planar2};
use fjm_control::{ControlError, ControllerSpec, Rafsmc, RafsmcConfig, SurfaceSpec, Switching};
use fjm_plant::FjmModel;

fn nominal() -> FjmModel {
    FjmModel::new(planar2(1.0), drives(1.0, 1.0)).unwrap()
}

fn build(cfg: RafsmcConfig) -> Result<Rafsmc, ControlError> {
    Rafsmc::for_period(cfg, nominal(), &[0.0, 0.0], 1e-4, &[])
}

fn expect_param(cfg: RafsmcConfig, name: &str) {
    match build(cfg) {
        Err(ControlError::InvalidParameter { name: n, reason }) => {
            assert_eq!(n, name);
            let msg = ControlError::InvalidParameter { name: n.clone(), reason }.to_string();
            assert!(msg.starts_with(name), "message `{msg}` should name `{name}`");
        }
        Err(e) => panic!("expected InvalidParameter({name}), got {e}"),
        Ok(_) => panic!("expected InvalidParameter({name}), got a controller"),
    }
}

#[test]
fn gamma_outside_unit_interval() {
    for g in [0.0, 1.0, 1.5, -0.2, f64::NAN] {
        expect_param(RafsmcConfig { gamma: g, ..Default::default() }, "gamma");
    }
}

#[test]
fn non_positive_k_mu_rho() {
    expect_param(RafsmcConfig { k: 0.0, ..Default::default() }, "k");
    expect_param(RafsmcConfig { k: -1.0, ..Default::default() }, "k");
    expect_param(RafsmcConfig { mu: 0.0, ..Default::default() }, "mu");
    expect_param(RafsmcConfig { rho: -2.0, ..Default::default() }, "rho");
}

#[test]
fn negative_adaptive_gains() {
    let mut c = RafsmcConfig::default();
    c.adaptation.k1 = -0.1;
    expect_param(c.clone(), "adaptation.k1");
    c.adaptation.k1 = 0.1;
    c.adaptation.k2 = -1.0;
    expect_param(c.clone(), "adaptation.k2");
    c.adaptation.k2 = 0.1;
    c.adaptation.leakage = -0.01;
    expect_param(c, "adaptation.leakage");
}

#[test]
fn bad_switching_parameters() {
    expect_param(RafsmcConfig { switching: Switching::Tanh { epsilon: 0.0 }, ..Default::default() }, "switching.epsilon");
    expect_param(RafsmcConfig { switching: Switching::Paper { p: 1.0, sigma_min: 0.0 }, ..Default::default() }, "switching.p");
}

#[test]
fn singular_cb() {
    let cfg = RafsmcConfig {
        surface: SurfaceSpec::Explicit { c1: vec![1.0; 2], c2: vec![1.0; 2], c3: vec![1.0; 2], c4: vec![0.0; 2] },
        ..Default::default()
    };
    assert!(matches!(build(cfg), Err(ControlError::SingularCb { .. })));
}

#[test]
fn wrong_dimensions() {
    let cfg = RafsmcConfig {
        surface: SurfaceSpec::Explicit { c1: vec![1.0; 3], c2: vec![1.0; 2], c3: vec![1.0; 2], c4: vec![1.0; 2] },
        ..Default::default()
    };
    assert!(matches!(build(cfg), Err(ControlError::Dimension { expected: 2, got: 3, .. })));
    assert!(matches!(
        Rafsmc::for_period(RafsmcConfig::default(), nominal(), &[0.0], 1e-4, &[]),
        Err(ControlError::Dimension { expected: 2, got: 1, .. })
    ));
}

#[test]
fn bad_poles() {
    expect_param(
        RafsmcConfig { surface: SurfaceSpec::Poles { poles: vec![[-1.0, 0.0], [1.0, 0.0], [-2.0, 0.0]] }, ..Default::default() },
        "surface.poles",
    );
    expect_param(
        RafsmcConfig { surface: SurfaceSpec::Poles { poles: vec![[-1.0, 0.0], [-1.0, 2.0]] }, ..Default::default() },
        "surface.poles",
    );
    expect_param(
        RafsmcConfig { surface: SurfaceSpec::Poles { poles: vec![[-1.0, 0.0], [-1.0, 2.0], [-1.0, 3.0]] }, ..Default::default() },
        "surface.poles",
    );
    expect_param(RafsmcConfig { surface: SurfaceSpec::Scaled { kappa: 0.0, pole_limit: 0.25 }, ..Default::default() }, "surface.kappa");
}

#[test]
fn baseline_gains_are_validated() {
    let n = nominal();
    for (name, spec) in [
        ("lambda", ControllerSpec::BlSmc(fjm_control::BlSmcConfig { lambda: 0.0, ..Default::default() })),
        ("damping_ratio", ControllerSpec::Pd(fjm_control::PdConfig { damping_ratio: -1.0, ..Default::default() })),
        ("bandwidth_factor", ControllerSpec::Composite(fjm_control::CompositeConfig { bandwidth_factor: 0.0, ..Default::default() })),
    ] {
        match fjm_control::build_controller(&spec, &n, &[0.0, 0.0], Some(1e-4), &[]) {
            Err(ControlError::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            Err(e) => panic!("{name}: unexpected {e}"),
            Ok(_) => panic!("{name}: built"),
        }
    }
}

#[test]
fn specs_deserialize_strictly() {
    let ok: ControllerSpec = toml::from_str("kind = \"rafsmc\"\nk = 3.0\n[switching]\nkind = \"sign\"\n").unwrap();
    assert!(matches!(ok, ControllerSpec::Rafsmc(RafsmcConfig { k, switching: Switching::Sign, .. }) if k == 3.0));
    let err = toml::from_str::<ControllerSpec>("kind = \"rafsmc\"\nkapa = 3.0\n").unwrap_err().to_string();
    assert!(err.contains("kapa"), "{err}");
    // Another kind is kept for a registry (fjm_sim::Registry) and refused when built here.
    let other: ControllerSpec = toml::from_str("kind = \"lqr\"\nq = 1.0\n").unwrap();
    assert!(matches!(&other, ControllerSpec::Custom(c) if c.kind == "lqr" && c.table["q"].as_float() == Some(1.0)), "{other:?}");
    let n = nominal();
    let e = fjm_control::build_controller(&other, &n, &[0.0, 0.0], Some(1e-4), &[]).err().expect("an unknown kind is not built");
    assert!(matches!(&e, ControlError::UnknownController { name } if name == "lqr"), "{e}");
    assert!(e.to_string().contains("rafsmc, rafsmc_paper, bl_smc, pd, composite"), "{e}");
}
