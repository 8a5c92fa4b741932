//! The track stations under the chassis and their contact law: the ground carries the robot
//! through them (see [`super::super::tracks`]), outside Rapier's contact solver.

use super::super::config::PlantConfig;
use super::super::tracks::{self, ContactLaw, TrackStation};
use super::RobotLayout;

/// The stations, `[left, right]` from the rear to the front (none on a test stand), and their
/// contact law: sized for the whole robot's mass and weight at its initial pose, the
/// friction's regularisation for the chassis body's inertia.
pub(super) fn layout(
    config: &PlantConfig,
    robot: &RobotLayout,
) -> Result<([Vec<TrackStation>; 2], ContactLaw), super::super::SimError> {
    let stations = if config.chassis_fixed {
        [Vec::new(), Vec::new()]
    } else {
        tracks::layout(robot.model, config)
    };
    let whole = robot.parts.robot_inertia(robot.model, config, &robot.rest);
    let count = stations.iter().flatten().count();
    let all: Vec<TrackStation> = stations.iter().flatten().copied().collect();
    let rate = tracks::friction_rate(
        &robot.parts.chassis_inertia,
        &whole,
        &all,
        if config.gravity_mps2 > 0.0 {
            config.gravity_mps2
        } else {
            crate::robot::GRAVITY
        },
    )?;
    let contact_law = ContactLaw::new(config, whole.mass, count, rate);
    Ok((stations, contact_law))
}
