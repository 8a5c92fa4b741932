//! The track force model ([`super::tracks`]) against the classical results of skid steering
//! (Wong, *Theory of Ground Vehicles*, the chapter on the steering of tracked vehicles), for
//! the robot's own contact length L, tread B, weight W and friction μ.
//!
//! Three levels are compared, each with what it assumes:
//! * **theory**: a rigid vehicle on two contact strips of length L at ±B/2, uniform pressure
//!   W/(2L) per unit length, no rolling resistance (the force model has none), the shear
//!   stress opposite the local sliding velocity with magnitude μp (Coulomb, the K → 0 limit)
//!   or μp(1 − e^(−j/K)) (Janosi–Hanamoto, `j` the shear displacement a track element has
//!   gathered since it touched down); quasi-static (no centrifugal force) unless said;
//!   integrated along the strips numerically ([`Contact::strips`]);
//! * **force model**: the same equations on the plant's own contact stations, with the loads
//!   they carry at rest and the plant's friction law ([`super::tracks::ContactLaw::friction`],
//!   regularised below `v_ε`), solved for the steady state ([`solve_steady`]);
//! * **Rapier plant**: the whole plant (articulated arm held in its carry pose, the spring
//!   stations' load transfer, the belts' drives) driven at constant belt speeds until steady
//!   ([`super::identify::steady`]).
//!
//! The closed forms of the simple theory (moment of turning resistance μWL/4, sprocket
//! thrusts ±μWL/(4B), the turning centre's forward shift s₀ = L a_y/(2 μ g) and the sliding
//! limit a_y = μ g) assume in addition that the lateral resistance is fully developed
//! everywhere, whatever the longitudinal slip: [`Contact::pure_lateral_moment`] evaluates the
//! stations under that assumption too, so that each step from theory to plant changes one
//! assumption.

use nalgebra::{Matrix3, Vector3, Vector4};
use serde::Serialize;

use super::config::PlantConfig;
use super::error::SimError;
use super::identify::{steady, Steady};
use super::tracks::ContactLaw;
use crate::robot::RobotModel;

/// Points per strip of the theory's numerical integration. The Coulomb moment of a strip
/// converges as 1/n²; 400 points put the quadrature error below 1e-5 relative.
pub const STRIP_POINTS: usize = 400;

/// How the ground's shear stress follows the sliding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// μ N opposite the sliding velocity, regularised below `eps` m/s (theory: tiny).
    Coulomb { eps_mps: f64 },
    /// The force model's own law (`ContactLaw::friction`).
    Model(ContactLaw),
    /// Janosi–Hanamoto: μ N (1 − e^(−|j|/K)) opposite the sliding velocity.
    JanosiHanamoto { k_m: f64 },
}

/// The contact points of both tracks, relative to the centre of mass (chassis axes), each
/// with its normal load, ordered rear to front on each side.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// `[left, right]`: (x, y, load N).
    pub points: [Vec<(f64, f64, f64)>; 2],
    pub mu: f64,
    /// The mass whose centripetal force the ground must give in a steady turn (kg); 0 for
    /// the quasi-static theory.
    pub mass_kg: f64,
    /// The contact length the strips span (m), for the theory's track-entry point.
    pub length_m: f64,
    /// The chassis reference point relative to the centre of mass (x, y; m).
    pub reference_m: [f64; 2],
}

/// A steady turn at belt speeds `[left, right]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyTurn {
    pub belt_mps: [f64; 2],
    /// Velocity of the centre of mass: forward, sideways (+ left); yaw rate.
    pub v_mps: f64,
    pub v_lateral_mps: f64,
    pub w_radps: f64,
    /// The ground's longitudinal force on each track (N): the sprocket thrust.
    pub thrust_n: [f64; 2],
    /// Velocity (forward, sideways) of the chassis reference point: midway between the
    /// tracks, on the ground under the geometric centre.
    pub reference_v_mps: [f64; 2],
}

impl SteadyTurn {
    /// Radius of the chassis reference point's path (m, + left): the vehicle's turning
    /// radius, as the kinematic R = (B/2)(1 + ρ)/(1 − ρ) counts it.
    pub fn radius_m(&self) -> f64 {
        let [v, vy] = self.reference_v_mps;
        v.hypot(vy) * v.signum() / self.w_radps
    }

    /// The turning centre's distance ahead of the centre of mass (m): x_ICR = −v_y / w.
    pub fn x_icr_m(&self) -> f64 {
        -self.v_lateral_mps / self.w_radps
    }

    /// Lateral acceleration of the centre of mass (m/s²).
    pub fn lateral_accel_mps2(&self) -> f64 {
        self.w_radps * self.v_mps.hypot(self.v_lateral_mps)
    }
}

impl Contact {
    /// The theory's two uniform strips of length `length` at ±`tread`/2 carrying `weight`.
    pub fn strips(length: f64, tread: f64, weight_n: f64, mu: f64, mass_kg: f64) -> Self {
        let n = STRIP_POINTS;
        let side = |y: f64| {
            (0..n)
                .map(|k| {
                    let x = -length / 2.0 + (k as f64 + 0.5) * length / n as f64;
                    (x, y, weight_n / (2 * n) as f64)
                })
                .collect()
        };
        Self {
            points: [side(tread / 2.0), side(-tread / 2.0)],
            mu,
            mass_kg,
            length_m: length,
            reference_m: [0.0, 0.0],
        }
    }

    /// Total normal load (N).
    pub fn weight_n(&self) -> f64 {
        self.points.iter().flatten().map(|p| p.2).sum()
    }

    /// The moment of turning resistance about the centre of mass when every point slides
    /// purely sideways at full friction, turning about the point `x_turn` (m ahead of the
    /// centre of mass): Σ μ N |x − x_turn|. For the uniform strips and x_turn = 0 it is
    /// μ W L / 4.
    pub fn pure_lateral_moment(&self, law: &Friction, x_turn: f64) -> f64 {
        self.points
            .iter()
            .flatten()
            .map(|&(x, _, n)| {
                // A large sideways slip, one way ahead of the turning point and the other
                // behind: the law's magnitude, whatever its regularisation.
                let slip = Vector3::new(0.0, (x - x_turn).signum() * 10.0, 0.0);
                let f = point_force(law, self.mu, n, &slip, f64::INFINITY);
                -(x - x_turn) * f.y
            })
            .sum()
    }

    /// Sum of the ground's forces on the chassis at centre-of-mass velocity `(v, v_y)`,
    /// yaw rate `w` and belt speeds `belts`: (F_x, F_y, M_z about the centre of mass,
    /// longitudinal force per track).
    pub fn forces(
        &self,
        law: &Friction,
        u: &Vector3<f64>,
        belts: [f64; 2],
    ) -> ([f64; 3], [f64; 2]) {
        let (v, vy, w) = (u.x, u.y, u.z);
        let mut total = [0.0; 3];
        let mut thrust = [0.0; 2];
        for (side, points) in self.points.iter().enumerate() {
            let b = belts[side];
            let slip_at = |x: f64, y: f64| Vector3::new(v - w * y - b, vy + w * x, 0.0);
            // Janosi–Hanamoto: shear displacement gathered from where the belt touches down
            // (the front for a belt running backwards under the chassis, b > 0).
            let order: Vec<usize> = if b >= 0.0 {
                (0..points.len()).rev().collect()
            } else {
                (0..points.len()).collect()
            };
            let mut j = Vector3::zeros();
            let mut prev: Option<(f64, Vector3<f64>)> = None;
            for &i in &order {
                let (x, y, n) = points[i];
                let s = slip_at(x, y);
                match prev {
                    None => {
                        let entry = if b >= 0.0 {
                            self.length_m / 2.0
                        } else {
                            -self.length_m / 2.0
                        };
                        j += s * ((entry - x).abs() / b.abs().max(1e-12));
                    }
                    Some((px, ps)) => {
                        j += (s + ps) * 0.5 * ((px - x).abs() / b.abs().max(1e-12));
                    }
                }
                prev = Some((x, s));
                let f = point_force(law, self.mu, n, &s, j.norm());
                total[0] += f.x;
                total[1] += f.y;
                total[2] += x * f.y - y * f.x;
                thrust[side] += f.x;
            }
        }
        (total, thrust)
    }

    /// The steady-state residual, scaled to O(1): the centripetal force is the ground's.
    fn residual(&self, law: &Friction, u: &Vector3<f64>, belts: [f64; 2]) -> Vector3<f64> {
        let (f, _) = self.forces(law, u, belts);
        let scale = self.mu * self.weight_n();
        let m = self.mass_kg;
        Vector3::new(
            (f[0] + m * u.z * u.y) / scale,
            (f[1] - m * u.z * u.x) / scale,
            f[2] / (scale * self.length_m),
        )
    }
}

/// The ground's force on one point of load `n` sliding at `slip` with shear displacement
/// `j` (only Janosi–Hanamoto reads it).
fn point_force(law: &Friction, mu: f64, n: f64, slip: &Vector3<f64>, j: f64) -> Vector3<f64> {
    match law {
        Friction::Coulomb { eps_mps } => -slip * (mu * n / slip.norm().max(*eps_mps)),
        Friction::Model(law) => law.friction(mu, n, slip),
        Friction::JanosiHanamoto { k_m } => {
            let norm = slip.norm();
            if norm < 1e-12 {
                return Vector3::zeros();
            }
            -slip / norm * (mu * n * (1.0 - (-j / k_m).exp()))
        }
    }
}

/// The steady turn of `contact` under `law` at belt speeds `belts` (left, right): Newton's
/// method on the three balances (forces along and across, moment about the centre of mass)
/// with a numerical Jacobian and a halving line search, from the kinematic turn slowed by
/// half. None when it does not converge (no steady turn: the vehicle slides out).
pub fn solve_steady(
    contact: &Contact,
    law: &Friction,
    belts: [f64; 2],
    tread: f64,
) -> Option<SteadyTurn> {
    let speed = belts[0].abs().max(belts[1].abs()).max(1e-6);
    let mut u = Vector3::new(
        0.5 * (belts[0] + belts[1]),
        0.0,
        (belts[1] - belts[0]) / tread / 1.5,
    );
    let mut r = contact.residual(law, &u, belts);
    for _ in 0..200 {
        if r.norm() < 1e-11 {
            break;
        }
        let mut jac = Matrix3::zeros();
        for k in 0..3 {
            let h = 1e-7 * speed * if k == 2 { 1.0 / tread } else { 1.0 };
            let mut up = u;
            let mut dn = u;
            up[k] += h;
            dn[k] -= h;
            let d =
                (contact.residual(law, &up, belts) - contact.residual(law, &dn, belts)) / (2.0 * h);
            jac.set_column(k, &d);
        }
        let step = jac.lu().solve(&(-r))?;
        let mut t = 1.0;
        loop {
            let trial = u + step * t;
            let rt = contact.residual(law, &trial, belts);
            if rt.norm() < r.norm() || t < 1e-6 {
                u = trial;
                r = rt;
                break;
            }
            t *= 0.5;
        }
    }
    if r.norm() > 1e-7 || !u.iter().all(|x| x.is_finite()) {
        return None;
    }
    let (_, thrust) = contact.forces(law, &u, belts);
    let [rx, ry] = contact.reference_m;
    Some(SteadyTurn {
        belt_mps: belts,
        v_mps: u.x,
        v_lateral_mps: u.y,
        w_radps: u.z,
        thrust_n: thrust,
        reference_v_mps: [u.x - u.z * ry, u.y + u.z * rx],
    })
}

/// Belt speeds `[left, right]` for a left turn at outer speed `outer` and ratio
/// ρ = inner / outer.
pub fn belts_for_ratio(outer: f64, ratio: f64) -> [f64; 2] {
    [outer * ratio, outer]
}

/// The kinematic (no-slip) turn at ratio ρ: radius of the centre line R = (B/2)(1 + ρ)/(1 − ρ)
/// and yaw rate w = b_o (1 − ρ)/B.
pub fn kinematic(ratio: f64, outer: f64, tread: f64) -> (f64, f64) {
    (
        tread / 2.0 * (1.0 + ratio) / (1.0 - ratio),
        outer * (1.0 - ratio) / tread,
    )
}

/// The robot's own figures that the theory takes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Chassis {
    /// Track contact length L (the URDF track's length) and tread B (gauge) (m).
    pub length_m: f64,
    pub tread_m: f64,
    /// The stations' span (first to last, m), their number per track and their mean
    /// distance from the track's middle (m).
    pub station_span_m: f64,
    pub stations_per_track: usize,
    pub station_mean_lever_m: f64,
    pub mass_kg: f64,
    pub weight_n: f64,
    pub mu: f64,
    pub g: f64,
    /// Centre of mass (with the payload, arm in the carry pose) in the chassis frame (m).
    pub com_m: [f64; 3],
    /// The force model's slip speed below which friction is viscous (m/s).
    pub slip_epsilon_mps: f64,
}

/// The plant's stations with the loads they carry at rest (the plant settled for
/// [`super::identify::SETTLE_S`] with the belts still), relative to the robot's centre of
/// mass; and the chassis figures.
pub fn plant_contact(
    model: &RobotModel,
    config: &PlantConfig,
    q_carry: &Vector4<f64>,
) -> Result<(Chassis, Contact, ContactLaw), SimError> {
    let rest = steady(model, config, q_carry, [0.0, 0.0])?;
    let holder = super::identify::Holder::new(model, config, q_carry)?;
    let law = holder.plant.contact_law();
    let layout = super::tracks::layout(model, config);
    let mut whole = super::slip_record::robot_inertia(model, q_carry);
    if config.payload_kg > 0.0 {
        let u = crate::robot::coords::to_urdf(q_carry);
        let values: std::collections::BTreeMap<&str, f64> = crate::robot::model::ARM_JOINTS
            .iter()
            .zip(u.iter())
            .map(|(n, v)| (*n, *v))
            .collect();
        let poses = model.link_poses(&values);
        let nozzle = poses[crate::robot::model::NOZZLE_LINK].translation.vector;
        whole = whole.combined(&crate::robot::inertia::RigidInertia::point_mass(
            config.payload_kg,
            nozzle,
        ));
    }
    let com = whole.com;
    let points = std::array::from_fn(|side| {
        layout[side]
            .iter()
            .zip(&rest.loads_n[side])
            .map(|(st, &n)| (st.centre.x - com.x, st.centre.y - com.y, n))
            .collect()
    });
    let span = layout[0].last().map_or(0.0, |l| l.centre.x) - layout[0][0].centre.x;
    let chassis = Chassis {
        length_m: model.chassis.track_length,
        tread_m: model.chassis.track_gauge,
        station_span_m: span,
        stations_per_track: layout[0].len(),
        station_mean_lever_m: layout[0].iter().map(|st| st.centre.x.abs()).sum::<f64>()
            / layout[0].len().max(1) as f64,
        mass_kg: whole.mass,
        weight_n: whole.mass * config.gravity_mps2,
        mu: config.ground_friction,
        g: config.gravity_mps2,
        com_m: [com.x, com.y, com.z],
        slip_epsilon_mps: law.slip_epsilon_mps,
    };
    let contact = Contact {
        points,
        mu: config.ground_friction,
        mass_kg: whole.mass,
        length_m: model.chassis.track_length,
        reference_m: [-com.x, -com.y],
    };
    Ok((chassis, contact, law))
}

/// The Rapier plant's steady turn at belt speeds `belts`, as a [`SteadyTurn`] of its centre
/// of mass (`com` in the chassis frame).
pub fn plant_turn(
    model: &RobotModel,
    config: &PlantConfig,
    q_carry: &Vector4<f64>,
    com: &[f64; 3],
    belts: [f64; 2],
) -> Result<(SteadyTurn, Steady), SimError> {
    let m = steady(model, config, q_carry, belts)?;
    // The reference point is the chassis origin; the centre of mass is at (x_c, y_c).
    let (v, vy) = (
        m.v_mps - m.w_radps * com[1],
        m.v_lateral_mps + m.w_radps * com[0],
    );
    Ok((
        SteadyTurn {
            belt_mps: m.belt_mps,
            v_mps: v,
            v_lateral_mps: vy,
            w_radps: m.w_radps,
            thrust_n: m.force_n,
            reference_v_mps: [m.v_mps, m.v_lateral_mps],
        },
        m,
    ))
}
