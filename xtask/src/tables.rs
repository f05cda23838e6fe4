//! `cargo xtask tables`: the rows of SM Tables 4 and 5 by enumeration (`--enumerate`), the
//! certified counts of every class (`--counts`, sharded and resumable) and the merged Tables
//! 1, 4 and 5 beside the published values (`--merge DIR`).

use clap::ValueEnum;
use solver_gen::prior::Prior;
use solver_gen::tables::{self, Published};
use solver_gen::Error;
use std::time::Instant;

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    Csv,
    Markdown,
}

/// Exactly one of the `what` group's flags says what to do.
#[derive(clap::Args)]
#[command(group = clap::ArgGroup::new("what").required(true).multiple(false))]
pub struct Args {
    /// Recompute `balanced`, `minimal` and `classes` of every row by exact enumeration.
    #[arg(long, group = "what")]
    enumerate: bool,
    /// Run certified monodromy for every minimal class of the selected rows of Tables 1, 4, 5,
    /// one result file per class under --out (a rerun skips finished classes).
    #[arg(long, group = "what")]
    counts: bool,
    /// Assemble the tables from the result files under DIR, beside the published values.
    #[arg(long, group = "what", value_name = "DIR")]
    merge: Option<std::path::PathBuf>,
    /// Audit a class's loop state (`.../tableT/PRIOR_MM/class_N.graph.ron` under the results
    /// directory): per fibre the pairing along the edges, the norms, the closest two solutions
    /// and the mirror images among the solutions (`solver_gen::audit`).
    #[arg(long, group = "what", value_name = "FILE")]
    inspect: Option<std::path::PathBuf>,
    /// With --inspect: write the fibre with more certified solutions in the seed's orbit as
    /// start data (RON, docs/formats.md), which `cargo xtask certify` checks again.
    #[arg(long, value_name = "FILE", requires = "inspect")]
    save_fibre: Option<std::path::PathBuf>,
    /// With --counts: only this parametrization (`omega`: Tables 1 and 5, `K`: Table 4).
    #[arg(long)]
    param: Option<solver_gen::formulation::Parametrization>,
    /// With --counts: only these tables (1, 4 or 5; repeatable).
    #[arg(long = "table")]
    tables: Vec<u8>,
    /// With --counts: run shard i of n (`i/n`, 0-based), e.g. one Slurm array task.
    #[arg(long, default_value = "0/1")]
    shard: solver_gen::counts::Shard,
    /// With --counts: directory of the per-class result files.
    #[arg(long, default_value = "docs/tables/results")]
    out: std::path::PathBuf,
    /// With --counts: base seed (each class derives its own from it and its identity).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// With --counts: certify every count with the trace test (affordable for small counts
    /// only, docs/homotopy.md); without it a count is monodromy's stagnation count, recorded as
    /// uncertified. A certifying run redoes the classes whose results have no trace test.
    #[arg(long)]
    trace: bool,
    /// With --counts --trace: also redo the classes whose trace test failed (after a change
    /// to the test, or to try another seed's luck); certified classes are kept.
    #[arg(long, requires = "trace")]
    retry_uncertified: bool,
    /// With --counts --trace: the unknowns the trace test slices and sums (`intrinsics`, `all`,
    /// `depth` for `λ₁₂` alone, or 0-based indices like `2`, the same for every class selected; docs/homotopy.md §One
    /// intrinsic). Recorded in each result file as `trace_coordinates`.
    #[arg(long, default_value = "intrinsics", requires = "trace")]
    trace_on: solver_gen::trace_test::TraceOn,
    /// With --counts: stop a class's monodromy after this many consecutive new loops without a
    /// new solution (recorded in each result file; `solver_gen::counts::COUNTS_STAGNATION_LOOPS`,
    /// docs/tables/README.md).
    #[arg(long, default_value_t = solver_gen::counts::COUNTS_STAGNATION_LOOPS)]
    stagnation_loops: usize,
    /// With --counts --trace: at most this many trace tests per class, each after one more
    /// monodromy loop and with the witness search continued (fewer when that monodromy has
    /// reached its edge bound, `solver_gen::monodromy::MAX_EDGES`; recorded in each result
    /// file as `certify_rounds`; `solver_gen::trace_test::CERTIFY_ROUNDS`). More rounds spend
    /// more CPU on a class whose missing witnesses come late; with --retry-uncertified the
    /// class starts afresh, and its first rounds repeat those of a run with fewer.
    #[arg(long, default_value_t = solver_gen::trace_test::CERTIFY_ROUNDS, requires = "trace",
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    certify_rounds: usize,
    /// With --counts: in the rows whose classes all have the same solutions (consistent data:
    /// every M = 2 row, M = 3 with N = 4, k = 1 or N = 5, k = 4; `Prior::consistent_data`,
    /// docs/tables/README.md) run only the first class; the merge takes it for the row.
    #[arg(long)]
    representatives: bool,
    /// Output format (default: markdown).
    #[arg(long, value_enum, default_value_t = Format::Markdown)]
    format: Format,
    /// Only the rows of these priors (repeatable), e.g. `--prior fguv0 --prior fg000`.
    #[arg(long = "prior")]
    priors: Vec<Prior>,
    /// Only the rows with this number of views (2 or 3).
    #[arg(long)]
    views: Option<usize>,
    /// With --enumerate: use the straightforward method (rank test per subsystem, VF2 against
    /// every class found so far) instead of the orbit enumeration, for timing comparisons.
    #[arg(long, requires = "enumerate")]
    baseline: bool,
}

pub fn run(args: Args) -> Result<(), String> {
    if args.counts {
        let sel = crate::counts::Selection {
            priors: args.priors,
            views: args.views,
            param: args.param,
            tables: args.tables,
            representatives: args.representatives,
        };
        return crate::counts::run_counts(
            &sel,
            args.shard,
            &args.out,
            args.seed,
            args.trace
                .then(|| crate::counts::Certify {
                    finished: if args.retry_uncertified {
                        solver_gen::counts::Finished::Certified
                    } else {
                        solver_gen::counts::Finished::TraceTested
                    },
                    on: args.trace_on.clone(),
                    rounds: args.certify_rounds,
                })
                .as_ref(),
            args.stagnation_loops,
        );
    }
    if let Some(file) = &args.inspect {
        return crate::counts::inspect(file, args.save_fibre.as_deref());
    }
    if let Some(dir) = &args.merge {
        let rows = crate::counts::merge(dir)?;
        print!(
            "{}",
            match args.format {
                Format::Csv => solver_gen::counts::to_csv(&rows),
                Format::Markdown => solver_gen::counts::to_markdown(&rows),
            }
        );
        return Ok(());
    }
    enumerate(args).map_err(|e| e.to_string())
}

fn enumerate(args: Args) -> Result<(), Error> {
    let selected: Vec<Published> = tables::published()?
        .into_iter()
        .filter(|p| args.priors.is_empty() || args.priors.contains(&p.prior))
        .filter(|p| args.views.is_none() || args.views == Some(p.views))
        .collect();
    let start = Instant::now();
    let rows = if args.baseline {
        selected
            .iter()
            .map(|p| tables::baseline_row(p.prior, p.views))
            .collect::<Result<Vec<_>, _>>()?
    } else {
        tables::enumerate_rows(&selected)?
    };
    eprintln!(
        "{} rows enumerated in {:.4} s{}",
        rows.len(),
        start.elapsed().as_secs_f64(),
        if args.baseline { " (baseline)" } else { "" }
    );
    print!(
        "{}",
        match args.format {
            Format::Csv => tables::csv(&rows),
            Format::Markdown => tables::markdown(&rows),
        }
    );
    Ok(())
}
