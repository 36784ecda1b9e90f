//! The `grainrig` command line: a thin clap layer over the library.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    if let Err(e) = cli::dispatch(args) {
        // One clear line: the error and its causes, skipping a cause whose text the message
        // already shows (library errors print their source inline).
        let mut msg = e.to_string();
        for cause in e.chain().skip(1) {
            let c = cause.to_string();
            if !msg.contains(&c) {
                msg.push_str(": ");
                msg.push_str(&c);
            }
        }
        eprintln!("grainrig: error: {msg}");
        std::process::exit(1);
    }
}
