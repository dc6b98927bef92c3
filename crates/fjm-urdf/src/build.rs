//! URDF text → [`Robot`]: the pre-pass over the XML ([`xml`](crate::xml)), urdf-rs for the
//! elements it reads, then the model builder, joint by joint, with the checks that name the
//! culprit.

use std::collections::HashMap;

use fjm_dynamics::spatial::rpy;
use fjm_dynamics::{DriveHint, JointLimits, JointSpec, JointType, LinkInertia, Model, ModelBuilder};
use nalgebra::{Matrix3, Vector3};

use crate::error::UrdfError;
use crate::options::{LoadOptions, MimicMode};
use crate::repair::repair_inertia;
use crate::robot::{JointInfo, JointKind, LinkCollision, LinkVisual, Mimic, Robot};
use crate::xml;

pub(crate) fn parse(xml: &str, options: LoadOptions<'_>) -> Result<Robot, UrdfError> {
    let fill = options.fill;
    let (text, mut warnings) = xml::normalise(xml)?;
    let doc = xml::document(&text)?;
    let facts = xml::prepass(&doc)?;
    warnings.extend(facts.warnings.iter().cloned());
    let u = urdf_rs::read_from_string(&xml::for_urdf_rs(&doc, &text))
        .map_err(|e| UrdfError::Xml { message: format!("urdf-rs cannot read the document: {}", e.to_string().replace('\n', " ")) })?;
    if u.links.len() != facts.links.len() || u.joints.len() != facts.joints.len() {
        return Err(UrdfError::Xml {
            message: format!(
                "urdf-rs read {} links and {} joints, the XML has {} and {}",
                u.links.len(),
                u.joints.len(),
                facts.links.len(),
                facts.joints.len()
            ),
        });
    }

    let collisions: Vec<LinkCollision> = facts.links.iter().flat_map(|lf| lf.collisions.iter().cloned()).collect();
    let mut visuals: Vec<LinkVisual> = facts.links.iter().flat_map(|lf| lf.visuals.iter().cloned()).collect();
    for m in visuals.iter_mut().filter_map(|v| v.material.as_mut()) {
        if m.rgba.is_none() {
            m.rgba = m.name.as_ref().and_then(|n| facts.materials.iter().find(|(k, _)| k == n)).map(|(_, c)| *c);
        }
    }
    let mut filled_inertia = Vec::new();
    let mut repaired_inertia = Vec::new();
    let mut b = ModelBuilder::new();
    for (l, lf) in u.links.iter().zip(&facts.links) {
        let inertia = if lf.has_inertial {
            let mut li = link_inertia(&l.inertial);
            if options.repair_inertia {
                if let Some(r) = repair_inertia(&l.name, &mut li) {
                    repaired_inertia.push(r);
                }
            }
            Some(li)
        } else {
            match fill.and_then(|f| f(&l.name, &lf.collisions)) {
                Some(i) => {
                    filled_inertia.push(l.name.clone());
                    Some(i)
                }
                None => None,
            }
        };
        b.add_link(&l.name, inertia)?;
    }
    for (j, jf) in u.joints.iter().zip(&facts.joints) {
        let spec = joint_spec(j, jf.has_limit, &mut warnings)?;
        b.add_joint(spec)?;
    }
    check_mimics(&u.joints, options.mimic, &mut b, &mut warnings)?;
    let model = b.build()?;
    warnings.extend(model.notes().iter().cloned());
    for l in &filled_inertia {
        warnings.push(format!("link `{l}` has no <inertial>: mass properties computed from its collision geometry"));
    }
    for r in &repaired_inertia {
        warnings.push(r.to_string());
    }

    let by_name: HashMap<&str, &urdf_rs::Joint> = u.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let joints = model.body_joint_names().iter().filter_map(|n| by_name.get(n.as_str())).map(|j| joint_info(j)).collect::<Vec<_>>();
    let mut drive_hints = drive_hints(&model, &by_name, &facts.transmissions, &mut warnings)?;
    for h in &mut drive_hints {
        let has_limit = u.joints.iter().zip(&facts.joints).find(|(j, _)| j.name == h.joint).is_some_and(|(_, jf)| jf.has_limit);
        if let (true, Some(j)) = (has_limit, by_name.get(h.joint.as_str())) {
            let e = j.limit.effort;
            h.effort = (e.is_finite() && e > 0.0).then_some(e);
        }
    }
    Ok(Robot { name: u.name, model, joints, drive_hints, warnings, source: None, collisions, visuals, filled_inertia, repaired_inertia })
}

/// `<inertial>` to the builder's form: inertia rotated from the `<origin rpy>` frame to the
/// link frame, `I_link = R I_origin Rᵀ`, centre of mass at `<origin xyz>`.
fn link_inertia(inertial: &urdf_rs::Inertial) -> LinkInertia {
    let o = &inertial.origin;
    let r = rpy(o.rpy[0], o.rpy[1], o.rpy[2]);
    let i = &inertial.inertia;
    let i_origin = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    LinkInertia { mass: inertial.mass.value, com: Vector3::from(o.xyz.0), inertia: r * i_origin * r.transpose() }
}

fn kind_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

fn joint_spec(j: &urdf_rs::Joint, has_limit: bool, warnings: &mut Vec<String>) -> Result<JointSpec, UrdfError> {
    let (kind, limited) = match j.joint_type {
        urdf_rs::JointType::Revolute => (JointType::Revolute, true),
        urdf_rs::JointType::Continuous => (JointType::Revolute, false),
        urdf_rs::JointType::Prismatic => (JointType::Prismatic, true),
        urdf_rs::JointType::Fixed => (JointType::Fixed, false),
        ref other => return Err(UrdfError::UnsupportedJoint { joint: j.name.clone(), kind: kind_name(other).to_string() }),
    };
    let limits = if !limited {
        None
    } else if !has_limit {
        warnings.push(format!(
            "joint `{}` is {} but has no <limit> (URDF requires one); treated as unlimited",
            j.name,
            kind_name(&j.joint_type)
        ));
        None
    } else {
        let l = &j.limit;
        if l.lower > l.upper {
            return Err(UrdfError::InvalidLimit {
                joint: j.name.clone(),
                reason: format!("lower must be ≤ upper, got lower = {}, upper = {}", l.lower, l.upper),
            });
        }
        for (what, v) in [("effort", l.effort), ("velocity", l.velocity)] {
            if v < 0.0 {
                return Err(UrdfError::InvalidLimit { joint: j.name.clone(), reason: format!("{what} must be ≥ 0, got {v}") });
            }
        }
        if l.lower == l.upper {
            warnings.push(format!(
                "joint `{}` <limit> has lower = upper = {} (lower/upper missing?): an empty range; the dynamics ignores it",
                j.name, l.lower
            ));
        }
        Some(JointLimits { lower: l.lower, upper: l.upper, velocity: l.velocity, effort: l.effort })
    };
    let axis = Vector3::from(j.axis.xyz.0);
    let norm = axis.norm();
    if kind != JointType::Fixed && norm > 1e-12 && (norm - 1.0).abs() > 1e-6 {
        warnings.push(format!(
            "joint `{}` <axis xyz=\"{} {} {}\"> is not a unit vector (length {norm}); normalised",
            j.name, axis[0], axis[1], axis[2]
        ));
    }
    let o = &j.origin;
    Ok(JointSpec {
        name: j.name.clone(),
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin_rotation: rpy(o.rpy[0], o.rpy[1], o.rpy[2]),
        origin_position: Vector3::from(o.xyz.0),
        axis,
        limits,
    })
}

/// The relation must name an existing movable joint other than itself; then it is given to
/// the builder ([`MimicMode::Follow`]) or only reported ([`MimicMode::Independent`]).
fn check_mimics(joints: &[urdf_rs::Joint], mode: MimicMode, b: &mut ModelBuilder, warnings: &mut Vec<String>) -> Result<(), UrdfError> {
    let by_name: HashMap<&str, &urdf_rs::Joint> = joints.iter().map(|j| (j.name.as_str(), j)).collect();
    for j in joints {
        let Some(m) = &j.mimic else { continue };
        if j.joint_type == urdf_rs::JointType::Fixed {
            continue;
        }
        let bad = |reason: &str| UrdfError::BadMimic { joint: j.name.clone(), mimicked: m.joint.clone(), reason: reason.into() };
        match by_name.get(m.joint.as_str()) {
            None => return Err(UrdfError::UnknownMimicJoint { joint: j.name.clone(), mimicked: m.joint.clone() }),
            Some(t) if t.name == j.name => return Err(bad("a joint cannot mimic itself")),
            Some(t) if t.joint_type == urdf_rs::JointType::Fixed => return Err(bad("the mimicked joint is fixed")),
            Some(_) if mode == MimicMode::Follow => {
                b.add_mimic(&j.name, &m.joint, m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0))?;
            }
            Some(_) => warnings.push(format!(
                "joint `{}` mimics `{}` (multiplier {}, offset {}): loaded as an independent degree of freedom, \
                 the constraint is not enforced",
                j.name,
                m.joint,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0)
            )),
        }
    }
    Ok(())
}

fn joint_info(j: &urdf_rs::Joint) -> JointInfo {
    let kind = match j.joint_type {
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        _ => JointKind::Revolute,
    };
    let axis = Vector3::from(j.axis.xyz.0);
    JointInfo {
        name: j.name.clone(),
        kind,
        parent_link: j.parent.link.clone(),
        child_link: j.child.link.clone(),
        axis: axis / axis.norm(),
        mimic: j.mimic.as_ref().map(|m| Mimic {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        }),
    }
}

/// Assigns the transmissions' drive data to the movable joints.
fn drive_hints(
    model: &Model<f64>,
    joints: &HashMap<&str, &urdf_rs::Joint>,
    transmissions: &[xml::TransmissionFacts],
    warnings: &mut Vec<String>,
) -> Result<Vec<DriveHint>, UrdfError> {
    let mut hints: Vec<DriveHint> =
        model.joint_names().iter().map(|n| DriveHint { joint: n.clone(), rotor_inertia: None, gear_ratio: None, effort: None }).collect();
    for t in transmissions {
        let err = |reason: String| UrdfError::Transmission { transmission: t.label.clone(), reason };
        let a = match t.actuators.as_slice() {
            [] => continue,
            [one] => one,
            many => {
                warnings.push(format!(
                    "transmission `{}` has {} actuators with drive data (a coupled transmission); ignored",
                    t.label,
                    many.len()
                ));
                continue;
            }
        };
        if let Some(ri) = a.rotor_inertia {
            if ri < 0.0 {
                return Err(err(format!("drake:rotor_inertia must be ≥ 0, got {ri}")));
            }
        }
        for (what, v) in [("drake:gear_ratio", a.gear_ratio), ("mechanicalReduction", a.reduction)] {
            if v == Some(0.0) {
                return Err(err(format!("{what} must not be 0")));
            }
        }
        let ratio = match (a.gear_ratio, a.reduction) {
            (Some(g), Some(r)) if g != r => {
                return Err(err(format!("drake:gear_ratio = {g} and mechanicalReduction = {r} disagree")));
            }
            (g, r) => g.or(r),
        };
        let joint = match t.joints.as_slice() {
            [] => {
                warnings.push(format!("transmission `{}` names no joint; its drive data is ignored", t.label));
                continue;
            }
            [one] => one,
            many => {
                warnings.push(format!(
                    "transmission `{}` couples {} joints ({}); its drive data is ignored",
                    t.label,
                    many.len(),
                    many.join(", ")
                ));
                continue;
            }
        };
        let Some(i) = model.joint_index(joint) else {
            if let Some(c) = model.body_index(joint).zip(model.coupling()) {
                let leader = &model.joint_names()[c.1.dof_of_body(c.0)];
                warnings.push(format!(
                    "transmission `{}` drives mimic joint `{joint}`, which follows `{leader}` and has no drive of its own; ignored",
                    t.label
                ));
                continue;
            }
            if joints.contains_key(joint.as_str()) {
                warnings.push(format!("transmission `{}` drives fixed joint `{joint}`; ignored", t.label));
                continue;
            }
            // Vendor files carry transmissions of joints cut away (the Talos arm): drive data
            // is optional, so this is a warning, not an error.
            warnings.push(format!("transmission `{}` names joint `{joint}`, which does not exist; ignored", t.label));
            continue;
        };
        let h = &mut hints[i];
        for (what, slot, new) in [("rotor inertia", &mut h.rotor_inertia, a.rotor_inertia), ("gear ratio", &mut h.gear_ratio, ratio)] {
            if let Some(v) = new {
                match *slot {
                    Some(old) if old != v => {
                        return Err(err(format!("joint `{joint}` already has {what} {old} from another transmission, got {v}")));
                    }
                    _ => *slot = Some(v),
                }
            }
        }
    }
    Ok(hints)
}
