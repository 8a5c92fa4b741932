//! The physics plant behind the control loop's [`control_loop::Plant`] interface, so the loop
//! that drives the model-only plant (and the mission) drives the Rapier plant unchanged.
//!
//! `sense` hands over the sensor reading (noisy if configured), `step` applies the arm
//! torques and the track speed command through [`Plant::step`]; the chassis acceleration
//! command, which only the model-only plant consumes, is ignored. The trait's `step` cannot
//! return an error: a refused command or a diverged state stops the plant (later steps do
//! nothing) and is kept in [`Plant::fault`]; `sense` then reads NaN, so the loop stops too.
//! The heading is handed over unwrapped ([`Plant::heading_unwrapped`]): the controllers
//! compare it directly with trajectory II's reference heading, which grows by 2π per lap.

use nalgebra::Vector4;

use super::plant::{ArmCommand, Plant, TrackCommand};
use crate::control::ChassisState;
use crate::control_loop::{self, Actuation, Sensed};

impl control_loop::Plant for Plant {
    fn sense(&self) -> Sensed {
        let s = Plant::sense(self);
        let stopped = if self.fault().is_some() {
            f64::NAN
        } else {
            0.0
        };
        Sensed {
            t: s.time_s,
            chassis: ChassisState {
                x: s.chassis.x + stopped,
                y: s.chassis.y,
                phi: self.heading_unwrapped(),
                v: s.chassis.v,
                w: s.chassis.w,
            },
            v_lateral: s.chassis_v_lateral_mps,
            q: s.q,
            qd: s.qd,
        }
    }

    /// Runs as many control periods as fit in `dt` (at least one); `dt` should be a whole
    /// number of the plant's control periods.
    fn step(&mut self, command: &Actuation, dt: f64) {
        let period = self.config().control_period_s;
        let periods = ((dt / period).round() as u64).max(1);
        let arm = ArmCommand { tau: command.tau };
        let tracks = TrackCommand {
            left_mps: command.tracks.left,
            right_mps: command.tracks.right,
        };
        for _ in 0..periods {
            if self.fault().is_some() {
                return;
            }
            if let Err(e) = Plant::step(self, &arm, &tracks) {
                self.set_fault(e);
            }
        }
    }

    fn applied_tau(&self) -> Vector4<f64> {
        self.tau_applied()
    }

    fn bodies(&self) -> Option<control_loop::BodyView> {
        let links = self.link_poses();
        let contacts = self
            .track_stations()
            .into_iter()
            .filter(|s| s.ground_force_n.norm() > 0.0)
            .map(|s| control_loop::ContactView {
                // The station's point on the belt, where the ground's force acts.
                point: nalgebra::Point3::from(s.centre),
                force_n: s.ground_force_n,
            })
            .collect();
        Some(control_loop::BodyView {
            chassis: self.chassis_pose(),
            links,
            contacts,
        })
    }
}
