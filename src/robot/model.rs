//! The robot model read from URDF: the tree, the paper's arm geometry derived from the joint
//! origins, limits in paper coordinates, composite inertias of the arm frames, the chassis
//! and its tracks. Built once, never changed during a run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector4};

use super::error::{Location, RobotError};
use super::inertia::RigidInertia;
use super::xml_index::{self, ElementLines};

/// The arm's URDF joints, root to tip. Their values are `S q` (see [`crate::robot::coords`]).
pub const ARM_JOINTS: [&str; 5] = ["joint_a", "joint_b", "joint_d", "joint_level", "joint_g"];
/// The link at the spray point P.
pub const NOZZLE_LINK: &str = "nozzle";
/// Track links, fixed to the chassis.
pub const TRACK_LINKS: [&str; 2] = ["track_left", "track_right"];
/// Optional link at the thermal camera's optical centre (+x is the optical axis).
pub const CAMERA_LINK: &str = "thermal_camera";

/// Table 2's dimensions, derived from the URDF joint origins (metres).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ArmGeometry {
    pub a1: f64,
    pub a2: f64,
    pub a3: f64,
    pub a4: f64,
    pub a5: f64,
    pub d1: f64,
    pub y5p: f64,
}

/// Limits in paper coordinates q = [θ1, θ2, θ3, θ4], read from the URDF joint limits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ArmLimits {
    pub q_lower: [f64; 4],
    pub q_upper: [f64; 4],
    /// Bounds of ψ = 180° − (θ2 − θ3), the angle between links 2 and 3 (rad).
    pub psi_min: f64,
    pub psi_max: f64,
    /// |q̇| bounds of the actuators (rad/s).
    pub qd_max: [f64; 4],
    /// |τ| bounds of the actuators A, B, D, G (N·m).
    pub tau_max: [f64; 4],
}

/// One of the five rigid bodies of the arm as the parallelogram makes it move: each turns
/// with θ1 about the vertical and with at most one absolute angle in the arm plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum ArmFrame {
    /// link_1: turns with θ1 only.
    Turret = 0,
    /// link_2: at B, pitched by θ2.
    Link2 = 1,
    /// link_3: at D, pitched by θ3.
    Link3 = 2,
    /// link_4: at the end of link 3, level.
    Link4 = 3,
    /// link_5 and the nozzle: at G, pitched by θ4.
    Link5 = 4,
}

impl ArmFrame {
    pub const ALL: [ArmFrame; 5] = [
        ArmFrame::Turret,
        ArmFrame::Link2,
        ArmFrame::Link3,
        ArmFrame::Link4,
        ArmFrame::Link5,
    ];

    /// Index into q of the absolute pitch angle of this frame, if it has one.
    pub fn pitch_index(self) -> Option<usize> {
        match self {
            ArmFrame::Link2 => Some(1),
            ArmFrame::Link3 => Some(2),
            ArmFrame::Link5 => Some(3),
            ArmFrame::Turret | ArmFrame::Link4 => None,
        }
    }

    fn of_joint(joint: &str) -> Option<Self> {
        Some(match joint {
            "joint_a" => ArmFrame::Turret,
            "joint_b" => ArmFrame::Link2,
            "joint_d" => ArmFrame::Link3,
            "joint_level" => ArmFrame::Link4,
            "joint_g" => ArmFrame::Link5,
            _ => return None,
        })
    }
}

/// The tracked chassis as the URDF draws it (metres, kg), in the chassis frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ChassisGeometry {
    /// Distance between the track centre lines.
    pub track_gauge: f64,
    /// Ground-contact length, width and height of one track (its collision box).
    pub track_length: f64,
    pub track_width: f64,
    pub track_height: f64,
    /// Mass of everything fixed to the chassis (body, tracks, mast, camera), arm excluded.
    pub mass: f64,
    /// Position of the arm base, frame {0}, in the chassis frame.
    pub arm_base: [f64; 3],
}

#[derive(Debug, Clone)]
pub struct RobotModel {
    pub source: PathBuf,
    pub urdf: urdf_rs::Robot,
    pub geometry: ArmGeometry,
    pub limits: ArmLimits,
    pub chassis: ChassisGeometry,
    /// Composite mass properties of each [`ArmFrame`], in that frame (no payload).
    pub arm_bodies: [RigidInertia; 5],
    /// The nozzle frame in the link_5 frame (its +x is the spray axis).
    pub nozzle_mount: Isometry3<f64>,
    /// The thermal camera frame in the chassis frame, if the URDF has one.
    pub camera_mount: Option<Isometry3<f64>>,
    pub(crate) lines: ElementLines,
}

/// The pose a URDF `<origin>` describes.
pub fn pose_of(origin: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = origin.xyz.0;
    let [roll, pitch, yaw] = origin.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

/// Tolerance for "this number must be zero" checks on URDF values.
const EXACT: f64 = 1e-9;

struct Checker<'a> {
    file: &'a Path,
    lines: &'a ElementLines,
}

impl Checker<'_> {
    fn joint_err(&self, joint: &str, problem: impl Into<String>) -> RobotError {
        RobotError::Invalid {
            at: Location::new(self.file, self.lines.joint(joint)),
            element: format!("joint '{joint}'"),
            problem: problem.into(),
        }
    }
    fn link_err(&self, link: &str, problem: impl Into<String>) -> RobotError {
        RobotError::Invalid {
            at: Location::new(self.file, self.lines.link(link)),
            element: format!("link '{link}'"),
            problem: problem.into(),
        }
    }
    fn robot_err(&self, problem: impl Into<String>) -> RobotError {
        RobotError::Invalid {
            at: Location::new(self.file, None),
            element: "robot".into(),
            problem: problem.into(),
        }
    }
}

impl RobotModel {
    /// Reads and validates a URDF file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, RobotError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| RobotError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(path, &bytes)
    }

    /// Validates URDF bytes; a byte that is not UTF-8 is reported at its line.
    pub fn from_bytes(file: &Path, bytes: &[u8]) -> Result<Self, RobotError> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            RobotError::Parse {
                at: Location::new(file, u32::try_from(line).ok()),
                message: format!("not UTF-8 text (byte 0x{:02x})", bytes[e.valid_up_to()]),
            }
        })?;
        Self::from_text(file, text)
    }

    /// Validates URDF text; `file` names it in errors.
    pub fn from_text(file: &Path, text: &str) -> Result<Self, RobotError> {
        let lines = xml_index::index(file, text)?;
        let urdf = urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse {
            at: Location::new(file, None),
            message: e.to_string(),
        })?;
        let check = Checker {
            file,
            lines: &lines,
        };
        // Named first: a missing arm joint also leaves its child without a parent.
        for name in ARM_JOINTS {
            if !urdf.joints.iter().any(|j| j.name == name) {
                return Err(check.robot_err(format!(
                    "the arm joint '{name}' is missing (the arm needs {})",
                    ARM_JOINTS.join(", ")
                )));
            }
        }
        let tree = Tree::new(&urdf, &check)?;
        check_inertials(&urdf, &check)?;
        let arm = tree.arm_chain(&check)?;
        let geometry = derive_geometry(&arm, &check)?;
        let limits = derive_limits(&arm, &check)?;
        let arm_bodies = arm_inertias(&urdf, &tree, &check)?;
        let nozzle_mount = pose_of(&arm.nozzle.origin);
        let axis = nozzle_mount.rotation * Vector3::x();
        if axis.y.abs() > 1e-9 {
            return Err(check.joint_err(
                &arm.nozzle.name,
                "the spray axis (the nozzle frame's +x) must lie in the arm plane: \
                 its origin rpy may only pitch it",
            ));
        }
        let chassis = chassis_geometry(&urdf, &tree, &arm, &check)?;
        let camera_mount = tree.fixed_pose_from_root(CAMERA_LINK);
        Ok(Self {
            source: file.to_path_buf(),
            geometry,
            limits,
            chassis,
            arm_bodies,
            nozzle_mount,
            camera_mount,
            lines,
            urdf,
        })
    }

    /// Line of a joint element in the source, for messages.
    pub fn joint_location(&self, joint: &str) -> Location {
        Location::new(&self.source, self.lines.joint(joint))
    }

    /// The URDF joint with this name.
    pub fn joint(&self, name: &str) -> Option<&urdf_rs::Joint> {
        self.urdf.joints.iter().find(|j| j.name == name)
    }

    /// Lower and upper paper-coordinate limits as vectors.
    pub fn q_bounds(&self) -> (Vector4<f64>, Vector4<f64>) {
        (
            Vector4::from(self.limits.q_lower),
            Vector4::from(self.limits.q_upper),
        )
    }
}

/// Parent/child structure of the URDF, checked to be a tree.
struct Tree<'a> {
    urdf: &'a urdf_rs::Robot,
    /// child link -> index of the joint that holds it
    parent_joint: BTreeMap<&'a str, usize>,
    root: &'a str,
}

/// The arm joints in order, and the fixed joint that carries the nozzle.
struct ArmChain<'a> {
    joints: [&'a urdf_rs::Joint; 5],
    nozzle: &'a urdf_rs::Joint,
}

impl<'a> Tree<'a> {
    fn new(urdf: &'a urdf_rs::Robot, check: &Checker) -> Result<Self, RobotError> {
        let mut links = BTreeMap::new();
        for link in &urdf.links {
            if links.insert(link.name.as_str(), ()).is_some() {
                return Err(check.link_err(&link.name, "a second link has this name"));
            }
        }
        let mut joint_names = BTreeMap::new();
        let mut parent_joint = BTreeMap::new();
        for (i, joint) in urdf.joints.iter().enumerate() {
            if joint_names.insert(joint.name.as_str(), ()).is_some() {
                return Err(check.joint_err(&joint.name, "a second joint has this name"));
            }
            for end in [&joint.parent.link, &joint.child.link] {
                if !links.contains_key(end.as_str()) {
                    return Err(check.joint_err(&joint.name, format!("no link named '{end}'")));
                }
            }
            if joint.parent.link == joint.child.link {
                return Err(check.joint_err(&joint.name, "parent and child are the same link"));
            }
            if let Some(&other) = parent_joint.get(joint.child.link.as_str()) {
                let other: &urdf_rs::Joint = &urdf.joints[other];
                return Err(check.joint_err(
                    &joint.name,
                    format!(
                        "kinematic loop: link '{}' is already the child of joint '{}'",
                        joint.child.link, other.name
                    ),
                ));
            }
            parent_joint.insert(joint.child.link.as_str(), i);
        }
        let roots: Vec<&str> = urdf
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_joint.contains_key(l))
            .collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => return Err(check.robot_err("kinematic loop: every link has a parent joint")),
            many => {
                return Err(check.robot_err(format!(
                    "the links do not form one tree: {} have no parent ({})",
                    many.len(),
                    many.join(", ")
                )))
            }
        };
        let tree = Self {
            urdf,
            parent_joint,
            root,
        };
        // With one root and one parent per link, a link that cannot reach the root sits on a
        // cycle.
        for link in &urdf.links {
            let mut at = link.name.as_str();
            for _ in 0..=urdf.links.len() {
                match tree.parent_joint.get(at) {
                    Some(&j) => at = &urdf.joints[j].parent.link,
                    None => break,
                }
            }
            if at != root {
                return Err(check.link_err(
                    &link.name,
                    "kinematic loop: following parents from this link never reaches the root",
                ));
            }
        }
        Ok(tree)
    }

    fn joint(&self, name: &str) -> Option<&'a urdf_rs::Joint> {
        self.urdf.joints.iter().find(|j| j.name == name)
    }

    fn parent_of(&self, link: &str) -> Option<&'a urdf_rs::Joint> {
        self.parent_joint.get(link).map(|&j| &self.urdf.joints[j])
    }

    /// Pose of `link` in the root frame if only fixed joints lie between them.
    fn fixed_pose_from_root(&self, link: &str) -> Option<Isometry3<f64>> {
        let mut pose = Isometry3::identity();
        let mut at = link;
        while at != self.root {
            let joint = self.parent_of(at)?;
            if joint.joint_type != urdf_rs::JointType::Fixed {
                return None;
            }
            pose = pose_of(&joint.origin) * pose;
            at = &joint.parent.link;
        }
        Some(pose)
    }

    fn arm_chain(&self, check: &Checker) -> Result<ArmChain<'a>, RobotError> {
        let mut joints = Vec::with_capacity(5);
        for name in ARM_JOINTS {
            let joint = self.joint(name).ok_or_else(|| {
                check.robot_err(format!(
                    "the arm joint '{name}' is missing (the arm needs {})",
                    ARM_JOINTS.join(", ")
                ))
            })?;
            if joint.joint_type != urdf_rs::JointType::Revolute {
                return Err(check.joint_err(
                    name,
                    format!("must be of type revolute, found {:?}", joint.joint_type)
                        .to_lowercase(),
                ));
            }
            joints.push(joint);
        }
        let joints: [&urdf_rs::Joint; 5] = joints.try_into().expect("five arm joints");
        if joints[0].parent.link != self.root {
            return Err(check.joint_err(
                "joint_a",
                format!(
                    "the arm must stand on the root link '{}', its parent is '{}'",
                    self.root, joints[0].parent.link
                ),
            ));
        }
        for pair in joints.windows(2) {
            if pair[1].parent.link != pair[0].child.link {
                return Err(check.joint_err(
                    &pair[1].name,
                    format!(
                        "its parent must be '{}' (the child of '{}'), found '{}'",
                        pair[0].child.link, pair[0].name, pair[1].parent.link
                    ),
                ));
            }
        }
        if !self.urdf.links.iter().any(|l| l.name == NOZZLE_LINK) {
            return Err(
                check.robot_err(format!("no link named '{NOZZLE_LINK}' (the spray point P)"))
            );
        }
        let nozzle = self
            .parent_of(NOZZLE_LINK)
            .filter(|j| j.parent.link == joints[4].child.link)
            .ok_or_else(|| {
                check.link_err(
                    NOZZLE_LINK,
                    format!(
                        "must hang from '{}' (the child of joint_g) by a fixed joint",
                        joints[4].child.link
                    ),
                )
            })?;
        if nozzle.joint_type != urdf_rs::JointType::Fixed {
            return Err(check.joint_err(&nozzle.name, "the nozzle's joint must be fixed"));
        }
        Ok(ArmChain { joints, nozzle })
    }
}

fn check_inertials(urdf: &urdf_rs::Robot, check: &Checker) -> Result<(), RobotError> {
    for link in &urdf.links {
        let inertial = &link.inertial;
        let mass = inertial.mass.value;
        if !mass.is_finite() || mass < 0.0 {
            return Err(check.link_err(
                &link.name,
                format!("<inertial> mass must be a finite number ≥ 0, found {mass}"),
            ));
        }
        let i = &inertial.inertia;
        let tensor = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        if tensor.iter().any(|v| !v.is_finite()) {
            return Err(check.link_err(&link.name, "<inertial> inertia has a non-finite entry"));
        }
        // Principal moments must be ≥ 0 and obey the triangle inequality.
        let mut moments: Vec<f64> = tensor.symmetric_eigenvalues().iter().copied().collect();
        moments.sort_by(f64::total_cmp);
        let scale = moments[2].abs().max(1e-12);
        if moments[0] < -1e-9 * scale || moments[0] + moments[1] < moments[2] * (1.0 - 1e-9) {
            return Err(check.link_err(
                &link.name,
                format!(
                    "<inertial> inertia is not physical: principal moments {:.4e}, {:.4e}, {:.4e} \
                     must be ≥ 0 and each at most the sum of the other two",
                    moments[0], moments[1], moments[2]
                ),
            ));
        }
        if mass > 0.0 && moments[0] <= 0.0 {
            return Err(check.link_err(
                &link.name,
                "<inertial> a link with mass needs a positive-definite inertia",
            ));
        }
    }
    Ok(())
}

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v.0[0], v.0[1], v.0[2])
}

fn derive_geometry(arm: &ArmChain, check: &Checker) -> Result<ArmGeometry, RobotError> {
    // Axes: joint_a vertical, the others along -y so that a positive angle lifts the link.
    for (i, joint) in arm.joints.iter().enumerate() {
        let axis = vec3(&joint.axis.xyz);
        let (expected, expected_text) = if i == 0 {
            (Vector3::z(), "0 0 1")
        } else {
            (-Vector3::y(), "0 -1 0")
        };
        let n = axis.norm();
        if !(n > 0.0) || (axis / n - expected).norm() > EXACT {
            return Err(check.joint_err(
                &joint.name,
                format!(
                    "axis must be xyz=\"{expected_text}\" for the paper's kinematics, found \"{} {} {}\"",
                    axis.x, axis.y, axis.z
                ),
            ));
        }
        let rpy = vec3(&joint.origin.rpy);
        if rpy.norm() > EXACT {
            return Err(check.joint_err(
                &joint.name,
                format!(
                    "origin rpy must be 0 0 0 (the paper's frames are parallel), found {} {} {}",
                    rpy.x, rpy.y, rpy.z
                ),
            ));
        }
        if i > 0 && joint.origin.xyz.0[1].abs() > EXACT {
            return Err(check.joint_err(
                &joint.name,
                "origin y must be 0: the arm lies in the x-z plane of link_1",
            ));
        }
        // Past joint_b, each joint sits on the previous link's x axis.
        if i > 1 && joint.origin.xyz.0[2].abs() > EXACT {
            return Err(check.joint_err(
                &joint.name,
                format!(
                    "origin z must be 0: the joint lies on the x axis of '{}'",
                    joint.parent.link
                ),
            ));
        }
    }
    let nozzle = &arm.nozzle.origin.xyz.0;
    if nozzle[1].abs() > EXACT {
        return Err(check.joint_err(
            &arm.nozzle.name,
            "origin y must be 0: P lies in the arm plane",
        ));
    }
    let x = |i: usize| arm.joints[i].origin.xyz.0[0];
    let geometry = ArmGeometry {
        a1: x(1),
        d1: arm.joints[1].origin.xyz.0[2],
        a2: x(2),
        a3: x(3),
        a4: x(4),
        a5: nozzle[0],
        y5p: nozzle[2],
    };
    for (name, joint, value) in [("a2", 2, geometry.a2), ("a3", 3, geometry.a3)] {
        if !(value > 0.0) {
            return Err(check.joint_err(
                &arm.joints[joint].name,
                format!("{name} = origin x must be > 0, found {value}"),
            ));
        }
    }
    Ok(geometry)
}

fn derive_limits(arm: &ArmChain, check: &Checker) -> Result<ArmLimits, RobotError> {
    for joint in arm.joints {
        let l = &joint.limit;
        if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
            return Err(check.joint_err(
                &joint.name,
                format!(
                    "<limit> needs lower < upper, found lower={} upper={}",
                    l.lower, l.upper
                ),
            ));
        }
        for (what, v) in [("effort", l.effort), ("velocity", l.velocity)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(check.joint_err(
                    &joint.name,
                    format!("<limit> {what} must be > 0, found {v}"),
                ));
            }
        }
    }
    let [a, b, d, level, g] = arm.joints.map(|j| &j.limit);
    let pi = std::f64::consts::PI;
    // ψ = π + joint_d must stay inside (0, π): the elbow-up branch, away from the singularities.
    if d.lower <= -pi || d.upper >= 0.0 {
        return Err(check.joint_err(
            "joint_d",
            format!(
                "<limit> must lie inside (-π, 0) so that the angle between links 2 and 3 \
                 (ψ = π + joint_d) stays in (0, π); found [{}, {}]",
                d.lower, d.upper
            ),
        ));
    }
    Ok(ArmLimits {
        q_lower: [a.lower, b.lower, -level.upper, g.lower],
        q_upper: [a.upper, b.upper, -level.lower, g.upper],
        psi_min: pi + d.lower,
        psi_max: pi + d.upper,
        qd_max: [a.velocity, b.velocity, level.velocity, g.velocity],
        tau_max: [a.effort, b.effort, d.effort, g.effort],
    })
}

/// Mass properties of one URDF link in its own frame.
/// A URDF link's inertial (mass, inertia tensor at its `<origin>`) in the link's frame: the
/// one reading of it, for the controllers' model and the Rapier plant's bodies alike.
pub fn link_inertia(link: &urdf_rs::Link) -> RigidInertia {
    let i = &link.inertial.inertia;
    let body = RigidInertia {
        mass: link.inertial.mass.value,
        com: Vector3::zeros(),
        inertia: Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        ),
    };
    body.transformed(&pose_of(&link.inertial.origin))
}

/// Sums every link on the arm into the arm frame that carries it. Links fixed to an arm link
/// (the nozzle, brackets) join that link's frame; a movable joint off the chain is refused.
fn arm_inertias(
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    check: &Checker,
) -> Result<[RigidInertia; 5], RobotError> {
    let mut bodies = [RigidInertia::ZERO; 5];
    for link in &urdf.links {
        // Walk up to the nearest arm joint, composing fixed joints on the way.
        let mut pose = Isometry3::identity();
        let mut at = link.name.as_str();
        let frame = loop {
            let Some(joint) = tree.parent_of(at) else {
                break None; // reached the root: a chassis link
            };
            if let Some(frame) = ArmFrame::of_joint(&joint.name) {
                break Some(frame);
            }
            if joint.joint_type != urdf_rs::JointType::Fixed && on_arm(tree, &joint.parent.link) {
                return Err(check.joint_err(
                    &joint.name,
                    "a movable joint on the arm that is not one of the arm joints",
                ));
            }
            pose = pose_of(&joint.origin) * pose;
            at = &joint.parent.link;
        };
        if let Some(frame) = frame {
            let i = frame as usize;
            bodies[i] = bodies[i].combined(&link_inertia(link).transformed(&pose));
        }
    }
    for frame in ArmFrame::ALL {
        let body = &bodies[frame as usize];
        if !(body.mass > 0.0) {
            let joint = ARM_JOINTS[frame as usize];
            let link = &tree.joint(joint).expect("arm joint").child.link;
            return Err(check.link_err(link, "an arm link needs a mass > 0"));
        }
    }
    Ok(bodies)
}

/// Whether a link lies on the arm (below joint_a).
fn on_arm(tree: &Tree, link: &str) -> bool {
    let mut at = link;
    while let Some(joint) = tree.parent_of(at) {
        if joint.name == ARM_JOINTS[0] {
            return true;
        }
        at = &joint.parent.link;
    }
    false
}

fn chassis_geometry(
    urdf: &urdf_rs::Robot,
    tree: &Tree,
    arm: &ArmChain,
    check: &Checker,
) -> Result<ChassisGeometry, RobotError> {
    let root = urdf
        .links
        .iter()
        .find(|l| l.name == tree.root)
        .expect("root link");
    if !(root.inertial.mass.value > 0.0) {
        return Err(check.link_err(tree.root, "the chassis needs a mass > 0"));
    }
    let mut tracks = Vec::new();
    for name in TRACK_LINKS {
        let link = urdf.links.iter().find(|l| l.name == name).ok_or_else(|| {
            check.robot_err(format!(
                "no link named '{name}' (the chassis has two tracks)"
            ))
        })?;
        let pose = tree.fixed_pose_from_root(name).ok_or_else(|| {
            check.link_err(name, "a track must be fixed to the chassis by fixed joints")
        })?;
        let size = link
            .collision
            .iter()
            .find_map(|c| match &c.geometry {
                urdf_rs::Geometry::Box { size } => Some(size.0),
                _ => None,
            })
            .ok_or_else(|| check.link_err(name, "a track needs a <collision> box"))?;
        if size.iter().any(|s| !(*s > 0.0)) {
            return Err(check.link_err(name, "the track's collision box needs sizes > 0"));
        }
        if !(link.inertial.mass.value > 0.0) {
            return Err(check.link_err(name, "a track needs a mass > 0"));
        }
        tracks.push((pose, size));
    }
    let gauge = (tracks[0].0.translation.vector - tracks[1].0.translation.vector)
        .y
        .abs();
    if !(gauge > tracks[0].1[1]) {
        return Err(check.link_err(
            TRACK_LINKS[0],
            format!("the tracks overlap: gauge {gauge} m is not more than a track's width"),
        ));
    }
    // Everything that is not on the arm rides on the chassis.
    let mass = urdf
        .links
        .iter()
        .filter(|l| !on_arm(tree, &l.name))
        .map(|l| l.inertial.mass.value)
        .sum();
    Ok(ChassisGeometry {
        track_gauge: gauge,
        track_length: tracks[0].1[0],
        track_width: tracks[0].1[1],
        track_height: tracks[0].1[2],
        mass,
        arm_base: arm.joints[0].origin.xyz.0,
    })
}
