//! `cargo xtask evaluate`: the synthetic evaluation of SM §11.4 for several solvers side by side
//! (docs/evaluation.md). Parsing and orchestration only; the work is `solvers::evaluate`.

use solvers::evaluate::{self, Intrinsics, Options};
use solvers::registry;
use solvers::scene::{Layout, SceneConfig};
use solvers::MinimalSolver;
use std::path::PathBuf;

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
    /// Solvers, comma-separated, e.g. `fguv0,ffuv0,fguvs,kruppa8`.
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
    /// Output directory for evaluation.csv and the SVG figures.
    #[arg(long, default_value = "target/evaluation")]
    out: PathBuf,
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
    let rows = evaluate::evaluate(&solvers, &opts)?;
    let files = evaluate::write_report(&rows, &args.out)?;
    eprintln!(
        "{} rows in {:.1} s; wrote {} files to {}",
        rows.len(),
        start.elapsed().as_secs_f64(),
        files.len(),
        args.out.display()
    );
    print!("{}", evaluate::summary(&rows));
    Ok(())
}
