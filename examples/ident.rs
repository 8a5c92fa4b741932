use firetwin::mission::Mission;
use firetwin::robot::ArmDynamics;
use firetwin::sim::{ArmCommand, TrackCommand};
use nalgebra::Vector4;
fn main() {
    let mission = Mission::prepare(std::path::Path::new("scenarios/class_20a.toml")).unwrap();
    let dynamics = ArmDynamics::new(&mission.model, 1.5);
    let q0 = mission.stage1.q_carry;
    let kp = Vector4::new(4e3, 8e3, 8e3, 100.0);
    let kd = Vector4::new(400.0, 800.0, 800.0, 1.0);
    let g = mission.model.chassis.track_gauge;
    println!("v_cmd R | vx vy w | yl yr xicr chi beta_deg ay");
    for &v in &[0.2, 0.4, 0.6, 0.8, 0.88, 1.0] {
        for &r in &[0.5, 0.6, 0.7, 0.86, 1.0, 1.2, 1.6, 2.0, 4.0, -0.86, -2.0] {
            let cfg = firetwin::sim::PlantConfig { payload_kg: 1.5, ..mission.scenario.plant.clone() };
            let init = firetwin::sim::InitialState { chassis_x_m: 0.0, chassis_y_m: 0.0, chassis_phi_rad: 0.0, q_rad: [q0[0], q0[1], q0[2], q0[3]] };
            let mut plant = firetwin::sim::Plant::new(&mission.model, &cfg, &init).unwrap();
            let w = v / r;
            let chi = 1.57;
            let tr = TrackCommand { left_mps: v - w * chi * g / 2.0, right_mps: v + w * chi * g / 2.0 };
            let mut acc = [0.0f64; 6];
            let mut n = 0.0;
            for k in 0..5000 {
                let s = plant.sense();
                let tau = dynamics.gravity_torque(&s.q) + kp.component_mul(&(q0 - s.q)) - kd.component_mul(&s.qd);
                plant.step(&ArmCommand { tau }, &tr).unwrap();
                if k >= 3500 {
                    let s = plant.sense();
                    acc[0] += s.chassis.v; acc[1] += s.chassis.v_lateral; acc[2] += s.chassis.w;
                    acc[3] += s.track_speeds_mps[0]; acc[4] += s.track_speeds_mps[1]; n += 1.0;
                }
            }
            let [vx, vy, wm, bl, br, _] = acc.map(|a| a / n);
            let yl = (vx - bl) / wm; let yr = (vx - br) / wm; let x = -vy / wm;
            println!("{v:.2} {r:.2} | {vx:.4} {vy:.4} {wm:.4} | {yl:.4} {yr:.4} {x:.4} chi {:.4} beta {:.2} ay {:.3}", (yl - yr) / g, (vy / vx).atan().to_degrees(), vx * wm);
        }
    }
}
