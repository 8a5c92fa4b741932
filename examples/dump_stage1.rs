use firetwin::mission::{physics, Mission};
use firetwin::modelsim::{Controllers, Plant};
fn main() {
    let mission = Mission::prepare(std::path::Path::new(&std::env::args().nth(1).unwrap_or("scenarios/class_20a.toml".into()))).unwrap();
    let mut plant = physics::plant(&mission).unwrap();
    let cfg = &mission.physics_run_config;
    let mut c = Controllers::new(&mission.model, cfg, &Plant::sense(&plant)).unwrap();
    let plan = &mission.stage1;
    let dt = cfg.control_period_s;
    let n = (plan.duration() / dt).round() as usize;
    println!("t,phase,xr,yr,phir,vr,wr,x,y,phi,v,w,vlat,e1,e2,e3,nx,ny,nz,nrx,nry,nrz");
    for k in 0..=n {
        let t = k as f64 * dt;
        let s = Plant::sense(&plant);
        let a = plan.arm_reference(&mission.model, t).unwrap();
        let r = plan.chassis_reference(t);
        let mut x = c.step(t, &s, &r, &a, &mut plant).unwrap();
        x.phase = a.phase;
        if k % 10 == 0 {
            let ph = match x.phase { firetwin::plan::ArmPhase::Pass(_) => 2, firetwin::plan::ArmPhase::Carry => 0, _ => 1 };
            println!("{t:.3},{ph},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
                x.chassis_ref[0], x.chassis_ref[1], x.chassis_ref[2], x.chassis_ref[3], x.chassis_ref[4],
                x.chassis[0], x.chassis[1], x.chassis[2], x.chassis[3], x.chassis[4], s.v_lateral,
                x.e[0], x.e[1], x.e[2], x.nozzle[0], x.nozzle[1], x.nozzle[2], x.nozzle_ref[0], x.nozzle_ref[1], x.nozzle_ref[2]);
        }
    }
}
