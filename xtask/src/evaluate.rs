//! `cargo xtask evaluate`: the synthetic evaluation of SM §11.4 for several solvers side by side
//! (docs/evaluation.md). Parsing and orchestration only; the work is `solvers::evaluate`.

use solver_gen::counts::Shard;
use solvers::evaluate::{self, store, Intrinsics, Options};
use solvers::registry;
use solvers::scene::{Layout, SceneConfig};
use solvers::MinimalSolver;
use std::path::PathBuf;

/// Least time between two progress lines.
const PROGRESS_INTERVAL: std::time::Duration = std::time::Duration::from_secs(30);

/// The camera placements of `--layout` ([`Layout`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum LayoutArg {
    General,
    Wide,
    Degenerate,
}

/// Arguments of `cargo xtask evaluate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Solvers, comma-separated, e.g. `fguv0,ffuv0,fguvs,kruppa8`; a depth solver's variant
    /// names its passes after `+`: `fguv0+second-pass`, `fguv0+arc`, `fguv0+arc=0.15`.
    #[arg(long, value_delimiter = ',', required = true)]
    solver: Vec<String>,
    /// Scenes per noise level.
    #[arg(long, default_value_t = 1000)]
    scenes: usize,
    /// Noise levels σ in pixels, comma-separated (default 0, 0.25, …, 2).
    #[arg(long, value_delimiter = ',')]
    sigma: Vec<f64>,
    /// Camera placement (`solvers::scene::Layout`): `general` (SM §11.4), `wide` (a capture
    /// that walks around the object, cameras 2 and 3 45°–60° around it from camera 1) or
    /// `degenerate` (Kruppa's degenerate configuration: centres on a sphere, axes through its
    /// centre).
    #[arg(long, value_enum, default_value_t = LayoutArg::General)]
    layout: LayoutArg,
    /// Shorthand for `--layout degenerate`.
    #[arg(long, conflicts_with = "layout")]
    degenerate: bool,
    /// One camera (f = 330, g = 310, u = 300, v = 250, s = 10) for every solver (SM Fig. 7)
    /// instead of the camera matching each solver's prior (SM Fig. 8).
    #[arg(long)]
    common_intrinsics: bool,
    /// Seed of the scenes and the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory: one result file per solver and scene (`scenes/`), written as each is
    /// done, so a rerun resumes; then evaluation.csv and the SVG figures once all are there.
    #[arg(long, default_value = "target/evaluation")]
    out: PathBuf,
    /// Run the scenes `j ≡ index (mod count)` only, e.g. `3/8` (one process of several; the
    /// report is written by whichever finds every scene done).
    #[arg(long, default_value = "0/1")]
    shard: Shard,
}

pub fn run(args: Args) -> Result<(), solvers::Error> {
    let boxed = args
        .solver
        .iter()
        .map(|n| registry::solver(n))
        .collect::<Result<Vec<_>, _>>()?;
    let solvers: Vec<&dyn MinimalSolver> = boxed.iter().map(|b| b.as_ref()).collect();
    let opts = Options {
        scenes: args.scenes,
        sigmas: if args.sigma.is_empty() {
            evaluate::default_sigmas()
        } else {
            args.sigma
        },
        layout: match (args.degenerate, args.layout) {
            (true, _) | (_, LayoutArg::Degenerate) => Layout::KruppaDegenerate,
            (_, LayoutArg::Wide) => Layout::WideBaseline,
            (_, LayoutArg::General) => Layout::General,
        },
        intrinsics: if args.common_intrinsics {
            Intrinsics::Common(SceneConfig::paper("fguvs").expect("known prior").intrinsics)
        } else {
            Intrinsics::Matched
        },
        seed: args.seed,
    };
    let start = std::time::Instant::now();
    // One line per PROGRESS_INTERVAL at most (and at the end), so a long run's log stays short.
    let last = std::sync::Mutex::new(None::<std::time::Instant>);
    let progress = |done: usize, total: usize| {
        let mut last = last.lock().unwrap_or_else(|e| e.into_inner());
        if done == total || last.is_none_or(|t| t.elapsed() >= PROGRESS_INTERVAL) {
            *last = Some(std::time::Instant::now());
            eprintln!(
                "evaluate: {done} of {total} units (solver × scene) of this shard, {:.0} s",
                start.elapsed().as_secs_f64()
            );
        }
    };
    let outcome = store::evaluate_in(
        &solvers,
        &opts,
        &args.out,
        (args.shard.index, args.shard.count),
        &progress,
    )?;
    eprintln!(
        "{} units computed, {} found done in {} ({:.1} s)",
        outcome.computed,
        outcome.reused,
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    let Some(rows) = outcome.rows else {
        eprintln!(
            "{} units of other shards are still missing; the report is written once they are \
             done (rerun this command without --shard to compute them here)",
            outcome.missing
        );
        return Ok(());
    };
    let files = evaluate::write_report(&rows, &args.out)?;
    eprintln!(
        "{} rows; wrote {} files to {}",
        rows.len(),
        files.len(),
        args.out.display()
    );
    print!("{}", evaluate::summary(&rows));
    Ok(())
}
