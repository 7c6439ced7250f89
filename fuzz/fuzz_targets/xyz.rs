//! Fuzz target: the xyz reader must return Ok or a typed error, never panic or hang.
#![no_main]

use blendfit::io::{parse_cloud, CloudFormat};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match parse_cloud(data, CloudFormat::Xyz, "fuzz.xyz") {
        Ok(loaded) => assert!(loaded
            .cloud
            .points()
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite()))),
        Err(e) => drop(e.to_string()),
    }
});
