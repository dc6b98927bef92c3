//! The paper-exact scenarios are the paper's setting (docs/paper-reproduction.md): the RAFSMC in
//! the paper's coordinates (55) against a hand computation, the disturbance (58) entering as
//! (56) says term by term, and each Table-2 row perturbing exactly one parameter.

use std::path::PathBuf;

use fjm::control::{Controller, ControllerSpec, Coordinates, Rafsmc, RafsmcConfig, ReferenceSample};
use fjm::plant::{DisturbanceInputs, Disturbances, FjmModel, PlantWorkspace, Term};
use fjm::sim::{LoadedScenario, Simulation};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn paper_scenarios() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(repo().join("scenarios/paper"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 15, "{v:?}");
    v
}

fn load(path: &PathBuf) -> (LoadedScenario, Simulation) {
    let loaded = LoadedScenario::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let sim = loaded.build().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (loaded, sim)
}

fn rafsmc_config(loaded: &LoadedScenario) -> Option<RafsmcConfig> {
    match &loaded.scenario.controller {
        ControllerSpec::Rafsmc(c) => Some(c.clone()),
        _ => None,
    }
}

fn sig(v: f64, g: f64) -> f64 {
    v.abs().powf(g) * v.signum() * f64::from(u8::from(v != 0.0))
}

/// [q, θm, q̇, θ̇m] → the paper's [α, θm, α̇, θ̇m] (single link, r = 1).
fn to_paper(v: &[f64]) -> [f64; 4] {
    [v[0] - v[1], v[1], v[2] - v[3], v[3]]
}

#[test]
fn paper_coordinates_form_c_h_and_sig_on_alpha_theta() {
    let (loaded, mut sim) = load(&repo().join("scenarios/paper/rotflex_tracking.toml"));
    let mut cfg = rafsmc_config(&loaded).unwrap();
    assert_eq!(cfg.coordinates, Coordinates::Paper);
    // Non-zero initial estimates so that ‖C‖ shows in K and in the adaptive laws.
    cfg.adaptation.alpha0 = 0.3;
    cfg.adaptation.beta0 = 0.2;
    let (mut xd, mut xdd) = ([0.0; 4], [0.0; 4]);
    sim.reference.sample(0.0, &mut xd, &mut xdd);
    assert_eq!((xd, xdd), ([0.0, 0.0, 1.5, 1.5], [1.5, 1.5, 0.0, 0.0]));
    let x = sim.x0.clone();
    assert_eq!(x, vec![3.0, 2.0, 0.0, 0.0], "x(0) = [1, 2, 0, 0] in (55)");
    let ts = sim.clock.ts;
    let mut ctrl = Rafsmc::for_period(cfg.clone(), sim.nominal.clone(), &xd[..1], ts, &[]).unwrap();
    let fjm =
        Rafsmc::for_period(RafsmcConfig { coordinates: Coordinates::Fjm, ..cfg.clone() }, sim.nominal.clone(), &xd[..1], ts, &[]).unwrap();

    // C on [q, θm, q̇, θ̇m] is [c1 c2 c3 c4]; on [α, θm, α̇, θ̇m] (q = α + θm) it is
    // [c1, c1 + c2, c3, c3 + c4].
    let c: Vec<f64> = fjm.surface_matrix().iter().copied().collect();
    assert_eq!(ctrl.surface_matrix_fjm().iter().copied().collect::<Vec<_>>(), c);
    let cp = [c[0], c[0] + c[1], c[2], c[2] + c[3]];
    for (got, want) in ctrl.surface_matrix().iter().zip(cp) {
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{got} vs {want}");
    }
    let norm_p = cp.iter().map(|v| v * v).sum::<f64>().sqrt();
    let norm_f = c.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((ctrl.c_norm() - norm_p).abs() < 1e-12 * norm_p, "{} vs {norm_p}", ctrl.c_norm());
    assert!((fjm.c_norm() - norm_f).abs() < 1e-12 * norm_f);
    assert!(norm_p < 0.8 * norm_f, "‖C‖ paper {norm_p} vs fjm {norm_f}: not coordinate-free");

    // One sample at t = 0, z = 0 (z(0) = 0 as printed).
    let reference = ReferenceSample { x_des: &xd, xdot_des: &xdd };
    let mut z = vec![0.0; ctrl.n_internal()];
    ctrl.init_internal(0.0, &x, &reference, &mut z);
    assert_eq!(&z[..4], &[0.0; 4]);
    assert_eq!((z[4], z[5]), (0.3, 0.2));
    let (mut u, mut zdot) = ([0.0], vec![0.0; 6]);
    ctrl.compute(0.0, &x, &reference, &z, &mut u, &mut zdot);
    let xhat: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a - b).collect();
    let e = to_paper(&xhat);
    assert_eq!(e, [1.0, 2.0, 0.0, -1.5]);
    let h = (1.0f64 + 4.0 + 2.25).sqrt(); // ‖x̂(0)‖ = 2.69 in (55), 4.18 in fjm's order
    let g = cfg.gamma;
    let zd: Vec<f64> = e.iter().map(|&v| v + sig(v, g)).collect();
    for k in 0..4 {
        assert!((zdot[k] - zd[k]).abs() < 1e-12, "ż_{k} = {} vs {}", zdot[k], zd[k]);
    }
    let s: f64 = cp.iter().zip(&e).map(|(a, b)| a * b).sum();
    let gain = cfg.rho + norm_p * (0.2 + 0.3 * h);
    let diag = ctrl.diagnostics();
    assert!((diag[0] - s).abs() < 1e-12 * s.abs().max(1.0), "s = {} vs {s}", diag[0]);
    assert!((diag[1] - gain).abs() < 1e-12 * gain, "K = {} vs {gain}", diag[1]);
    assert!((diag[2] - h).abs() < 1e-14, "h = {} vs {h}", diag[2]);
    // w = C_P [P (f_nom − ẋ_des) + k (e + sig(e)^γ)], U = (C T B)⁻¹ (−μ s − K sign(s) − w).
    let mut f = [0.0; 4];
    sim.nominal.drift(&mut PlantWorkspace::new(&sim.nominal), &x, &mut f);
    let fp = to_paper(&[f[0] - xdd[0], f[1] - xdd[1], f[2] - xdd[2], f[3] - xdd[3]]);
    let w: f64 = (0..4).map(|k| cp[k] * (fp[k] + cfg.k * zd[k])).sum();
    let cb = c[3] * sim.nominal.input_matrix_diag()[0];
    let u_hand = (-cfg.mu * s - gain * s.signum() - w) / cb;
    assert!((u[0] - u_hand).abs() < 1e-10 * u_hand.abs(), "U = {} vs {u_hand}", u[0]);
    // α̂' = k1 ‖C‖ (s sign s) h, β̂' = k2 ‖C‖ (s sign s) (no leakage).
    assert!((zdot[4] - cfg.adaptation.k1 * norm_p * s.abs() * h).abs() < 1e-12 * zdot[4].abs());
    assert!((zdot[5] - cfg.adaptation.k2 * norm_p * s.abs()).abs() < 1e-12 * zdot[5].abs());
    eprintln!("‖C‖: paper {norm_p:.4}, fjm {norm_f:.4}; ‖x̂(0)‖: paper {h:.4}, fjm {:.4}", xhat.iter().map(|v| v * v).sum::<f64>().sqrt());
}

/// The change of [α̈, θ̈m] (paper's ẋ3, ẋ4) that `d` makes at (t, x), u = 0.
fn accel_change(plant: &FjmModel, d: &Disturbances, t: f64, x: &[f64], xhat: &[f64]) -> (f64, f64) {
    let mut ws = PlantWorkspace::new(plant);
    let (mut with, mut without) = ([0.0; 4], [0.0; 4]);
    plant.derivatives(&mut ws, t, x, &[0.0], &DisturbanceInputs::new(d, Some(xhat)), &mut with);
    plant.derivatives(&mut ws, t, x, &[0.0], &DisturbanceInputs::NONE, &mut without);
    let (dq, dth) = (with[2] - without[2], with[3] - without[3]);
    (dq - dth, dth)
}

#[test]
fn disturbance_58_enters_as_56_says_term_by_term() {
    // (56): ẋ3 = α̈ = f1 + b1 U + Δf,  ẋ4 = θ̈m = f2 + b2 U + F_a f_a, with
    // Δf = 0.5 sin(0.3t) + 0.7 sign(x1) + 2‖x̂‖ (x1 = α, x̂ on (55)) and f_a = 4 on [4, 9].
    let states: [[f64; 4]; 4] = [[3.0, 2.0, 0.0, 0.0], [0.5, 1.0, -0.3, 0.2], [-0.4, -1.1, 0.7, -2.0], [-0.2, 0.3, 1.0, 1.0]];
    let mut first: Option<Disturbances> = None;
    for path in paper_scenarios() {
        let (_, mut sim) = load(&path);
        let d = sim.disturbances.clone().expect("every paper scenario has (58)");
        match &first {
            None => first = Some(d.clone()),
            Some(f) => assert_eq!(&d, f, "{}: the same (58) in every paper scenario", path.display()),
        }
        let Term::Sum { terms } = &d.link_uncertainty[0] else { panic!("Δf is a sum") };
        assert_eq!(terms.len(), 3);
        for t in [0.5, 4.0, 6.3, 9.0, 9.5, 13.0] {
            let (mut xd, mut xdd) = ([0.0; 4], [0.0; 4]);
            sim.reference.sample(t, &mut xd, &mut xdd);
            for x in &states {
                let xhat: Vec<f64> = x.iter().zip(&xd).map(|(a, b)| a - b).collect();
                let alpha = x[0] - x[1];
                let p = to_paper(&xhat);
                let by_term = [0.5 * (0.3 * t).sin(), 0.7 * alpha.signum(), 2.0 * p.iter().map(|v| v * v).sum::<f64>().sqrt()];
                for (k, want) in by_term.iter().enumerate() {
                    let only = Disturbances::none(1).with(fjm::plant::Channel::LinkUncertainty, 0, terms[k].clone());
                    let (da, dth) = accel_change(&sim.plant, &only, t, x, &xhat);
                    assert!(
                        (da - want).abs() < 1e-9 * want.abs().max(1.0),
                        "{}: term {k} at t = {t}, x = {x:?}: α̈ += {da}, (56) says {want}",
                        path.display()
                    );
                    assert!(dth.abs() < 1e-12, "{}: term {k} must leave θ̈m alone, got {dth}", path.display());
                }
                let fault = if (4.0..=9.0).contains(&t) { 4.0 } else { 0.0 };
                let (da, dth) = accel_change(&sim.plant, &d, t, x, &xhat);
                let df: f64 = by_term.iter().sum();
                assert!((da - df).abs() < 1e-9 * df.abs().max(1.0), "{}: α̈ += {da}, (56) says Δf = {df}", path.display());
                assert!((dth - fault).abs() < 1e-9, "{}: θ̈m += {dth}, (56) says f_a = {fault}", path.display());
            }
        }
    }
}

/// Every parameter of the plant that differs from the nominal model, with its ratio.
fn differences(plant: &FjmModel, nominal: &FjmModel) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (i, (p, n)) in plant.drives().iter().zip(nominal.drives()).enumerate() {
        for (name, a, b) in [
            ("stiffness", p.stiffness, n.stiffness),
            ("rotor_inertia", p.rotor_inertia, n.rotor_inertia),
            ("motor_damping", p.motor_damping, n.motor_damping),
            ("link_damping", p.link_damping, n.link_damping),
            ("back_emf_damping", p.back_emf_damping, n.back_emf_damping),
            ("input_gain", p.input_gain, n.input_gain),
            ("reduction", p.reduction, n.reduction),
        ] {
            if a != b {
                out.push((format!("joint {i} {name}"), a / b));
            }
        }
        assert_eq!(p.input_limit, n.input_limit);
    }
    let (rp, rn) = (plant.rigid(), nominal.rigid());
    assert_eq!(rp.nb(), rn.nb());
    for b in 0..rn.nb() {
        let (ip, inom) = (rp.inertia(b), rn.inertia(b));
        if ip.m != inom.m {
            out.push((format!("body {b} mass"), ip.m / inom.m));
        }
        if (ip.com() - inom.com()).norm() > 1e-15 {
            out.push((format!("body {b} centre of mass"), f64::NAN));
        }
        if (ip.i - inom.i).norm() > 1e-15 {
            out.push((format!("body {b} inertia about the joint"), ip.i[(0, 0)] / inom.i[(0, 0)]));
        }
    }
    out
}

#[test]
fn each_table2_scenario_perturbs_exactly_one_parameter() {
    for (stem, what, factor) in [
        ("rotflex_table2_stiffness", "joint 0 stiffness", 1.2),
        ("rotflex_table2_mass", "body 0 mass", 0.8),
        ("rotflex_table2_damping", "joint 0 link_damping", 1.15),
    ] {
        for suffix in ["", "_consistent"] {
            let path = repo().join(format!("scenarios/paper/{stem}{suffix}.toml"));
            let (_, sim) = load(&path);
            let diff = differences(&sim.plant, &sim.nominal);
            assert_eq!(diff.len(), 1, "{}: {diff:?}", path.display());
            assert_eq!(diff[0].0, what, "{}", path.display());
            assert!((diff[0].1 - factor).abs() < 1e-12, "{}: {diff:?}", path.display());
        }
    }
    // The mass row keeps Jarm, the inertia about the pivot: the pendulum's g(q) scales alone.
    let (_, sim) = load(&repo().join("scenarios/paper/rotflex_table2_mass.toml"));
    let jarm = |m: &FjmModel| {
        let mut d = nalgebra::DMatrix::zeros(1, 1);
        fjm::dynamics::crba(m.rigid(), &mut fjm::dynamics::Workspace::new(m.rigid()), &[0.7], &mut d);
        d[(0, 0)]
    };
    let (jp, jn) = (jarm(&sim.plant), jarm(&sim.nominal));
    assert!((jp - jn).abs() < 1e-15 && (jn - 0.00352).abs() < 1e-9, "Jarm {jp} vs {jn}");
}

#[test]
fn paper_exact_scenarios_use_the_paper_coordinates() {
    for path in paper_scenarios() {
        let (loaded, _) = load(&path);
        let Some(cfg) = rafsmc_config(&loaded) else { continue };
        let exact = !path.to_string_lossy().contains("consistent");
        let want = if exact { Coordinates::Paper } else { Coordinates::Fjm };
        assert_eq!(cfg.coordinates, want, "{}", path.display());
        if exact {
            let saturated = path.to_string_lossy().contains("saturated");
            assert_eq!(cfg.adaptation.freeze_when_saturated, saturated, "{}: freezing is fjm's, named only where used", path.display());
            assert!(!cfg.start_on_surface && !cfg.norm_c34 && cfg.adaptation.leakage == 0.0, "{}", path.display());
        }
    }
}
