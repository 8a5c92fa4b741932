//! The environment: the ground and the obstacles, colliders of one fixed body.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d::glamx::Vec3;
use rapier3d::prelude::*;

use super::super::config::PlantConfig;
use super::super::convert::pose_f32;
use super::{groups, Sets};

/// Half the side of the ground slab (m): far beyond any mission's reach.
const GROUND_HALF_SIZE_M: f32 = 500.0;

/// Adds the fixed body with the ground (a slab whose top is z = 0) and the obstacles; returns
/// the ground's collider, which the track stations stand on. Both combine friction with `Min`,
/// so their own coefficient from the config is the contact's.
pub(super) fn add(sets: &mut Sets, config: &PlantConfig) -> ColliderHandle {
    let env = sets.bodies.insert(RigidBodyBuilder::fixed());
    let ground = sets.colliders.insert_with_parent(
        ColliderBuilder::cuboid(GROUND_HALF_SIZE_M, GROUND_HALF_SIZE_M, 0.5)
            .translation(Vec3::new(0.0, 0.0, -0.5))
            .friction(config.ground_friction as f32)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .collision_groups(groups::ground()),
        env,
        &mut sets.bodies,
    );
    for o in &config.obstacles {
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::from(o.center_m)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), o.yaw_rad),
        );
        let [hx, hy, hz] = o.half_extents_m.map(|v| v as f32);
        sets.colliders.insert_with_parent(
            ColliderBuilder::cuboid(hx, hy, hz)
                .position(pose_f32(&pose))
                .friction(config.obstacle_friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .collision_groups(groups::obstacle()),
            env,
            &mut sets.bodies,
        );
    }
    ground
}
