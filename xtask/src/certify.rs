//! `cargo xtask certify FILE… [--trace]`: the Krawczyk certificate of start data
//! ([`solver_gen::certify`]): how many start solutions are proven regular solutions, in
//! pairwise disjoint boxes, i.e. a proven lower bound of the solution count; with `--trace`,
//! also the trace test of their completeness ([`solver_gen::trace_test`], on the unknown
//! intrinsics: docs/homotopy.md §Trace test).

use solver_gen::certify::certify_start_data;
use solver_gen::formulation::Formulation;
use solver_gen::monodromy::MonodromyOptions;
use solver_gen::trace_test::{trace_test_resumable, InFlightHook, SearchInFlight, TraceOn};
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
    /// Also run the trace test: is every solution of the fibre there?
    #[arg(long)]
    trace: bool,
    /// The unknowns the trace test slices and sums: `intrinsics` (the unknown intrinsics, all
    /// unknowns where none is; `solver_gen::trace_test::Slice::of`), `all` (the
    /// slice of Leykin–Rodriguez–Sottile on every unknown: many more witnesses), `depth`
    /// (`λ₁₂` alone, the fewest witnesses where it separates the fibre), or a
    /// comma-separated list of 0-based unknown indices (`0` for the first intrinsic alone;
    /// `Slice::on`).
    #[arg(long, default_value = "intrinsics")]
    trace_on: TraceOn,
    /// With --trace: print a line on stderr after each batch of the monodromy that computes
    /// the slice's witnesses.
    #[arg(long)]
    progress: bool,
    /// Seed of the trace test's random line, slices and loops.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// With --trace and one file: save the test's state to this file after each loop of its
    /// witness search (atomically), resume from it when it exists (same file, seed and
    /// --trace-on), and remove it when the test ends. A kill then costs at most one loop.
    #[arg(long, requires = "trace")]
    state: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), String> {
    if args.state.is_some() && args.files.len() != 1 {
        return Err(format!(
            "--state saves the trace test of one start-data file, not {}",
            args.files.len()
        ));
    }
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
        if args.trace {
            trace(file, &data, args)?;
        }
    }
    Ok(())
}

/// The trace test of the start data's solutions at their start parameters.
fn trace(file: &std::path::Path, data: &StartData, args: &Args) -> Result<(), String> {
    let form = Formulation::of_start_data(data).map_err(|e| format!("{}: {e}", file.display()))?;
    let clock = Instant::now();
    let opts = MonodromyOptions {
        seed: args.seed,
        progress: args.progress.then(|| {
            std::sync::Arc::new(move |p: &solver_gen::monodromy::Progress| {
                eprintln!(
                    "[{:>7.1} s] slice: {} witnesses, {} paths ({} failed), {} loops",
                    clock.elapsed().as_secs_f64(),
                    p.at_base,
                    p.paths,
                    p.failed,
                    p.loops
                );
            }) as solver_gen::monodromy::ProgressHook
        }),
        ..Default::default()
    };
    let from: Option<SearchInFlight> = match &args.state {
        Some(state) => crate::saved::load(state)?,
        None => None,
    };
    if let (Some(from), Some(state)) = (&from, &args.state) {
        eprintln!(
            "{}: resuming the trace test from {} ({} loops of the witness search)",
            file.display(),
            state.display(),
            from.loops()
        );
    }
    let on_loop = args.state.clone().map(|state| {
        std::sync::Arc::new(move |s: &SearchInFlight| crate::saved::save(&state, s)) as InFlightHook
    });
    let t = trace_test_resumable(
        crate::generate::evaluator(&form),
        &data.start_parameters_c(),
        &data.solutions_c(),
        &args
            .trace_on
            .slice(&form)
            .map_err(|e| format!("{}: {e}", file.display()))?,
        &opts,
        from,
        on_loop,
    )
    .map_err(|e| format!("{}: {e}", file.display()))?;
    if let Some(state) = &args.state {
        crate::saved::remove(state)?;
    }
    println!(
        "{}: trace test on unknowns {:?} ({} symmetries): residual {:.3e}, at the wide step \
         {:.3e} ({}; tolerance {:.0e} for both), {} witnesses on the slice ({}), separation {:.3e}, {} paths ({} lost), {} pencil \
         checks, {} stagnant slice loops, {} slice searches abandoned after a jump, {:.1} s",
        file.display(),
        t.coordinates,
        t.symmetries,
        t.residual,
        t.wide_residual,
        if t.certifies() {
            "certified complete"
        } else {
            "not certified"
        },
        solver_gen::trace_test::TRACE_TOL,
        t.witnesses,
        t.tested_at(),
        t.separation,
        t.paths_tracked,
        t.lost,
        t.checks,
        t.stagnant_loops,
        t.jumps,
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}
