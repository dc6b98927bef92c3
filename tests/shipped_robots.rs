//! The shipped robots as a user loads them (URDF + drive file): the rigid identities on each,
//! and the paper's rotary flexible joint against its closed form (54).

use std::path::PathBuf;

use fjm::dynamics::random::SplitMix64;
use fjm::dynamics::{aba, coriolis_matrix, crba, gravity, rnea, Workspace};
use fjm::plant::{DisturbanceInputs, FjmModel, PlantWorkspace};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// `robot` is a directory under robots/ (`panda`, `vendor/ur10`); its files are named after
/// the last component.
fn load(robot: &str) -> FjmModel {
    let stem = robot.rsplit('/').next().unwrap_or(robot);
    let urdf = repo(&format!("robots/{robot}/{stem}.urdf"));
    fjm::sim::load_plant(&urdf, &repo(&format!("robots/{robot}/{stem}.drives.toml")), Default::default()).unwrap().plant
}

fn robots() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(repo("robots"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir() && e.file_name() != "vendor")
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    // robots/vendor/<name>/: vendor URDFs with user-written drive files (one README for all).
    v.extend(
        std::fs::read_dir(repo("robots/vendor"))
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_dir())
            .map(|e| format!("vendor/{}", e.file_name().to_string_lossy())),
    );
    v.sort();
    v
}

#[test]
fn every_shipped_robot_loads_with_its_drives_and_satisfies_the_identities() {
    let names = robots();
    assert!(names.len() >= 4, "{names:?}");
    for name in names {
        let readme = if name.starts_with("vendor/") { repo("robots/vendor/README.md") } else { repo(&format!("robots/{name}/README.md")) };
        assert!(readme.exists(), "{name}: README.md with the sources is missing");
        let fjm = load(&name);
        let m = fjm.rigid();
        let n = m.nv();
        let (mut ws, md) = (Workspace::new(m), m.cast::<Dual64>());
        let mut wsd = Workspace::new(&md);
        let mut rng = SplitMix64::new(99);
        for _ in 0..5 {
            let (q, qd, qdd) = (rng.vector(n, -2.0, 2.0), rng.vector(n, -2.0, 2.0), rng.vector(n, -5.0, 5.0));
            let (mut tau, mut g, mut back) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let (mut d, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            rnea(m, &mut ws, &q, &qd, &qdd, &mut tau);
            crba(m, &mut ws, &q, &mut d);
            coriolis_matrix(m, &mut ws, &q, &qd, &mut c);
            gravity(m, &mut ws, &q, &mut g);
            let v = |x: &[f64]| DVector::from_column_slice(x);
            let want = &d * v(&qdd) + &c * v(&qd) + v(&g);
            assert!((v(&tau) - &want).norm() <= 1e-10 * (1.0 + want.norm()), "{name}: rnea ≠ D q̈ + C q̇ + g");
            aba(m, &mut ws, &q, &qd, &tau, &mut back);
            assert!((v(&back) - v(&qdd)).norm() <= 1e-9 * (1.0 + v(&qdd).norm()), "{name}: aba(rnea(q̈)) ≠ q̈");
            // Ḋ = C + Cᵀ by dual numbers along q̇.
            let qq: Vec<Dual64> = q.iter().zip(&qd).map(|(&a, &b)| Dual64::new(a, b)).collect();
            let mut dd = DMatrix::from_element(n, n, Dual64::from_re(0.0));
            crba(&md, &mut wsd, &qq, &mut dd);
            let ddot = dd.map(|x| x.eps);
            assert!((&ddot - (&c + c.transpose())).norm() <= 1e-10 * (1.0 + ddot.norm()), "{name}: Ḋ ≠ C + Cᵀ");
        }
    }
}

#[test]
fn rotflex_from_its_files_matches_the_papers_closed_form() {
    // Paper eq. (54) in α = q − θm coordinates, without the link-damping reaction that (52)
    // puts on the motor (docs/math.md §4); K1, K2 from (53) and Table 1.
    let p = load("rotflex");
    let (jarm, m, h, g0) = (0.00352, 0.1, 0.15, 9.81);
    let (jeq, beq, barm, ks) = (0.0023, 0.07, 0.004, 1.2485);
    let (kg, kt, km, rm, eg, em) = (70.0, 0.00767, 0.00767, 2.4, 0.89, 0.84);
    let k1 = eg * kg * em * kt / rm;
    let k2 = eg * kg * kg * em * km * kt / rm;
    let mut ws = PlantWorkspace::new(&p);
    let mut rng = SplitMix64::new(54);
    let mut xdot = [0.0; 4];
    for _ in 0..20 {
        let (alpha, theta, alphad, thetad, u) =
            (rng.range(-1.0, 1.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-10.0, 10.0));
        let x = [theta + alpha, theta, thetad + alphad, thetad];
        p.derivatives(&mut ws, 0.0, &x, &[u], &DisturbanceInputs::NONE, &mut xdot);
        let thetadd = (-k2 - beq) / jeq * thetad + ks / jeq * alpha + k1 / jeq * u;
        let alphadd = m * g0 * h * (theta + alpha).sin() / jarm + ((k2 + beq) / jeq - barm / jarm) * thetad
            - barm / jarm * alphad
            - ks * (jarm + jeq) / (jarm * jeq) * alpha
            - k1 / jeq * u;
        let ours = [xdot[0] - xdot[1], xdot[1], xdot[2] - xdot[3], xdot[3]];
        let paper = [alphad, thetad, alphadd, thetadd];
        for k in 0..4 {
            assert!((ours[k] - paper[k]).abs() <= 1e-12 * paper[k].abs().max(1.0), "component {k}: ours {} vs (54) {}", ours[k], paper[k]);
        }
    }
}
