//! What the sweeps under `examples/` share: their few command-line arguments.

use blendfit::fit::{FitOptions, ModelKind};

/// The value after `name` on the command line, if given.
pub fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// The fit options of `--model NAME` (default `auto`) and `--blend
/// spline|transition|both|auto` (default `spline`), as `blendfit fit` reads them.
pub fn options(args: &[String]) -> FitOptions {
    let model = arg(args, "--model").unwrap_or_else(|| "auto".into());
    let kind = ModelKind::parse(&model).unwrap_or_else(|| panic!("unknown model {model}"));
    let blend = arg(args, "--blend").unwrap_or_else(|| "spline".into());
    FitOptions::DEFAULT
        .with_model(kind)
        .with_blend_name(&blend)
        .unwrap_or_else(|e| panic!("{e}"))
}
