//! The arm's joint limits, engaged only near them.
//!
//! Rapier builds every limit's constraint row at each step, but the row can push only while
//! its joint is past the limit at the start of the step (its impulse bounds are zero
//! otherwise): a limit far from its joint never acts, yet its row costs a solve with the
//! multibody's mass matrix, and the θ3 stops' impulse joint one generic joint in the solver
//! (together ≈ 4 % of a physics mission's instructions). So each limit is on only while its
//! joint is within [`ENGAGE_MARGIN_RAD`] of it, or past it: the motion is that of every limit
//! on.

use super::arm::joint_state;
use super::world::{ArmHandles, World};
use crate::robot::coords;
use rapier3d::prelude::JointAxesMask;

/// How near its limit a joint must be for the limit to be on (rad). Any margin ≥ 0 gives the
/// same motion, since a limit acts only past it; this one covers the f32 difference between
/// the two measures of θ3 (the joint coordinates here, the bodies' poses in the stops' joint).
pub const ENGAGE_MARGIN_RAD: f64 = 0.01;

/// Whether `q` is within the margin of the range `[lo, hi]`'s ends, or outside it.
fn near_limit(q: f64, [lo, hi]: [f64; 2]) -> bool {
    q <= lo + ENGAGE_MARGIN_RAD || q >= hi - ENGAGE_MARGIN_RAD
}

/// Switches each arm limit on or off for the next step by where its joint is now.
pub(crate) fn engage_near(world: &mut World, arm: &ArmHandles) {
    let (u, _) = joint_state(world, arm);
    for (i, (handle, range)) in arm.joints.iter().zip(arm.limits).enumerate() {
        let Some(range) = range else {
            continue;
        };
        let (mb, id) = world
            .multibody_joints
            .get_mut(*handle)
            .expect("arm joint in the world");
        let joint = &mut mb.link_mut(id).expect("arm link").joint;
        joint
            .data
            .limit_axes
            .set(JointAxesMask::ANG_X, near_limit(u[i], range));
    }
    let near = near_limit(coords::from_urdf(&u)[2], arm.stop_range);
    let enabled = world
        .impulse_joints
        .get(arm.stop_joint)
        .map(|j| j.data.is_enabled());
    if enabled != Some(near) {
        // Only on a change: a joint taken out for writing is re-assembled by the solver.
        if let Some(joint) = world.impulse_joints.get_mut(arm.stop_joint, false) {
            joint.data.set_enabled(near);
        }
    }
}
