//! The tracked chassis: how the tracks touch the ground, and the track drive (motor) model.
//!
//! # Track–ground contact: a force model, not Rapier contacts
//! Each track meets the ground at `road_wheels_per_track` contact stations spread evenly
//! along the track's ground-contact length (under the road wheels of a real track; the end
//! stations one road-wheel radius in from the track's ends). At every physics step, before
//! Rapier steps, firetwin computes the ground's force on each station from the chassis state
//! and applies it to the chassis body as an external force at the station ([`TrackForces`]),
//! as vehicle simulators commonly do (regularised Coulomb friction at contact stations):
//! * **where the ground is**: a ray cast (parry) from one road-wheel radius above the station
//!   straight down against the ground colliders gives the ground point and its normal `n`,
//!   so slopes and steps of the ground colliders work; the station's penetration `d` is the
//!   depth of the belt's bottom below that point along `n`;
//! * **normal force**: a stiff spring–damper on the penetration, `N = max(0, k d + c ḋ)`, with
//!   `k` such that the robot's weight shared evenly sinks a station [`STATIC_SINKAGE_M`]
//!   (a rubber pad's compression) and `c` critically damping one station's share of the mass.
//!   Over a rigid chassis, equal linear springs spread the weight linearly along and across
//!   the tracks, as an elastic track pressure distribution does; the loads sum to the weight
//!   and balance the moments;
//! * **friction**: opposite the slip `s` of the belt over the ground at the station (the
//!   chassis point's velocity in the ground's tangent plane minus the belt's surface velocity,
//!   the belt's bottom run moving backwards at the belt speed), of magnitude `μ N` and
//!   regularised below a slip speed `v_ε`: `F = −μ N s / max(|s|, v_ε)`. `μ` is the ground
//!   collider's friction or, where the station stands on one, a friction patch's.
//!
//! Why not Rapier's contacts: Rapier 0.36 solves the two friction directions of a contact
//! together with the contact's effective mass `K` (Δλ = −K⁻¹·Δv, then the cone cap), so a
//! sliding contact's friction points along `−K⁻¹·v`, not along `−v` as Coulomb's law of
//! maximal dissipation has it, and `K` is anisotropic for any contact point on the chassis
//! (up to 9× under the track ends). The earlier plant restored Coulomb's direction by giving
//! each station a ball shoe of its own (isotropic `K`) welded to a belt carrier on a
//! force-limited drive joint: ten bodies and twelve joints on the 11-DoF multibody, which cost
//! the plant 1.7× bare Rapier's step and needed four solver iterations to keep the shoes at
//! their stations. Here the direction is exact by construction (`−s`), there are no track
//! bodies or joints at all, and the track model does not depend on the solver iterations.
//!
//! The forces are explicit in the chassis state (computed from the state at the start of the
//! step). Below `v_ε` friction is a viscous damper `μ N / v_ε` per station; explicitly
//! integrated it decays without overshoot while `μ g dt κ / v_ε < 1` (the bound of a point
//! mass is `μ g dt / v_ε < 1`), where `κ ≥ 1` says how much the stations' lever arms about the
//! chassis's centre of mass (yaw; pitch and roll through its height) raise the damping rate
//! over the translational one ([`friction_rate`], computed from the model's inertia: κ ≈ 2.2
//! for this robot). `v_ε` is chosen at [`SLIP_STABILITY_RATIO`] = 0.5 of that bound:
//! `v_ε = μ_max g κ dt / 0.5` (31 mm/s on dry ground, μ 0.7, at 1 ms), `μ_max` the largest
//! friction under the tracks. Below `v_ε` a gripping track creeps at `v_ε F/(μ N)` under a traction `F`,
//! and a static load on a slope creeps likewise.
//!
//! # Drive model
//! A track drive is a speed servo with two limits, as a real gear-motor drive:
//! * the servo's speed reference follows the command at most at `track_max_accel_mps2`;
//! * the motor force at the belt is limited to `track_max_force_n`.
//!
//! The belt speed `b` is a state of each track. The belt (with its road wheels and sprocket)
//! has an inertia `m_b` (`track_belt_mass_kg`) on its own degree of freedom: the motor force
//! `F_m = clamp(K (r − b), ±F_max)` drives it (`K` stiff: [`SERVO_LAG_AT_FULL_FORCE_MPS`] of lag
//! at the force limit) and the ground's friction along the track `F_g` brakes it:
//! `m_b ḃ = F_m − F_g`. The friction depends on `b` through the slip, so `b` is solved
//! implicitly each step ([`solve_belt`]: the residual is monotone in `b`, a safeguarded Newton
//! iteration in a bracket), which keeps a belt of a few kg stable against thousands of N of
//! friction. The chassis feels the ground forces only: the motor's reaction is internal, and a
//! closed belt loop carries no net momentum relative to the chassis (its runs move in opposite
//! directions), so the belt's mass rides in the chassis body (the URDF's track links) and its
//! inertia `m_b` only on the belt's degree of freedom. A force-limited start therefore
//! accelerates at `2 F_max / (M + 2 m_b)`: each motor also spins up its own belt. Driving into
//! a wall with motors weaker than the grip stalls the belts; with stronger motors the tracks
//! spin on the spot.
//!
use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::math::Real;
use rapier3d::parry::query::Ray;
use rapier3d::prelude::*;

use super::config::{FrictionPatch, PlantConfig};
use super::convert::{vec_f32, vec_f64};
use crate::robot::model::TRACK_LINKS;
use crate::robot::RobotModel;

/// Index of the left and the right track in `[left, right]` arrays.
pub const LEFT: usize = 0;
pub const RIGHT: usize = 1;

/// One contact station of a track, in the chassis frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackStation {
    /// 0 = rearmost.
    pub index: usize,
    /// The station's contact point on the belt's bottom, in the chassis frame (z = 0: on the
    /// chassis's ground plane).
    pub centre: Vector3<f64>,
}

/// Station layout `[left, right]`: evenly spaced from one road-wheel radius inside one end of
/// the track's contact length to as far inside the other, under each track's centre line.
pub fn layout(model: &RobotModel, config: &PlantConfig) -> [Vec<TrackStation>; 2] {
    let r = config.road_wheel_radius_m;
    let n = config.road_wheels_per_track as usize;
    let length = model.chassis.track_length;
    let zero = model.link_poses(&Default::default());
    TRACK_LINKS.map(|name| {
        let centre = zero[name].translation.vector;
        let span = (length - 2.0 * r).max(0.0);
        (0..n)
            .map(|i| TrackStation {
                index: i,
                centre: Vector3::new(
                    centre.x - span / 2.0 + span * i as f64 / (n - 1) as f64,
                    centre.y,
                    0.0,
                ),
            })
            .collect()
    })
}

/// Static sinkage of a station under an even share of the robot's weight (m): a rubber track
/// pad's compression. It sets the contact stiffness; the heave frequency is then
/// √(g / 1 mm) ≈ 99 rad/s, ω dt ≈ 0.1 at 1 ms.
pub const STATIC_SINKAGE_M: f64 = 1e-3;

/// Damping ratio of the normal spring–damper for one station's share of the mass.
const NORMAL_DAMPING_RATIO: f64 = 1.0;

/// The explicit friction's stability ratio `μ g dt κ / v_ε` that `v_ε` is chosen for (the
/// bound is 1; see the module docs).
pub const SLIP_STABILITY_RATIO: f64 = 0.5;

/// Lag of the speed servo behind its reference at the force limit (m/s): the servo gain is
/// `track_max_force_n / SERVO_LAG_AT_FULL_FORCE_MPS`. A tenth of [`BEHIND_TOLERANCE_MPS`].
pub const SERVO_LAG_AT_FULL_FORCE_MPS: f64 = 1e-3;

/// How far a belt may trail its reference before the drive counts as force-limited (m/s).
/// Within the limit the stiff servo keeps the belt within [`SERVO_LAG_AT_FULL_FORCE_MPS`].
pub const BEHIND_TOLERANCE_MPS: f64 = 0.01;

/// The contact law of the stations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Normal stiffness per station (N/m).
    pub stiffness_n_per_m: f64,
    /// Normal damping per station (N·s/m).
    pub damping_ns_per_m: f64,
    /// Slip speed below which friction is regularised (m/s).
    pub slip_epsilon_mps: f64,
    /// How far above the station the ground ray starts (m): the road wheel's axle height.
    pub ray_height_m: f64,
}

impl ContactLaw {
    /// The law for a robot of mass `mass_kg` on `stations` stations, whose friction's
    /// damping rate per unit `μ / v_ε` is `friction_rate` (m/s², [`friction_rate`]).
    pub fn new(config: &PlantConfig, mass_kg: f64, stations: usize, friction_rate: f64) -> Self {
        let g = config.gravity_mps2;
        let share = mass_kg / stations.max(1) as f64;
        // Without gravity nothing presses the tracks down; keep the stiffness of 1 g so that
        // the law stays well defined.
        let weight_g = if g > 0.0 { g } else { crate::robot::GRAVITY };
        let stiffness = share * weight_g / STATIC_SINKAGE_M;
        let mu_max = config
            .friction_patches
            .iter()
            .map(|p| p.friction)
            .fold(config.ground_friction, f64::max);
        let dt = config.physics_dt_s();
        let slip_epsilon = mu_max * friction_rate * dt / SLIP_STABILITY_RATIO;
        Self {
            stiffness_n_per_m: stiffness,
            damping_ns_per_m: 2.0 * NORMAL_DAMPING_RATIO * (stiffness * share).sqrt(),
            slip_epsilon_mps: slip_epsilon.max(1e-6),
            ray_height_m: config.road_wheel_radius_m,
        }
    }

    /// Regularised Coulomb friction for a slip `s` (m/s, tangent) under a normal load `n` (N).
    pub fn friction(&self, mu: f64, normal_n: f64, slip: &Vector3<f64>) -> Vector3<f64> {
        -slip * (mu * normal_n / slip.norm().max(self.slip_epsilon_mps))
    }
}

/// The fastest rate at which regularised friction (`μ N / v_ε` per station, in both tangent
/// directions) damps the chassis, per unit `μ / v_ε` (m/s²): the largest eigenvalue of
/// `M⁻¹ Σ N_i J_iᵀ J_i`, where `M` is the chassis body's 6×6 mass matrix (the body alone: an
/// articulated arm only adds inertia, so this bounds the real rate), `J_i` maps the body's
/// twist to the tangential velocity of station `i` and `N_i` are the static loads under the
/// robot's weight (an affine distribution whose resultant passes through the robot's centre
/// of mass: what equal springs under a rigid chassis carry). For a point mass it is `g`; the
/// stations' lever arms about the chassis's centre of mass (yaw, and pitch and roll through
/// the centre of mass's height) raise it.
///
/// No stations (a chassis on a test stand) is no friction: the rate is `g`'s, which only
/// sizes a regularisation nothing uses. Stations whose loads the three balances do not fix
/// (all on one line) and a chassis body without a positive-definite mass matrix are errors.
pub(crate) fn friction_rate(
    chassis: &crate::robot::inertia::RigidInertia,
    robot: &crate::robot::inertia::RigidInertia,
    stations: &[TrackStation],
    gravity_mps2: f64,
) -> Result<f64, super::SimError> {
    use nalgebra::{Matrix3, Matrix6, RowVector6};
    if stations.is_empty() {
        return Ok(gravity_mps2);
    }
    let not_positive = || super::SimError::Model {
        link: "chassis".to_string(),
        problem: format!(
            "the chassis body's mass ({} kg) and inertia are not positive definite: the \
             tracks' friction cannot be sized for it",
            chassis.mass
        ),
    };
    if !(chassis.mass > 0.0) {
        return Err(not_positive());
    }
    let weight = robot.mass * gravity_mps2;
    // Affine loads N_i = a + b x_i + c y_i: Σ N = W, Σ N x = W x_c, Σ N y = W y_c.
    let mut normal = Matrix3::zeros();
    for st in stations {
        let row = Vector3::new(1.0, st.centre.x, st.centre.y);
        normal += row * row.transpose();
    }
    let rhs = Vector3::new(weight, weight * robot.com.x, weight * robot.com.y);
    let coef =
        normal
            .try_inverse()
            .map(|inv| inv * rhs)
            .ok_or_else(|| super::SimError::Config {
                field: "road_wheel_radius_m",
                problem: format!(
                    "the {} track stations lie on one line (the tracks' contact length is no \
                 longer than two road-wheel radii, or the tracks share a centre line): the \
                 loads they carry are not determined",
                    stations.len()
                ),
            })?;
    let mut damping = Matrix6::zeros();
    for st in stations {
        let load = (coef.x + coef.y * st.centre.x + coef.z * st.centre.y).max(0.0);
        let r = st.centre - chassis.com;
        for t in [Vector3::x(), Vector3::y()] {
            let rt = r.cross(&t);
            let j = RowVector6::new(t.x, t.y, t.z, rt.x, rt.y, rt.z);
            damping += j.transpose() * j * load;
        }
    }
    let mut mass = Matrix6::zeros();
    mass.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * chassis.mass));
    mass.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&chassis.inertia);
    let chol = mass.cholesky().ok_or_else(not_positive)?;
    let l_inv = chol
        .l()
        .try_inverse()
        .expect("a Cholesky factor has a positive diagonal");
    let sym = l_inv * damping * l_inv.transpose();
    let sym = (sym + sym.transpose()) * 0.5;
    Ok(sym.symmetric_eigenvalues().max().max(gravity_mps2))
}

/// What one station touches at the start of a step: everything its force needs but the belt
/// speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationContact {
    /// The station's point on the belt in the world.
    pub point: Vector3<f64>,
    /// The ground's normal there (zero when the station is off the ground).
    pub normal: Vector3<f64>,
    /// Normal load (N, ≥ 0).
    pub normal_n: f64,
    /// Friction coefficient there.
    pub mu: f64,
    /// The chassis point's velocity in the ground's tangent plane (m/s).
    pub tangent_velocity: Vector3<f64>,
    /// The belt's forward direction in the ground's tangent plane (unit).
    pub forward: Vector3<f64>,
}

impl StationContact {
    /// The belt's slip over the ground at belt speed `belt` (m/s).
    pub fn slip(&self, belt: f64) -> Vector3<f64> {
        self.tangent_velocity - self.forward * belt
    }

    /// The ground's force on the station at belt speed `belt`: normal load plus friction.
    pub fn force(&self, law: &ContactLaw, belt: f64) -> Vector3<f64> {
        if self.normal_n <= 0.0 {
            return Vector3::zeros();
        }
        self.normal * self.normal_n + law.friction(self.mu, self.normal_n, &self.slip(belt))
    }
}

/// The ground under the stations: the colliders the ray casts look at and the friction
/// patches over them.
pub(crate) struct TrackGround {
    /// Each ground collider and its friction coefficient (the config's, in f64).
    pub colliders: Vec<(ColliderHandle, f64)>,
    pub patches: Vec<FrictionPatch>,
}

impl TrackGround {
    /// Casts a ray down from `height` above `point`; the highest ground hit within `height`
    /// (at or above the point), with its normal and friction.
    fn probe(
        &self,
        colliders: &ColliderSet,
        point: &Vector3<f64>,
        height: f64,
    ) -> Option<(Vector3<f64>, Vector3<f64>, f64)> {
        let origin = point + Vector3::z() * height;
        let ray = Ray::new(vec_f32(&origin), -rapier3d::glamx::Vec3::Z);
        let mut best: Option<(Real, Vector3<f64>, f64)> = None;
        for (handle, friction) in &self.colliders {
            let collider = &colliders[*handle];
            if let Some(hit) = collider.shape().cast_ray_and_get_normal(
                collider.position(),
                &ray,
                height as Real,
                true,
            ) {
                if best.is_none_or(|(toi, ..)| hit.time_of_impact < toi) {
                    best = Some((hit.time_of_impact, vec_f64(hit.normal), *friction));
                }
            }
        }
        best.map(|(toi, normal, friction)| {
            let hit = origin - Vector3::z() * toi as f64;
            // A ray starting inside the ground reports no usable normal: the ground is then
            // taken as level there.
            let normal = if toi > 0.0 && normal.z > 0.0 {
                normal.normalize()
            } else {
                Vector3::z()
            };
            let mu = self
                .patches
                .iter()
                .find(|p| p.contains(hit.x, hit.y))
                .map_or(friction, |p| p.friction);
            (hit, normal, mu)
        })
    }
}

/// The ground forces on the stations of the chassis in one state, and the belt speeds solved
/// with them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrackForces {
    /// `[left, right]`, each station in layout order.
    pub contacts: [Vec<StationContact>; 2],
    /// The ground's force on each station (N, world frame).
    pub forces: [Vec<Vector3<f64>>; 2],
}

/// The chassis's state as the contact model sees it.
pub(crate) struct ChassisKinematics<'a> {
    /// The URDF chassis frame in the world.
    pub pose: Isometry3<f64>,
    /// Velocity of a world point rigidly attached to the chassis.
    pub velocity_at: &'a dyn Fn(&Vector3<f64>) -> Vector3<f64>,
}

/// The contact of every station in the chassis state `chassis`.
pub(crate) fn contacts(
    law: &ContactLaw,
    ground: &TrackGround,
    colliders: &ColliderSet,
    layout: &[Vec<TrackStation>; 2],
    chassis: &ChassisKinematics,
) -> [Vec<StationContact>; 2] {
    let forward_chassis = chassis.pose.rotation * Vector3::x();
    layout.clone().map(|side| {
        side.iter()
            .map(|station| {
                let point = (chassis.pose * Point3::from(station.centre)).coords;
                let v = (chassis.velocity_at)(&point);
                let off = StationContact {
                    point,
                    normal: Vector3::zeros(),
                    normal_n: 0.0,
                    mu: 0.0,
                    tangent_velocity: Vector3::zeros(),
                    forward: forward_chassis,
                };
                let Some((hit, n, mu)) = ground.probe(colliders, &point, law.ray_height_m) else {
                    return off;
                };
                let depth = (hit - point).dot(&n);
                let rate = -v.dot(&n);
                let load = law.stiffness_n_per_m * depth + law.damping_ns_per_m * rate;
                if depth <= 0.0 || load <= 0.0 {
                    return off;
                }
                let f = forward_chassis - n * n.dot(&forward_chassis);
                StationContact {
                    point,
                    normal: n,
                    normal_n: load,
                    mu,
                    tangent_velocity: v - n * n.dot(&v),
                    forward: f.try_normalize(1e-9).unwrap_or(forward_chassis),
                }
            })
            .collect()
    })
}

/// The belt speed after a step of `dt_s` from `belt_mps`, with the servo at `reference_mps`,
/// against the ground friction of `contacts` (one track's stations), by implicit Euler:
/// `m_b (b − b₀)/dt = F_m(b) − F_g(b)`, with `F_m(b) = clamp(gain (r − b), ±F_max)` and `F_g`
/// the friction's component along the belt. Returns `(b, F_m(b))`.
///
/// The residual is strictly increasing in `b` (the friction is the negative gradient of a
/// convex dissipation in the slip; the clamped servo decreases with `b`), so it has one root,
/// bracketed by `b₀ ± dt (F_max + Σ μ N) / m_b`: a Newton iteration kept inside the shrinking
/// bracket (a bisection step where Newton would leave it) converges to it.
pub fn solve_belt(
    law: &ContactLaw,
    contacts: &[StationContact],
    drive: &DriveParameters,
    belt_mps: f64,
    reference_mps: f64,
    dt_s: f64,
) -> (f64, f64) {
    let motor = |b: f64| {
        (drive.gain_ns_per_m * (reference_mps - b)).clamp(-drive.max_force_n, drive.max_force_n)
    };
    let inertia = drive.belt_mass_kg / dt_s;
    // Residual and its derivative.
    let residual = |b: f64| -> (f64, f64) {
        let mut r = inertia * (b - belt_mps);
        let mut dr = inertia;
        for c in contacts.iter().filter(|c| c.normal_n > 0.0) {
            let s = c.slip(b);
            let norm = s.norm();
            let scale = c.mu * c.normal_n;
            let f = &c.forward;
            if norm > law.slip_epsilon_mps {
                // F·f = −μN (s·f)/|s|; d/db with ds/db = −f: μN (1 − (s·f)²/|s|²)/|s|.
                let sf = s.dot(f);
                r += -scale * sf / norm;
                dr += scale * (1.0 - sf * sf / (norm * norm)) / norm;
            } else {
                r += -scale * s.dot(f) / law.slip_epsilon_mps;
                dr += scale / law.slip_epsilon_mps;
            }
        }
        let m = drive.gain_ns_per_m * (reference_mps - b);
        r -= m.clamp(-drive.max_force_n, drive.max_force_n);
        if m.abs() < drive.max_force_n {
            dr += drive.gain_ns_per_m;
        }
        (r, dr)
    };
    let grip: f64 = contacts.iter().map(|c| c.mu * c.normal_n).sum();
    let reach = dt_s * (drive.max_force_n + grip) / drive.belt_mass_kg;
    let (mut lo, mut hi) = (belt_mps - reach - 1e-9, belt_mps + reach + 1e-9);
    // Newton's method safeguarded by bisection (`rtsafe`): a bisection step wherever Newton
    // would leave the bracket or not halve the step.
    let mut b = reference_mps.clamp(lo, hi);
    let (mut r, mut dr) = residual(b);
    if r < 0.0 {
        lo = b;
    } else {
        hi = b;
    }
    let (mut step_old, mut step) = (hi - lo, hi - lo);
    for _ in 0..100 {
        if r == 0.0 {
            break;
        }
        if ((b - hi) * dr - r) * ((b - lo) * dr - r) > 0.0
            || (2.0 * r).abs() > (step_old * dr).abs()
        {
            step_old = step;
            step = 0.5 * (hi - lo);
            b = lo + step;
        } else {
            step_old = step;
            step = r / dr;
            b -= step;
        }
        if step.abs() < 1e-13 * (1.0 + b.abs()) {
            break;
        }
        (r, dr) = residual(b);
        if r < 0.0 {
            lo = b;
        } else {
            hi = b;
        }
    }
    (b, motor(b))
}

/// A track drive's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParameters {
    /// The belt's inertia on its degree of freedom (kg).
    pub belt_mass_kg: f64,
    /// Force limit at the belt (N).
    pub max_force_n: f64,
    /// Speed servo gain (N per m/s).
    pub gain_ns_per_m: f64,
    /// Acceleration limit of the speed reference (m/s²).
    pub max_accel_mps2: f64,
}

impl DriveParameters {
    pub fn new(config: &PlantConfig) -> Self {
        Self {
            belt_mass_kg: config.track_belt_mass_kg,
            max_force_n: config.track_max_force_n,
            gain_ns_per_m: config.track_max_force_n / SERVO_LAG_AT_FULL_FORCE_MPS,
            max_accel_mps2: config.track_max_accel_mps2,
        }
    }
}

/// The state of the two track drives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Drives {
    /// `[left, right]` belt speed (m/s): what the belt does over the ground-facing run, the
    /// encoder reading.
    pub belt_mps: [f64; 2],
    /// The command after the acceleration limit (m/s): the servo's reference.
    pub reference_mps: [f64; 2],
    /// Motor force at the belt in the last physics step (N), positive driving forward.
    pub force_n: [f64; 2],
    /// Whether the force limit holds the belt back: it runs more than
    /// [`BEHIND_TOLERANCE_MPS`] behind its reference.
    pub force_limited: [bool; 2],
}

impl Drives {
    /// Advances both drives by `dt_s` against the stations' contacts, and returns the ground
    /// forces on the stations at the new belt speeds (what the chassis feels in the step).
    pub fn advance(
        &mut self,
        command_mps: [f64; 2],
        law: &ContactLaw,
        drive: &DriveParameters,
        contacts: &[Vec<StationContact>; 2],
        dt_s: f64,
    ) -> [Vec<Vector3<f64>>; 2] {
        let max_step = drive.max_accel_mps2 * dt_s;
        std::array::from_fn(|side| {
            let reference = &mut self.reference_mps[side];
            *reference += (command_mps[side] - *reference).clamp(-max_step, max_step);
            let (belt, force) = solve_belt(
                law,
                &contacts[side],
                drive,
                self.belt_mps[side],
                *reference,
                dt_s,
            );
            self.belt_mps[side] = belt;
            self.force_n[side] = force;
            self.force_limited[side] = (*reference - belt).abs() > BEHIND_TOLERANCE_MPS;
            contacts[side].iter().map(|c| c.force(law, belt)).collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(mass: f64) -> crate::robot::inertia::RigidInertia {
        crate::robot::inertia::RigidInertia {
            mass,
            com: Vector3::new(0.0, 0.0, 0.4),
            inertia: nalgebra::Matrix3::from_diagonal(&Vector3::new(100.0, 150.0, 200.0)),
        }
    }

    fn stations(xs: &[f64]) -> Vec<TrackStation> {
        [-0.5, 0.5]
            .iter()
            .flat_map(|&y| {
                xs.iter().enumerate().map(move |(index, &x)| TrackStation {
                    index,
                    centre: Vector3::new(x, y, 0.0),
                })
            })
            .collect()
    }

    /// Stations spread along the tracks size the friction; stations all at one x (a track no
    /// longer than two road-wheel radii) leave their loads undetermined, and a chassis without
    /// mass has no rate: both are errors that name what to fix, not a default in their place.
    #[test]
    fn friction_rate_refuses_what_it_cannot_size() {
        let g = 9.81;
        let rate = friction_rate(&body(500.0), &body(700.0), &stations(&[-0.6, 0.0, 0.6]), g)
            .expect("spread stations");
        assert!(rate.is_finite() && rate >= g, "{rate}");
        let err =
            friction_rate(&body(500.0), &body(700.0), &stations(&[0.0, 0.0, 0.0]), g).unwrap_err();
        assert!(err.to_string().contains("road_wheel_radius_m"), "{err}");
        let err = friction_rate(&body(0.0), &body(700.0), &stations(&[-0.6, 0.6]), g).unwrap_err();
        assert!(err.to_string().contains("chassis"), "{err}");
        // On a test stand there are no stations and nothing to size.
        assert_eq!(friction_rate(&body(500.0), &body(700.0), &[], g), Ok(g));
    }

    fn law() -> ContactLaw {
        ContactLaw {
            stiffness_n_per_m: 4e5,
            damping_ns_per_m: 1e3,
            slip_epsilon_mps: 0.01,
            ray_height_m: 0.1,
        }
    }

    fn drive() -> DriveParameters {
        DriveParameters {
            belt_mass_kg: 30.0,
            max_force_n: 1000.0,
            gain_ns_per_m: 1e6,
            max_accel_mps2: 2.0,
        }
    }

    /// A level station under load `n`, the chassis point moving at `v` (world x, y).
    fn station(n: f64, v: [f64; 2]) -> StationContact {
        StationContact {
            point: Vector3::zeros(),
            normal: Vector3::z(),
            normal_n: n,
            mu: 0.5,
            tangent_velocity: Vector3::new(v[0], v[1], 0.0),
            forward: Vector3::x(),
        }
    }

    #[test]
    fn friction_opposes_the_slip_and_is_capped_at_mu_n() {
        let law = law();
        for s in [
            Vector3::new(0.3, -0.2, 0.0),
            Vector3::new(-1e-3, 4e-3, 0.0),
            Vector3::new(0.0, 2.0, 0.0),
        ] {
            let f = law.friction(0.5, 1000.0, &s);
            // The angle from its sine (acos of the cosine resolves only ≈ 1e-8 rad).
            let angle = (-s).cross(&f).norm() / (s.norm() * f.norm());
            assert!(
                angle < 1e-12 && (-s).dot(&f) > 0.0,
                "friction {f:?} vs slip {s:?}: {angle} rad"
            );
            assert!(f.norm() <= 500.0 + 1e-9);
            if s.norm() >= law.slip_epsilon_mps {
                assert!((f.norm() - 500.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn belt_follows_its_reference_within_the_force_limit() {
        // A gripping track moving with its belt: no friction, the servo only spins the belt.
        let contacts = [station(1000.0, [0.5, 0.0])];
        let (b, f) = solve_belt(&law(), &contacts, &drive(), 0.5, 0.502, 1e-3);
        // The belt's inertia takes 30 kg · 2 mm/s / 1 ms = 60 N; the slip's friction adds
        // μ N s / v_ε; both within the limit, the servo lags by force / gain.
        assert!((b - (0.502 - f / 1e6)).abs() < 1e-9, "belt {b}");
        assert!(f > 0.0 && f < 1000.0);
        let slip = 0.5 - b;
        let expected = 30.0 * (b - 0.5) / 1e-3 - 0.5 * 1000.0 * slip / 0.01;
        assert!((f - expected).abs() < 1e-6, "force {f} vs {expected}");
    }

    #[test]
    fn at_the_force_limit_the_belt_balances_motor_ground_and_inertia() {
        // Reference far ahead: the motor pushes its limit; the slipping station brakes with
        // μ N = 500 N; the belt gains (1000 − 500) N · 1 ms / 30 kg.
        let contacts = [station(1000.0, [0.0, 0.0])];
        let (b, f) = solve_belt(&law(), &contacts, &drive(), 0.5, 2.0, 1e-3);
        assert_eq!(f, 1000.0);
        assert!((b - (0.5 + 500.0 * 1e-3 / 30.0)).abs() < 1e-9, "belt {b}");
    }

    #[test]
    fn drives_ramp_at_the_acceleration_limit() {
        let mut d = Drives::default();
        let none: [Vec<StationContact>; 2] = [Vec::new(), Vec::new()];
        let law = law();
        let drive = DriveParameters {
            max_accel_mps2: 2.0,
            ..drive()
        };
        d.advance([1.0, -1.0], &law, &drive, &none, 0.1);
        assert!((d.reference_mps[0] - 0.2).abs() < 1e-12);
        assert!((d.reference_mps[1] + 0.2).abs() < 1e-12);
        for _ in 0..10 {
            d.advance([1.0, -1.0], &law, &drive, &none, 0.1);
        }
        assert_eq!(d.reference_mps, [1.0, -1.0]);
        assert!(d.belt_mps[0] > 0.99 && d.belt_mps[1] < -0.99);
        assert_eq!(d.force_limited, [false; 2]);
    }
}
