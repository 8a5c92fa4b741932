//! Any bytes given as a scenario file: the parser returns a scenario or an error, never
//! panics, and the error names the file.
#![no_main]

use std::path::Path;

use firetwin::scenario::{decode, Scenario};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let file = Path::new("fuzz.toml");
    let result = decode(file, data).and_then(|text| Scenario::parse(file, text));
    if let Err(e) = result {
        assert!(e.to_string().starts_with("fuzz.toml"), "{e}");
    }
});
