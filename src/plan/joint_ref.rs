//! Fig. 10: the joint reference q_R from the chassis motion and the nozzle's world path, with
//! q̇_R and q̈_R from the exact time derivatives of the IK.
//!
//! The nozzle point p(t) is given in the world with ṗ, p̈, and its pitch φ_n (θ4 = −φ_n) with
//! its rates. The chassis is a planar rigid body: origin c = (X, Y, 0), heading φ, forward
//! speed v, yaw rate w, and their rates v̇, ẇ; frame {0} sits at `arm_base` b in the chassis
//! frame, axes parallel to it. In frame {0}, with d = p − c and ω = w ẑ:
//!
//! ```text
//! p0 = Rᵀ d − b
//! ṗ0 = Rᵀ (ḋ − ω × d)
//! p̈0 = Rᵀ (d̈ − 2 ω × ḋ − ω̇ × d + ω × (ω × d))
//! ċ = v (cos φ, sin φ, 0),   c̈ = (v̇ cos φ − v w sin φ, v̇ sin φ + v w cos φ, 0)
//! ```
//!
//! q_R is Eq. 2 (elbow up) at p0. Then in cylindrical coordinates of frame {0},
//! θ1 = atan2(y, x) and r = |(x, y)| with their first and second derivatives in closed form,
//! and in the arm plane (r, z) = f(θ2, θ3, θ4) of the corrected Eq. 1, whose Hessian is
//! diagonal (each term depends on one angle):
//!
//! ```text
//! J₂ [θ̇2 θ̇3]ᵀ = [ṙ, ż]ᵀ − ∂f/∂θ4 θ̇4
//! J₂ [θ̈2 θ̈3]ᵀ = [r̈, z̈]ᵀ − ∂f/∂θ4 θ̈4 − Σₖ ∂²f/∂θk² θ̇k²
//! ```
//!
//! with J₂ = ∂f/∂(θ2, θ3), det J₂ = a2 a3 sin(θ3 − θ2) ≠ 0 for ψ inside (0, π). No numerical
//! differentiation: q̇_R and q̈_R are exact for the given motion, which is what keeps them
//! consistent with q_R at every instant and across the seams of [`super::stage1`].

use nalgebra::{Matrix2, Vector2, Vector3, Vector4};

use crate::robot::{IkError, RobotModel};

/// Planar rigid-body motion of the chassis to second order, as the exact derivatives of the
/// IK need it: a [`super::ChassisReference`], or a measured state with the commanded
/// accelerations.
///
/// Not `control::ChassisState`, the measured state the chassis SMC and both plants report:
/// that is first order (pose, forward speed, yaw rate); this adds the accelerations v̇, ẇ and
/// the sideways drift `v_lat` that move frame {0} under the nozzle. It lives in the plan,
/// below the controllers, because the plan's joint reference is computed from it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ChassisMotion {
    pub x: f64,
    pub y: f64,
    pub phi: f64,
    pub v: f64,
    pub w: f64,
    pub v_dot: f64,
    pub w_dot: f64,
    /// Sideways speed of the origin (m/s, + left): zero on a reference, the drift of a
    /// skid-steered chassis when measured. Its rate is taken as zero.
    pub v_lat: f64,
}

impl From<&super::ChassisReference> for ChassisMotion {
    fn from(r: &super::ChassisReference) -> Self {
        Self {
            x: r.x,
            y: r.y,
            phi: r.phi,
            v: r.v,
            w: r.w,
            v_dot: r.v_dot,
            w_dot: r.w_dot,
            v_lat: 0.0,
        }
    }
}

impl ChassisMotion {
    /// The chassis at rest on `path` at arc length `s`, facing along it.
    pub fn at_rest_on(path: &super::ChassisPath, s: f64) -> Self {
        let p = path.at(s);
        Self {
            x: p.x,
            y: p.y,
            phi: p.heading,
            ..Default::default()
        }
    }

    /// World position of a point given in frame {0} (arm base `b` in the chassis frame).
    pub fn to_world(&self, b: &Vector3<f64>, p0: &Vector3<f64>) -> Vector3<f64> {
        let (s, c) = self.phi.sin_cos();
        let local = b + p0;
        Vector3::new(
            self.x + c * local.x - s * local.y,
            self.y + s * local.x + c * local.y,
            local.z,
        )
    }
}

/// Nozzle point P in the world, its velocity and acceleration, and its pitch below the
/// horizontal (θ4 = −pitch) with its rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NozzleTarget {
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
    pub pitch: f64,
    pub pitch_rate: f64,
    pub pitch_acc: f64,
}

/// q_R, q̇_R, q̈_R in paper coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReference {
    pub q: Vector4<f64>,
    pub qd: Vector4<f64>,
    pub qdd: Vector4<f64>,
}

impl JointReference {
    pub fn hold(q: Vector4<f64>) -> Self {
        Self {
            q,
            qd: Vector4::zeros(),
            qdd: Vector4::zeros(),
        }
    }
}

/// The nozzle target expressed in frame {0}: position, velocity, acceleration.
pub fn target_in_arm_frame(
    arm_base: &Vector3<f64>,
    chassis: &ChassisMotion,
    target: &NozzleTarget,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (s, c) = chassis.phi.sin_cos();
    let centre = Vector3::new(chassis.x, chassis.y, 0.0);
    let (v, u, w) = (chassis.v, chassis.v_lat, chassis.w);
    let c_dot = Vector3::new(v * c - u * s, v * s + u * c, 0.0);
    // d/dt of v·fwd + u·left with u̇ = 0: v̇·fwd + v w·left − u w·fwd.
    let c_ddot = Vector3::new(
        (chassis.v_dot - u * w) * c - v * w * s,
        (chassis.v_dot - u * w) * s + v * w * c,
        0.0,
    );
    let omega = Vector3::new(0.0, 0.0, chassis.w);
    let omega_dot = Vector3::new(0.0, 0.0, chassis.w_dot);
    let d = target.p - centre;
    let d_dot = target.v - c_dot;
    let d_ddot = target.a - c_ddot;
    // Rᵀ for a yaw rotation.
    let rt = |u: Vector3<f64>| Vector3::new(c * u.x + s * u.y, -s * u.x + c * u.y, u.z);
    let p0 = rt(d) - arm_base;
    let v0 = rt(d_dot - omega.cross(&d));
    let a0 =
        rt(d_ddot - 2.0 * omega.cross(&d_dot) - omega_dot.cross(&d)
            + omega.cross(&omega.cross(&d)));
    (p0, v0, a0)
}

/// q_R, q̇_R, q̈_R for a nozzle target seen from a moving chassis. With `check_limits` the
/// joint limits are enforced as in [`RobotModel::ik`]; without, only reach is (for the run
/// loop, which follows a plan whose limits were checked beforehand).
pub fn joint_reference(
    model: &RobotModel,
    chassis: &ChassisMotion,
    target: &NozzleTarget,
    check_limits: bool,
) -> Result<JointReference, IkError> {
    let base = Vector3::from(model.chassis.arm_base);
    let (p0, v0, a0) = target_in_arm_frame(&base, chassis, target);
    let q = if check_limits {
        model.ik(&p0, target.pitch)?
    } else {
        model.geometry.ik_unchecked(
            &p0,
            target.pitch,
            (model.limits.psi_min, model.limits.psi_max),
        )?
    };
    let (qd, qdd) = ik_rates(model, &q, &p0, &v0, &a0, target);
    Ok(JointReference { q, qd, qdd })
}

fn ik_rates(
    model: &RobotModel,
    q: &Vector4<f64>,
    p0: &Vector3<f64>,
    v0: &Vector3<f64>,
    a0: &Vector3<f64>,
    target: &NozzleTarget,
) -> (Vector4<f64>, Vector4<f64>) {
    let g = &model.geometry;
    // Cylindrical coordinates of P in frame {0}.
    let (x, y) = (p0.x, p0.y);
    let (xd, yd) = (v0.x, v0.y);
    let (xdd, ydd) = (a0.x, a0.y);
    let r2 = x * x + y * y;
    let r = r2.sqrt();
    let rd = (x * xd + y * yd) / r;
    let t1d = (x * yd - y * xd) / r2;
    let rdd = (xd * xd + yd * yd + x * xdd + y * ydd - rd * rd) / r;
    let t1dd = (x * ydd - y * xdd - 2.0 * r * rd * t1d) / r2;
    // Arm plane.
    let t4d = -target.pitch_rate;
    let t4dd = -target.pitch_acc;
    let (s2, c2) = q[1].sin_cos();
    let (s3, c3) = q[2].sin_cos();
    let (s4, c4) = q[3].sin_cos();
    let j2 = Matrix2::new(-g.a2 * s2, -g.a3 * s3, g.a2 * c2, g.a3 * c3);
    let f4 = Vector2::new(-g.a5 * s4 - g.y5p * c4, g.a5 * c4 - g.y5p * s4);
    let f44 = Vector2::new(-g.a5 * c4 + g.y5p * s4, -g.a5 * s4 - g.y5p * c4);
    let inv = j2
        .try_inverse()
        .expect("det J₂ = a2 a3 sin(θ3 − θ2) ≠ 0 inside the ψ limits");
    let w23 = inv * (Vector2::new(rd, v0.z) - f4 * t4d);
    let (t2d, t3d) = (w23[0], w23[1]);
    let f22 = Vector2::new(-g.a2 * c2, -g.a2 * s2);
    let f33 = Vector2::new(-g.a3 * c3, -g.a3 * s3);
    let rhs =
        Vector2::new(rdd, a0.z) - f4 * t4dd - f22 * t2d * t2d - f33 * t3d * t3d - f44 * t4d * t4d;
    let a23 = inv * rhs;
    (
        Vector4::new(t1d, t2d, t3d, t4d),
        Vector4::new(t1dd, a23[0], a23[1], t4dd),
    )
}
