//! The result of a sweep: one row per variant, as JSON (with the sweep's definition, so that
//! shards can be checked and merged) or CSV. Nothing here depends on the wall clock, so the
//! same sweep gives the same bytes whatever the number of jobs or shards.

use serde::{Deserialize, Serialize};

use super::keys::Axis;
use super::shard::Shard;
use crate::report::{Report, Verdict};

/// What was swept. Two pieces belong to the same sweep when their definitions are equal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    pub firetwin: String,
    /// The scenario as given on the command line.
    pub scenario: String,
    /// FNV-1a (64 bit) of the scenario's, the URDF's and the slip model's bytes (the slip
    /// model's empty when the scenario names none).
    pub inputs_fnv1a: String,
    pub axes: Vec<Axis>,
    /// Variants in the whole sweep (all shards).
    pub variants: usize,
    /// The plant every variant ran on.
    pub plant: crate::mission::physics::PlantKind,
}

/// A sweep's result file. `shard` is null for a whole sweep and for merged shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepFile {
    pub sweep: Definition,
    pub shard: Option<Shard>,
    pub rows: Vec<Row>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RowVerdict {
    Pass,
    Fail,
    /// The variant could not be run: out of reach, over an effort limit, a bad value.
    Invalid,
}

impl RowVerdict {
    fn name(self) -> &'static str {
        match self {
            RowVerdict::Pass => "pass",
            RowVerdict::Fail => "fail",
            RowVerdict::Invalid => "invalid",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Position in the cartesian product (see [`super::keys::Grid`]).
    pub index: usize,
    /// One value per axis, in `--set` order.
    pub values: Vec<f64>,
    pub verdict: RowVerdict,
    pub reason: String,
    /// Shoulder-to-wrist span of the variant's arm, when its URDF loads (m).
    pub r_min_m: Option<f64>,
    pub r_max_m: Option<f64>,
    /// The run's figures; absent for an invalid variant.
    pub results: Option<Results>,
}

/// A run's figures, from its report. Non-finite numbers (a diverged run) are absent.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub stage1_s: Option<f64>,
    pub stage2_s: Option<f64>,
    /// K1 → End, the figure the paper compares with the discharge time.
    pub total_s: Option<f64>,
    /// Home → End.
    pub run_s: Option<f64>,
    pub max_e1_mm: Option<f64>,
    pub max_e2_mm: Option<f64>,
    pub max_e3_deg: Option<f64>,
    pub settle_s: Option<f64>,
    pub arm_mean_x_mm: Option<f64>,
    pub arm_mean_y_mm: Option<f64>,
    pub arm_mean_z_mm: Option<f64>,
    pub arm_max_x_mm: Option<f64>,
    pub arm_max_y_mm: Option<f64>,
    pub arm_max_z_mm: Option<f64>,
    pub tau1_peak_nm: Option<f64>,
    pub tau2_peak_nm: Option<f64>,
    pub tau3_peak_nm: Option<f64>,
    pub tau4_peak_nm: Option<f64>,
    pub agent_used_kg: Option<f64>,
    pub flames_remaining: usize,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Results {
    pub fn of(report: &Report) -> Self {
        let t = &report.timing_s;
        let c = &report.chassis_tracking;
        let (mean, max) = (
            &report.arm_tracking.mean_abs_mm,
            &report.arm_tracking.max_abs_mm,
        );
        let tau = report.torque.peak_nm.map(finite);
        Self {
            stage1_s: t.stage1.and_then(finite),
            stage2_s: t.stage2.and_then(finite),
            total_s: finite(t.total),
            run_s: finite(t.run),
            max_e1_mm: finite(c.max_e1_mm),
            max_e2_mm: finite(c.max_e2_mm),
            max_e3_deg: finite(c.max_e3_deg),
            settle_s: c.settle_s.and_then(finite),
            arm_mean_x_mm: finite(mean.x),
            arm_mean_y_mm: finite(mean.y),
            arm_mean_z_mm: finite(mean.z),
            arm_max_x_mm: finite(max.x),
            arm_max_y_mm: finite(max.y),
            arm_max_z_mm: finite(max.z),
            tau1_peak_nm: tau[0],
            tau2_peak_nm: tau[1],
            tau3_peak_nm: tau[2],
            tau4_peak_nm: tau[3],
            agent_used_kg: finite(report.agent.used_kg),
            flames_remaining: report.flames.remaining,
        }
    }

    /// CSV column names and cells, in one place so that they cannot drift apart.
    fn cells(&self) -> Vec<(&'static str, String)> {
        let n = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        vec![
            ("stage1_s", n(self.stage1_s)),
            ("stage2_s", n(self.stage2_s)),
            ("total_s", n(self.total_s)),
            ("run_s", n(self.run_s)),
            ("max_e1_mm", n(self.max_e1_mm)),
            ("max_e2_mm", n(self.max_e2_mm)),
            ("max_e3_deg", n(self.max_e3_deg)),
            ("settle_s", n(self.settle_s)),
            ("arm_mean_x_mm", n(self.arm_mean_x_mm)),
            ("arm_mean_y_mm", n(self.arm_mean_y_mm)),
            ("arm_mean_z_mm", n(self.arm_mean_z_mm)),
            ("arm_max_x_mm", n(self.arm_max_x_mm)),
            ("arm_max_y_mm", n(self.arm_max_y_mm)),
            ("arm_max_z_mm", n(self.arm_max_z_mm)),
            ("tau1_peak_nm", n(self.tau1_peak_nm)),
            ("tau2_peak_nm", n(self.tau2_peak_nm)),
            ("tau3_peak_nm", n(self.tau3_peak_nm)),
            ("tau4_peak_nm", n(self.tau4_peak_nm)),
            ("agent_used_kg", n(self.agent_used_kg)),
            ("flames_remaining", self.flames_remaining.to_string()),
        ]
    }
}

impl Row {
    pub fn invalid(
        index: usize,
        values: Vec<f64>,
        reason: String,
        reach: Option<(f64, f64)>,
    ) -> Self {
        Self {
            index,
            values,
            verdict: RowVerdict::Invalid,
            reason,
            r_min_m: reach.map(|r| r.0),
            r_max_m: reach.map(|r| r.1),
            results: None,
        }
    }

    pub fn ran(index: usize, values: Vec<f64>, report: &Report, reach: (f64, f64)) -> Self {
        Self {
            index,
            values,
            verdict: match report.verdict {
                Verdict::Pass => RowVerdict::Pass,
                Verdict::Fail => RowVerdict::Fail,
            },
            reason: report.reason.clone(),
            r_min_m: Some(reach.0),
            r_max_m: Some(reach.1),
            results: Some(Results::of(report)),
        }
    }
}

impl SweepFile {
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("sweep results serialize");
        s.push('\n');
        s
    }

    /// Header `index, KEY…, verdict, reason, r_min_m, r_max_m, <results>`; an invalid
    /// variant leaves the result cells empty.
    pub fn to_csv(&self) -> String {
        let empty = Results::default().cells();
        let mut header: Vec<String> = vec!["index".into()];
        header.extend(self.sweep.axes.iter().map(|a| a.key.clone()));
        header.extend(["verdict", "reason", "r_min_m", "r_max_m"].map(String::from));
        header.extend(empty.iter().map(|(name, _)| name.to_string()));
        let mut out = csv_line(&header);
        for row in &self.rows {
            let n = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
            let mut cells = vec![row.index.to_string()];
            cells.extend(row.values.iter().map(f64::to_string));
            cells.push(row.verdict.name().into());
            cells.push(row.reason.clone());
            cells.push(n(row.r_min_m));
            cells.push(n(row.r_max_m));
            match &row.results {
                Some(r) => cells.extend(r.cells().into_iter().map(|(_, c)| c)),
                None => cells.extend(empty.iter().map(|_| String::new())),
            }
            out.push_str(&csv_line(&cells));
        }
        out
    }
}

/// One RFC 4180 line: cells with a comma, quote or line break are quoted.
pub fn csv_line(cells: &[String]) -> String {
    let quoted: Vec<String> = cells
        .iter()
        .map(|c| {
            if c.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c.clone()
            }
        })
        .collect();
    quoted.join(",") + "\n"
}
