//! `[record]`: how often a recording (`--rrd`, `--connect`) logs what; the recorder reads them.

/// How often things are logged.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields, default)]
pub struct RecordRates {
    /// Robot, cone, cells and paths (Hz).
    pub rate_3d_hz: f64,
    /// Plots: every `plot_every` control steps (1 = every step).
    pub plot_every: u32,
    /// Thermal frames shown between the looks (Hz; 0: only the looks'). They are the
    /// recording's own, taken at half the camera's resolution (as every frame is shown), with
    /// their own noise: the mission never sees them.
    pub thermal_hz: f64,
}

impl Default for RecordRates {
    fn default() -> Self {
        Self {
            rate_3d_hz: 50.0,
            plot_every: 1,
            thermal_hz: 1.0,
        }
    }
}
