//! `cargo xtask certify FILE…`: the Krawczyk certificate of start data
//! ([`solver_gen::certify`]): how many start solutions are proven regular solutions, in
//! pairwise disjoint boxes, i.e. a proven lower bound of the solution count.

use solver_gen::certify::certify_start_data;
use solvers::start_data::StartData;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Start data files (`start-data/*.ron`).
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), String> {
    for file in &args.files {
        let data = StartData::load(file).map_err(|e| e.to_string())?;
        let clock = Instant::now();
        let c = certify_start_data(&data).map_err(|e| format!("{}: {e}", file.display()))?;
        println!(
            "{}: {} of {} start solutions certified (Krawczyk), {} in pairwise disjoint boxes: \
             at least {} regular solutions at the start parameters ({:.1} s)",
            file.display(),
            c.certified,
            c.solutions,
            c.distinct,
            c.distinct,
            clock.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
