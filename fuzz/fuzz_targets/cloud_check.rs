//! The check every point-cloud fuzz target runs (included by each with `#[path]`): the reader
//! returns Ok with finite points only, or a typed error whose message can be formatted; it
//! never panics or hangs.

use blendfit::io::{parse_cloud, CloudFormat};

/// Parses `data` as `format` and checks the reader's contract.
pub fn check(data: &[u8], format: CloudFormat, name: &str) {
    match parse_cloud(data, format, name) {
        Ok(loaded) => assert!(loaded
            .cloud
            .points()
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite()))),
        Err(e) => drop(e.to_string()),
    }
}
