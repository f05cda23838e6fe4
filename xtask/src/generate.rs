//! `cargo xtask generate`: the generated evaluator `solvers/src/generated/<name>.rs` and the
//! start data `start-data/<name>.ron` of a relaxation (docs/codegen.md). Orchestration only:
//! the code comes from `solver_gen::codegen`, the start data from monodromy + trace test.

use crate::saved::{self, SavedCertify};
use clap::Args;
use solver_gen::codegen::{self, SolverSpec};
use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::{CheckpointHook, MonodromyOptions};
use solver_gen::trace_test::{
    extend_formulation, resume_certified_formulation, resume_formulation, solve_formulation_with,
    start_data, CertifiedSolutions, CertifyState, TraceOn,
};
use solvers::generated;
use solvers::homotopy::System;
use solvers::start_data::StartData;
use std::path::{Path, PathBuf};

/// The compiled generated evaluator of `form`, if this binary holds one for exactly this
/// relaxation (prior, views, parametrization and kept equations all match): monodromy then
/// tracks on straight-line code instead of the interpreted formulation (docs/homotopy.md
/// §fguv0 at scale). A stale module (kept equations changed since it was compiled) is
/// never matched.
pub fn compiled_evaluator(form: &Formulation) -> Option<&'static dyn System> {
    macro_rules! candidates {
        ($($m:ident),*) => {
            [$((
                generated::$m::PRIOR,
                generated::$m::VIEWS,
                generated::$m::PARAMETRIZATION,
                &generated::$m::KEPT[..],
                &generated::$m::DepthEquations as &'static dyn System,
            )),*]
        };
    }
    let (prior, param) = (form.prior().to_string(), form.parametrization().to_string());
    candidates!(ffuv0, fguv0, fguvs)
        .into_iter()
        .find(|(p, m, par, kept, _)| {
            *p == prior && *m == form.views() && *par == param && *kept == form.kept()
        })
        .map(|c| c.4)
}

/// The fastest evaluator of `form`: its compiled module (see [`compiled_evaluator`]), else the
/// interpreted formulation itself.
pub fn evaluator(form: &Formulation) -> &dyn System {
    compiled_evaluator(form).unwrap_or(form)
}

/// [`solver_gen::trace_test::extend_formulation`] on the fastest evaluator of `form`.
pub fn extend(
    form: &Formulation,
    p0: &[solvers::homotopy::C64],
    known: &[Vec<solvers::homotopy::C64>],
    opts: &MonodromyOptions,
) -> Result<solver_gen::monodromy::MonodromyResult, String> {
    extend_formulation(form, evaluator(form), p0, known, opts).map_err(|e| e.to_string())
}

/// [`solver_gen::trace_test::resume_formulation`] on the fastest evaluator of `form`.
pub fn resume(
    form: &Formulation,
    state: &solver_gen::monodromy::GraphState,
    opts: &MonodromyOptions,
) -> Result<solver_gen::monodromy::MonodromyResult, String> {
    resume_formulation(form, evaluator(form), state, opts).map_err(|e| e.to_string())
}

/// [`solver_gen::trace_test::resume_certified_formulation`] on the fastest evaluator of `form`.
pub fn resume_certified(
    form: &Formulation,
    state: &CertifyState,
    on: &TraceOn,
    opts: &MonodromyOptions,
) -> Result<CertifiedSolutions, String> {
    resume_certified_formulation(form, evaluator(form), state, on, opts).map_err(|e| e.to_string())
}

/// Monodromy on the fastest evaluator of `form`.
pub fn solve(
    form: &Formulation,
    opts: &MonodromyOptions,
    certify: Option<&TraceOn>,
) -> Result<
    (
        solver_gen::monodromy::MonodromyResult,
        Option<solver_gen::trace_test::TraceReport>,
    ),
    String,
> {
    solve_formulation_with(form, evaluator(form), opts, certify).map_err(|e| e.to_string())
}

/// Start data of `form` by monodromy ([`solve`], seed `opts.seed`; `dropped` in SM notation,
/// recorded in the file). With `trace`, certified complete by the trace test on those
/// unknowns or refused (docs/homotopy.md §Trace test); without, the count is monodromy's
/// stagnation count and the data record `trace_residual: NaN`. The data are named after the prior; callers rename them.
pub fn monodromy_start_data(
    form: &Formulation,
    dropped: &[String],
    opts: &MonodromyOptions,
    trace: Option<&TraceOn>,
) -> Result<StartData, String> {
    let (result, report) = solve(form, opts, trace)?;
    checked_start_data(form, dropped, opts.seed, result, report)
}

/// The start data of a monodromy result, refused when its trace test failed.
fn checked_start_data(
    form: &Formulation,
    dropped: &[String],
    seed: u64,
    result: solver_gen::monodromy::MonodromyResult,
    report: Option<solver_gen::trace_test::TraceReport>,
) -> Result<StartData, String> {
    if let Some(report) = report.as_ref().filter(|t| !t.certifies()) {
        return Err(format!(
            "{} solutions not certified complete (trace residual {:e}); try another --seed",
            result.solutions.len(),
            report.residual
        ));
    }
    // Without a certificate, the node with more solutions is the more complete start.
    let result = if report.is_some() {
        result
    } else {
        result.based_at_larger_fibre()
    };
    Ok(start_data(form, dropped, seed, &result, report.as_ref()))
}

/// Finishes the certified run of `saved` exactly as it would have ended.
fn resume_trace(
    form: &Formulation,
    dropped: &[String],
    saved: &SavedCertify,
    opts: &MonodromyOptions,
) -> Result<StartData, String> {
    let c = resume_certified(form, &saved.state, &saved.on, opts)?;
    checked_start_data(form, dropped, opts.seed, c.monodromy, Some(c.trace))
}

/// Loads the start data at `path` and checks that they belong to `form`'s relaxation (prior,
/// views, parametrization and kept equations): a file to resume from must be of the same
/// system.
pub fn load_start_data_of(form: &Formulation, path: &Path) -> Result<StartData, String> {
    let data = StartData::load(path).map_err(|e| e.to_string())?;
    if data.kept != form.kept()
        || data.views != form.views()
        || data.parametrization != form.parametrization().to_string()
        || data.prior != form.prior().to_string()
    {
        return Err(format!(
            "{} holds start data of another relaxation ({} M={} {}, kept {:?})",
            path.display(),
            data.prior,
            data.views,
            data.parametrization,
            data.kept
        ));
    }
    Ok(data)
}

/// Finishes the run interrupted at the checkpoint `partial` (written by [`checkpointer`]):
/// its solutions are the start of [`extend`] with the same seed, i.e. the same node and
/// loops, so the search resumes where it stopped (paths already tracked are tracked again;
/// no solution is lost). Refuses a checkpoint of another relaxation (remove the file).
fn resume_partial(
    form: &Formulation,
    dropped: &[String],
    partial: &Path,
    opts: &MonodromyOptions,
) -> Result<StartData, String> {
    let saved = load_start_data_of(form, partial)?;
    eprintln!(
        "resuming from {} ({} solutions)",
        partial.display(),
        saved.solution_count
    );
    let result = extend(
        form,
        &saved.start_parameters_c(),
        &saved.solutions_c(),
        opts,
    )?;
    Ok(start_data(
        form,
        dropped,
        saved.seed,
        &result.based_at_larger_fibre(),
        None,
    ))
}

/// Writes start data to `path` atomically (temporary file, then rename: an interrupted run
/// leaves the old file or none), creating its directory.
pub fn save_start_data(data: &StartData, path: &Path) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    data.save(path)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// A [`MonodromyOptions::checkpoint`] hook that saves the state of the search as start data
/// of `form` (named `name`) to `path`, atomically, after each batch that found new solutions:
/// an interrupted run loses no solution and resumes from the file. A failed write is reported
/// on stderr and the search goes on (the previous checkpoint stays intact).
pub fn checkpointer(
    form: &Formulation,
    dropped: &[String],
    seed: u64,
    name: &str,
    path: &Path,
) -> CheckpointHook {
    let (form, dropped, name, path) = (
        form.clone(),
        dropped.to_vec(),
        name.to_string(),
        path.to_path_buf(),
    );
    std::sync::Arc::new(move |result| {
        let mut data = start_data(&form, &dropped, seed, result, None);
        data.name = name.clone();
        if let Err(e) = save_start_data(&data, &path) {
            eprintln!("checkpoint not saved: {e}");
        }
    })
}

/// Arguments of `cargo xtask generate`.
#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// One of the practical solvers of SM §11.1: `ffuv0`, `fguv0`, `fguvs` (default: all three).
    #[arg(long, conflicts_with_all = ["prior", "drop", "name"])]
    pub solver: Option<String>,
    /// Any other minimal class (M = 3, ω): the prior, e.g. `fgu00` …
    #[arg(long, requires_all = ["drop", "name"])]
    pub prior: Option<String>,
    /// … the dropped equations, comma-separated, e.g. `d12_45,d13_45` …
    #[arg(long)]
    pub drop: Option<String>,
    /// … and the module name, e.g. `fgu00_a`.
    #[arg(long)]
    pub name: Option<String>,
    /// Seed of the monodromy run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write only the Rust module, not the start data (no monodromy). Without it, the search
    /// saves a checkpoint `start-data/<name>.partial.ron` after each batch that found new
    /// solutions, resumes from it when it exists, and removes it when done.
    #[arg(long)]
    pub code_only: bool,
    /// Certify completeness with the trace test and refuse uncertified data (docs/homotopy.md
    /// §Trace test: out of reach for fguv0-size systems today). Without it the count is the
    /// monodromy's stagnation count and the file records `trace_residual: NaN`.
    #[arg(long)]
    pub trace: bool,
    /// With --trace: the unknowns the trace test slices and sums (`intrinsics`, `all`,
    /// `depth` for `λ₁₂` alone, or 0-based indices like `2`; docs/homotopy.md §One intrinsic).
    #[arg(long, default_value = "intrinsics", requires = "trace")]
    pub trace_on: TraceOn,
}

/// The workspace root (this crate lives in `<root>/xtask`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Writes the module `solvers/src/generated/<name>.rs` (atomically, declaring it in `mod.rs`).
pub fn write_solver_module(form: &Formulation, name: &str, cmd: &str) -> Result<PathBuf, String> {
    let source = codegen::generate(form, name, cmd).map_err(|e| e.to_string())?;
    let dir = root().join("solvers/src/generated");
    codegen::write_module(&dir, name, &source)
        .map_err(|e| format!("cannot write {}: {e}", dir.display()))?;
    Ok(dir.join(format!("{name}.rs")))
}

pub fn run(args: &GenerateArgs) -> Result<(), String> {
    // (name, prior, dropped, regenerate command)
    let jobs: Vec<(String, String, Vec<String>, String)> = match (&args.solver, &args.prior) {
        (_, Some(prior)) => {
            let name = args
                .name
                .clone()
                .expect("clap requires --name with --prior");
            let drop = args
                .drop
                .clone()
                .expect("clap requires --drop with --prior");
            let dropped: Vec<String> = drop
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let refs: Vec<&str> = dropped.iter().map(String::as_str).collect();
            let cmd = codegen::custom_regenerate_cmd(prior, &refs, &name);
            vec![(name, prior.clone(), dropped, cmd)]
        }
        (solver, None) => {
            let specs: Vec<SolverSpec> = match solver {
                Some(s) => vec![SolverSpec::practical(s).ok_or_else(|| {
                    format!(
                        "unknown solver `{s}`: use ffuv0, fguv0, fguvs, or --prior/--drop/--name"
                    )
                })?],
                None => codegen::PRACTICAL_SOLVERS.to_vec(),
            };
            specs
                .iter()
                .map(|s| {
                    let dropped = s.dropped.iter().map(|d| d.to_string()).collect();
                    (
                        s.name.to_string(),
                        s.prior.to_string(),
                        dropped,
                        s.regenerate_cmd(),
                    )
                })
                .collect()
        }
    };
    for (name, prior, dropped, cmd) in jobs {
        let refs: Vec<&str> = dropped.iter().map(String::as_str).collect();
        let prior = prior.parse().map_err(|e| format!("{e}"))?;
        let form = Formulation::dropping(prior, 3, Parametrization::Omega, &refs)
            .map_err(|e| format!("{e}"))?;
        let path = write_solver_module(&form, &name, &cmd)?;
        println!("{name}: wrote {}", path.display());
        if args.code_only {
            continue;
        }
        let partial = root()
            .join("start-data")
            .join(format!("{name}.partial.ron"));
        let traced = root()
            .join("start-data")
            .join(format!("{name}.certify.ron"));
        let opts = MonodromyOptions {
            seed: args.seed,
            checkpoint: Some(checkpointer(&form, &dropped, args.seed, &name, &partial)),
            // A run that ends is written or refused, and its state removed: no `Failed` state.
            certify_checkpoint: args.trace.then(|| {
                let clock = solver_gen::counts::Clock::start();
                saved::certify_saver(&traced, None, &args.trace_on, Default::default(), clock)
            }),
            ..Default::default()
        };
        let saved = if args.trace {
            SavedCertify::load_for(&traced, &args.trace_on, args.seed)
                .map_err(|e| format!("{name}: {e}"))?
        } else {
            None
        };
        if let Some(s) = &saved {
            eprintln!(
                "{name}: resuming the certified run from {} ({} failed rounds, {} solutions)",
                traced.display(),
                s.state.rounds,
                s.state.monodromy.solutions.len()
            );
        }
        let outcome = if let Some(saved) = &saved {
            resume_trace(&form, &dropped, saved, &opts)
        } else if partial.exists() && !args.trace {
            resume_partial(&form, &dropped, &partial, &opts)
        } else {
            monodromy_start_data(&form, &dropped, &opts, args.trace.then_some(&args.trace_on))
        };
        if args.trace && outcome.is_err() {
            // The run ended, refused: a rerun (with another --seed) starts afresh.
            saved::remove(&traced)?;
        }
        let mut data = outcome.map_err(|e| format!("{name}: {e}"))?;
        data.name = name.clone();
        let path = root().join("start-data").join(format!("{name}.ron"));
        save_start_data(&data, &path)?;
        saved::remove(&partial)?;
        saved::remove(&traced)?;
        println!(
            "{name}: {} solutions, trace residual {:e}, wrote {}",
            data.solution_count,
            data.trace_residual,
            path.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_exact_relaxation_gets_the_compiled_evaluator() {
        for spec in codegen::PRACTICAL_SOLVERS {
            let form = spec.formulation().unwrap();
            let sys = compiled_evaluator(&form).expect("a practical solver is compiled in");
            assert_eq!((sys.nvars(), sys.nparams()), (form.nvars(), form.nparams()));
        }
        let fguv0 = "fguv0".parse().unwrap();
        let other =
            Formulation::dropping(fguv0, 3, Parametrization::Omega, &["d12_45", "d13_35"]).unwrap();
        assert!(compiled_evaluator(&other).is_none());
        let k = Formulation::dropping(fguv0, 3, Parametrization::K, &["d12_45", "d13_45"]).unwrap();
        assert!(compiled_evaluator(&k).is_none());
    }

    #[test]
    fn a_resume_file_must_be_of_the_same_relaxation() {
        let file = root().join("start-data/fguv0.ron");
        let fguv0 = SolverSpec::practical("fguv0")
            .unwrap()
            .formulation()
            .unwrap();
        let data = load_start_data_of(&fguv0, &file).unwrap();
        assert_eq!(data.kept, fguv0.kept());
        let ffuv0 = SolverSpec::practical("ffuv0")
            .unwrap()
            .formulation()
            .unwrap();
        let err = load_start_data_of(&ffuv0, &file).unwrap_err();
        assert!(err.contains("another relaxation"), "{err}");
    }
}
