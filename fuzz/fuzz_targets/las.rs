//! Fuzz target: the LAS/LAZ reader (the las and laz crates) must return Ok or a typed error, never panic or hang.
#![no_main]

#[path = "cloud_check.rs"]
mod cloud_check;

use blendfit::io::CloudFormat;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| cloud_check::check(data, CloudFormat::Las, "fuzz.las"));
