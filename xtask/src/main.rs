//! `cargo xtask …`: the offline jobs. Argument parsing and orchestration only; the mathematics
//! lives in `solver-gen`. Each subcommand lives in its own module.

mod certify;
mod counts;
mod draw;
mod evaluate;
mod generate;
mod instances;
mod kruppa;
mod monodromy;
mod saved;
mod select;
mod tables;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "xtask",
    about = "Offline jobs of autocal: tables, certify, draw, monodromy, generate, generate-kruppa, evaluate, select, instances"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rows of SM Tables 1, 4 and 5: enumeration (--enumerate), certified counts (--counts), merge (--merge).
    Tables(tables::Args),
    /// Proven lower bounds of solution counts: the Krawczyk test on start data.
    Certify(certify::Args),
    /// One SVG per isomorphism class of minimal relaxations of a prior.
    Draw(draw::Args),
    /// Solution count and start data of one relaxation by monodromy.
    Monodromy(monodromy::MonodromyArgs),
    /// Synthetic evaluation of solvers side by side: CSV, box plots, summary (SM §11.4).
    Evaluate(evaluate::Args),
    /// Generated evaluator and start data of a solver (docs/codegen.md).
    Generate(generate::GenerateArgs),
    /// Start data of the Kruppa relaxation by monodromy (start-data/kruppa.ron).
    GenerateKruppa(kruppa::KruppaArgs),
    /// The choice among tied minimal relaxations by mean reprojection error (SM §11.1).
    Select(select::Args),
    /// Start data tracked to random real instances: failed paths, true solution found.
    Instances(instances::Args),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Tables(args) => tables::run(args),
        Command::Certify(args) => certify::run(&args),
        Command::Draw(args) => draw::run(args).map_err(|e| e.to_string()),
        Command::Monodromy(args) => monodromy::run(&args),
        Command::Evaluate(args) => evaluate::run(args).map_err(|e| e.to_string()),
        Command::Generate(args) => generate::run(&args),
        Command::GenerateKruppa(args) => kruppa::run(&args),
        Command::Select(args) => select::run(&args).map_err(|e| e.to_string()),
        Command::Instances(args) => instances::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
