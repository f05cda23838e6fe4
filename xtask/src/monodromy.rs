//! `cargo xtask monodromy`: solution count and start data of one relaxation by monodromy.

use clap::Args;
use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::{MonodromyOptions, Progress, ProgressHook};
use solver_gen::trace_test::start_data;
use solvers::homotopy::Predictor;
use std::path::PathBuf;

/// Arguments of `cargo xtask monodromy`.
#[derive(Args, Debug)]
pub struct MonodromyArgs {
    /// Prior name, e.g. `fguv0` (formulation.md §2).
    #[arg(long)]
    pub prior: String,
    /// Number of views M (2 or 3).
    #[arg(long)]
    pub views: usize,
    /// Dropped equations, comma-separated, e.g. `d12_45,d13_45` (empty: none).
    #[arg(long, default_value = "")]
    pub drop: String,
    /// `omega` or `K`.
    #[arg(long, default_value = "omega")]
    pub param: String,
    /// Seed of the seed pair, the nodes and the bends.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Certify with the trace test (docs/homotopy.md §Trace test; costly for large systems).
    #[arg(long)]
    pub trace: bool,
    /// With --trace: the unknowns the trace test slices and sums (`intrinsics`, `all`,
    /// `depth` for `λ₁₂` alone, or 0-based indices like `2`; docs/homotopy.md §One intrinsic).
    #[arg(long, default_value = "intrinsics", requires = "trace")]
    pub trace_on: solver_gen::trace_test::TraceOn,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Step budget of one path attempt (default `solvers::homotopy::MAX_STEPS`; fguv0 paths
    /// that exhaust it are the ones monodromy loses, docs/homotopy.md §fguv0 at scale).
    #[arg(long, default_value_t = solvers::homotopy::MAX_STEPS)]
    pub max_steps: usize,
    /// Predictor of the path tracker: `pade` (Padé(2, 1), the default) or `rk4`
    /// (docs/homotopy.md §Predictor).
    #[arg(long, default_value = "pade", value_parser = ["pade", "rk4"])]
    pub predictor: String,
    /// Print a line on stderr after each batch of paths (solutions, paths, elapsed time); with
    /// --trace the lines after the search are the trace test's slice monodromy, whose
    /// solutions are its witnesses.
    #[arg(long)]
    pub progress: bool,
    /// Stop after this many consecutive new loops without a new solution (default
    /// `solver_gen::monodromy::STAGNATION_LOOPS`; more loops for the last few solutions of a
    /// large class, docs/homotopy.md §fguv0 at scale).
    #[arg(long, default_value_t = solver_gen::monodromy::STAGNATION_LOOPS)]
    pub stagnation_loops: usize,
    /// Scaled condition above which an endpoint counts as singular (default
    /// `solvers::homotopy::SINGULAR_CONDITION_AT_NODES`).
    #[arg(long, default_value_t = solvers::homotopy::SINGULAR_CONDITION_AT_NODES)]
    pub singular_condition: f64,
    /// Extend the run saved in this start-data file (same relaxation): its solutions at its
    /// base node are the start, and new loops drawn from `--seed` look for more. The saved
    /// file (`--save`) keeps the earlier file's seed and records the union.
    #[arg(long, conflicts_with = "trace")]
    pub resume: Option<PathBuf>,
    /// Write the start data (RON) to this file, atomically, at the end and after each batch
    /// that found new solutions (a checkpoint: resume an interrupted run with `--resume`).
    #[arg(long)]
    pub save: Option<PathBuf>,
}

/// A [`ProgressHook`] printing one line per batch on stderr.
pub fn progress_printer(start: std::time::Instant) -> ProgressHook {
    std::sync::Arc::new(move |p: &Progress| {
        eprintln!(
            "[{:>7.1} s] {} solutions at the base, {} at the node, {} paths ({} failed), {} loops",
            start.elapsed().as_secs_f64(),
            p.at_base,
            p.at_node,
            p.paths,
            p.failed,
            p.loops
        );
    })
}

pub fn run(args: &MonodromyArgs) -> Result<(), String> {
    let prior = args.prior.parse().map_err(|e| format!("{e}"))?;
    let param: Parametrization = args.param.parse().map_err(|e| format!("{e}"))?;
    let dropped: Vec<String> = args
        .drop
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    let names: Vec<&str> = dropped.iter().map(String::as_str).collect();
    let form =
        Formulation::dropping(prior, args.views, param, &names).map_err(|e| format!("{e}"))?;
    let resume = args
        .resume
        .as_ref()
        .map(|path| crate::generate::load_start_data_of(&form, path))
        .transpose()?;
    // A resumed run records the seed of the run it extends.
    let seed = resume.as_ref().map_or(args.seed, |d| d.seed);
    let start = std::time::Instant::now();
    let opts = MonodromyOptions {
        seed: args.seed,
        progress: args.progress.then(|| progress_printer(start)),
        checkpoint: args
            .save
            .as_ref()
            .map(|path| crate::generate::checkpointer(&form, &dropped, seed, &args.prior, path)),
        tracker: solvers::homotopy::TrackerOptions {
            max_steps: args.max_steps,
            singular_condition: args.singular_condition,
            predictor: match args.predictor.as_str() {
                "rk4" => Predictor::RungeKutta,
                _ => Predictor::Pade,
            },
            ..MonodromyOptions::default().tracker
        },
        stagnation_loops: args.stagnation_loops,
        ..Default::default()
    };
    let (result, trace) = match &resume {
        Some(data) => {
            let result = crate::generate::extend(
                &form,
                &data.start_parameters_c(),
                &data.solutions_c(),
                &opts,
            )?;
            (result, None)
        }
        None => crate::generate::solve(&form, &opts, args.trace.then_some(&args.trace_on))?,
    };
    let seconds = start.elapsed().as_secs_f64();
    if let Some(path) = &args.save {
        // Uncertified: save the node with more solutions (MonodromyResult::based_at_larger_fibre).
        let based = if trace.is_some() {
            result.clone()
        } else {
            result.clone().based_at_larger_fibre()
        };
        let data = start_data(&form, &dropped, seed, &based, trace.as_ref());
        crate::generate::save_start_data(&data, path)?;
    }
    let residual = trace.as_ref().map(|t| t.residual);
    if args.json {
        let obj = serde_json::json!({
            "prior": args.prior,
            "views": args.views,
            "param": param.to_string(),
            "dropped": dropped,
            "seed": args.seed,
            "solutions": result.solutions.len(),
            "solutions_at_node": result.node_solutions.len(),
            "paths_tracked": result.paths_tracked,
            "failed_paths": result.failed_paths,
            "edge_conflicts": result.edge_conflicts,
            "rejected_jumps": result.rejected,
            "failures_inf_sing_underflow_maxsteps": result.failures,
            "steps_per_path": result.steps as f64 / result.paths_tracked.max(1) as f64,
            "loops": result.loops,
            "seconds": seconds,
            "trace_residual": residual,
            "trace_residual_wide": trace.as_ref().map(|t| t.wide_residual),
            "trace_witnesses": trace.as_ref().map(|t| t.witnesses),
            "trace_at_node": trace.as_ref().map(|t| t.at_node),
            "trace_checks": trace.as_ref().map(|t| t.checks),
            "trace_stagnant_loops": trace.as_ref().map(|t| t.stagnant_loops),
            "trace_jumps": trace.as_ref().map(|t| t.jumps),
            "certified": trace.as_ref().map(|t| t.certifies()),
        });
        println!("{obj}");
    } else {
        println!(
            "{} M={} {} drop [{}]: {} solutions ({} at the other node), {} paths ({} failed, {} edge conflicts, {} jumps rejected), {} loops, {:.2} s, trace residual {}",
            args.prior,
            args.views,
            param,
            dropped.join(","),
            result.solutions.len(),
            result.node_solutions.len(),
            result.paths_tracked,
            result.failed_paths,
            result.edge_conflicts,
            result.rejected,
            result.loops,
            seconds,
            residual.map_or("not computed".to_string(), |r| format!("{r:e}")),
        );
    }
    Ok(())
}
