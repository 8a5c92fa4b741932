//! The horseshoe plan's end-face sprays: a short sweep of the nozzle across one end face of a
//! crib, from beyond that end, made while the chassis is on a long side.
//!
//! # Why from a long side
//!
//! The arm has no wrist yaw: the spray axis lies in the vertical plane through the turret
//! axis and the nozzle, pitched `pitch` below the outward horizontal (past 90°: back towards
//! the turret), and the nozzle cannot come within about 1.3 m of the turret axis. A ray strikes
//! the −x end face (outward normal −x) only travelling +x, from a nozzle beyond that end (x <
//! −half_x). With the spray pitched back, the ray travels from the nozzle towards the turret:
//! the turret must be further +x than the nozzle, i.e. the chassis on a long side with the arm
//! reaching past the end. From the end's own corners or straight the turret is beyond the end
//! itself, and the back-pitched spray travels away from the face. A long side's pass placed
//! early ends with the nozzle leading the turret past the far end: the sweep follows it there.
//! So the +x face is sprayed from side 1 (the −y side, heading +x) after its pass, and the −x
//! face from side 3 after its pass, the same sweep turned by 180° about the crib's centre.
//!
//! Which placements strike the face is decided from the fire's geometry
//! ([`EndSpray::axis_strikes`]): the cone's axis, from the nozzle with the chassis where the
//! plan puts it, must meet the face rectangle.

use nalgebra::Vector3;

use super::footprint::Footprint;
use super::nozzle::PassPath;

/// Length of the sweep across the face (m): a short line rather than a fixed point, so that
/// the nozzle has a speed and the sweep a duration like every pass (a design choice).
pub const SWEEP_LENGTH_M: f64 = 0.2;

/// One end-face spray: where the nozzle sweeps and which face it aims at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndSpray {
    /// +1: the +x end face (from side 1); −1: the −x end face (from side 3).
    pub end: f64,
    pub path: PassPath,
    /// Spray pitch below the outward horizontal (rad).
    pub pitch: f64,
    half_x: f64,
    half_y: f64,
    face_z: [f64; 2],
}

impl EndSpray {
    /// The sweep of end face `end` (+1: +x, −1: −x) of a crib whose end faces span `face_z`
    /// in height, from the long side whose far face is towards `far` (+1: +y, the chassis on
    /// side 1; −1: −y, on side 3): `beyond_m` past the face, its middle `offset_m` from the
    /// crib's long axis towards the far face, at `height_m`, moving towards the chassis' side
    /// over [`SWEEP_LENGTH_M`] (the side's pass ends on the far side).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        footprint: &Footprint,
        end: f64,
        far: f64,
        face_z: [f64; 2],
        beyond_m: f64,
        offset_m: f64,
        height_m: f64,
        pitch_deg: f64,
    ) -> Option<Self> {
        let Footprint::Rectangle { half_x, half_y } = *footprint else {
            return None;
        };
        let start = Vector3::new(
            end * (half_x + beyond_m),
            far * (offset_m + 0.5 * SWEEP_LENGTH_M),
            height_m,
        );
        let dir = Vector3::new(0.0, -far, 0.0);
        Some(Self {
            end,
            path: PassPath::Line {
                start,
                dir,
                length: SWEEP_LENGTH_M,
            },
            pitch: pitch_deg.to_radians(),
            half_x,
            half_y,
            face_z,
        })
    }

    /// Whether the spray's axis, from `nozzle` with the turret axis at `turret` (world x, y),
    /// meets the end face: the axis leaves along the turret's radial azimuth, pitched.
    pub fn axis_strikes(&self, nozzle: &Vector3<f64>, turret: [f64; 2]) -> bool {
        let radial = Vector3::new(nozzle.x - turret[0], nozzle.y - turret[1], 0.0);
        let Some(radial) = radial.try_normalize(1e-9) else {
            return false;
        };
        let axis = radial * self.pitch.cos() - Vector3::z() * self.pitch.sin();
        let face_x = self.end * self.half_x;
        // Travelling towards the face from beyond it.
        if !(axis.x * self.end < 0.0 && (nozzle.x - face_x) * self.end > 0.0) {
            return false;
        }
        let t = (face_x - nozzle.x) / axis.x;
        let hit = nozzle + t * axis;
        hit.y.abs() <= self.half_y && hit.z >= self.face_z[0] && hit.z <= self.face_z[1]
    }
}
