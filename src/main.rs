//! The `blendfit` command line: a thin layer over the library (see `blendfit --help`).

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        eprintln!("blendfit: error: {}", message(&e));
        std::process::exit(1);
    }
}

/// The error and its causes, outermost first, joined by ": ". A cause whose text its error
/// already shows (the library's errors name their causes) is not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain().map(ToString::to_string) {
        if !out.contains(&cause) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&cause);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::message;

    /// A library error that shows its cause keeps one copy; a context adds its own text.
    #[test]
    fn causes_are_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::from(blendfit::io::IoError::Unreadable {
            path: "a.ply".into(),
            source: io,
        })
        .context("loading the scan");
        assert_eq!(
            message(&e),
            "loading the scan: a.ply: cannot read: no such file"
        );
    }
}
