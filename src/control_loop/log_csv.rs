//! The control log as CSV (`firetwin run --log FILE`): one row per control period of the
//! whole run (Stage I, the top spray, Stage II), every figure the report sums up at the time
//! it was measured, for plotting outside the Rerun viewer (pandas, a spreadsheet).
//!
//! Numbers are written in Rust's shortest round-trip form (`{:?}`: `0.25`, `4.5e-11`), so a
//! parsed value is the logged one bit for bit; the same scenario and seed give the same file.

use std::fmt::Write;

use super::run::Sample;
use crate::plan::ArmPhase;

/// The columns, in order (SI units; positions and headings in the world frame).
pub const COLUMNS: &[&str] = &[
    "t_s",
    // 1 for the samples the report's chassis and nozzle figures are taken over (Stage I).
    "stage1",
    // carry, approach, pass or return, and the side of trajectory II (0 in carry).
    "arm_phase",
    "side",
    "x_ref_m",
    "y_ref_m",
    "phi_ref_rad",
    "v_ref_mps",
    "w_ref_rps",
    "x_m",
    "y_m",
    "phi_rad",
    "v_mps",
    "w_rps",
    // The chassis controller's errors, against the course (heading + modelled sideslip).
    "e1_m",
    "e2_m",
    "e3_rad",
    "sideslip_rad",
    "sideslip_model_rad",
    "track_left_mps",
    "track_right_mps",
    "q_ref1_rad",
    "q_ref2_rad",
    "q_ref3_rad",
    "q_ref4_rad",
    "q1_rad",
    "q2_rad",
    "q3_rad",
    "q4_rad",
    // Eq. 7's torque and the torque applied after saturation.
    "tau_cmd1_nm",
    "tau_cmd2_nm",
    "tau_cmd3_nm",
    "tau_cmd4_nm",
    "tau1_nm",
    "tau2_nm",
    "tau3_nm",
    "tau4_nm",
    "nozzle_ref_x_m",
    "nozzle_ref_y_m",
    "nozzle_ref_z_m",
    "nozzle_x_m",
    "nozzle_y_m",
    "nozzle_z_m",
];

fn phase_columns(phase: ArmPhase) -> (&'static str, usize) {
    match phase {
        ArmPhase::Carry => ("carry", 0),
        ArmPhase::Approach(i) => ("approach", i),
        ArmPhase::Pass(i) => ("pass", i),
        ArmPhase::Return(i) => ("return", i),
    }
}

/// The log of `samples`, the first `stage1_len` of them Stage I's.
pub fn samples_csv(samples: &[Sample], stage1_len: usize) -> String {
    let mut out = COLUMNS.join(",");
    out.push('\n');
    for (k, s) in samples.iter().enumerate() {
        let (phase, side) = phase_columns(s.phase);
        let _ = write!(out, "{:?},{},{phase},{side}", s.t, u8::from(k < stage1_len));
        let numbers = s
            .chassis_ref
            .iter()
            .chain(&s.chassis)
            .chain(&s.e)
            .chain([
                &s.sideslip,
                &s.sideslip_model,
                &s.tracks.left,
                &s.tracks.right,
            ])
            .chain(&s.q_ref)
            .chain(&s.q)
            .chain(&s.tau_cmd)
            .chain(&s.tau)
            .chain(&s.nozzle_ref)
            .chain(&s.nozzle);
        for x in numbers {
            let _ = write!(out, ",{x:?}");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::TrackSpeeds;

    /// A sample whose every number is different, so that a column in the wrong place or
    /// written twice shows.
    fn distinct_sample() -> Sample {
        let n = |base: f64| move |i: usize| base + i as f64;
        Sample {
            t: 0.25,
            phase: ArmPhase::Pass(3),
            chassis_ref: std::array::from_fn(n(10.0)),
            chassis: std::array::from_fn(n(20.0)),
            e: std::array::from_fn(n(30.0)),
            sideslip: 40.0,
            sideslip_model: 41.0,
            s_chassis: [0.0; 2],
            chassis_accel: [0.0; 2],
            tracks: TrackSpeeds {
                left: 42.0,
                right: 43.0,
            },
            q_ref: std::array::from_fn(n(50.0)),
            q: std::array::from_fn(n(60.0)),
            s_arm: [0.0; 4],
            tau_cmd: std::array::from_fn(n(70.0)),
            tau: std::array::from_fn(n(80.0)),
            nozzle_ref: std::array::from_fn(n(90.0)),
            nozzle: std::array::from_fn(n(100.0)),
        }
    }

    #[test]
    fn each_column_holds_the_field_it_names() {
        let s = distinct_sample();
        let csv = samples_csv(&[s, s], 1);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        let header: Vec<&str> = lines[0].split(',').collect();
        assert_eq!(header, COLUMNS);
        let value = |row: usize, name: &str| -> String {
            let k = header.iter().position(|h| *h == name).unwrap();
            lines[row].split(',').nth(k).unwrap().to_string()
        };
        for row in 1..=2 {
            assert_eq!(lines[row].split(',').count(), COLUMNS.len());
        }
        let expected = [
            ("t_s", "0.25"),
            ("arm_phase", "pass"),
            ("side", "3"),
            ("x_ref_m", "10.0"),
            ("w_ref_rps", "14.0"),
            ("x_m", "20.0"),
            ("w_rps", "24.0"),
            ("e1_m", "30.0"),
            ("e3_rad", "32.0"),
            ("sideslip_rad", "40.0"),
            ("sideslip_model_rad", "41.0"),
            ("track_left_mps", "42.0"),
            ("track_right_mps", "43.0"),
            ("q_ref1_rad", "50.0"),
            ("q4_rad", "63.0"),
            ("tau_cmd2_nm", "71.0"),
            ("tau4_nm", "83.0"),
            ("nozzle_ref_x_m", "90.0"),
            ("nozzle_z_m", "102.0"),
        ];
        for (name, v) in expected {
            assert_eq!(value(1, name), v, "{name}");
        }
        assert_eq!(value(1, "stage1"), "1");
        assert_eq!(value(2, "stage1"), "0");
    }
}
