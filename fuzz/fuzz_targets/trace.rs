//! Fuzz target: the `--trace` reader must return Ok or a typed error, never panic or hang;
//! records it accepts must write back (one JSON line each) to text that parses to equal records.
#![no_main]

use blendfit::io::parse_trace;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match parse_trace(data, "fuzz.jsonl") {
        Ok(records) => {
            let text: String = records
                .iter()
                .map(|r| serde_json::to_string(r).expect("a record serializes") + "\n")
                .collect();
            let again = parse_trace(text.as_bytes(), "again.jsonl")
                .unwrap_or_else(|e| panic!("written trace does not parse again: {e}\n{text}"));
            assert_eq!(again, records, "round trip changed the trace\n{text}");
        }
        Err(e) => drop(e.to_string()),
    }
});
