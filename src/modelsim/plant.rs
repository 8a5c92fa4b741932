//! The model-only plant: Eq. 5 for the arm and Eq. 9 with the unicycle kinematics for the
//! chassis, integrated with RK4, behind the loop's [`Plant`] interface.
//!
//! # What it leaves out
//!
//! Eq. 5 with M, C, G of a fixed base: the chassis' acceleration and yaw rate do not act on
//! the arm here, and the arm's reaction does not act on the chassis (the physics plant has
//! both). The chassis obeys Eq. 9 exactly: no slip, no track dynamics.

use nalgebra::Vector4;

use super::disturbance::DisturbanceSignal;
use crate::control::ChassisState;
use crate::control_loop::{Actuation, Plant, Sensed};
use crate::robot::ArmDynamics;

/// State vector: chassis x, y, φ, v, w, then q (4), then q̇ (4).
type State = [f64; 13];

/// Eq. 5 + Eq. 9 with RK4 and a zero-order hold on the command.
#[derive(Debug, Clone)]
pub struct ModelPlant {
    t: f64,
    x: State,
    dynamics: ArmDynamics,
    disturbance: DisturbanceSignal,
    tau_max: Option<[f64; 4]>,
    substeps: usize,
    applied: Vector4<f64>,
}

impl ModelPlant {
    /// `tau_max`: saturate the joint torques at these bounds (None: apply them as computed).
    pub fn new(
        dynamics: ArmDynamics,
        chassis: ChassisState,
        q: Vector4<f64>,
        qd: Vector4<f64>,
        disturbance: DisturbanceSignal,
        tau_max: Option<[f64; 4]>,
        substeps: usize,
    ) -> Self {
        let mut x = [0.0; 13];
        x[..5].copy_from_slice(&[chassis.x, chassis.y, chassis.phi, chassis.v, chassis.w]);
        x[5..9].copy_from_slice(q.as_slice());
        x[9..].copy_from_slice(qd.as_slice());
        Self {
            t: 0.0,
            x,
            dynamics,
            disturbance,
            tau_max,
            substeps: substeps.max(1),
            applied: Vector4::zeros(),
        }
    }

    fn derivative(&self, t: f64, x: &State, tau: &Vector4<f64>, accel: [f64; 2]) -> State {
        let f = self.disturbance.chassis(t);
        let tau_d = Vector4::from(self.disturbance.arm(t));
        let (phi, v, w) = (x[2], x[3], x[4]);
        let q = Vector4::new(x[5], x[6], x[7], x[8]);
        let qd = Vector4::new(x[9], x[10], x[11], x[12]);
        let qdd = self
            .dynamics
            .acceleration(&q, &qd, &(tau + tau_d))
            .unwrap_or_else(|| Vector4::repeat(f64::NAN));
        let mut dx = [0.0; 13];
        dx[0] = v * phi.cos();
        dx[1] = v * phi.sin();
        dx[2] = w;
        dx[3] = accel[0] - f[0];
        dx[4] = accel[1] - f[1];
        dx[5..9].copy_from_slice(qd.as_slice());
        dx[9..].copy_from_slice(qdd.as_slice());
        dx
    }
}

fn axpy(x: &State, h: f64, k: &State) -> State {
    std::array::from_fn(|i| x[i] + h * k[i])
}

impl Plant for ModelPlant {
    fn sense(&self) -> Sensed {
        let x = &self.x;
        Sensed {
            t: self.t,
            chassis: ChassisState {
                x: x[0],
                y: x[1],
                phi: x[2],
                v: x[3],
                w: x[4],
            },
            v_lateral: 0.0,
            q: Vector4::new(x[5], x[6], x[7], x[8]),
            qd: Vector4::new(x[9], x[10], x[11], x[12]),
        }
    }

    fn step(&mut self, command: &Actuation, dt: f64) {
        let tau = match self.tau_max {
            Some(max) => Vector4::from_fn(|i, _| command.tau[i].clamp(-max[i], max[i])),
            None => command.tau,
        };
        self.applied = tau;
        let accel = command.chassis_accel;
        let h = dt / self.substeps as f64;
        for _ in 0..self.substeps {
            let (t, x) = (self.t, self.x);
            let k1 = self.derivative(t, &x, &tau, accel);
            let k2 = self.derivative(t + 0.5 * h, &axpy(&x, 0.5 * h, &k1), &tau, accel);
            let k3 = self.derivative(t + 0.5 * h, &axpy(&x, 0.5 * h, &k2), &tau, accel);
            let k4 = self.derivative(t + h, &axpy(&x, h, &k3), &tau, accel);
            self.x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            self.t += h;
        }
    }

    fn applied_tau(&self) -> Vector4<f64> {
        self.applied
    }
}
