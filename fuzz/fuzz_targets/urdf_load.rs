//! Any bytes given as a URDF file: the loader returns a validated model or an error, never
//! panics, and the error names the file.
#![no_main]

use std::path::Path;

use firetwin::robot::RobotModel;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let file = Path::new("fuzz.urdf");
    if let Err(e) = RobotModel::from_bytes(file, data) {
        assert!(e.to_string().starts_with("fuzz.urdf"), "{e}");
    }
});
