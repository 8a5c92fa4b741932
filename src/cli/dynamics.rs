//! `firetwin dynamics [URDF] --q θ1,θ2,θ3,θ4 [--qd …] [--payload KG] [--json]`

use std::path::PathBuf;

use nalgebra::{Matrix4, Vector4};
use serde::Serialize;

use super::{load_robot, outln, parse_numbers, print_json, CliError};
use firetwin::robot::kinematics::Q_NAMES;
use firetwin::robot::ArmDynamics;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// URDF file (default: urdf/fire_manipulator.urdf)
    pub urdf: Option<PathBuf>,
    /// Joint angles θ1,θ2,θ3,θ4 in radians (absolute link angles, paper coordinates)
    #[arg(long, value_name = "θ1,θ2,θ3,θ4", allow_hyphen_values = true)]
    pub q: String,
    /// Joint rates (rad/s); default zero
    #[arg(long, value_name = "θ̇1,θ̇2,θ̇3,θ̇4", allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Point payload at the nozzle point P (kg); default none: exactly the URDF's inertials
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub payload: Option<f64>,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct Report {
    urdf: String,
    q: [f64; 4],
    qd: [f64; 4],
    payload_kg: f64,
    gravity_mps2: f64,
    M: [[f64; 4]; 4],
    C: [[f64; 4]; 4],
    G: [f64; 4],
    C_qd: [f64; 4],
    /// Torque that holds the pose at rest: G(q).
    tau_static: [f64; 4],
    effort_limit: [f64; 4],
    /// |tau_static| / effort_limit per actuator.
    effort_ratio: [f64; 4],
    within_effort_limits: bool,
    /// None when q is inside the joint limits, else which limit it breaks.
    joint_limit_violation: Option<String>,
}

fn rows(m: &Matrix4<f64>) -> [[f64; 4]; 4] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

fn array(v: &Vector4<f64>) -> [f64; 4] {
    [v[0], v[1], v[2], v[3]]
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let q = Vector4::from(parse_numbers::<4>("--q", &args.q)?);
    let qd = match &args.qd {
        Some(text) => Vector4::from(parse_numbers::<4>("--qd", text)?),
        None => Vector4::zeros(),
    };
    let payload = args.payload.unwrap_or(0.0);
    if !(payload.is_finite() && payload >= 0.0) {
        return Err(CliError::BadArgument {
            flag: "--payload",
            problem: format!("must be a finite mass ≥ 0 kg, found {payload}"),
        });
    }
    let model = load_robot(args.urdf.as_deref())?;
    let arm = ArmDynamics::new(&model, payload);
    let d = arm.evaluate(&q, &qd);
    let limit = model.limits.tau_max;
    let ratio: [f64; 4] = std::array::from_fn(|i| d.g[i].abs() / limit[i]);
    let report = Report {
        urdf: model.source.display().to_string(),
        q: array(&q),
        qd: array(&qd),
        payload_kg: payload,
        gravity_mps2: arm.gravity,
        M: rows(&d.m),
        C: rows(&d.c),
        G: array(&d.g),
        C_qd: array(&d.c_qd(&qd)),
        tau_static: array(&d.g),
        effort_limit: limit,
        effort_ratio: ratio,
        within_effort_limits: ratio.iter().all(|r| *r <= 1.0),
        joint_limit_violation: model.limits.check(&q).err().map(|e| e.to_string()),
    };
    if args.json {
        print_json(&report)
    } else {
        super::emit(&table(&report))
    }
}

fn table(r: &Report) -> String {
    let mut out = String::new();
    outln!(
        out,
        "URDF: {}   payload {:.2} kg   g = {} m/s²",
        r.urdf,
        r.payload_kg,
        r.gravity_mps2
    );
    outln!(
        out,
        "q  = [{}] rad\nq̇  = [{}] rad/s",
        join(&r.q, 6),
        join(&r.qd, 6)
    );
    if let Some(v) = &r.joint_limit_violation {
        outln!(out, "note: this pose is outside the joint limits: {v}");
    }
    outln!(out, "M(q) [kg·m²]:");
    for row in &r.M {
        outln!(out, "  [{}]", join(row, 6));
    }
    outln!(out, "C(q, q̇) [kg·m²/s]:");
    for row in &r.C {
        outln!(out, "  [{}]", join(row, 6));
    }
    outln!(out, "C q̇ = [{}] N·m", join(&r.C_qd, 6));
    outln!(out, "G(q) = [{}] N·m", join(&r.G, 6));
    outln!(out, "Static torque against the effort limits:");
    for i in 0..4 {
        outln!(
            out,
            "  {:<14}{:>10.2} N·m of {:>6.0} N·m  ({:>5.1} %)",
            Q_NAMES[i],
            r.tau_static[i],
            r.effort_limit[i],
            100.0 * r.effort_ratio[i]
        );
    }
    outln!(
        out,
        "{}",
        if r.within_effort_limits {
            "The actuators hold this pose."
        } else {
            "The actuators CANNOT hold this pose."
        }
    );
    out
}

fn join(values: &[f64], digits: usize) -> String {
    values
        .iter()
        .map(|v| format!("{v:>12.digits$}"))
        .collect::<Vec<_>>()
        .join(",")
}
