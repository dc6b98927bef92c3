//! `<collision>` and `<visual>` elements, read strictly: origin, one geometry with positive
//! sizes, material colours.

use roxmltree::{Document, Node};

use super::rules::{check_number, parse_numbers, Policy};
use super::{children, line_of, location, require_attr, xml_err};
use crate::error::UrdfError;

/// Reads one `<collision>` of link `top` strictly: finite numbers, positive sizes, one
/// geometry. An unknown geometry kind is a warning (the link has no shape from it), never a
/// silent drop.
pub(super) fn collision(
    doc: &Document<'_>,
    top: Node<'_, '_>,
    c: Node<'_, '_>,
    warnings: &mut Vec<String>,
) -> Result<Option<crate::LinkCollision>, UrdfError> {
    let link = top.attribute("name").unwrap_or_default().to_string();
    Ok(placed_geometry(doc, top, c, "collision", warnings)?.map(|(xyz, rpy, geometry)| crate::LinkCollision {
        link,
        name: c.attribute("name").map(str::to_string),
        xyz,
        rpy,
        geometry,
    }))
}

/// Reads one `<visual>` of link `top` with the checks of a `<collision>`; since a visual
/// never enters the dynamics or the collision checks, a bad one is a warning (the link is
/// drawn without it), not an error. The material's colour is its inline `<color rgba>`;
/// a colour given only by name is resolved later against the top-level materials.
pub(super) fn visual(doc: &Document<'_>, top: Node<'_, '_>, v: Node<'_, '_>, warnings: &mut Vec<String>) -> Option<crate::LinkVisual> {
    let link = top.attribute("name").unwrap_or_default().to_string();
    let (xyz, rpy, geometry) = match placed_geometry(doc, top, v, "visual", warnings) {
        Ok(Some(g)) => g,
        Ok(None) => return None,
        Err(e) => {
            warnings.push(format!("{e}; link `{link}` is drawn without this <visual>"));
            return None;
        }
    };
    let material = children(v, "material").next().map(|m| crate::VisualMaterial {
        name: m.attribute("name").map(str::to_string),
        rgba: material_color(doc, top, m, warnings),
        texture: children(m, "texture").next().and_then(|t| t.attribute("filename")).map(str::to_string),
    });
    Some(crate::LinkVisual { link, name: v.attribute("name").map(str::to_string), xyz, rpy, geometry, material })
}

/// The `<color rgba>` of a `<material>` (four numbers in [0, 1]); a bad one is a warning.
pub(super) fn material_color(doc: &Document<'_>, top: Node<'_, '_>, m: Node<'_, '_>, warnings: &mut Vec<String>) -> Option<[f64; 4]> {
    let c = children(m, "color").next()?;
    let text = c.attribute("rgba")?;
    let where_ = || {
        if top == m {
            format!("<material name=\"{}\"> <color> attribute `rgba` (line {})", m.attribute("name").unwrap_or(""), line_of(doc, c))
        } else {
            location(doc, top, &["visual", "material", "color"], Some("rgba"), c)
        }
    };
    match parse_numbers(text, 4) {
        Ok(v) if v.iter().all(|x| (0.0..=1.0).contains(x)) => Some([v[0], v[1], v[2], v[3]]),
        Ok(_) => {
            warnings.push(format!("{}: each component must be in [0, 1], got `{text}`; colour ignored", where_()));
            None
        }
        Err(e) => {
            warnings.push(format!("{}: {e}; colour ignored", where_()));
            None
        }
    }
}

/// The `<origin>` and `<geometry>` of a `<collision>` or `<visual>` element (`el`), strictly:
/// finite numbers, positive sizes, one geometry. `Ok(None)` (and a warning) for an unknown
/// geometry kind.
#[allow(clippy::type_complexity)] // (xyz, rpy, geometry), read once by two callers
pub(super) fn placed_geometry(
    doc: &Document<'_>,
    top: Node<'_, '_>,
    c: Node<'_, '_>,
    el: &'static str,
    warnings: &mut Vec<String>,
) -> Result<Option<([f64; 3], [f64; 3], crate::CollisionGeometry)>, UrdfError> {
    use crate::CollisionGeometry;
    let link = top.attribute("name").unwrap_or_default().to_string();
    let num = |path: &[&str], node: Node<'_, '_>, attr: &str, n: usize| -> Result<Vec<f64>, UrdfError> {
        let v = require_attr(doc, top, path, node, attr)?;
        check_number(v, n, Policy::Finite, || location(doc, top, path, Some(attr), node))
    };
    let positive = |path: &[&str], node: Node<'_, '_>, attr: &str, v: &[f64]| -> Result<(), UrdfError> {
        if v.iter().any(|x| *x <= 0.0) {
            return Err(xml_err(format!(
                "{}: must be > 0, got `{}`",
                location(doc, top, path, Some(attr), node),
                node.attribute(attr).unwrap_or("")
            )));
        }
        Ok(())
    };
    let mut it = children(c, "origin");
    let origin = it.next();
    if let Some(second) = it.next() {
        return Err(xml_err(format!("{}: <origin> may appear only once", location(doc, top, &[el, "origin"], None, second))));
    }
    let (mut xyz, mut rpy) = ([0.0; 3], [0.0; 3]);
    if let Some(o) = origin {
        for (attr, out) in [("xyz", &mut xyz), ("rpy", &mut rpy)] {
            if o.attribute(attr).is_some() {
                out.copy_from_slice(&num(&[el, "origin"], o, attr, 3)?);
            }
        }
    }
    let geoms: Vec<Node<'_, '_>> = children(c, "geometry").collect();
    let g = match geoms.as_slice() {
        [g] => *g,
        [] => return Err(xml_err(format!("{}: missing <geometry>", location(doc, top, &[el], None, c)))),
        [_, second, ..] => {
            return Err(xml_err(format!("{}: <geometry> may appear only once", location(doc, top, &[el, "geometry"], None, *second))))
        }
    };
    let shapes: Vec<Node<'_, '_>> = g.children().filter(|n| n.is_element()).collect();
    let s = match shapes.as_slice() {
        [s] => *s,
        [] => return Err(xml_err(format!("{}: empty <geometry>", location(doc, top, &[el, "geometry"], None, g)))),
        [_, second, ..] => {
            return Err(xml_err(format!("{}: more than one shape in <geometry>", location(doc, top, &[el, "geometry"], None, *second))))
        }
    };
    let kind = s.tag_name().name();
    let path = [el, "geometry", kind];
    let geometry = match kind {
        "box" => {
            let size = num(&path, s, "size", 3)?;
            positive(&path, s, "size", &size)?;
            CollisionGeometry::Box { size: [size[0], size[1], size[2]] }
        }
        "cylinder" => {
            let radius = num(&path, s, "radius", 1)?;
            positive(&path, s, "radius", &radius)?;
            let length = num(&path, s, "length", 1)?;
            positive(&path, s, "length", &length)?;
            CollisionGeometry::Cylinder { radius: radius[0], length: length[0] }
        }
        "sphere" => {
            let radius = num(&path, s, "radius", 1)?;
            positive(&path, s, "radius", &radius)?;
            CollisionGeometry::Sphere { radius: radius[0] }
        }
        "mesh" => {
            let filename = require_attr(doc, top, &path, s, "filename")?.trim().to_string();
            let scale = if s.attribute("scale").is_some() {
                let v = num(&path, s, "scale", 3)?;
                if v.contains(&0.0) {
                    return Err(xml_err(format!("{}: must not be 0", location(doc, top, &path, Some("scale"), s))));
                }
                [v[0], v[1], v[2]]
            } else {
                [1.0; 3]
            };
            CollisionGeometry::Mesh { filename, scale }
        }
        other => {
            warnings.push(format!(
                "{}: unknown geometry <{other}>; link `{link}` has no {el} shape from it",
                location(doc, top, &[el, "geometry"], None, s)
            ));
            return Ok(None);
        }
    };
    Ok(Some((xyz, rpy, geometry)))
}
