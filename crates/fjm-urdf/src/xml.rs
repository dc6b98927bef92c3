//! The strict pre-pass over the raw XML (roxmltree), run before urdf-rs.
//!
//! urdf-rs accepts much that a dynamics model must not: any root element, NaN and infinite
//! numbers, vectors with stray tokens (`xyz="1 abc 2 3"` reads as `1 2 3`), a revolute joint
//! without `<limit>` (all zeros), and it reports a bad number without saying where. This pass
//! checks every numeric attribute urdf-rs reads, the required elements and attributes, and
//! records what urdf-rs defaults silently (a missing `<inertial>`, a missing `<limit>`), so
//! that the conversion can tell "absent" from "zero".

use roxmltree::{Document, Node, ParsingOptions};

use crate::error::UrdfError;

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

/// How strictly a numeric attribute is checked.
#[derive(Clone, Copy, PartialEq)]
enum Policy {
    /// Must be finite (it enters the dynamics).
    Finite,
    /// Must not be NaN (limits: infinite means unlimited).
    NotNan,
    /// Must parse (urdf-rs reads it; it does not enter the dynamics).
    Parse,
}

type Rule = (&'static str, usize, Policy);

const ORIGIN: &[Rule] = &[("xyz", 3, Policy::Finite), ("rpy", 3, Policy::Finite), ("quat_xyzw", 4, Policy::Finite)];
const INERTIA: &[Rule] = &[
    ("ixx", 1, Policy::Finite),
    ("ixy", 1, Policy::Finite),
    ("ixz", 1, Policy::Finite),
    ("iyy", 1, Policy::Finite),
    ("iyz", 1, Policy::Finite),
    ("izz", 1, Policy::Finite),
];
const LIMIT: &[Rule] = &[
    ("lower", 1, Policy::NotNan),
    ("upper", 1, Policy::NotNan),
    ("effort", 1, Policy::NotNan),
    ("velocity", 1, Policy::NotNan),
    ("acceleration", 1, Policy::NotNan),
    ("deceleration", 1, Policy::NotNan),
    ("jerk", 1, Policy::NotNan),
];
const LIMIT_PARSE: &[Rule] = &[
    ("lower", 1, Policy::Parse),
    ("upper", 1, Policy::Parse),
    ("effort", 1, Policy::Parse),
    ("velocity", 1, Policy::Parse),
    ("acceleration", 1, Policy::Parse),
    ("deceleration", 1, Policy::Parse),
    ("jerk", 1, Policy::Parse),
];

/// The numeric attributes urdf-rs reads at `path` (element names below a top-level `top`).
/// Visuals, collisions, materials, `<dynamics>`, `<calibration>` and `<safety_controller>`
/// are not given to urdf-rs (see [`for_urdf_rs`]) and not checked.
fn rules(top: &str, path: &[&str], fixed_joint: bool) -> &'static [Rule] {
    match (top, path) {
        ("link", ["inertial", "origin"]) => ORIGIN,
        ("link", ["inertial", "mass"]) => &[("value", 1, Policy::Finite)],
        ("link", ["inertial", "inertia"]) => INERTIA,
        ("joint", ["origin"]) => ORIGIN,
        // A fixed joint's axis, limit and mimic are ignored, but urdf-rs still parses them.
        ("joint", ["axis"]) if fixed_joint => &[("xyz", 3, Policy::Parse)],
        ("joint", ["axis"]) => &[("xyz", 3, Policy::Finite)],
        ("joint", ["limit"]) if fixed_joint => LIMIT_PARSE,
        ("joint", ["limit"]) => LIMIT,
        ("joint", ["mimic"]) if fixed_joint => &[("multiplier", 1, Policy::Parse), ("offset", 1, Policy::Parse)],
        ("joint", ["mimic"]) => &[("multiplier", 1, Policy::Finite), ("offset", 1, Policy::Finite)],
        _ => &[],
    }
}

/// Elements that may appear at most once below a top-level element.
fn singletons(top: &str, path: &[&str]) -> &'static [&'static str] {
    match (top, path) {
        ("link", []) => &["inertial"],
        ("link", ["inertial"]) => &["origin", "mass", "inertia"],
        ("joint", []) => &["origin", "parent", "child", "axis", "limit", "mimic"],
        _ => &[],
    }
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

/// Parses a whitespace-separated list of exactly `n` numbers, as URDF writes them.
pub(crate) fn parse_numbers(text: &str, n: usize) -> Result<Vec<f64>, String> {
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let mut out = Vec::with_capacity(n);
    for t in &tokens {
        match t.parse::<f64>() {
            Ok(x) => out.push(x),
            Err(_) => {
                return Err(if n == 1 {
                    format!("expected a number, found `{text}`")
                } else {
                    format!("expected {n} numbers, found `{t}` in `{text}`")
                })
            }
        }
    }
    if out.len() != n {
        return Err(if n == 1 {
            format!("expected a number, found `{text}`")
        } else {
            format!("expected {n} numbers, found {} in `{text}`", out.len())
        });
    }
    Ok(out)
}

fn check_number(value: &str, n: usize, policy: Policy, where_: impl Fn() -> String) -> Result<Vec<f64>, UrdfError> {
    let v = parse_numbers(value, n).map_err(|m| xml_err(format!("{}: {m}", where_())))?;
    let bad = match policy {
        Policy::Finite => v.iter().any(|x| !x.is_finite()),
        Policy::NotNan => v.iter().any(|x| x.is_nan()),
        Policy::Parse => false,
    };
    if bad {
        return Err(UrdfError::NonFinite { element: where_(), value: value.trim().to_string() });
    }
    Ok(v)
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

/// Reads one `<collision>` of link `top` strictly: finite numbers, positive sizes, one
/// geometry. An unknown geometry kind is a warning (the link has no shape from it), never a
/// silent drop.
fn collision(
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
fn visual(doc: &Document<'_>, top: Node<'_, '_>, v: Node<'_, '_>, warnings: &mut Vec<String>) -> Option<crate::LinkVisual> {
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
fn material_color(doc: &Document<'_>, top: Node<'_, '_>, m: Node<'_, '_>, warnings: &mut Vec<String>) -> Option<[f64; 4]> {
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
fn placed_geometry(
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

/// Reads one `<transmission>`: the joints it names and its drive data (Drake and ROS tags).
fn transmission(doc: &Document<'_>, top: Node<'_, '_>, k: usize) -> Result<TransmissionFacts, UrdfError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_name_end_skips_prolog() {
        let t = "<?xml version=\"1.0\"?>\n<!-- <x> -->\n<!DOCTYPE robot>\n<robot name=\"a\"/>";
        let at = root_name_end(t).unwrap();
        assert_eq!(&t[..at].rsplit('<').next().unwrap(), &"robot");
    }

    #[test]
    fn parse_numbers_is_strict() {
        assert_eq!(parse_numbers(" 1 2\t3 ", 3).unwrap(), vec![1.0, 2.0, 3.0]);
        assert!(parse_numbers("1 abc 2 3", 3).is_err());
        assert!(parse_numbers("1 2", 3).is_err());
        assert!(parse_numbers("", 1).is_err());
    }
}
