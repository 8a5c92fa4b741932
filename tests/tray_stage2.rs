//! Stage II over a class B tray: from the station beside the tray the thermal camera cannot
//! see a band along the near rim (the wall hides it), so Stage II also looks from further
//! stations on the path around the tray (`mission::look`) while the extinguisher lasts, and
//! attacks what those looks find. After a lap (class A) there is one look, as in the paper.

mod common;

use firetwin::mission::look::cells_in_view;
use firetwin::mission::physics::{MissionPlant, PlantKind};
use firetwin::mission::{Mission, Quiet};
use firetwin::plan::ChassisMotion;

/// `scenarios/class_233b.toml` (the shipped 6 kg / 15 s extinguisher) with the tray's rating
/// changed and `extra` appended to `[extinguisher]`.
fn tray_mission(rating: u32, extra: &str) -> Mission {
    let text = std::fs::read_to_string(common::repo_path("scenarios/class_233b.toml"))
        .unwrap()
        .replace("rating = 233", &format!("rating = {rating}"))
        .replace(
            "discharge_time_s = 15.0",
            &format!("discharge_time_s = 15.0\n{extra}"),
        )
        .replace(
            "\"../urdf/",
            &format!("\"{}/urdf/", env!("CARGO_MANIFEST_DIR")),
        );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(format!("class_{rating}b.toml"));
    std::fs::write(&file, text).unwrap();
    Mission::prepare(&file).unwrap()
}

#[test]
fn the_further_looks_see_what_the_station_cannot() {
    for rating in [34, 89, 233] {
        let m = tray_mission(rating, "");
        let s_station = m.stage1.tray().unwrap().station.s;
        let pose = m
            .camera_pose(&ChassisMotion::at_rest_on(m.stage1.path(), s_station))
            .unwrap();
        let from_station = cells_in_view(&m.fire, &m.scenario.camera, &pose);
        let hidden = from_station.iter().filter(|v| !**v).count();
        let mut stations = m.look_stations(s_station);
        assert_eq!(stations.unseen(), hidden);
        assert!(hidden > 0, "{rating}B: the station sees every cell");
        // With time and agent to spare the looks go on until every cell has been seen.
        let perimeter = m.stage1.path().perimeter;
        let mut s_now = s_station;
        let mut looks = 0;
        while let Some(s) = stations.next(s_now, |_| true) {
            assert!(
                s > s_now && s < s_now + perimeter,
                "{rating}B: {s} not ahead of {s_now}"
            );
            s_now = s;
            looks += 1;
        }
        println!(
            "{rating}B: {} cells, {hidden} hidden from the station, {looks} further look(s), \
             {} never seen",
            m.fire.cell_count(),
            stations.unseen()
        );
        assert_eq!(stations.unseen(), 0, "{rating}B: cells never seen");
        // None it cannot afford.
        let mut stations = m.look_stations(s_station);
        assert_eq!(stations.next(s_station, |_| false), None);
    }
}

#[test]
fn after_a_lap_stage2_looks_once() {
    let m = Mission::prepare(&common::repo_path("scenarios/class_20a.toml")).unwrap();
    let s_end = m.stage1.chassis_reference(m.stage1.duration()).s;
    assert_eq!(m.look_stations(s_end).next(s_end, |_| true), None);
}

#[test]
fn stage2_finds_and_attacks_what_burns_behind_the_near_rim_of_89b() {
    // With a powder about five times less effective than the fitted one (0.2 kg/m², as an
    // `[agent]` override) the sweeps leave 89B's near rim burning, where the station's look
    // cannot see it. With an on-target valve the agent does not run while the chassis drives
    // round to look.
    let m = tray_mission(
        89,
        "valve = \"on_target\"\n[agent]\nextinguish_kg_m2 = 0.2\nhold_kg_m2 = 0.133",
    );
    let mut plant = MissionPlant::build(&m, PlantKind::Model).unwrap();
    let out = plant.run(&m, &mut Quiet);
    let after_stage1: usize = out.surfaces.iter().map(|s| s.burning_after_stage1).sum();
    assert!(after_stage1 > 0, "nothing left burning after Stage I");
    println!(
        "89B: {after_stage1} cells burn after Stage I; Stage II finds {} flame(s), attacks {}, \
         {} cells burn at the end ({:?}, {:.2} s)",
        out.flames_detected_stage2,
        out.stops.len(),
        out.burning_cells_end,
        out.ending,
        out.t_end
    );
    assert!(
        out.flames_detected_stage2 > 0 && !out.stops.is_empty(),
        "{after_stage1} cells burn after Stage I; Stage II found {} flame(s), attacked {}",
        out.flames_detected_stage2,
        out.stops.len()
    );
}
