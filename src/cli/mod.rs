//! Command-line definitions. Each subcommand lives in its own file and calls the library.

pub mod analyse;
pub mod bench;
pub mod material;
pub mod merge;
pub mod precision;
pub mod run;
pub mod stability;
pub mod sweep;

use clap::{Parser, Subcommand};

/// grainrig — a particle-damper laboratory inside the computer (after Darabi 2013).
#[derive(Debug, Parser)]
#[command(name = "grainrig", version, about, long_about = None)]
pub struct Cli {
    /// No progress bars (they are drawn only on a terminal, for work longer than about 2 s).
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Analyse a bench or simulated trace: dissipated power, damping, stiffness, loss factor.
    Analyse(analyse::Args),
    /// Viscoelastic material data: master curves, WLF shifts, Prony fits, nomogram queries.
    Material(material::Args),
    /// Run a virtual experiment described by a scene file in rigs/.
    Run(run::Args),
    /// Run a study: a sweep over scene keys or a sensitivity sample (resumable, shardable).
    Sweep(Box<sweep::Args>),
    /// The stability matrix: small scenes on stiff and extreme cases, printed as a table.
    Stability(stability::Args),
    /// Join the partial results of a sharded study (`sweep --shard K/N`).
    Merge(merge::Args),
    /// Error against run time: a result's error vs a fine reference over numerical settings.
    Precision(Box<precision::Args>),
    /// DEM speed table: container scenes on 1 and 2 threads, with their physical result.
    Bench(bench::Args),
}

/// Run the parsed command.
pub fn dispatch(cli: Cli) -> anyhow::Result<()> {
    grainrig::progress::enable(!cli.quiet);
    match cli.command {
        Command::Analyse(a) => analyse::run(a),
        Command::Material(a) => material::run(a),
        Command::Run(a) => run::run(a),
        Command::Sweep(a) => sweep::run(*a),
        Command::Merge(a) => merge::run(a),
        Command::Precision(a) => precision::run(*a),
        Command::Bench(a) => bench::run(a),
        Command::Stability(a) => stability::run(a),
    }
}
