//! The strict pre-pass over the raw XML (roxmltree), run before urdf-rs.
//!
//! urdf-rs accepts much that a dynamics model must not: any root element, NaN and infinite
//! numbers, vectors with stray tokens (`xyz="1 abc 2 3"` reads as `1 2 3`), a revolute joint
//! without `<limit>` (all zeros), and it reports a bad number without saying where. This pass
//! checks every numeric attribute urdf-rs reads, the required elements and attributes, and
//! records what urdf-rs defaults silently (a missing `<inertial>`, a missing `<limit>`), so
//! that the conversion can tell "absent" from "zero".
//!
//! This file holds the pass itself (document limits, locations, the tree walk, the facts it
//! records); `rules.rs` the numeric rules per element and the number reader, `geometry.rs`
//! `<collision>` and `<visual>`, `transmission.rs` `<transmission>`.

mod geometry;
mod rules;
mod transmission;

use roxmltree::{Document, Node, ParsingOptions};

use crate::error::UrdfError;
use geometry::{collision, material_color, visual};
use rules::{check_number, rules, singletons};
use transmission::transmission;

/// Facts about one top-level `<link>`, in document order.
#[derive(Debug)]
pub(crate) struct LinkFacts {
    pub(crate) has_inertial: bool,
    /// Its `<collision>` elements, in document order.
    pub(crate) collisions: Vec<crate::LinkCollision>,
    /// Its `<visual>` elements, in document order (materials not yet resolved by name).
    pub(crate) visuals: Vec<crate::LinkVisual>,
}

/// Facts about one top-level `<joint>`, in document order.
#[derive(Debug)]
pub(crate) struct JointFacts {
    pub(crate) has_limit: bool,
}

/// The drive data of one `<actuator>` (or of a transmission in the older format, where
/// `<mechanicalReduction>` sits directly in `<transmission>`).
#[derive(Debug, Default)]
pub(crate) struct ActuatorFacts {
    /// Drake `<drake:rotor_inertia value>`.
    pub(crate) rotor_inertia: Option<f64>,
    /// Drake `<drake:gear_ratio value>`.
    pub(crate) gear_ratio: Option<f64>,
    /// ROS `<mechanicalReduction>`.
    pub(crate) reduction: Option<f64>,
}

impl ActuatorFacts {
    pub(crate) fn is_empty(&self) -> bool {
        self.rotor_inertia.is_none() && self.gear_ratio.is_none() && self.reduction.is_none()
    }
}

/// One top-level `<transmission>` as written.
#[derive(Debug)]
pub(crate) struct TransmissionFacts {
    /// Name, or `#k (line n)` when unnamed.
    pub(crate) label: String,
    /// Joints it names (`<joint name="..">`).
    pub(crate) joints: Vec<String>,
    /// Drive data per actuator that carries any (the older format counts as one).
    pub(crate) actuators: Vec<ActuatorFacts>,
}

/// What the pre-pass learned.
#[derive(Debug)]
pub(crate) struct Facts {
    pub(crate) links: Vec<LinkFacts>,
    pub(crate) joints: Vec<JointFacts>,
    pub(crate) transmissions: Vec<TransmissionFacts>,
    /// Top-level `<material name>` colours, in document order.
    pub(crate) materials: Vec<(String, [f64; 4])>,
    pub(crate) warnings: Vec<String>,
}

fn options<'a>() -> ParsingOptions<'a> {
    ParsingOptions { allow_dtd: true, ..ParsingOptions::default() }
}

/// Parses `xml` as XML. A namespace prefix that is used but never declared (`drake:` in many
/// Drake files: Drake's parser is not namespace-aware) is declared on the root element and
/// reported as a warning; the returned text is what urdf-rs must read too.
pub(crate) fn normalise(xml: &str) -> Result<(String, Vec<String>), UrdfError> {
    let mut text = xml.strip_prefix('\u{feff}').unwrap_or(xml).to_string();
    let mut warnings = Vec::new();
    for _ in 0..32 {
        match Document::parse_with_options(&text, options()) {
            Ok(_) => return Ok((text, warnings)),
            Err(roxmltree::Error::UnknownNamespace(prefix, pos)) => {
                let Some(at) = root_name_end(&text) else {
                    return Err(not_xml(&roxmltree::Error::UnknownNamespace(prefix, pos)));
                };
                text.insert_str(at, &format!(" xmlns:{prefix}=\"urn:fjm:undeclared:{prefix}\""));
                warnings
                    .push(format!("namespace prefix `{prefix}:` is used (line {}) but never declared; accepted as undeclared", pos.row));
            }
            Err(e) => return Err(not_xml(&e)),
        }
    }
    Err(UrdfError::Xml { message: "not well-formed XML: too many undeclared namespace prefixes".into() })
}

fn not_xml(e: &roxmltree::Error) -> UrdfError {
    let msg = e.to_string();
    let pos = e.pos();
    let message = if msg.contains(&format!(" at {pos}")) {
        format!("not well-formed XML: {msg}")
    } else {
        format!("not well-formed XML: {msg} (at {pos})")
    };
    UrdfError::Xml { message }
}

/// Byte offset just after the root element's name in its start tag.
fn root_name_end(text: &str) -> Option<usize> {
    let mut i = 0;
    while let Some(off) = text[i..].find('<') {
        let j = i + off;
        let rest = &text[j..];
        if rest.starts_with("<?") {
            i = j + rest.find("?>")? + 2;
        } else if rest.starts_with("<!--") {
            i = j + rest.find("-->")? + 3;
        } else if rest.starts_with("<!") {
            // DOCTYPE, possibly with an internal subset `[...]`.
            let close = match (rest.find('['), rest.find('>')) {
                (Some(b), Some(g)) if b < g => rest.find("]>")? + 2,
                (_, Some(g)) => g + 1,
                _ => return None,
            };
            i = j + close;
        } else {
            let name_len = rest[1..].find(|c: char| c.is_whitespace() || c == '/' || c == '>')?;
            return Some(j + 1 + name_len);
        }
    }
    None
}

/// Deepest element nesting accepted. A URDF needs about 6 levels (robot, link, visual,
/// geometry, mesh); urdf-rs's XML layer recurses over the tree and would overflow the stack
/// on a maliciously deep document (an abort, not even a panic).
const MAX_DEPTH: usize = 64;

/// Parses the normalised text and rejects absurdly deep nesting.
pub(crate) fn document(text: &str) -> Result<Document<'_>, UrdfError> {
    let doc = Document::parse_with_options(text, options()).map_err(|e| not_xml(&e))?;
    // Ends of the open elements (document order: an element opens inside every element on
    // the stack whose range it starts in).
    let mut open: Vec<usize> = Vec::new();
    for n in doc.root().descendants().filter(|n| n.is_element()) {
        let r = n.range();
        while open.last().is_some_and(|&end| end <= r.start) {
            open.pop();
        }
        open.push(r.end);
        if open.len() > MAX_DEPTH {
            return Err(xml_err(format!("elements nested more than {MAX_DEPTH} deep (line {}); a URDF needs far fewer", line_of(&doc, n))));
        }
    }
    Ok(doc)
}

/// The text urdf-rs reads: the document without what does not enter the dynamics (visuals,
/// collisions and materials, where urdf-rs is stricter than urdfdom, e.g. it rejects an
/// empty `<texture/>`; joint `<dynamics>`, `<calibration>`, `<safety_controller>`).
/// Removing byte ranges keeps everything else as written.
pub(crate) fn for_urdf_rs(doc: &Document<'_>, text: &str) -> String {
    let mut cut: Vec<std::ops::Range<usize>> = Vec::new();
    for top in doc.root_element().children().filter(|c| c.is_element()) {
        let drop: &[&str] = match top.tag_name().name() {
            "material" => {
                cut.push(top.range());
                continue;
            }
            "link" => &["visual", "collision"],
            "joint" => &["dynamics", "calibration", "safety_controller"],
            _ => continue,
        };
        for c in top.children().filter(|c| c.is_element() && drop.contains(&c.tag_name().name())) {
            cut.push(c.range());
        }
    }
    cut.sort_by_key(|r| r.start);
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for r in cut {
        if r.start >= at {
            out.push_str(&text[at..r.start]);
            at = r.end;
        }
    }
    out.push_str(&text[at..]);
    out
}

/// "link `arm`" / "joint `elbow`" / "transmission `t1`" / "<material>".
fn top_label(top: Node<'_, '_>) -> String {
    let kind = top.tag_name().name();
    match top.attribute("name") {
        Some(n) => format!("{kind} `{n}`"),
        None => format!("<{kind}>"),
    }
}

fn line_of(doc: &Document<'_>, node: Node<'_, '_>) -> u32 {
    doc.text_pos_at(node.range().start).row
}

/// `link `arm` <inertial><mass value> (line 12)`.
fn location(doc: &Document<'_>, top: Node<'_, '_>, path: &[&str], attr: Option<&str>, node: Node<'_, '_>) -> String {
    let mut s = top_label(top);
    if !path.is_empty() {
        s.push(' ');
        for (k, p) in path.iter().enumerate() {
            s.push('<');
            s.push_str(p);
            if k + 1 == path.len() {
                if let Some(a) = attr {
                    s.push(' ');
                    s.push_str(a);
                }
            }
            s.push('>');
        }
    } else if let Some(a) = attr {
        s.push_str(&format!(" attribute `{a}`"));
    }
    s.push_str(&format!(" (line {})", line_of(doc, node)));
    s
}

fn xml_err(message: String) -> UrdfError {
    UrdfError::Xml { message }
}

fn require_attr<'a>(doc: &Document<'_>, top: Node<'_, '_>, path: &[&str], node: Node<'a, '_>, attr: &str) -> Result<&'a str, UrdfError> {
    node.attribute(attr).ok_or_else(|| xml_err(format!("{}: missing attribute `{attr}`", location(doc, top, path, None, node))))
}

fn children<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    node.children().filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// Checks the whole document and collects the facts urdf-rs hides.
pub(crate) fn prepass(doc: &Document<'_>) -> Result<Facts, UrdfError> {
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(xml_err(format!("the root element is <{}> (line {}), expected <robot>", root.tag_name().name(), line_of(doc, root))));
    }
    let mut facts = Facts { links: Vec::new(), joints: Vec::new(), transmissions: Vec::new(), materials: Vec::new(), warnings: Vec::new() };
    let version = root.attribute("version").unwrap_or("1.0").trim().to_string();
    let quat_supported = !matches!(version.as_str(), "1.0" | "1");
    if root.attribute("name").is_none_or(|n| n.trim().is_empty()) {
        facts.warnings.push("the <robot> element has no name".into());
    }
    let mut n_trans = 0usize;
    for top in root.children().filter(|c| c.is_element()) {
        match top.tag_name().name() {
            "link" => {
                require_attr(doc, top, &[], top, "name")?;
                check_tree(doc, top, top, &mut Vec::new(), false, quat_supported, &mut facts.warnings)?;
                let inertial = children(top, "inertial").next();
                if let Some(inertial) = inertial {
                    for (el, attrs) in [("mass", &["value"][..]), ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"][..])] {
                        let Some(e) = children(inertial, el).next() else {
                            return Err(xml_err(format!("{}: missing <{el}>", location(doc, top, &["inertial"], None, inertial))));
                        };
                        for a in attrs {
                            require_attr(doc, top, &["inertial", el], e, a)?;
                        }
                    }
                }
                let mut collisions = Vec::new();
                for c in children(top, "collision") {
                    if let Some(lc) = collision(doc, top, c, &mut facts.warnings)? {
                        collisions.push(lc);
                    }
                }
                let mut visuals = Vec::new();
                for v in children(top, "visual") {
                    if let Some(lv) = visual(doc, top, v, &mut facts.warnings) {
                        visuals.push(lv);
                    }
                }
                facts.links.push(LinkFacts { has_inertial: inertial.is_some(), collisions, visuals });
            }
            "material" => {
                if let (Some(name), Some(rgba)) = (top.attribute("name"), material_color(doc, top, top, &mut facts.warnings)) {
                    facts.materials.push((name.to_string(), rgba));
                }
            }
            "joint" => {
                require_attr(doc, top, &[], top, "name")?;
                let kind = require_attr(doc, top, &[], top, "type")?;
                const KINDS: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];
                if !KINDS.contains(&kind) {
                    return Err(xml_err(format!(
                        "{}: unknown joint type `{kind}` (expected revolute, continuous, prismatic or fixed)",
                        location(doc, top, &[], None, top)
                    )));
                }
                let fixed = kind == "fixed";
                check_tree(doc, top, top, &mut Vec::new(), fixed, quat_supported, &mut facts.warnings)?;
                for el in ["parent", "child"] {
                    let Some(e) = children(top, el).next() else {
                        return Err(xml_err(format!("{}: missing <{el} link=\"..\"/>", location(doc, top, &[], None, top))));
                    };
                    require_attr(doc, top, &[el], e, "link")?;
                }
                if let Some(axis) = children(top, "axis").next() {
                    require_attr(doc, top, &["axis"], axis, "xyz")?;
                }
                let limit = children(top, "limit").next();
                if let Some(limit) = limit {
                    require_attr(doc, top, &["limit"], limit, "velocity")?;
                }
                if !fixed {
                    if let Some(m) = children(top, "mimic").next() {
                        require_attr(doc, top, &["mimic"], m, "joint")?;
                    }
                }
                facts.joints.push(JointFacts { has_limit: limit.is_some() });
            }
            "transmission" => {
                n_trans += 1;
                facts.transmissions.push(transmission(doc, top, n_trans)?);
            }
            _ => {}
        }
    }
    Ok(facts)
}

/// Checks the numeric attributes and singleton elements below `top`, recursively.
fn check_tree<'a>(
    doc: &Document<'_>,
    top: Node<'_, '_>,
    node: Node<'a, '_>,
    path: &mut Vec<&'a str>,
    fixed_joint: bool,
    quat_supported: bool,
    warnings: &mut Vec<String>,
) -> Result<(), UrdfError> {
    let top_kind = top.tag_name().name();
    for &s in singletons(top_kind, path) {
        let mut it = children(node, s);
        if let (Some(_), Some(second)) = (it.next(), it.next()) {
            path.push(s);
            let loc = location(doc, top, path, None, second);
            path.pop();
            return Err(xml_err(format!("{loc}: <{s}> may appear only once")));
        }
    }
    for child in node.children().filter(|c| c.is_element()) {
        let name = child.tag_name().name();
        path.push(name);
        for &(attr, n, policy) in rules(top_kind, path, fixed_joint) {
            if let Some(v) = child.attribute(attr) {
                if attr == "quat_xyzw" && !quat_supported {
                    warnings.push(format!(
                        "{}: quat_xyzw needs <robot version=\"1.1\"> or later and is ignored",
                        location(doc, top, path, Some(attr), child)
                    ));
                    continue;
                }
                check_number(v, n, policy, || location(doc, top, path, Some(attr), child))?;
            }
        }
        if path.len() < 4 {
            check_tree(doc, top, child, path, fixed_joint, quat_supported, warnings)?;
        }
        path.pop();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_name_end_skips_prolog() {
        let t = "<?xml version=\"1.0\"?>\n<!-- <x> -->\n<!DOCTYPE robot>\n<robot name=\"a\"/>";
        let at = root_name_end(t).unwrap();
        assert_eq!(&t[..at].rsplit('<').next().unwrap(), &"robot");
    }
}
