//! The paper's single rotary flexible joint (eqs. 52–54, docs/math.md §4) against our general
//! plant (3)–(4).

mod common;

use common::{rotflex_rigid, G, H, JARM, M};
use fjm_dynamics::random::SplitMix64;
use fjm_plant::{parse_drive_file, DisturbanceInputs, DriveKind, FjmModel, InputKind, PlantWorkspace};

// Table 1 (and Quanser's default Ks).
const JEQ: f64 = 0.0023;
const BEQ: f64 = 0.07;
const BARM: f64 = 0.004;
const KS: f64 = 1.2485;
const KG: f64 = 70.0;
const KT: f64 = 0.00767;
const KM: f64 = 0.00767;
const RM: f64 = 2.4;
const ETA_G: f64 = 0.89;
const ETA_M: f64 = 0.84;

/// The drive in the style of docs/drive-file.md (lumped, voltage input, electrics).
const ROTFLEX_DRIVES: &str = r#"
# rotflex.drives.toml
[defaults]
kind = "lumped"
input = "voltage"
inertia = 0.0023            # Jeq
damping = 0.07              # Beq
link_damping = 0.004        # Barm
stiffness = 1.2485          # Ks
gear_ratio = 70             # Kg (an integer is accepted)
torque_constant = 0.00767   # Kt
back_emf_constant = 0.00767 # Km (= Kb)
resistance = 2.4            # Rm
motor_efficiency = 0.84
gear_efficiency = 0.89
"#;

fn rotflex() -> FjmModel {
    let rigid = rotflex_rigid();
    let drives = parse_drive_file(ROTFLEX_DRIVES, rigid.joint_names(), &[]).unwrap();
    FjmModel::new(rigid, drives).unwrap()
}

#[test]
fn drive_file_gives_quanser_k1_k2() {
    let p = rotflex();
    let d = &p.drives()[0];
    // (53): K1 = ηg Kg ηm Kt / Rm, K2 = ηg Kg² ηm Km Kt / Rm
    let k1 = ETA_G * KG * ETA_M * KT / RM;
    let k2 = ETA_G * KG * KG * ETA_M * KM * KT / RM;
    assert_eq!(d.kind, DriveKind::Lumped);
    assert_eq!(d.input, InputKind::Voltage);
    assert!((d.input_gain - k1).abs() < 1e-15 * k1);
    assert!((d.back_emf_damping - k2).abs() < 1e-15 * k2);
    assert_eq!(d.reduction, 1.0);
    assert_eq!(d.rotor_inertia, JEQ);
    assert_eq!(d.motor_damping, BEQ);
    assert_eq!(d.link_damping, BARM);
    assert_eq!(d.stiffness, KS);
    assert_eq!(d.gear_ratio, Some(KG));
    assert!(d.electrics.is_some());
    assert!((p.input_matrix_diag()[0] - k1 / JEQ).abs() < 1e-13);
}

#[test]
fn matches_paper_eq_54_without_link_damping_reaction() {
    let p = rotflex();
    let mut ws = PlantWorkspace::new(&p);
    let k1 = ETA_G * KG * ETA_M * KT / RM;
    let k2 = ETA_G * KG * KG * ETA_M * KM * KT / RM;
    let mgh = M * G * H;
    let mut rng = SplitMix64::new(54);
    let mut xdot = [0.0; 4];
    for _ in 0..20 {
        // Paper coordinates (55): [α, θm, α̇, θ̇m], α = q − θm.
        let (alpha, theta, alphad, thetad) = (rng.range(-1.0, 1.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0));
        let u = rng.range(-10.0, 10.0);
        // Ours (5): [q, θm, q̇, θ̇m].
        let x = [theta + alpha, theta, thetad + alphad, thetad];
        p.derivatives(&mut ws, 0.0, &x, &[u], &DisturbanceInputs::NONE, &mut xdot);

        // (52), second line, with q = θm + α:
        //   Jarm q̈ − m g h sin q + Barm q̇ = −Ks α
        // (52), first line minus second line:
        //   Jeq θ̈m + Beq θ̇m − Barm q̇ = τm + Ks α,  τm = K1 U − K2 θ̇m      (53)
        // The "− Barm q̇" (reaction of the link damping on the motor) is not in (3)–(4):
        // docs/math.md §4 drops it, so
        //   θ̈m = (−K2 − Beq)/Jeq θ̇m + Ks/Jeq α + K1/Jeq U
        // and with q̈ = (m g h sin q − Barm (θ̇m + α̇) − Ks α)/Jarm, α̈ = q̈ − θ̈m:
        //   α̈ = m g h sin(θm + α)/Jarm + ((K2 + Beq)/Jeq − Barm/Jarm) θ̇m − Barm/Jarm α̇
        //       − Ks (Jarm + Jeq)/(Jarm Jeq) α − K1/Jeq U
        // ((54) as printed has (K2 + Beq − Barm)/Jeq, +Barm/Jeq α̇ in θ̈m and
        //  −Barm (Jarm + Jeq)/(Jarm Jeq) α̇ in α̈: the same with the reaction term.)
        let thetadd = (-k2 - BEQ) / JEQ * thetad + KS / JEQ * alpha + k1 / JEQ * u;
        let alphadd = mgh * (theta + alpha).sin() / JARM + ((k2 + BEQ) / JEQ - BARM / JARM) * thetad
            - BARM / JARM * alphad
            - KS * (JARM + JEQ) / (JARM * JEQ) * alpha
            - k1 / JEQ * u;

        let ours = [xdot[0] - xdot[1], xdot[1], xdot[2] - xdot[3], xdot[3]];
        let paper = [alphad, thetad, alphadd, thetadd];
        for k in 0..4 {
            let tol = 1e-12 * paper[k].abs().max(1.0);
            assert!((ours[k] - paper[k]).abs() <= tol, "component {k}: ours {} vs (54) {} at x = {x:?}, u = {u}", ours[k], paper[k]);
        }
    }
}

#[test]
fn rotflex_gravity_is_an_inverted_pendulum() {
    // g(q) = −m g h sin q: at q = 0.5 and rest, with θm = q (no deflection) and U = 0,
    // q̈ = m g h sin q / Jarm.
    let p = rotflex();
    let mut ws = PlantWorkspace::new(&p);
    let mut xdot = [0.0; 4];
    p.drift(&mut ws, &[0.5, 0.5, 0.0, 0.0], &mut xdot);
    assert!((xdot[2] - M * G * H * 0.5f64.sin() / JARM).abs() < 1e-12);
    assert_eq!(xdot[3], 0.0);
}
