//! Algorithm I.1 / I.2 (`mission::stage2::plan_stops`) on the 20A path: each flame gets a
//! spray position C_i from which the nozzle's axis passes within the allowed miss of it, the
//! stops come in the order of one anticlockwise pass, a flame the arm can reach from where the
//! chassis stands is sprayed from there, and a flame nowhere near the path is reported.

mod common;

use firetwin::mission::aim::nozzle_world;
use firetwin::mission::stage2::plan_stops;
use firetwin::mission::Mission;
use nalgebra::Point3;

fn mission() -> Mission {
    Mission::prepare(&common::repo_path("scenarios/class_20a.toml")).unwrap()
}

/// Distance from `p` to the spray axis of the nozzle at the stop, from FK (not from the
/// aim search's own bookkeeping).
fn miss(m: &Mission, stop: &firetwin::mission::stage2::SprayStop, p: &Point3<f64>) -> f64 {
    let (origin, axis) = nozzle_world(&m.model, &stop.c, &stop.aim.q);
    let axis = axis.normalize();
    let d = p - origin;
    assert!(d.dot(&axis) > 0.0, "the flame is behind the nozzle");
    (d - d.dot(&axis) * axis).norm()
}

#[test]
fn stops_aim_at_their_flames_in_one_anticlockwise_pass() {
    let m = mission();
    let path = m.stage1.path();
    let sp = &m.scenario.spray;
    let max_miss = sp.aim_distance_m.get() * sp.half_angle_deg.to_radians().tan();
    // One flame on each face of the 2 m × 0.5 m crib, at mid-height, and one on the top.
    let flames = [
        Point3::new(0.4, -0.25, 0.55),
        Point3::new(1.0, 0.0, 0.55),
        Point3::new(-0.4, 0.25, 0.55),
        Point3::new(-1.0, 0.1, 0.55),
        Point3::new(0.0, 0.0, 0.81),
    ];
    let s_now = path.a_point(1).s + 0.3;
    let (stops, missed) = plan_stops(
        &m.model,
        path,
        &flames,
        s_now,
        sp.aim_distance_m.get(),
        max_miss,
    );
    assert!(missed.is_empty(), "{missed:?}");
    assert_eq!(stops.len(), flames.len());
    let mut last = s_now;
    for stop in &stops {
        assert!(
            stop.s >= last && stop.s < s_now + path.perimeter,
            "{stop:?}"
        );
        last = stop.s;
        let e = miss(&m, stop, &stop.flame);
        assert!(
            e <= max_miss + 1e-9,
            "miss {e} > {max_miss} for {:?}",
            stop.flame
        );
        // C_i is on the path.
        let p = path.at(stop.s);
        assert!((p.x - stop.c.x).hypot(p.y - stop.c.y) < 1e-9);
    }
}

#[test]
fn a_flame_in_reach_from_here_is_sprayed_from_here_not_a_lap_later() {
    let m = mission();
    let path = m.stage1.path();
    let sp = &m.scenario.spray;
    let max_miss = sp.aim_distance_m.get() * sp.half_angle_deg.to_radians().tan();
    // Where Stage II starts in the 20A run: just past A1 on the −y side. A flame on the −x end
    // face is nearest side 4, which the anticlockwise pass meets last.
    let s_now = path.a_point(1).s + 0.2;
    let flame = Point3::new(-1.0, -0.15, 0.6);
    let (stops, missed) = plan_stops(
        &m.model,
        path,
        &[flame],
        s_now,
        sp.aim_distance_m.get(),
        max_miss,
    );
    assert!(missed.is_empty());
    let stop = &stops[0];
    assert_eq!(stop.group, (7, 8), "nearest A-segment: side 4");
    assert!(
        stop.s - s_now < 0.5 * path.perimeter,
        "drives {:.2} m of a {:.2} m lap",
        stop.s - s_now,
        path.perimeter
    );
    assert!(miss(&m, stop, &flame) <= max_miss + 1e-9);
}

#[test]
fn a_flame_far_from_the_path_is_reported_unreachable() {
    let m = mission();
    let path = m.stage1.path();
    let sp = &m.scenario.spray;
    let max_miss = sp.aim_distance_m.get() * sp.half_angle_deg.to_radians().tan();
    let far = Point3::new(8.0, 8.0, 0.5);
    let (stops, missed) = plan_stops(
        &m.model,
        path,
        &[far],
        0.0,
        sp.aim_distance_m.get(),
        max_miss,
    );
    assert!(stops.is_empty());
    assert_eq!(missed.len(), 1);
}
