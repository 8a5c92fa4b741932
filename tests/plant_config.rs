//! The plant's configuration (TOML, validation), its clock, and what it reports about the
//! robot's links in each arm mode.

mod plant_support;

use firetwin::robot::model::ARM_JOINTS;
use firetwin::sim::{ArmMode, InitialState, Obstacle, Plant, PlantConfig, SimError, TrackCommand};
use nalgebra::Vector4;
use plant_support::model;

#[test]
fn config_reads_from_toml_with_defaults_and_units_in_names() {
    let text = r#"
        control_period_s = 0.002
        substeps = 4
        ground_friction = 0.4
        arm = "welded"
        seed = 9

        [sensor_noise]
        q_rad = 1e-3

        [[obstacles]]
        center_m = [3.0, 0.0, 0.405]
        half_extents_m = [1.0, 0.25, 0.405]
    "#;
    let config: PlantConfig = toml::from_str(text).unwrap();
    assert_eq!(config.control_period_s, 0.002);
    assert_eq!(config.substeps, 4);
    assert_eq!(config.arm, ArmMode::Welded);
    assert_eq!(config.sensor_noise.q_rad, 1e-3);
    assert_eq!(config.sensor_noise.nozzle_m, 0.0);
    assert_eq!(config.obstacles.len(), 1);
    assert_eq!(config.obstacles[0].yaw_rad, 0.0);
    assert_eq!(
        config.track_max_force_n,
        PlantConfig::default().track_max_force_n
    );
    assert!((config.physics_dt_s() - 0.0005).abs() < 1e-15);
    config.validate().unwrap();

    let round_trip: PlantConfig = toml::from_str(&toml::to_string(&config).unwrap()).unwrap();
    assert_eq!(round_trip, config);
}

#[test]
fn unknown_keys_are_refused_by_name() {
    let err = toml::from_str::<PlantConfig>("control_period = 0.001").unwrap_err();
    assert!(err.to_string().contains("control_period"), "{err}");
    let err = toml::from_str::<PlantConfig>("[sensor_noise]\nq = 1.0").unwrap_err();
    assert!(err.to_string().contains('q'), "{err}");
    let err = toml::from_str::<PlantConfig>("arm = \"floppy\"").unwrap_err();
    assert!(err.to_string().contains("floppy"), "{err}");
}

#[test]
fn validation_names_the_field() {
    let cases: [(&str, PlantConfig); 6] = [
        (
            "substeps",
            PlantConfig {
                substeps: 0,
                ..Default::default()
            },
        ),
        (
            "control_period_s",
            PlantConfig {
                control_period_s: -1e-3,
                ..Default::default()
            },
        ),
        (
            "ground_friction",
            PlantConfig {
                ground_friction: f64::NAN,
                ..Default::default()
            },
        ),
        (
            "track_max_force_n",
            PlantConfig {
                track_max_force_n: 0.0,
                ..Default::default()
            },
        ),
        (
            "stand_height_m",
            PlantConfig {
                stand_height_m: 1.0,
                ..Default::default()
            },
        ),
        (
            "obstacles",
            PlantConfig {
                obstacles: vec![Obstacle {
                    center_m: [0.0; 3],
                    yaw_rad: 0.0,
                    half_extents_m: [1.0, 0.0, 1.0],
                }],
                ..Default::default()
            },
        ),
    ];
    let model = model();
    for (field, config) in cases {
        match Plant::new(&model, &config, &InitialState::default()) {
            Err(SimError::Config { field: f, problem }) => {
                assert_eq!(f, field, "{problem}");
            }
            Err(e) => panic!("{field}: wrong error {e}"),
            Ok(_) => panic!("{field}: accepted"),
        }
    }
}

#[test]
fn on_the_test_stand_the_tracks_do_not_run() {
    let config = PlantConfig {
        chassis_fixed: true,
        stand_height_m: 0.5,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(&model(), &config, &InitialState::default()).unwrap();
    let chassis = plant.chassis_pose();
    assert!((chassis.translation.z - 0.5).abs() < 1e-6);
    let cmd = TrackCommand {
        left_mps: 0.5,
        right_mps: 0.5,
    };
    for _ in 0..100 {
        plant.step(&Default::default(), &cmd).unwrap();
    }
    assert_eq!(plant.sense().track_speeds_mps, [0.0; 2]);
    assert!(plant.track_stations().is_empty());
    assert_eq!(plant.chassis_pose(), chassis);
}

#[test]
fn the_clock_counts_control_periods() {
    let config = PlantConfig {
        control_period_s: 0.002,
        substeps: 4,
        ..PlantConfig::default()
    };
    let mut plant = Plant::new(&model(), &config, &InitialState::default()).unwrap();
    assert_eq!(plant.time(), 0.0);
    for _ in 0..10 {
        let r = plant
            .step(&Default::default(), &TrackCommand::default())
            .unwrap();
        assert_eq!(r.time_s, plant.time());
    }
    assert_eq!(plant.steps(), 10);
    assert!((plant.time() - 0.02).abs() < 1e-15);
    assert_eq!(plant.sense().time_s, plant.time());
}

#[test]
fn link_poses_agree_with_the_sensors_and_the_model() {
    let model = model();
    let initial = InitialState {
        chassis_x_m: 2.0,
        chassis_y_m: -1.0,
        chassis_phi_rad: 0.7,
        ..InitialState::default()
    };
    let q0 = Vector4::from(initial.q_rad);
    for arm in [ArmMode::Articulated, ArmMode::Welded, ArmMode::Absent] {
        let config = PlantConfig {
            arm,
            ..PlantConfig::default()
        };
        let plant = Plant::new(&model, &config, &initial).unwrap();
        let poses = plant.link_poses();
        let chassis = plant.chassis_pose();
        assert!(
            (chassis.translation.vector - nalgebra::Vector3::new(2.0, -1.0, 0.0)).norm() < 1e-6
        );
        assert!((plant.sense().chassis.phi - 0.7).abs() < 1e-6);
        assert!((poses["chassis"].translation.vector - chassis.translation.vector).norm() < 1e-9);
        let camera = chassis * model.camera_mount.expect("the URDF has a camera");
        assert!(
            (poses["thermal_camera"].translation.vector - camera.translation.vector).norm() < 1e-5
        );
        // The nozzle the sensors report is frame {0} composed with the model's FK.
        let s = plant.sense();
        let fk = plant.arm_base_pose() * model.nozzle_pose(&q0);
        assert!(
            (s.nozzle.translation.vector - fk.translation.vector).norm() < 1e-5,
            "{arm:?}"
        );
        assert!(s.nozzle.rotation.angle_to(&fk.rotation) < 1e-5, "{arm:?}");
        let arm_links: Vec<String> = ARM_JOINTS
            .iter()
            .map(|j| model.joint(j).unwrap().child.link.clone())
            .collect();
        match arm {
            ArmMode::Absent => {
                assert!(arm_links.iter().all(|l| !poses.contains_key(l)));
                assert!(!poses.contains_key("nozzle"));
            }
            _ => {
                // Every URDF link, the nozzle where the sensors put it.
                assert_eq!(poses.len(), model.urdf.links.len());
                let nozzle = &poses["nozzle"];
                assert!((nozzle.translation.vector - s.nozzle.translation.vector).norm() < 1e-5);
                let level = plant.link4_level_error_rad();
                assert_eq!(level.is_some(), arm == ArmMode::Articulated);
            }
        }
    }
}

#[test]
fn crib_stand_in_has_the_standard_dimensions() {
    let crib = Obstacle::class_a_crib(20, [3.0, 1.0], 0.0);
    let [hx, hy, hz] = crib.half_extents_m;
    assert!((2.0 * hx - 2.0).abs() < 1e-12, "20A is 2.0 m long");
    assert!((2.0 * hy - 0.5).abs() < 1e-12, "500 mm wide");
    assert!(
        (2.0 * hz - 0.81).abs() < 1e-12,
        "560 mm of crib on a 250 mm stand"
    );
    assert_eq!(crib.center_m, [3.0, 1.0, hz]);
}

/// The physics plant behind the control loop's `control_loop::Plant` interface: the same
/// readings, `dt` a whole number of control periods, saturated torques reported, and a bad
/// command stops the plant with the error kept.
#[test]
fn the_control_loop_drives_the_physics_plant_through_its_trait() {
    use firetwin::control::TrackSpeeds;
    use firetwin::control_loop::{Actuation, Plant as LoopPlant};
    let model = model();
    let mut plant = Plant::new(&model, &PlantConfig::default(), &InitialState::default()).unwrap();
    let tau_max = Vector4::from(model.limits.tau_max);
    let command = Actuation {
        tau: Vector4::new(0.0, 1e5, 0.0, 0.0),
        chassis_accel: [0.0; 2],
        tracks: TrackSpeeds {
            left: 0.2,
            right: 0.2,
        },
    };
    LoopPlant::step(&mut plant, &command, 0.005);
    assert_eq!(plant.steps(), 5);
    assert_eq!(LoopPlant::applied_tau(&plant)[1], tau_max[1]);
    let sensed = LoopPlant::sense(&plant);
    let reading = *plant.sense();
    assert_eq!(sensed.t, reading.time_s);
    assert_eq!(sensed.q, reading.q);
    assert_eq!(
        (sensed.chassis.x, sensed.chassis.v),
        (reading.chassis.x, reading.chassis.v)
    );
    assert!(plant.fault().is_none());

    let bad = Actuation {
        tau: Vector4::repeat(f64::NAN),
        ..command
    };
    LoopPlant::step(&mut plant, &bad, 0.003);
    assert!(matches!(
        plant.fault(),
        Some(SimError::NonFiniteCommand { .. })
    ));
    assert_eq!(
        plant.steps(),
        5,
        "a refused command must not advance the plant"
    );
    LoopPlant::step(&mut plant, &command, 0.001);
    assert_eq!(plant.steps(), 5, "a faulted plant stays stopped");
}
