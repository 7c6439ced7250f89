//! Garbage the commands used to accept with exit 0 (issue 21, section 6): each is now an
//! error naming what is wrong, or does what was asked.

use super::{gallery_in, run};
use std::path::Path;

/// The stderr of a run that must fail, after checking that it failed and wrote no `out`.
fn refused(args: &[&str], out: &Path) -> String {
    let o = run(args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded: {stderr}");
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
    stderr
}

#[test]
fn render_size_out_of_range_is_refused_not_wrapped() {
    let d = gallery_in("garbage_size");
    let model = d.join("sphere.json");
    let out = d.join("r.png");
    let (m, o) = (model.to_str().unwrap(), out.to_str().unwrap());
    // 4294967936 = 2^32 + 640: it used to wrap to a 640x480 picture.
    for size in [
        "4294967936x480",
        "640x4294967776",
        "8193x480",
        "15x480",
        "99999999999999999999999x4",
    ] {
        let e = refused(&["render", m, "-o", o, "--size", size], &out);
        assert!(
            e.contains("--size") && e.contains("16 ..= 8192"),
            "{size}: {e}"
        );
    }
    let e = refused(&["render", m, "-o", o, "--size", "640.5x480"], &out);
    assert!(e.contains("--size") && e.contains("whole number"), "{e}");
    // Both limits themselves are accepted.
    let o16 = run(&["render", m, "-o", o, "--size", "16x8192"]);
    assert!(
        o16.status.success(),
        "{}",
        String::from_utf8_lossy(&o16.stderr)
    );
    let img = blendfit::render::Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!((img.width(), img.height()), (16, 8192));
}
