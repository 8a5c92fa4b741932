//! The layout the recording opens with: the 3D scene on the left above the thermal image and
//! a top view of trajectory II (Fig. 14); the plots in tabs on the right (Figs. 11, 12, 15).
//!
//! Written to the blueprint stream directly (not with `rerun::blueprint::Blueprint`) because
//! the Rust builder cannot set a time series view's legend corner and value axis, nor a 3D
//! view's eye; and so that the ids are fixed, which keeps a recording's bytes the same from
//! run to run.

use rerun::external::re_log_types::BlueprintActivationCommand;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, PlotLegend, ScalarAxis, TimePanelBlueprint,
    ViewBlueprint, ViewContents, ViewportBlueprint, VisualBounds2D,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ContainerKind, Corner2D, Eye3DKind, PanelState,
};
use rerun::{AsComponents, RecordingStream, RecordingStreamBuilder};

use super::plots::PLOTS;

/// What the layout frames, known from the mission (the 3D eye) and, at the end of a run, from
/// the data (the plots' value ranges).
#[derive(Debug, Clone)]
pub struct Framing {
    /// Where the 3D eye looks, and its distance.
    pub target: [f32; 3],
    pub radius: f32,
    /// Per plot in [`PLOTS`] order, the range its values took (None: not known yet).
    pub ranges: Vec<Option<(f64, f64)>>,
    /// The thermal image's colour-map range (K) and its size as shown (pixels).
    pub thermal_k: (f64, f64),
    pub thermal_px: [u32; 2],
}

/// The thermal view's title: the colour map and its range.
pub fn thermal_title(lo_k: f64, hi_k: f64) -> String {
    format!("Thermal camera · temperature (K), inferno {lo_k:.0}–{hi_k:.0} K")
}

struct Writer {
    rec: RecordingStream,
    next: u64,
    /// The id of the container logged last.
    last_container: u128,
}

impl Writer {
    /// A fixed id for the next part, formatted as a UUID (the viewer parses it).
    fn id(&mut self) -> (u128, String) {
        self.next += 1;
        let id = 0xf17e_0000_0000_4000_8000_0000_0000_0000_u128 + u128::from(self.next);
        let h = format!("{id:032x}");
        let uuid = format!(
            "{}-{}-{}-{}-{}",
            &h[..8],
            &h[8..12],
            &h[12..16],
            &h[16..20],
            &h[20..]
        );
        (id, uuid)
    }

    fn view(
        &mut self,
        class: &str,
        name: &str,
        origin: &str,
        contents: &[&str],
        properties: &[(&str, &dyn AsComponents)],
    ) -> Result<String, rerun::RecordingStreamError> {
        let path = format!("view/{}", self.id().1);
        self.rec.log(
            format!("{path}/ViewContents"),
            &ViewContents::new(contents.iter().map(|q| q.to_string())),
        )?;
        self.rec.log(
            path.as_str(),
            &ViewBlueprint::new(class)
                .with_display_name(name)
                .with_space_origin(origin),
        )?;
        for (property, archetype) in properties {
            self.rec
                .log(format!("{path}/{property}"), &AsDyn(*archetype))?;
        }
        Ok(path)
    }

    fn container(
        &mut self,
        kind: ContainerKind,
        children: &[String],
        shares: &[f32],
    ) -> Result<String, rerun::RecordingStreamError> {
        self.named_container(kind, None, children, shares)
    }

    fn named_container(
        &mut self,
        kind: ContainerKind,
        name: Option<&str>,
        children: &[String],
        shares: &[f32],
    ) -> Result<String, rerun::RecordingStreamError> {
        let (id, uuid) = self.id();
        let path = format!("container/{uuid}");
        self.last_container = id;
        let mut arch =
            ContainerBlueprint::new(kind).with_contents(children.iter().map(|c| c.as_str()));
        if let Some(name) = name {
            arch = arch.with_display_name(name);
        }
        match kind {
            ContainerKind::Horizontal if !shares.is_empty() => {
                arch = arch.with_col_shares(shares.iter().copied());
            }
            ContainerKind::Vertical if !shares.is_empty() => {
                arch = arch.with_row_shares(shares.iter().copied());
            }
            _ => {}
        }
        self.rec.log(path.as_str(), &arch)?;
        Ok(path)
    }
}

/// Lets a `&dyn AsComponents` be logged.
struct AsDyn<'a>(&'a dyn AsComponents);

impl AsComponents for AsDyn<'_> {
    fn as_serialized_batches(&self) -> Vec<rerun::SerializedComponentBatch> {
        self.0.as_serialized_batches()
    }
}

/// The value axis of a plot: its data with room above for the legend (one line of the
/// legend per series, about 22 of a plot's 260 points each), so that the legend covers no data.
fn axis(range: Option<(f64, f64)>, lines: usize) -> ScalarAxis {
    let Some((lo, hi)) = range else {
        return ScalarAxis::new();
    };
    let span = (hi - lo).max(1e-6 * hi.abs().max(1.0)).max(1e-9);
    let legend = (0.05 + lines as f64 * 22.0 / 260.0).min(0.65);
    // The data takes the lower (1 − legend) of the height.
    let top = hi + span * legend / (1.0 - legend);
    ScalarAxis::new().with_range(rerun::components::Range1D::new(lo - 0.04 * span, top))
}

pub fn send(rec: &RecordingStream, framing: &Framing) -> Result<(), rerun::RecordingStreamError> {
    let application_id = rec
        .store_info()
        .map(|info| info.application_id().clone())
        .unwrap_or_else(|| "firetwin".into());
    let (bp, storage) = RecordingStreamBuilder::new(application_id)
        .recording_id("firetwin_blueprint")
        .blueprint()
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    let mut w = Writer {
        rec: bp,
        next: 0,
        last_container: 0,
    };

    let [x, y, z] = framing.target;
    let d = framing.radius;
    let eye = EyeControls3D::new()
        .with_kind(Eye3DKind::Orbital)
        .with_position([x - 0.75 * d, y - 1.25 * d, z + 0.9 * d])
        .with_look_target([x, y, z])
        .with_eye_up([0.0, 0.0, 1.0]);
    let scene = w.view(
        "3D",
        "Robot and test fire (m)",
        "world",
        &["+ $origin/**"],
        &[("EyeControls3D", &eye)],
    )?;
    let top_eye = EyeControls3D::new()
        .with_kind(Eye3DKind::Orbital)
        .with_position([x, y - 0.02 * d, 1.7 * d])
        .with_look_target([x, y, 0.0])
        .with_eye_up([0.0, 1.0, 0.0]);
    let top = w.view(
        "3D",
        "Fig. 14 · trajectory II, top view (m)",
        "world",
        &[
            "+ $origin/paths/**",
            "+ $origin/points/**",
            "+ $origin/fire/parts/**",
            "- $origin/points/nozzle",
            "- $origin/paths/nozzle_actual",
            "- $origin/paths/nozzle_reference",
        ],
        &[("EyeControls3D", &top_eye)],
    )?;
    let [tw, th] = framing.thermal_px.map(f64::from);
    let bounds = VisualBounds2D::new(rerun::datatypes::Range2D {
        x_range: [0.0, tw].into(),
        y_range: [0.0, th].into(),
    });
    let thermal = w.view(
        "2D",
        &thermal_title(framing.thermal_k.0, framing.thermal_k.1),
        "camera",
        &["+ $origin/**"],
        &[("VisualBounds2D", &bounds)],
    )?;
    let below = w.container(ContainerKind::Horizontal, &[thermal, top], &[1.0, 1.0])?;
    let left = w.container(ContainerKind::Vertical, &[scene, below], &[3.0, 2.0])?;

    // One view per distinct `view` of the plots, in their order: its value axis covers all
    // of its plots' values, its legend all of their lines.
    let mut origins: Vec<&str> = Vec::new();
    for plot in PLOTS {
        if !origins.contains(&plot.view) {
            origins.push(plot.view);
        }
    }
    let mut views = Vec::new();
    for origin in &origins {
        let (mut range, mut lines, mut title) = (None::<(f64, f64)>, 0, "");
        for (k, plot) in PLOTS.iter().enumerate() {
            if plot.view != *origin {
                continue;
            }
            title = plot.title;
            lines += plot.lines.len();
            if let Some((lo, hi)) = framing.ranges.get(k).copied().flatten() {
                range = Some(range.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
            }
        }
        let legend = PlotLegend::new().with_corner(Corner2D::LeftTop);
        let axis = axis(range, lines);
        views.push(w.view(
            "TimeSeries",
            title,
            origin,
            &["+ $origin/**"],
            &[("PlotLegend", &legend), ("ScalarAxis", &axis)],
        )?);
    }
    let view_of = |name: &str| -> String {
        let k = origins
            .iter()
            .position(|o| *o == name)
            .expect("a plot's view");
        views[k].clone()
    };
    let tab = |w: &mut Writer, names: &[&str]| {
        let children: Vec<String> = names.iter().map(|n| view_of(n)).collect();
        w.container(ContainerKind::Tabs, &children, &[])
    };
    let fig11 = tab(&mut w, &["plots/joints", "plots/nozzle"])?;
    // The passes under the nozzle error, on the same time axis: where the report measures.
    let nozzle = w.named_container(
        ContainerKind::Vertical,
        Some("Fig. 12 · nozzle error and passes"),
        &[view_of("plots/nozzle_error"), view_of("plots/passes")],
        &[2.0, 1.0],
    )?;
    let fig12 = w.container(
        ContainerKind::Tabs,
        &[
            nozzle,
            view_of("plots/joint_error"),
            view_of("plots/torque"),
        ],
        &[],
    )?;
    let log = w.view("TextLog", "Mission log", "log", &["+ $origin/**"], &[])?;
    let mut fig15: Vec<String> = [
        "plots/chassis_error",
        "plots/heading_error",
        "plots/tracks",
        "plots/chassis",
        "plots/agent",
        "plots/fire",
    ]
    .iter()
    .map(|name| view_of(name))
    .collect();
    fig15.push(log);
    let fig15 = w.container(ContainerKind::Tabs, &fig15, &[])?;
    // Fig. 11's joint angles have the longest legend: its row is the tallest.
    let right = w.container(
        ContainerKind::Vertical,
        &[fig11, fig12, fig15],
        &[1.3, 1.0, 1.0],
    )?;
    let root = w.container(ContainerKind::Horizontal, &[left, right], &[3.0, 2.0])?;
    debug_assert!(root.ends_with(&format!("{:012x}", w.last_container & 0xffff_ffff_ffff)));
    let root_id = rerun::datatypes::Uuid {
        bytes: w.last_container.to_be_bytes(),
    };
    w.rec.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(root_id)
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    // The views need the room: the blueprint and selection panels start collapsed.
    w.rec.log(
        "blueprint_panel",
        &PanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    w.rec.log(
        "selection_panel",
        &PanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    w.rec.log(
        "time_panel",
        &TimePanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    let msgs = storage.take();
    let Some(blueprint_id) = msgs.first().map(|m| m.store_id().clone()) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}
