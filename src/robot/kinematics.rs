//! Kinematics of the palletizing arm in the paper's absolute-angle coordinates
//! q = [θ1, θ2, θ3, θ4], in frame {0} (arm base on the chassis deck).
//!
//! Corrected Eq. (1):
//!   r = a1 + a2 cos θ2 + a3 cos θ3 + a4 + a5 cos θ4 − y5P sin θ4
//!   z = d1 + a2 sin θ2 + a3 sin θ3 + a5 sin θ4 + y5P cos θ4
//!   x = r cos θ1,  y = r sin θ1
//! IK is Eq. (2), the elbow-up two-link solution, with θ4 = −φ.

use nalgebra::{Isometry3, Matrix3x4, Translation3, UnitQuaternion, Vector3, Vector4};

use super::model::{ArmGeometry, ArmLimits, RobotModel};

/// Names of the paper coordinates, for messages.
pub const Q_NAMES: [&str; 4] = [
    "θ1 (joint A)",
    "θ2 (joint B)",
    "θ3 (joint D)",
    "θ4 (joint G)",
];

/// Limits are checked with this slack so that values printed with 8 digits still pass.
const LIMIT_SLACK: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError {
    #[error("target is not a finite point")]
    NotFinite,
    #[error(
        "out of reach: the wrist centre is {distance_m:.4} m from joint B, the arm spans \
         [{r_min_m:.4}, {r_max_m:.4}] m"
    )]
    OutOfReach {
        distance_m: f64,
        r_min_m: f64,
        r_max_m: f64,
    },
    #[error("{joint} = {value_deg:.2}° is outside its limits [{lower_deg:.2}°, {upper_deg:.2}°]")]
    JointLimit {
        joint: &'static str,
        value_deg: f64,
        lower_deg: f64,
        upper_deg: f64,
    },
}

impl ArmGeometry {
    /// (r, z) of the nozzle point P in the arm plane.
    #[inline]
    pub fn nozzle_rz(&self, q: &Vector4<f64>) -> (f64, f64) {
        let (s2, c2) = q[1].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let (s4, c4) = q[3].sin_cos();
        (
            self.a1 + self.a2 * c2 + self.a3 * c3 + self.a4 + self.a5 * c4 - self.y5p * s4,
            self.d1 + self.a2 * s2 + self.a3 * s3 + self.a5 * s4 + self.y5p * c4,
        )
    }

    /// Nozzle point P in frame {0} (corrected Eq. 1).
    #[inline]
    pub fn fk(&self, q: &Vector4<f64>) -> Vector3<f64> {
        let (r, z) = self.nozzle_rz(q);
        let (s1, c1) = q[0].sin_cos();
        Vector3::new(r * c1, r * s1, z)
    }

    /// ∂P/∂q, 3×4, in frame {0}.
    pub fn jacobian(&self, q: &Vector4<f64>) -> Matrix3x4<f64> {
        let (r, _) = self.nozzle_rz(q);
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let (s4, c4) = q[3].sin_cos();
        let dr = [-self.a2 * s2, -self.a3 * s3, -self.a5 * s4 - self.y5p * c4];
        let dz = [self.a2 * c2, self.a3 * c3, self.a5 * c4 - self.y5p * s4];
        Matrix3x4::new(
            -r * s1,
            c1 * dr[0],
            c1 * dr[1],
            c1 * dr[2],
            r * c1,
            s1 * dr[0],
            s1 * dr[1],
            s1 * dr[2],
            0.0,
            dz[0],
            dz[1],
            dz[2],
        )
    }

    /// Distance from joint B to the wrist joint G for an angle ψ between links 2 and 3.
    pub fn shoulder_to_wrist(&self, psi: f64) -> f64 {
        (self.a2 * self.a2 + self.a3 * self.a3 - 2.0 * self.a2 * self.a3 * psi.cos()).sqrt()
    }

    /// Elbow-up IK (Eq. 2) without limit checks beyond reach; `phi` is the nozzle's downward
    /// pitch (θ4 = −φ). Returns q with θ1 = atan2(y, x).
    pub fn ik_unchecked(
        &self,
        target: &Vector3<f64>,
        phi: f64,
        psi_range: (f64, f64),
    ) -> Result<Vector4<f64>, IkError> {
        if !(target.iter().all(|v| v.is_finite()) && phi.is_finite()) {
            return Err(IkError::NotFinite);
        }
        let theta1 = target.y.atan2(target.x);
        let theta4 = -phi;
        let (s4, c4) = theta4.sin_cos();
        let r_p = target.x.hypot(target.y);
        let dr2 = r_p - self.a1 + self.y5p * s4 - self.a4 - self.a5 * c4;
        let dz2 = target.z - self.d1 - self.a5 * s4 - self.y5p * c4;
        let rho2 = dr2 * dr2 + dz2 * dz2;
        let rho = rho2.sqrt();
        let (r_min, r_max) = (
            self.shoulder_to_wrist(psi_range.0),
            self.shoulder_to_wrist(psi_range.1),
        );
        if !(rho >= r_min - 1e-12 && rho <= r_max + 1e-12) {
            return Err(IkError::OutOfReach {
                distance_m: rho,
                r_min_m: r_min,
                r_max_m: r_max,
            });
        }
        let (a2, a3) = (self.a2, self.a3);
        let base = dz2.atan2(dr2);
        let clamp = |v: f64| v.clamp(-1.0, 1.0);
        let theta2 = clamp((rho2 + a2 * a2 - a3 * a3) / (2.0 * a2 * rho)).acos() + base;
        let theta3 = -clamp((rho2 + a3 * a3 - a2 * a2) / (2.0 * a3 * rho)).acos() + base;
        Ok(Vector4::new(theta1, theta2, theta3, theta4))
    }
}

impl ArmLimits {
    /// ψ = π − (θ2 − θ3).
    pub fn psi(q: &Vector4<f64>) -> f64 {
        std::f64::consts::PI - (q[1] - q[2])
    }

    /// The first joint (or ψ) outside its range.
    pub fn check(&self, q: &Vector4<f64>) -> Result<(), IkError> {
        for i in 0..4 {
            if !(q[i] >= self.q_lower[i] - LIMIT_SLACK && q[i] <= self.q_upper[i] + LIMIT_SLACK) {
                return Err(IkError::JointLimit {
                    joint: Q_NAMES[i],
                    value_deg: q[i].to_degrees(),
                    lower_deg: self.q_lower[i].to_degrees(),
                    upper_deg: self.q_upper[i].to_degrees(),
                });
            }
        }
        let psi = Self::psi(q);
        if !(psi >= self.psi_min - LIMIT_SLACK && psi <= self.psi_max + LIMIT_SLACK) {
            return Err(IkError::JointLimit {
                joint: "ψ (angle between links 2 and 3)",
                value_deg: psi.to_degrees(),
                lower_deg: self.psi_min.to_degrees(),
                upper_deg: self.psi_max.to_degrees(),
            });
        }
        Ok(())
    }
}

impl RobotModel {
    /// Nozzle point P in frame {0}.
    pub fn fk(&self, q: &Vector4<f64>) -> Vector3<f64> {
        self.geometry.fk(q)
    }

    /// IK with every limit checked: an error, never NaN, for a target out of reach or limits.
    pub fn ik(&self, target: &Vector3<f64>, phi: f64) -> Result<Vector4<f64>, IkError> {
        let q =
            self.geometry
                .ik_unchecked(target, phi, (self.limits.psi_min, self.limits.psi_max))?;
        self.limits.check(&q)?;
        Ok(q)
    }

    /// Pose of the nozzle frame in frame {0}; its +x is the spray axis.
    pub fn nozzle_pose(&self, q: &Vector4<f64>) -> Isometry3<f64> {
        let p = self.geometry.fk(q);
        // link_5's orientation: yaw θ1, then pitch θ4 about −y.
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[0])
            * UnitQuaternion::from_axis_angle(&-Vector3::y_axis(), q[3])
            * self.nozzle_mount.rotation;
        Isometry3::from_parts(Translation3::from(p), rotation)
    }

    /// How far the spray axis points below link 5's own direction (rad): the nozzle's mount
    /// pitch in the URDF. The spray points `θ4 = tilt − pitch` for a spray `pitch` below the
    /// outward horizontal, so the arm sprays pitches in [tilt − θ4max, tilt − θ4min].
    pub fn spray_tilt(&self) -> f64 {
        let axis = self.nozzle_mount.rotation * Vector3::x();
        (-axis.z).atan2(axis.x)
    }

    /// θ4 for a spray `pitch` (rad) below the outward horizontal (> π/2: back towards the
    /// turret).
    pub fn theta4_for_spray_pitch(&self, pitch: f64) -> f64 {
        self.spray_tilt() - pitch
    }

    /// r_min and r_max: the shoulder-to-wrist span allowed by ψ's limits.
    pub fn reach(&self) -> (f64, f64) {
        (
            self.geometry.shoulder_to_wrist(self.limits.psi_min),
            self.geometry.shoulder_to_wrist(self.limits.psi_max),
        )
    }
}
