//! The arm's sliding-mode controller, Eq. 5–7, with M, C, G from [`ArmDynamics`] (the
//! model, never read from the physics engine).
//!
//! ```text
//! e = q_R − q,   s = ė + Λ e                                        (6)
//! τ = M(q) [q̈_R + Λ ė + K sat(s / Φ)] + C(q, q̇) q̇ + G(q)          (7)
//! ```
//!
//! With the exact model, Eq. 5 and Eq. 7 give ṡ = −K sat(s/Φ) − M⁻¹ τ_d for a torque
//! disturbance τ_d: outside the boundary layer |s_i| > Φ_i the surface is reached in finite time
//! if K_i > |(M⁻¹ τ_d)_i|, inside it s obeys ṡ = −(K/Φ) s − M⁻¹ τ_d and stays within
//! |M⁻¹ τ_d| Φ / K < Φ.
//!
//! # Boundary layer, not the sign function
//!
//! The paper writes sign(s). In a sampled loop (1 kHz here, torque held between samples) the
//! sign function makes τ jump by 2 M K at every sample once s is near zero: with K = 2 rad/s²
//! and M ≈ 40 kg·m² that is ±80 N·m on joints B and D at 500 Hz, which excites everything the
//! model leaves out (gear backlash, link flexibility, the physics engine's joint solver). The
//! boundary layer replaces sign(s) by sat(s/Φ): a linear feedback of bandwidth K/Φ inside the
//! layer, the sign function outside. K/Φ is kept at 100 1/s, a tenth of the control rate,
//! so the sampled loop stays well damped. `boundary_layer = 0` gives the paper's sign
//! function; [`super::chatter`] measures the difference (tests/control_smc.rs).

use nalgebra::Vector4;
use serde::{Deserialize, Serialize};

use super::error::ControlError;
use crate::plan::JointReference;
use crate::robot::ArmDynamics;

/// Gains of Eq. 6–7, per joint θ1…θ4 (scenario `[arm.smc]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ArmSmcGains {
    /// Λ: slope of the sliding surface (1/s). 25 1/s puts the error's time constant at 40 ms.
    pub lambda: [f64; 4],
    /// K: switching gain (rad/s²); must exceed the largest |M⁻¹ τ_d| the disturbance causes.
    pub k: [f64; 4],
    /// Φ: half-width of the boundary layer (rad/s); 0 selects the sign function.
    pub boundary_layer: [f64; 4],
}

impl Default for ArmSmcGains {
    fn default() -> Self {
        let k = [2.0, 2.0, 2.0, 4.0];
        Self {
            lambda: [25.0; 4],
            k,
            // K/Φ = 100 1/s.
            boundary_layer: k.map(|k| k / 100.0),
        }
    }
}

impl ArmSmcGains {
    pub fn validate(&self) -> Result<(), ControlError> {
        for i in 0..4 {
            for (field, value, zero_ok) in [
                ("lambda", self.lambda[i], false),
                ("k", self.k[i], false),
                ("boundary_layer", self.boundary_layer[i], true),
            ] {
                let ok = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
                if !ok {
                    return Err(ControlError::Gain {
                        section: None,
                        field,
                        index: i,
                        value,
                        expected: if zero_ok { "≥ 0" } else { "> 0" },
                    });
                }
            }
        }
        Ok(())
    }
}

/// sat(s/Φ), or sign(s) for Φ = 0.
#[inline]
pub fn sat(s: f64, phi: f64) -> f64 {
    if phi > 0.0 {
        (s / phi).clamp(-1.0, 1.0)
    } else if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One evaluation of Eq. 6–7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSmcOutput {
    /// Joint torques τ (N·m), paper coordinates, before any actuator saturation.
    pub tau: Vector4<f64>,
    pub e: Vector4<f64>,
    pub e_dot: Vector4<f64>,
    pub s: Vector4<f64>,
}

/// The arm controller: stateless, the gains only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmSmc {
    pub gains: ArmSmcGains,
}

impl ArmSmc {
    pub fn new(gains: ArmSmcGains) -> Result<Self, ControlError> {
        gains.validate()?;
        Ok(Self { gains })
    }

    /// τ for the measured (q, q̇) and the reference (q_R, q̇_R, q̈_R).
    pub fn update(
        &self,
        dynamics: &ArmDynamics,
        q: &Vector4<f64>,
        qd: &Vector4<f64>,
        reference: &JointReference,
    ) -> ArmSmcOutput {
        let g = &self.gains;
        let lambda = Vector4::from(g.lambda);
        let e = reference.q - q;
        let e_dot = reference.qd - qd;
        let s = e_dot + lambda.component_mul(&e);
        let switching = Vector4::from_fn(|i, _| g.k[i] * sat(s[i], g.boundary_layer[i]));
        let d = dynamics.evaluate(q, qd);
        let tau = d.m * (reference.qdd + lambda.component_mul(&e_dot) + switching) + d.c * qd + d.g;
        ArmSmcOutput { tau, e, e_dot, s }
    }
}
