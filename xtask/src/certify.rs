//! `cargo xtask certify FILE…`: the Krawczyk certificate of start data
//! ([`solver_gen::certify`]): how many start solutions are proven regular solutions, in
//! pairwise disjoint boxes, i.e. a proven lower bound of the solution count.

use solver_gen::certify::certify_start_data;
use solvers::start_data::StartData;
use std::path::PathBuf;
use std::time::Instant;

/// How many uncertified solutions are listed by index.
const SHOWN: usize = 20;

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
        let uncertified: Vec<usize> = (0..c.solutions).filter(|&i| c.boxes[i].is_none()).collect();
        if !uncertified.is_empty() {
            println!(
                "{}: not certified (first {}): {:?}",
                file.display(),
                uncertified.len().min(SHOWN),
                &uncertified[..uncertified.len().min(SHOWN)]
            );
        }
    }
    Ok(())
}
