//! The robot from its URDF: each link an entity under its parent's (so the viewer composes
//! the transforms), its visuals logged once, and per frame the chassis pose and the joint
//! transforms (URDF origin × joint motion).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector4};
use rerun::RecordingStream;

use crate::control_loop::BodyView;
use crate::mission::StepView;
use crate::robot::coords::to_urdf;
use crate::robot::model::{pose_of, ARM_JOINTS};
use crate::robot::tree::joint_motion;
use crate::robot::RobotModel;

pub const ROBOT: &str = "world/robot";

pub fn transform(pose: &Isometry3<f64>) -> rerun::Transform3D {
    let t = pose.translation.vector;
    let q = pose.rotation.coords; // x, y, z, w
    rerun::Transform3D::from_translation_rotation(
        [t.x as f32, t.y as f32, t.z as f32],
        rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32]),
    )
}

fn color(rgba: [f64; 4]) -> rerun::Color {
    let c = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    rerun::Color::from_unmultiplied_rgba(c(rgba[0]), c(rgba[1]), c(rgba[2]), c(rgba[3]))
}

/// A URDF mesh file name as a path: relative to the URDF's folder (`package://` and
/// `file://` prefixes dropped).
fn mesh_path(urdf: &Path, filename: &str) -> PathBuf {
    let name = filename
        .strip_prefix("file://")
        .or_else(|| filename.strip_prefix("package://"))
        .unwrap_or(filename);
    let name = Path::new(name);
    if name.is_absolute() {
        name.to_path_buf()
    } else {
        urdf.parent().unwrap_or(Path::new(".")).join(name)
    }
}

pub struct RobotLogger {
    root_path: String,
    /// Arm joints: (index into the URDF joint list, entity path of the child link).
    moving: Vec<(usize, String)>,
    /// Per moving joint, its parent link (whose entity holds the child's entity).
    parents: Vec<String>,
    /// The root link (the chassis).
    root: String,
    urdf: urdf_rs::Robot,
    /// Buffered frames: times, then per entity (root first, then `moving`) its poses.
    times: Vec<f64>,
    poses: Vec<Vec<Isometry3<f64>>>,
}

impl RobotLogger {
    pub fn new(
        rec: &RecordingStream,
        model: &RobotModel,
    ) -> Result<Self, rerun::RecordingStreamError> {
        let urdf = model.urdf.clone();
        let parent_of: BTreeMap<&str, &urdf_rs::Joint> = urdf
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let root = urdf
            .links
            .iter()
            .find(|l| !parent_of.contains_key(l.name.as_str()))
            .map(|l| l.name.clone())
            .unwrap_or_default();
        // Entity path of each link: its ancestors' names.
        let path_of = |link: &str| {
            let mut names = vec![link.to_string()];
            let mut at = link;
            while let Some(j) = parent_of.get(at) {
                at = &j.parent.link;
                names.push(at.to_string());
            }
            names.reverse();
            format!("{ROBOT}/{}", names.join("/"))
        };
        let materials: BTreeMap<&str, [f64; 4]> = urdf
            .materials
            .iter()
            .filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0)))
            .collect();
        for link in &urdf.links {
            let path = path_of(&link.name);
            for (k, visual) in link.visual.iter().enumerate() {
                let entity = format!("{path}/visual_{k}");
                rec.log_static(entity.as_str(), &transform(&pose_of(&visual.origin)))?;
                let rgba = visual
                    .material
                    .as_ref()
                    .and_then(|m| {
                        m.color
                            .as_ref()
                            .map(|c| c.rgba.0)
                            .or_else(|| materials.get(m.name.as_str()).copied())
                    })
                    .unwrap_or([0.7, 0.7, 0.7, 1.0]);
                let c = color(rgba);
                match &visual.geometry {
                    urdf_rs::Geometry::Box { size } => {
                        let s = size.0;
                        rec.log_static(
                            entity.as_str(),
                            &rerun::Boxes3D::from_sizes([[s[0] as f32, s[1] as f32, s[2] as f32]])
                                .with_colors([c])
                                .with_fill_mode(rerun::FillMode::Solid),
                        )?;
                    }
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        rec.log_static(
                            entity.as_str(),
                            &rerun::Cylinders3D::from_lengths_and_radii(
                                [*length as f32],
                                [*radius as f32],
                            )
                            .with_colors([c])
                            .with_fill_mode(rerun::FillMode::Solid),
                        )?;
                    }
                    urdf_rs::Geometry::Sphere { radius } => {
                        rec.log_static(
                            entity.as_str(),
                            &rerun::Ellipsoids3D::from_radii([*radius as f32])
                                .with_colors([c])
                                .with_fill_mode(rerun::FillMode::Solid),
                        )?;
                    }
                    urdf_rs::Geometry::Mesh { filename, scale } => {
                        // A mesh the URDF names by a path relative to itself (assets/). A
                        // copy of the URDF elsewhere (a sweep's variant) may not find it:
                        // the visual is then left out, and the recording says so.
                        let file = mesh_path(&model.source, filename);
                        match rerun::Asset3D::from_file_path(&file) {
                            Ok(asset) => {
                                if let Some(s) = scale {
                                    let s = s.0;
                                    rec.log_static(
                                        entity.as_str(),
                                        &transform(&pose_of(&visual.origin)).with_scale([
                                            s[0] as f32,
                                            s[1] as f32,
                                            s[2] as f32,
                                        ]),
                                    )?;
                                }
                                rec.log_static(entity.as_str(), &asset.with_albedo_factor(c.0))?;
                            }
                            Err(e) => rec.log_static(
                                "log/recording",
                                &rerun::TextLog::new(format!(
                                    "{}: mesh {} not drawn: {e}",
                                    link.name,
                                    file.display()
                                ))
                                .with_level(rerun::TextLogLevel::WARN),
                            )?,
                        }
                    }
                    // Capsules: their frame still shows as the link's axes.
                    _ => {}
                }
            }
        }
        // Fixed joints never move: log them once.
        let mut moving = Vec::new();
        for (i, joint) in urdf.joints.iter().enumerate() {
            let path = path_of(&joint.child.link);
            if joint.joint_type == urdf_rs::JointType::Fixed {
                rec.log_static(path.as_str(), &transform(&pose_of(&joint.origin)))?;
            } else {
                moving.push((i, path));
            }
        }
        let root_path = path_of(&root);
        let poses = vec![Vec::new(); moving.len() + 1];
        let parents = moving
            .iter()
            .map(|(i, _)| urdf.joints[*i].parent.link.clone())
            .collect();
        Ok(Self {
            root_path,
            moving,
            parents,
            root,
            urdf,
            times: Vec::new(),
            poses,
        })
    }

    /// Frames buffered since the last flush.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Sends the buffered frames as one column chunk per entity.
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), rerun::RecordingStreamError> {
        if self.times.is_empty() {
            return Ok(());
        }
        let paths = std::iter::once(&self.root_path).chain(self.moving.iter().map(|(_, p)| p));
        for (path, poses) in paths.zip(&mut self.poses) {
            let time =
                rerun::TimeColumn::new_duration_secs(super::TIMELINE, self.times.iter().copied());
            let translations: Vec<[f32; 3]> = poses
                .iter()
                .map(|p| {
                    let t = p.translation.vector;
                    [t.x as f32, t.y as f32, t.z as f32]
                })
                .collect();
            let rotations: Vec<rerun::Quaternion> = poses
                .iter()
                .map(|p| {
                    let q = p.rotation.coords;
                    rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32])
                })
                .collect();
            let columns = rerun::Transform3D::update_fields()
                .with_many_translation(translations)
                .with_many_quaternion(rotations)
                .columns_of_unit_batches()
                .map_err(rerun::RecordingStreamError::from)?;
            rec.send_columns(path.as_str(), [time], columns)?;
            poses.clear();
        }
        self.times.clear();
        Ok(())
    }

    /// Buffers the chassis pose and the joint transforms of one frame: from the plant's
    /// bodies where it has them (the Rapier plant: the chassis' 6-DoF pose and each link's
    /// pose relative to its parent's), else from the sensed planar pose and joint angles.
    pub fn push(&mut self, step: &StepView, bodies: Option<&BodyView>) {
        let c = &step.sample.chassis;
        let chassis = bodies.map_or_else(
            || {
                Isometry3::from_parts(
                    Translation3::new(c[0], c[1], 0.0),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c[2]),
                )
            },
            |b| b.chassis,
        );
        self.times.push(step.t);
        self.poses[0].push(chassis);
        let values = to_urdf(&Vector4::from(step.sample.q));
        for (k, (i, _)) in self.moving.iter().enumerate() {
            let joint = &self.urdf.joints[*i];
            let parent = &self.parents[k];
            let simulated = bodies.and_then(|b| {
                let child = b.links.get(&joint.child.link)?;
                let parent = b
                    .links
                    .get(parent)
                    .or((*parent == self.root).then_some(&b.chassis))?;
                Some(parent.inverse() * child)
            });
            let pose = simulated.unwrap_or_else(|| {
                let v = ARM_JOINTS
                    .iter()
                    .position(|n| *n == joint.name)
                    .map_or(0.0, |a| values[a]);
                pose_of(&joint.origin) * joint_motion(joint, v)
            });
            self.poses[k + 1].push(pose);
        }
    }
}
