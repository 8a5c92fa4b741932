//! The spray cone and deposition of agent onto the burning cells.
//!
//! A [`Spray`] is a cone from the nozzle: agent leaves uniformly in solid angle inside the
//! half-angle (a top-hat profile) and travels on straight rays up to `range_m`. One
//! [`FireField::deposit`] call sends `flow_kg_s · dt` along `spray_rays` rays of equal weight
//! (a spherical-Fibonacci pattern on the cone's cap: stratified in cos θ, golden-angle in φ),
//! whose offsets follow a 2-D low-discrepancy (R2) sequence from call to call, so the pattern
//! never repeats and the time average converges quickly. Each ray's share lands on the first
//! thing it hits: a burning cell (kept on the fuel), a part that does not burn (lost,
//! structure), the ground (lost, ground), or nothing within range (lost, range). Of what
//! strikes a cell, the agent's `cloud_fraction` disperses over the cells around the strike
//! (`cloud_radius_m`, faces round the corner included) and the rest stays on the cell.

use nalgebra::{Point3, Unit, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use super::{check_min, check_range, FireError, FireField, HitTarget, TestFire};

/// One spray cone from the nozzle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spray {
    /// Nozzle point (world, m).
    pub origin: Point3<f64>,
    /// Cone axis (world, unit).
    pub axis: Unit<Vector3<f64>>,
    /// Half-angle of the cone (rad), in (0, π/2).
    pub half_angle_rad: f64,
    /// Throw: agent that has hit nothing after this distance is lost (m).
    pub range_m: f64,
    /// Agent mass flow (kg/s), ≥ 0.
    pub flow_kg_s: f64,
}

/// Where the agent of one [`FireField::deposit`] call went (kg).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DepositReport {
    /// flow × dt.
    pub discharged_kg: f64,
    /// Landed on burning cells.
    pub on_cells_kg: f64,
    /// Landed on the ground.
    pub lost_ground_kg: f64,
    /// Landed on a part that does not burn.
    pub lost_structure_kg: f64,
    /// Hit nothing within range.
    pub lost_range_kg: f64,
    /// Rays cast.
    pub rays: u32,
    /// Rays that hit a cell.
    pub rays_on_cells: u32,
    /// Distinct cells hit.
    pub cells_hit: u32,
}

/// Plastic number: the R2 sequence's generator (Roberts, 2018).
const PLASTIC: f64 = 1.324_717_957_244_746;
/// Golden-angle fraction of a turn: (3 − √5)/2.
const GOLDEN_TURN: f64 = 0.381_966_011_250_105_1;

impl Spray {
    /// A cone from `origin` with its axis through `target`.
    pub fn aimed_at(
        origin: Point3<f64>,
        target: Point3<f64>,
        half_angle_rad: f64,
        range_m: f64,
        flow_kg_s: f64,
    ) -> Spray {
        Spray {
            origin,
            axis: Unit::new_normalize(target - origin),
            half_angle_rad,
            range_m,
            flow_kg_s,
        }
    }

    /// Checks the cone's fields; the error names the field (`spray.<name>`).
    pub fn validate(&self) -> Result<(), FireError> {
        for (field, v) in [
            ("spray.origin.x", self.origin.x),
            ("spray.origin.y", self.origin.y),
            ("spray.origin.z", self.origin.z),
            ("spray.axis.x", self.axis.x),
            ("spray.axis.y", self.axis.y),
            ("spray.axis.z", self.axis.z),
        ] {
            if !v.is_finite() {
                return Err(FireError::InvalidParameter {
                    field: field.into(),
                    value: v,
                    expected: "a finite coordinate",
                });
            }
        }
        check_range(
            "spray.half_angle_rad",
            self.half_angle_rad,
            1e-6,
            PI / 2.0 - 1e-6,
            "an angle in (0, π/2) rad",
        )?;
        check_min(
            "spray.range_m",
            self.range_m,
            0.0,
            true,
            "a finite range > 0 m",
        )?;
        check_min(
            "spray.flow_kg_s",
            self.flow_kg_s,
            0.0,
            false,
            "a finite mass flow >= 0 kg/s",
        )?;
        Ok(())
    }

    /// Solid angle of the cone (sr).
    pub fn solid_angle_sr(&self) -> f64 {
        TAU * (1.0 - self.half_angle_rad.cos())
    }

    /// The `n` ray directions of deposition call number `k` (each carries 1/n of the agent).
    pub fn directions(&self, n: usize, k: u64) -> Vec<Unit<Vector3<f64>>> {
        let a = self.axis.into_inner();
        // A perpendicular basis from the world axis least aligned with the cone axis.
        let helper = if a.x.abs() <= a.y.abs() && a.x.abs() <= a.z.abs() {
            Vector3::x()
        } else if a.y.abs() <= a.z.abs() {
            Vector3::y()
        } else {
            Vector3::z()
        };
        let e1 = a.cross(&helper).normalize();
        let e2 = a.cross(&e1);
        let (s, r) = r2(k);
        let one_minus_cos = 1.0 - self.half_angle_rad.cos();
        (0..n)
            .map(|i| {
                let u = (i as f64 + s) / n as f64;
                let cos_t = 1.0 - u * one_minus_cos;
                let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                let phi = TAU * (i as f64 * GOLDEN_TURN + r).fract();
                let d = a * cos_t + (e1 * phi.cos() + e2 * phi.sin()) * sin_t;
                Unit::new_normalize(d)
            })
            .collect()
    }
}

/// Offsets (in [0, 1)²) of call `k`: the R2 low-discrepancy sequence.
fn r2(k: u64) -> (f64, f64) {
    let a1 = 1.0 / PLASTIC;
    let a2 = 1.0 / (PLASTIC * PLASTIC);
    let kf = k as f64;
    ((0.5 + a1 * kf).fract(), (0.5 + a2 * kf).fract())
}

impl FireField {
    /// Sends the agent of one control step (`spray.flow_kg_s · dt`) along the spray's rays and
    /// books it on the cells it reaches, or as lost. Cells that receive agent become active.
    /// Cost: `model().spray_rays` BVH ray casts, independent of the number of cells.
    pub fn deposit(
        &mut self,
        fire: &TestFire,
        spray: &Spray,
        dt: f64,
    ) -> Result<DepositReport, FireError> {
        self.check_fire(fire)?;
        spray.validate()?;
        check_min("dt (s)", dt, 0.0, false, "a finite time step >= 0 s")?;
        let n = self.model().spray_rays as usize;
        let total = spray.flow_kg_s * dt;
        let mut report = DepositReport {
            discharged_kg: total,
            rays: n as u32,
            ..DepositReport::default()
        };
        let k = self.next_deposit_index();
        if total <= 0.0 {
            report.rays = 0;
            return Ok(report);
        }
        let per_ray = total / n as f64;
        let mut hit_cells: Vec<u32> = Vec::new();
        let (mut n_ground, mut n_structure, mut n_range) = (0u32, 0u32, 0u32);
        for dir in spray.directions(n, k) {
            match fire.cast_ray(&spray.origin, &dir, spray.range_m) {
                Some(hit) => match hit.target {
                    HitTarget::Cell(c) => hit_cells.push(c as u32),
                    HitTarget::Part(_) => n_structure += 1,
                    HitTarget::Ground => n_ground += 1,
                },
                None => n_range += 1,
            }
        }
        report.rays_on_cells = hit_cells.len() as u32;
        report.on_cells_kg = per_ray * hit_cells.len() as f64;
        // Strikes per cell in cell order, so that the sums do not depend on the ray order.
        hit_cells.sort_unstable();
        for run in hit_cells.chunk_by(|a, b| a == b) {
            self.strike(run[0] as usize, per_ray * run.len() as f64);
        }
        report.lost_ground_kg = per_ray * n_ground as f64;
        report.lost_structure_kg = per_ray * n_structure as f64;
        report.lost_range_kg = per_ray * n_range as f64;
        hit_cells.dedup();
        report.cells_hit = hit_cells.len() as u32;
        let ledger = self.ledger_mut();
        ledger.discharged_kg += total;
        ledger.lost_ground_kg += report.lost_ground_kg;
        ledger.lost_structure_kg += report.lost_structure_kg;
        ledger.lost_range_kg += report.lost_range_kg;
        Ok(report)
    }
}
