//! The `blendfit` command line: a thin layer over the library (see `blendfit --help`).

mod cli;

fn main() {
    if let Err(e) = cli::run() {
        eprintln!("blendfit: error: {e:#}");
        std::process::exit(1);
    }
}
