//! The unit of each numeric scenario key, for validation's messages, the JSON Schema and the
//! key reference. Units are in the key names (`_m`, `_s`, `_mps`, …: [`SUFFIXES`]); a key
//! whose name carries none is listed in [`NAMED`] with its unit, or `–` for a pure number.
//! A new numeric key with neither fails the reference test.

/// Name endings and the units they stand for, longest first where one ends another.
pub const SUFFIXES: [(&str, &str); 20] = [
    ("_kg_m2_s", "1/s per kg/m²"),
    ("_kg_m2", "kg/m²"),
    ("_per_s", "1/s"),
    ("_mps2", "m/s²"),
    ("_rps2", "rad/s²"),
    ("_radps", "rad/s"),
    ("_mps", "m/s"),
    ("_nm", "N·m"),
    ("_mm", "mm"),
    ("_hz", "Hz"),
    ("_kg", "kg"),
    ("_deg", "°"),
    ("_rad", "rad"),
    ("_m", "m"),
    ("_s", "s"),
    ("_k", "K"),
    ("_n", "N"),
    ("_prob", "–"),
    ("_scale", "–"),
    ("_fraction", "–"),
];

/// Numeric keys whose names carry no unit, each with its unit (`–`: a pure number; two
/// units: those of an array's two entries).
pub const NAMED: [(&str, &str); 43] = [
    ("seed", "–"),
    ("fire.rating", "–"),
    ("fire.model.reignite_intensity", "–"),
    ("fire.model.spray_rays", "rays"),
    ("camera.width", "pixels"),
    ("camera.height", "pixels"),
    ("arm.smc.lambda", "1/s"),
    ("arm.smc.k", "rad/s²"),
    ("arm.smc.boundary_layer", "rad/s"),
    ("chassis.smc.k1", "1/s"),
    ("chassis.smc.k2", "1/s"),
    ("chassis.smc.k3", "1/s"),
    ("chassis.smc.q1", "1/s"),
    ("chassis.smc.q2", "1/s"),
    ("chassis.smc.p1", "m/s²"),
    ("chassis.smc.p2", "rad/s²"),
    ("chassis.smc.boundary_layer", "m/s, rad/s"),
    ("chassis.physics_smc.k1", "1/s"),
    ("chassis.physics_smc.k2", "1/s"),
    ("chassis.physics_smc.k3", "1/s"),
    ("chassis.physics_smc.q1", "1/s"),
    ("chassis.physics_smc.q2", "1/s"),
    ("chassis.physics_smc.p1", "m/s²"),
    ("chassis.physics_smc.p2", "rad/s²"),
    ("chassis.physics_smc.boundary_layer", "m/s, rad/s"),
    ("chassis.twist_loop.kp", "–"),
    ("chassis.twist_loop.i_max", "m/s, rad/s"),
    ("chassis.twist_loop.leash", "m/s, rad/s"),
    ("disturbances.chassis_max", "m/s², rad/s²"),
    ("plant.substeps", "substeps"),
    ("plant.solver_iterations", "iterations"),
    ("plant.ground_friction", "–"),
    ("plant.obstacle_friction", "–"),
    ("plant.road_wheels_per_track", "wheels"),
    ("plant.friction_patches.friction", "–"),
    ("stage2.max_flames", "flames"),
    ("stage2.detect.frames", "frames"),
    ("stage2.detect.min_pixels", "pixels"),
    ("record.plot_every", "control steps"),
    ("variation.ground_friction", "–"),
    ("variation.burning_rate", "–"),
    ("variation.spread_delay", "–"),
    ("variation.preburn_unevenness", "–"),
];

/// The unit of the dotted scenario `key`, if it has one: [`NAMED`] first, then the name's
/// ending.
pub fn of(key: &str) -> Option<&'static str> {
    if let Some((_, unit)) = NAMED.iter().find(|(k, _)| *k == key) {
        return Some(unit);
    }
    let name = key.rsplit('.').next().unwrap_or(key);
    SUFFIXES
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|(_, unit)| *unit)
}
