//! Variant URDFs: the user's URDF text with swept dimensions and masses written into it in
//! place. Only attribute values are replaced; comments, layout and line numbers stay, so the
//! loader's messages about a variant point at the same lines as in the user's file.
//!
//! Which origin gives which dimension follows `robot::model`: a1 = joint_b x, d1 = joint_b z,
//! a2 = joint_d x, a3 = joint_level x, a4 = joint_g x, a5 = nozzle joint x, y5P = nozzle
//! joint z; the track gauge is the y distance of the two tracks' fixed joints.

use std::collections::BTreeMap;
use std::ops::Range;

use roxmltree::{Document, Node};

use super::keys::{ArmDimension, UrdfKey};
use crate::robot::model::{NOZZLE_LINK, TRACK_LINKS};

/// How close a drawn length must be to a joint offset to count as spanning it (m).
const SAME_LENGTH: f64 = 1e-6;

/// The URDF text with `changes` applied. Arm dimensions go first (stretching a link uses its
/// current mass), masses last. An error names a URDF whose structure the edit cannot handle
/// (a missing element or attribute); values are not judged here — the loader does that.
pub fn write_variant(text: &str, changes: &[(&UrdfKey, f64)]) -> Result<String, String> {
    let doc = Document::parse(text).map_err(|e| format!("not well-formed XML: {e}"))?;
    let mut edits = Edits::default();
    let rank = |k: &UrdfKey| match k {
        UrdfKey::Arm(_) => 0,
        UrdfKey::TrackGauge => 1,
        UrdfKey::Mass(_) => 2,
    };
    let mut ordered: Vec<&(&UrdfKey, f64)> = changes.iter().collect();
    ordered.sort_by_key(|(k, _)| rank(k));
    for &&(key, value) in &ordered {
        match key {
            UrdfKey::Arm(d) => set_arm(&doc, &mut edits, *d, value)?,
            UrdfKey::TrackGauge => set_gauge(&doc, &mut edits, value)?,
            UrdfKey::Mass(link) => set_mass(&doc, &mut edits, link, value)?,
        }
    }
    Ok(edits.render(text))
}

/// New values of attributes, by the byte range of the old value.
#[derive(Default)]
struct Edits {
    values: BTreeMap<usize, (Range<usize>, Vec<f64>)>,
}

impl Edits {
    /// The attribute's numbers as edited so far.
    fn numbers(&self, node: Node, attr: &str) -> Result<Vec<f64>, String> {
        let a = node
            .attribute_node(attr)
            .ok_or_else(|| format!("{} has no {attr} attribute", describe(node)))?;
        if let Some((_, v)) = self.values.get(&a.range_value().start) {
            return Ok(v.clone());
        }
        a.value()
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("{} {attr}=\"{}\" is not numbers", describe(node), a.value()))
    }

    /// The attribute's numbers, which must be `n` of them.
    fn vector(&self, node: Node, attr: &str, n: usize) -> Result<Vec<f64>, String> {
        let v = self.numbers(node, attr)?;
        if v.len() != n {
            return Err(format!("{} {attr} needs {n} numbers", describe(node)));
        }
        Ok(v)
    }

    fn set(&mut self, node: Node, attr: &str, value: Vec<f64>) {
        let range = node
            .attribute_node(attr)
            .expect("read before it is set")
            .range_value();
        self.values.insert(range.start, (range, value));
    }

    fn render(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len());
        let mut at = 0;
        for (range, value) in self.values.values() {
            out.push_str(&text[at..range.start]);
            let words: Vec<String> = value.iter().map(|v| v.to_string()).collect();
            out.push_str(&words.join(" "));
            at = range.end;
        }
        out.push_str(&text[at..]);
        out
    }
}

fn describe(node: Node) -> String {
    let mut at = node;
    loop {
        if let Some(name) = at.attribute("name") {
            return format!(
                "<{}> of {} '{name}'",
                node.tag_name().name(),
                at.tag_name().name()
            );
        }
        match at.parent_element() {
            Some(p) => at = p,
            None => return format!("<{}>", node.tag_name().name()),
        }
    }
}

fn robot<'a, 'i>(doc: &'a Document<'i>) -> Vec<Node<'a, 'i>> {
    doc.root_element()
        .children()
        .filter(|n| n.is_element())
        .collect()
}

fn named<'a, 'i>(doc: &'a Document<'i>, tag: &str, name: &str) -> Result<Node<'a, 'i>, String> {
    robot(doc)
        .into_iter()
        .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
        .ok_or_else(|| format!("the URDF has no {tag} '{name}'"))
}

fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|n| n.has_tag_name(tag))
}

fn origin_of<'a, 'i>(node: Node<'a, 'i>) -> Result<Node<'a, 'i>, String> {
    child(node, "origin").ok_or_else(|| format!("{} has no <origin>", describe(node)))
}

/// The joint whose child is `link`.
fn parent_joint<'a, 'i>(doc: &'a Document<'i>, link: &str) -> Result<Node<'a, 'i>, String> {
    robot(doc)
        .into_iter()
        .find(|n| {
            n.has_tag_name("joint")
                && child(*n, "child").and_then(|c| c.attribute("link")) == Some(link)
        })
        .ok_or_else(|| format!("no joint holds the link '{link}'"))
}

fn link_of_joint(joint: Node, end: &str) -> Result<String, String> {
    child(joint, end)
        .and_then(|c| c.attribute("link"))
        .map(str::to_string)
        .ok_or_else(|| format!("{} has no <{end} link=…>", describe(joint)))
}

fn set_arm(doc: &Document, edits: &mut Edits, d: ArmDimension, value: f64) -> Result<(), String> {
    use ArmDimension::*;
    let joint = match d {
        A1 | D1 => named(doc, "joint", "joint_b")?,
        A2 => named(doc, "joint", "joint_d")?,
        A3 => named(doc, "joint", "joint_level")?,
        A4 => named(doc, "joint", "joint_g")?,
        A5 | Y5p => parent_joint(doc, NOZZLE_LINK)?,
    };
    let component = if matches!(d, D1 | Y5p) { 2 } else { 0 };
    let origin = origin_of(joint)?;
    let mut xyz = edits.vector(origin, "xyz", 3)?;
    let old = xyz[component];
    xyz[component] = value;
    edits.set(origin, "xyz", xyz);
    if component == 0 && value > 0.0 {
        let link = link_of_joint(joint, "parent")?;
        stretch(doc, edits, &link, old, value)?;
    }
    Ok(())
}

/// A link drawn as a beam from its joint to the next one — a box of length `old` centred at
/// x = old/2 — is redrawn to the new length. Its mass stays; its centre of mass moves to the
/// middle and its moments about y and z follow the box formula m (L² + h²) / 12.
fn stretch(
    doc: &Document,
    edits: &mut Edits,
    link: &str,
    old: f64,
    new: f64,
) -> Result<(), String> {
    let link = named(doc, "link", link)?;
    let mut stretched = false;
    for shape in link
        .children()
        .filter(|n| n.has_tag_name("visual") || n.has_tag_name("collision"))
    {
        let Some(size_node) = child(shape, "geometry").and_then(|g| child(g, "box")) else {
            continue;
        };
        let Some(origin) = child(shape, "origin") else {
            continue;
        };
        let mut size = edits.vector(size_node, "size", 3)?;
        let mut xyz = edits.vector(origin, "xyz", 3)?;
        let level =
            origin.attribute("rpy").is_none() || edits.vector(origin, "rpy", 3)? == [0.0; 3];
        if level && (size[0] - old).abs() < SAME_LENGTH && (xyz[0] - old / 2.0).abs() < SAME_LENGTH
        {
            size[0] = new;
            xyz[0] = new / 2.0;
            edits.set(size_node, "size", size);
            edits.set(origin, "xyz", xyz);
            stretched = true;
        }
    }
    let Some(inertial) = child(link, "inertial") else {
        return Ok(());
    };
    let Some(origin) = child(inertial, "origin") else {
        return Ok(());
    };
    let mut com = edits.vector(origin, "xyz", 3)?;
    if !stretched || (com[0] - old / 2.0).abs() > SAME_LENGTH {
        return Ok(());
    }
    com[0] = new / 2.0;
    edits.set(origin, "xyz", com);
    let mass_node =
        child(inertial, "mass").ok_or_else(|| format!("{} has no <mass>", describe(inertial)))?;
    let mass = edits.vector(mass_node, "value", 1)?[0];
    let inertia = child(inertial, "inertia")
        .ok_or_else(|| format!("{} has no <inertia>", describe(inertial)))?;
    for attr in ["iyy", "izz"] {
        let i = edits.vector(inertia, attr, 1)?[0];
        edits.set(
            inertia,
            attr,
            vec![i + mass * (new * new - old * old) / 12.0],
        );
    }
    Ok(())
}

/// Moves both tracks sideways, symmetrically about their middle. Needs each track on a
/// fixed joint straight from the root link without rotation, so that the joint's y is the
/// track's y in the chassis frame.
fn set_gauge(doc: &Document, edits: &mut Edits, gauge: f64) -> Result<(), String> {
    let mut joints = Vec::new();
    for track in TRACK_LINKS {
        let joint = parent_joint(doc, track)?;
        let parent = link_of_joint(joint, "parent")?;
        if parent_joint(doc, &parent).is_ok() || joint.attribute("type") != Some("fixed") {
            return Err(format!(
                "chassis.track_gauge: {} must be a fixed joint on the root link",
                describe(joint)
            ));
        }
        let origin = origin_of(joint)?;
        if origin.attribute("rpy").is_some() && edits.vector(origin, "rpy", 3)? != [0.0; 3] {
            return Err(format!(
                "chassis.track_gauge: {} must have rpy 0 0 0",
                describe(origin)
            ));
        }
        joints.push((origin, edits.vector(origin, "xyz", 3)?));
    }
    let middle = (joints[0].1[1] + joints[1].1[1]) / 2.0;
    for (origin, mut xyz) in joints {
        let side = if xyz[1] >= middle { 1.0 } else { -1.0 };
        xyz[1] = middle + side * gauge / 2.0;
        edits.set(origin, "xyz", xyz);
    }
    Ok(())
}

/// Sets a link's mass and scales its inertia with it (same shape, denser material).
fn set_mass(doc: &Document, edits: &mut Edits, link: &str, mass: f64) -> Result<(), String> {
    let node = named(doc, "link", link).map_err(|e| format!("mass.{link}: {e}"))?;
    let inertial = child(node, "inertial")
        .ok_or_else(|| format!("mass.{link}: {} has no <inertial>", describe(node)))?;
    let mass_node =
        child(inertial, "mass").ok_or_else(|| format!("{} has no <mass>", describe(inertial)))?;
    let old = edits.vector(mass_node, "value", 1)?[0];
    edits.set(mass_node, "value", vec![mass]);
    if old > 0.0 {
        let inertia = child(inertial, "inertia")
            .ok_or_else(|| format!("{} has no <inertia>", describe(inertial)))?;
        for attr in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
            let i = edits.vector(inertia, attr, 1)?[0];
            edits.set(inertia, attr, vec![i * mass / old]);
        }
    }
    Ok(())
}
