//! What the sweeps under `examples/` share: their few command-line arguments.

use blendfit::blend::BlendKind;
use blendfit::fit::{FitOptions, ModelKind, TransitionTrial};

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
    let o = FitOptions::DEFAULT.with_model(kind);
    match arg(args, "--blend").as_deref() {
        None | Some("spline") => o,
        Some("auto") => o
            .with_transition_trial(TransitionTrial::AllRound)
            .expect("all round"),
        Some("transition") => o
            .with_blend(BlendKind::Transition)
            .and_then(|o| o.with_transition_trial(TransitionTrial::Never))
            .expect("--blend transition"),
        Some("both") => o
            .with_transition_trial(TransitionTrial::Always)
            .expect("--blend both needs --model auto"),
        Some(b) => panic!("unknown blend {b}"),
    }
}
