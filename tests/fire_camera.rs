//! Thermal camera: image geometry, finding lit cells, cold scenes, seeded noise and dropout,
//! connectivity of hot spots.

use firetwin::fire::{
    detect_flames, detect_flames_in_frames, look_interval_s, AgentEffect, AgentKind, CameraConfig,
    Connectivity, FireClass, FireField, FireModel, HotSpotOptions, TestFire, ThermalCamera,
    ThermalImage,
};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// Camera pose (camera → world) at `eye` with its +x optical axis towards `target`, +z up.
fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let fwd = (target - eye).normalize();
    let left = Vector3::z().cross(&fwd).normalize();
    let up = fwd.cross(&left);
    let rot = Rotation3::from_basis_unchecked(&[fwd, left, up]);
    Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

fn cold(fire: &TestFire) -> FireField {
    let class = fire.class();
    FireField::cold(
        fire,
        FireModel::for_class(class),
        AgentEffect::defaults(AgentKind::Powder, class),
    )
    .unwrap()
}

/// A 4×4 frame at ambient, looking at the crib from 3 m, every pixel 2.75 m deep: the pixels
/// a test sets are its hot spots.
fn synthetic_frame() -> ThermalImage {
    ThermalImage {
        width: 4,
        height: 4,
        pose: look_at(Point3::new(0.0, -3.0, 0.5), Point3::new(0.0, 0.0, 0.5)),
        focal_px: 2.0,
        max_range_m: 10.0,
        ambient_k: 293.15,
        temp_k: vec![293.15; 16],
        range_m: vec![2.75; 16],
    }
}

fn camera(noise: f64, dropout: f64, seed: u64) -> ThermalCamera {
    ThermalCamera::new(
        CameraConfig {
            noise_std_k: noise,
            dropout_prob: dropout,
            ..CameraConfig::default()
        },
        seed,
    )
    .unwrap()
}

/// One lit cell, seen from several viewpoints (side, oblique from above, onto a tray), with and
/// without noise and dropout: exactly one flame, within 5 cm of the cell's centre, on the cell's
/// surface plane.
#[test]
fn camera_finds_one_lit_cell_within_5_cm() {
    let crib = TestFire::new(FireClass::A, 20).unwrap();
    let tray = TestFire::new(FireClass::B, 55).unwrap();
    let cases = [
        (
            &crib,
            Point3::new(0.35, -0.25, 0.52),
            Point3::new(0.9, -3.0, 1.3),
        ),
        (
            &crib,
            Point3::new(-0.62, 0.1, 0.796),
            Point3::new(-2.5, -1.5, 2.2),
        ),
        (
            &crib,
            Point3::new(1.0, 0.05, 0.4),
            Point3::new(3.5, 1.0, 0.9),
        ),
        (
            &tray,
            Point3::new(0.3, -0.2, 0.035),
            Point3::new(2.0, -1.0, 2.5),
        ),
    ];
    for (fire, spot, eye) in cases {
        let i = fire.nearest_cell(&spot);
        let cell = fire.cells()[i];
        let mut f = cold(fire);
        f.ignite(fire, i).unwrap();
        // Only the lit cell is hot: its neighbours are not burning yet.
        assert_eq!(f.burning_count(), 1);
        let pose = look_at(eye, cell.centre);
        for (noise, dropout) in [(0.0, 0.0), (2.0, 0.05)] {
            let mut cam = camera(noise, dropout, 3);
            let img = cam.capture(fire, &f, &pose).unwrap();
            let mut flames = detect_flames(&img, fire, &HotSpotOptions::default());
            flames.sort_by_key(|f| std::cmp::Reverse(f.pixels));
            assert!(!flames.is_empty(), "{} {spot}: nothing found", fire.label());
            // With noise and dropout a pixel or two at the edge of the cell's image (seen
            // between two sticks) may come apart from the rest; nothing may show elsewhere.
            for extra in &flames[1..] {
                let off = (extra.world - cell.centre).norm();
                assert!(
                    noise > 0.0 && extra.pixels <= 3 && off < 0.1,
                    "{} {spot}: a second hot spot {extra:?}",
                    fire.label()
                );
            }
            let fl = flames[0];
            let err = (fl.world - cell.centre).norm();
            assert!(err < 0.05, "{} {spot}: {err} m off", fire.label());
            // On the cell's plane (the back-projection hits the surface).
            let off_plane = (fl.world - cell.centre).dot(&cell.normal);
            assert!(off_plane.abs() < 1e-5, "{off_plane}");
            assert!(
                fl.pixels > 20,
                "a 0.1 m cell from a few metres spans many pixels"
            );
            assert!(fl.peak_temp_k > 900.0);
        }
    }
}

#[test]
fn cold_scene_reports_nothing() {
    for fire in [
        TestFire::new(FireClass::A, 55).unwrap(),
        TestFire::new(FireClass::B, 233).unwrap(),
    ] {
        let f = cold(&fire);
        let mut cam = camera(3.0, 0.01, 9);
        let pose = look_at(Point3::new(-2.0, -4.0, 2.0), Point3::new(0.0, 0.0, 0.3));
        let img = cam.capture(&fire, &f, &pose).unwrap();
        let flames = detect_flames(&img, &fire, &HotSpotOptions::default());
        assert!(flames.is_empty(), "{}: {flames:?}", fire.label());
        // Even a low threshold finds nothing: everything reads ambient plus noise.
        let low = HotSpotOptions {
            threshold_k: 293.15 + 8.0 * 3.0,
            ..HotSpotOptions::default()
        };
        assert!(detect_flames(&img, &fire, &low).is_empty());
        let valid: Vec<f64> = img
            .temp_k
            .iter()
            .filter(|t| t.is_finite())
            .map(|&t| t as f64)
            .collect();
        let n = valid.len() as f64;
        let mean = valid.iter().sum::<f64>() / n;
        let sd = (valid.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / n).sqrt();
        assert!((mean - 293.15).abs() < 0.05, "mean {mean}");
        assert!((sd - 3.0).abs() < 0.05, "noise sd {sd}");
        let dropped = img.temp_k.iter().filter(|t| t.is_nan()).count() as f64;
        assert!((dropped / img.temp_k.len() as f64 - 0.01).abs() < 0.002);
    }
}

/// Pixel geometry: the image centre looks along the optical axis; camera +y is image left; a
/// world point projects onto the pixel whose ray hits it; a fully involved crib fills the
/// expected part of the frame.
#[test]
fn image_geometry_follows_the_pinhole_model() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    let mut cam = camera(0.0, 0.0, 1);
    // Looking along world +y from −4 m: camera +y (image left) is world −x.
    let eye = Point3::new(0.0, -4.0, 0.523);
    let pose = look_at(eye, Point3::new(0.0, 0.0, 0.523));
    let img = cam.capture(&fire, &f, &pose).unwrap();
    let (o, d) = img.ray_world(320.0, 240.0);
    assert!((o - eye).norm() < 1e-12 && (d.into_inner() - Vector3::y()).norm() < 1e-12);
    let (_, d_left) = img.ray_world(0.5, 240.0);
    assert!(d_left.x < 0.0, "image left must be world −x here");
    // The −y side spans x ∈ [−1, 1] at 3.75 m: ±atan(1/3.75) ≈ ±14.9° of a ±25° field.
    let f_px = img.focal_px;
    assert!((f_px - 320.0 / 25f64.to_radians().tan()).abs() < 1e-9);
    let u_edge = 320.0 - f_px * 1.0 / 3.75;
    let row = 240;
    // A burning cell reads 1000 K ± the flame's flicker (15 % of its 707 K above ambient).
    let hot = |u: u32| img.temp(u, row) > 800.0;
    // World x = −1 (left end) appears at u = 320 − f·1/3.75.
    assert!(hot((u_edge + 2.0) as u32) && !hot((u_edge - 2.0) as u32));
    assert!(hot((640.0 - u_edge - 2.0) as u32) && !hot((640.0 - u_edge + 2.0) as u32));
    // Range image: the centre pixel sees the −y face 3.75 m away.
    let r = img.range_m[(row * 640 + 320) as usize] as f64;
    assert!((r - 3.75).abs() < 1e-4, "{r}");
    // Projection round trip.
    let p = Point3::new(0.4, -0.25, 0.6);
    let (x, y) = img.project(&p).unwrap();
    let (o, d) = img.ray_world(x, y);
    let hit = fire.cast_ray(&o, &d, 10.0).unwrap();
    assert!((hit.point - p).norm() < 1e-6);
    assert!(
        img.project(&Point3::new(0.0, -6.0, 0.5)).is_none(),
        "behind the camera"
    );
}

#[test]
fn noise_and_dropout_are_seeded() {
    let fire = TestFire::new(FireClass::A, 13).unwrap();
    let f = FireField::with_agent(&fire, AgentKind::Powder).unwrap();
    let pose = look_at(Point3::new(0.0, -3.0, 1.5), Point3::new(0.0, 0.0, 0.5));
    let grab = |seed| {
        let mut cam = camera(1.0, 0.02, seed);
        let a = cam.capture(&fire, &f, &pose).unwrap();
        let b = cam.capture(&fire, &f, &pose).unwrap();
        (a, b)
    };
    let bits = |img: &ThermalImage| img.temp_k.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
    let (a1, b1) = grab(42);
    let (a2, _) = grab(42);
    let (a3, _) = grab(43);
    assert_eq!(bits(&a1), bits(&a2), "same seed, same frames");
    assert_ne!(bits(&a1), bits(&b1), "successive frames get fresh noise");
    assert_ne!(bits(&a1), bits(&a3), "another seed, other noise");
    // Invalid configuration names the field.
    let msg = ThermalCamera::new(
        CameraConfig {
            dropout_prob: 1.5,
            ..CameraConfig::default()
        },
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("invalid dropout_prob"), "{msg}");
}

/// Several separate lit cells are reported separately, each at its cell; 4- vs 8-connectivity
/// on a synthetic frame with two diagonal pixels.
#[test]
fn several_flames_and_connectivity() {
    let fire = TestFire::new(FireClass::A, 27).unwrap();
    let mut f = cold(&fire);
    let spots = [
        Point3::new(-1.0, -0.25, 0.35),
        Point3::new(0.0, -0.25, 0.7),
        Point3::new(0.9, -0.25, 0.45),
    ];
    let cells: Vec<usize> = spots.iter().map(|p| fire.nearest_cell(p)).collect();
    for &i in &cells {
        f.ignite(&fire, i).unwrap();
    }
    let mut cam = camera(0.5, 0.0, 5);
    let pose = look_at(Point3::new(0.0, -3.5, 1.0), Point3::new(0.0, 0.0, 0.5));
    let img = cam.capture(&fire, &f, &pose).unwrap();
    let flames = detect_flames(&img, &fire, &HotSpotOptions::default());
    assert_eq!(flames.len(), 3, "{flames:?}");
    for &i in &cells {
        let c = fire.cells()[i].centre;
        let best = flames
            .iter()
            .map(|fl| (fl.world - c).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 0.05, "cell {i}: nearest flame {best} m away");
    }

    // Synthetic 4×4 frame: two hot pixels touching at a corner.
    let mut img = synthetic_frame();
    img.temp_k[5] = 1000.0; // (1, 1)
    img.temp_k[10] = 800.0; // (2, 2)
    let eight = detect_flames(&img, &fire, &HotSpotOptions::default());
    let four = detect_flames(
        &img,
        &fire,
        &HotSpotOptions {
            connectivity: Connectivity::Four,
            ..HotSpotOptions::default()
        },
    );
    assert_eq!(eight.len(), 1);
    assert_eq!(eight[0].pixels, 2);
    assert_eq!(eight[0].peak_temp_k, 1000.0);
    assert_eq!(eight[0].centroid_px, (2.0, 2.0));
    assert_eq!(four.len(), 2);
    let big = HotSpotOptions {
        min_pixels: 2,
        connectivity: Connectivity::Four,
        ..HotSpotOptions::default()
    };
    assert!(detect_flames(&img, &fire, &big).is_empty());
}

/// Stage II's question: flame or glowing char? One cell burns, another was put out (with
/// agent on it: it cools fast) and still reads 900 K. By temperature alone both are hot spots;
/// over four frames 0.1 s apart only the flame flickers, so only it is a flame. With the
/// flicker test switched off (`min_flicker_k = 0`) both count again.
#[test]
fn flicker_over_frames_tells_flame_from_glowing_char() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let flame = fire.nearest_cell(&Point3::new(0.6, -0.25, 0.52));
    let char_cell = fire.nearest_cell(&Point3::new(-0.6, -0.25, 0.52));
    let mut f = cold(&fire);
    f.ignite(&fire, flame).unwrap();
    f.ignite(&fire, char_cell).unwrap();
    f.extinguish(&fire, char_cell).unwrap();
    f.apply_agent(char_cell, 0.05).unwrap();
    let eye = Point3::new(0.0, -3.0, 1.2);
    let pose = look_at(eye, Point3::new(0.0, -0.25, 0.5));
    let mut cam = camera(0.5, 0.0, 9);
    let mut frames = Vec::new();
    for k in 0..4 {
        if k > 0 {
            f.step(&fire, 0.1).unwrap();
        }
        frames.push(cam.capture(&fire, &f, &pose).unwrap());
    }
    assert_eq!(f.burning_count(), 1, "the flame has not spread in 0.3 s");
    let char_drop = f.temperature_k(char_cell);
    assert!(char_drop > 350.0, "the char still reads hot: {char_drop} K");
    let opts = HotSpotOptions::default();
    let hot = detect_flames(&frames[0], &fire, &opts);
    assert_eq!(hot.len(), 2, "by temperature: {hot:?}");
    let flames = detect_flames_in_frames(&frames, &fire, &opts);
    assert_eq!(flames.len(), 1, "by flicker: {flames:?}");
    let at = fire.cells()[flame].centre;
    assert!(
        (flames[0].world - at).norm() < 0.1,
        "{:?} vs {at}",
        flames[0]
    );
    let no_flicker = HotSpotOptions {
        min_flicker_k: 0.0,
        ..opts
    };
    assert_eq!(
        detect_flames_in_frames(&frames, &fire, &no_flicker).len(),
        2
    );
}

/// A dim flame flickers across the threshold: on the 20A crib after Stage I a cell at 7 %
/// intensity read 341, 351, 353, 344 K over a look's four frames (threshold 350 K, mean
/// 347.5 K). Frames 2 and 3 each show it as a hot spot, and it flickers by ≈ 10 K less its
/// trend, so it is a flame, reported at its hottest reading. Beside it, char at 360 → 354 K is
/// hot in every frame but only cools: not a flame.
#[test]
fn a_dim_flame_hot_in_some_frames_only_is_a_flame_and_cooling_char_is_not() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let frame = |flame_k: f32, char_k: f32| {
        let mut img = synthetic_frame();
        img.temp_k[5] = flame_k; // (1, 1)
        img.temp_k[15] = char_k; // (3, 3), not touching it
        img
    };
    let frames = [
        frame(341.1, 360.0),
        frame(351.2, 358.0),
        frame(353.1, 356.0),
        frame(344.4, 354.0),
    ];
    let flames = detect_flames_in_frames(&frames, &fire, &HotSpotOptions::default());
    assert_eq!(flames.len(), 1, "{flames:?}");
    assert_eq!(flames[0].centroid_px, (1.5, 1.5));
    assert!((flames[0].peak_temp_k - 353.1).abs() < 1e-3, "{flames:?}");
    // Never above the threshold: not a hot spot in any frame, whatever its flicker.
    let cooler = frames.clone().map(|mut f| {
        f.temp_k[5] -= 4.0;
        f
    });
    assert!(detect_flames_in_frames(&cooler, &fire, &HotSpotOptions::default()).is_empty());
}

/// The frame skips the scene's geometry outside the fire's window (see
/// `ThermalImage::window_of`): every pixel must still read what a ray cast against the whole
/// scene reads, from afar, from close by with the fire overflowing the image, from above, from
/// a pose looking away, and for a tray.
#[test]
fn windowed_frame_reads_what_every_ray_sees() {
    let crib = TestFire::new(FireClass::A, 20).unwrap();
    let tray = TestFire::new(FireClass::B, 34).unwrap();
    let cases = [
        (
            &crib,
            Point3::new(3.0, -2.5, 1.6),
            Point3::new(0.0, 0.0, 0.4),
        ),
        (
            &crib,
            Point3::new(0.9, -1.0, 0.9),
            Point3::new(0.2, 0.0, 0.4),
        ),
        (
            &crib,
            Point3::new(0.3, 0.2, 3.0),
            Point3::new(0.0, 0.0, 0.0),
        ),
        (
            &crib,
            Point3::new(2.0, 2.0, 1.0),
            Point3::new(4.0, 4.0, 1.0),
        ),
        (
            &tray,
            Point3::new(2.0, -1.0, 2.5),
            Point3::new(0.0, 0.0, 0.0),
        ),
    ];
    for (k, (fire, eye, target)) in cases.into_iter().enumerate() {
        let mut field = cold(fire);
        for i in (0..fire.cells().len()).step_by(7) {
            field.ignite(fire, i).unwrap();
        }
        let pose = look_at(eye, target);
        let image = camera(0.0, 0.0, 1).capture(fire, &field, &pose).unwrap();
        let range = CameraConfig::default().max_range_m;
        let mut part_pixels = 0;
        for v in 0..image.height {
            for u in 0..image.width {
                let (origin, dir) = image.ray_world(u as f64 + 0.5, v as f64 + 0.5);
                let hit = fire.cast_ray(&origin, &dir, range);
                let expect = hit.map_or(f32::INFINITY, |h| h.distance_m as f32);
                let idx = (v * image.width + u) as usize;
                assert_eq!(image.range_m[idx], expect, "case {k}, pixel ({u}, {v})");
                if hit.is_some_and(|h| !matches!(h.target, firetwin::fire::HitTarget::Ground)) {
                    part_pixels += 1;
                }
            }
        }
        // Cases 0-2 and the tray see the fire: the window must not have hidden it.
        if k != 3 {
            assert!(
                part_pixels > 100,
                "case {k}: {part_pixels} pixels on the fire"
            );
        }
    }
}

/// Stage II's look shades every frame from one ray trace while the robot holds still
/// (`ThermalCamera::trace` then `shade`): a frame shaded from a trace made before the fire
/// changed reads the fire as it is now, as a fresh capture does: the same pixels bit for bit,
/// noise and dropout included (cameras with the same seed), and hot where the cells caught fire
/// after the trace was made.
#[test]
fn frames_shaded_from_one_trace_read_the_fire_as_it_is_now() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let pose = look_at(Point3::new(3.0, -2.5, 1.6), Point3::new(0.0, 0.0, 0.4));
    let mut field = cold(&fire);
    let mut traced = camera(1.0, 0.01, 7);
    let mut fresh = camera(1.0, 0.01, 7);
    let trace = traced.trace(&fire, &pose);
    assert_eq!(trace.pose(), &pose);
    // Bit for bit (a dropped-out pixel is NaN, which `==` never matches).
    let differing = |a: &ThermalImage, b: &ThermalImage| {
        assert_eq!((a.pose, a.temp_k.len()), (b.pose, b.temp_k.len()));
        let bits = |img: &ThermalImage| -> Vec<(u32, u32)> {
            img.temp_k
                .iter()
                .zip(&img.range_m)
                .map(|(t, r)| (t.to_bits(), r.to_bits()))
                .collect()
        };
        bits(a).iter().zip(bits(b)).filter(|(x, y)| *x != y).count()
    };
    let before = traced.shade(&trace, &fire, &field).unwrap();
    assert_eq!(
        differing(&before, &fresh.capture(&fire, &field, &pose).unwrap()),
        0
    );
    for i in (0..fire.cells().len()).step_by(3) {
        field.ignite(&fire, i).unwrap();
    }
    field.step(&fire, 2.0).unwrap();
    let after = traced.shade(&trace, &fire, &field).unwrap();
    assert_eq!(
        differing(&after, &fresh.capture(&fire, &field, &pose).unwrap()),
        0
    );
    let hot = |img: &ThermalImage| img.temp_k.iter().filter(|t| **t > 500.0).count();
    assert_eq!(hot(&before), 0);
    assert!(hot(&after) > 100, "{} hot pixels", hot(&after));
}

/// A look's frames must span half a puffing period of the fire's flames at least
/// (`look_interval_s`): over a shorter stretch a flame's sinusoidal flicker is nearly a
/// straight line, the detrended flicker test passes only the cells near a crest, and one
/// burning surface falls apart into many small "flames", or a small one is missed. A 233B
/// tray (3 m across: puffing at 0.86 Hz) burning in patches, as after the sweeps, seen from its
/// station: every hot spot is a flame (nothing was sprayed: no char), one flame per hot spot.
#[test]
fn a_large_trays_burning_surface_is_one_flame_per_hot_spot() {
    let fire = TestFire::new(FireClass::B, 233).unwrap();
    let mut field = cold(&fire);
    for i in (0..fire.cells().len()).step_by(4) {
        field.ignite(&fire, i).unwrap();
    }
    field.step(&fire, 2.0).unwrap();
    let opts = HotSpotOptions::default();
    let interval = look_interval_s(&opts, &fire);
    assert!(interval > opts.frame_interval_s, "{interval}");
    let pose = look_at(Point3::new(0.0, -3.2, 1.6), Point3::new(0.0, 0.0, 0.3));
    let mut cam = camera(0.5, 0.0, 3);
    let trace = cam.trace(&fire, &pose);
    let mut frames = Vec::new();
    for k in 0..opts.frames {
        if k > 0 {
            field.step(&fire, interval).unwrap();
        }
        frames.push(cam.shade(&trace, &fire, &field).unwrap());
    }
    let hot_spots = detect_flames(&frames[0], &fire, &opts).len();
    let flames = detect_flames_in_frames(&frames, &fire, &opts).len();
    assert!(hot_spots >= 1);
    assert_eq!(
        flames, hot_spots,
        "{flames} flames in {hot_spots} hot spot(s)"
    );
}

/// A small fire's flames puff fast enough for the scenario's interval: it is kept.
#[test]
fn a_crib_looks_at_the_scenarios_interval() {
    let fire = TestFire::new(FireClass::A, 20).unwrap();
    let opts = HotSpotOptions::default();
    assert_eq!(look_interval_s(&opts, &fire), opts.frame_interval_s);
}
