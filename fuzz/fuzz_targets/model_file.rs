//! Fuzz target: the model-file parser must return Ok or a typed error, never panic or hang;
//! a file it accepts must write back (`to_json`) to text that parses to an equal value.
#![no_main]

use blendfit::io::model_file::ModelFile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match ModelFile::parse(&text, "fuzz.json") {
        Ok(file) => {
            let json = file.to_json();
            let again = ModelFile::parse(&json, "again.json")
                .unwrap_or_else(|e| panic!("written model does not parse again: {e}\n{json}"));
            assert_eq!(again, file, "round trip changed the model\n{json}");
        }
        Err(e) => drop(e.to_string()),
    }
});
