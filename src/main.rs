//! The `grainrig` command line: a thin clap layer over the library.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    if let Err(e) = cli::dispatch(args) {
        eprintln!("grainrig: error: {e:#}");
        std::process::exit(1);
    }
}
