//! `<transmission>` elements: the joints each names and its drive data (Drake and ROS tags).

use roxmltree::{Document, Node};

use super::rules::{check_number, Policy};
use super::{children, line_of, location, require_attr, xml_err, ActuatorFacts, TransmissionFacts};
use crate::error::UrdfError;

/// Reads one `<transmission>`: the joints it names and its drive data (Drake and ROS tags).
pub(super) fn transmission(doc: &Document<'_>, top: Node<'_, '_>, k: usize) -> Result<TransmissionFacts, UrdfError> {
    let label = match top.attribute("name") {
        Some(n) => n.to_string(),
        None => format!("#{k} (line {})", line_of(doc, top)),
    };
    let mut joints = Vec::new();
    for j in children(top, "joint") {
        joints.push(require_attr(doc, top, &["joint"], j, "name")?.to_string());
    }
    let read = |path: &[&str], node: Node<'_, '_>, attr: Option<&str>, slot: &mut Option<f64>| -> Result<(), UrdfError> {
        let value = match attr {
            Some(a) => require_attr(doc, top, path, node, a)?,
            None => node.text().unwrap_or(""),
        };
        let v = check_number(value, 1, Policy::Finite, || location(doc, top, path, attr, node))?[0];
        if slot.is_some() {
            return Err(xml_err(format!("{}: given twice", location(doc, top, path, None, node))));
        }
        *slot = Some(v);
        Ok(())
    };
    let mut actuators = Vec::new();
    let mut legacy = ActuatorFacts::default();
    for el in top.children().filter(|c| c.is_element()) {
        match el.tag_name().name() {
            "actuator" => {
                let mut a = ActuatorFacts::default();
                for c in el.children().filter(|c| c.is_element()) {
                    match c.tag_name().name() {
                        "rotor_inertia" => read(&["actuator", "drake:rotor_inertia"], c, Some("value"), &mut a.rotor_inertia)?,
                        "gear_ratio" => read(&["actuator", "drake:gear_ratio"], c, Some("value"), &mut a.gear_ratio)?,
                        "mechanicalReduction" => read(&["actuator", "mechanicalReduction"], c, None, &mut a.reduction)?,
                        _ => {}
                    }
                }
                if !a.is_empty() {
                    actuators.push(a);
                }
            }
            "mechanicalReduction" => read(&["mechanicalReduction"], el, None, &mut legacy.reduction)?,
            _ => {}
        }
    }
    if !legacy.is_empty() {
        actuators.push(legacy);
    }
    Ok(TransmissionFacts { label, joints, actuators })
}
