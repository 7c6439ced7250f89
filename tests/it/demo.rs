//! `blendfit demo` shows the default: it fits with `--model auto`, as `fit` does (before: `se+se`).

use std::process::Command;

#[test]
fn demo_fits_with_the_default_model_and_reports_it_in_words() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("demo-auto");
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_blendfit"))
        .args(["demo", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("report.json")).unwrap();
    let rep: serde_json::Value = serde_json::from_str(&text).unwrap();
    let candidates = rep["candidates"]
        .as_array()
        .expect("auto lists its candidates");
    assert!(candidates.len() > 1, "{candidates:?}");
    assert!(rep["selected_by"].is_string());
    let kept = rep["model"].as_str().unwrap();
    assert!(candidates.iter().any(|c| c["model"] == kept), "{kept}");
    // The bullet is a blend (sphere over cylinder): no single part explains it, so the kept
    // model is a blend and the summary has two parts.
    assert_eq!(rep["summary"]["parts"].as_array().map(Vec::len), Some(2));
    // The showcase fit is clean (issue 19): no folded surface (before, with `se+se`, a fold
    // ring showed red at the top), and no warning.
    assert_eq!(rep["folded_area_pct"], 0.0, "{rep}");
    assert_eq!(rep["warnings"], serde_json::json!([]), "{rep}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("s1: ") && stdout.contains("s2: "),
        "{stdout}"
    );
}
