//! `firetwin inspect [URDF] [--json] [--point NAME=x,y,z,phi …]`

use std::path::PathBuf;

use nalgebra::Vector3;
use serde::Serialize;

use super::{load_robot, outln, parse_numbers, print_json, CliError};
use firetwin::robot::kinematics::Q_NAMES;
use firetwin::robot::{ArmGeometry, ArmLimits, ChassisGeometry, RobotModel, Workspace};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// URDF file (default: urdf/fire_manipulator.urdf)
    pub urdf: Option<PathBuf>,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
    /// Check that P can reach a point in frame {0}: NAME=x,y,z,phi (m, m, m, rad; phi is the
    /// nozzle's downward pitch, θ4 = −phi). Repeatable.
    #[arg(long = "point", value_name = "NAME=x,y,z,phi")]
    pub points: Vec<String>,
    /// Nozzle pitch θ4 (rad) for which the workspace boundary is drawn
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub theta4: f64,
}

#[derive(Serialize)]
struct Report<'a> {
    urdf: String,
    geometry_m: &'a ArmGeometry,
    limits: &'a ArmLimits,
    reach: Reach,
    chassis: &'a ChassisGeometry,
    arm_mass_kg: f64,
    workspace: Workspace,
    points: Vec<PointCheck>,
}

#[derive(Serialize)]
struct Reach {
    r_min_m: f64,
    r_max_m: f64,
    /// Largest horizontal distance of P from the base axis over the workspace boundary.
    max_radius_m: f64,
}

#[derive(Serialize)]
struct PointCheck {
    name: String,
    xyz_m: [f64; 3],
    phi_rad: f64,
    reachable: bool,
    q_rad: Option<[f64; 4]>,
    reason: Option<String>,
}

pub fn run(args: &Args) -> Result<(), CliError> {
    let model = load_robot(args.urdf.as_deref())?;
    let points = args
        .points
        .iter()
        .map(|spec| check_point(&model, spec))
        .collect::<Result<Vec<_>, _>>()?;
    let workspace = model.workspace(args.theta4);
    let (r_min_m, r_max_m) = model.reach();
    let max_radius_m = workspace
        .boundary
        .iter()
        .map(|p| p[0])
        .fold(f64::MIN, f64::max);
    let report = Report {
        urdf: model.source.display().to_string(),
        geometry_m: &model.geometry,
        limits: &model.limits,
        reach: Reach {
            r_min_m,
            r_max_m,
            max_radius_m,
        },
        chassis: &model.chassis,
        arm_mass_kg: model.arm_bodies.iter().map(|b| b.mass).sum(),
        workspace,
        points,
    };
    if args.json {
        print_json(&report)
    } else {
        super::emit(&table(&report))
    }
}

fn check_point(model: &RobotModel, spec: &str) -> Result<PointCheck, CliError> {
    let (name, values) = spec.split_once('=').ok_or_else(|| CliError::BadArgument {
        flag: "--point",
        problem: format!("'{spec}' is not NAME=x,y,z,phi"),
    })?;
    let [x, y, z, phi] = parse_numbers::<4>("--point", values)?;
    let xyz = Vector3::new(x, y, z);
    let result = model.reach_point(name, &xyz, phi);
    Ok(PointCheck {
        name: name.to_string(),
        xyz_m: [x, y, z],
        phi_rad: phi,
        reachable: result.is_ok(),
        q_rad: result.as_ref().ok().map(|q| [q[0], q[1], q[2], q[3]]),
        reason: result.err().map(|e| e.source.to_string()),
    })
}

fn table(r: &Report) -> String {
    let mut out = String::new();
    let g = r.geometry_m;
    outln!(out, "URDF: {}", r.urdf);
    outln!(out, "Arm geometry (Table 2), from the joint origins:");
    for (name, value, from) in [
        ("a1", g.a1, "joint_b origin x"),
        ("d1", g.d1, "joint_b origin z"),
        ("a2", g.a2, "joint_d origin x"),
        ("a3", g.a3, "joint_level origin x"),
        ("a4", g.a4, "joint_g origin x"),
        ("a5", g.a5, "joint_nozzle origin x"),
        ("y5P", g.y5p, "joint_nozzle origin z"),
    ] {
        outln!(out, "  {name:<4}{:>9.1} mm   {from}", value * 1000.0);
    }
    let l = r.limits;
    outln!(out, "Joint limits (paper coordinates, absolute angles):");
    for i in 0..4 {
        outln!(
            out,
            "  {:<14}{:>8.2}° .. {:>7.2}°   |q̇| ≤ {:.2} rad/s   |τ| ≤ {:.0} N·m",
            Q_NAMES[i],
            l.q_lower[i].to_degrees(),
            l.q_upper[i].to_degrees(),
            l.qd_max[i],
            l.tau_max[i]
        );
    }
    outln!(
        out,
        "  {:<14}{:>8.2}° .. {:>7.2}°   (angle between links 2 and 3, from joint_d)",
        "ψ",
        l.psi_min.to_degrees(),
        l.psi_max.to_degrees()
    );
    outln!(out,
        "Reach: r_min {:.1} mm, r_max {:.1} mm (joint B to wrist); P reaches {:.1} mm from the base axis",
        r.reach.r_min_m * 1000.0,
        r.reach.r_max_m * 1000.0,
        r.reach.max_radius_m * 1000.0
    );
    let (zmin, zmax) = r
        .workspace
        .boundary
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    outln!(out,
        "Workspace of P at θ4 = {:.1}°: z from {:.1} to {:.1} mm ({} boundary points; --json lists them)",
        r.workspace.theta4.to_degrees(),
        zmin * 1000.0,
        zmax * 1000.0,
        r.workspace.boundary.len()
    );
    let c = r.chassis;
    outln!(out,
        "Chassis: track gauge {:.0} mm, track {:.0} × {:.0} mm, mass {:.1} kg; arm base at ({:.0}, {:.0}, {:.0}) mm; arm mass {:.1} kg",
        c.track_gauge * 1000.0,
        c.track_length * 1000.0,
        c.track_width * 1000.0,
        c.mass,
        c.arm_base[0] * 1000.0,
        c.arm_base[1] * 1000.0,
        c.arm_base[2] * 1000.0,
        r.arm_mass_kg
    );
    for p in &r.points {
        match (&p.q_rad, &p.reason) {
            (Some(q), _) => outln!(
                out,
                "Point {}: reachable, q = [{:.2}°, {:.2}°, {:.2}°, {:.2}°]",
                p.name,
                q[0].to_degrees(),
                q[1].to_degrees(),
                q[2].to_degrees(),
                q[3].to_degrees()
            ),
            (None, Some(reason)) => outln!(out, "Point {}: NOT reachable: {reason}", p.name),
            (None, None) => {}
        }
    }
    out
}
