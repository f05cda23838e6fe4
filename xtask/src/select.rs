//! `cargo xtask select --prior P`: the choice among tied relaxations (SM §11.1).
//!
//! Where several minimal classes of a prior reach the minimum solution count (fguv0, M = 3, ω:
//! three classes of 2313, SM Table 6), the SM generates a solver for each, compares their mean
//! reprojection error `Re` on the same synthetic scenes and keeps the lowest (the others were
//! within 1 %). Steps, each in its own function below:
//!
//! 1. the minimal classes (`solver_gen::enumeration`) and their counts ([`count_of`]: a
//!    certified result file of `cargo xtask tables --counts`, SM Table 6, the count of the
//!    class's start data, an uncertified result file, or else a monodromy run now);
//! 2. the classes of minimal count ([`tied`]);
//! 3. start data per tied class ([`find_start_data`]: `start-data/<name>.ron` of a practical
//!    solver in the class, else `DIR/<prior>-<dropped>.ron`, else monodromy, saved there
//!    atomically so an interrupted run resumes);
//! 4. one online solver per class ([`class_solver`]: the compiled generated evaluator when the
//!    relaxation is exactly a generated one, else the interpreted formulation);
//! 5. `solvers::evaluate` on identical scenes, the per-class summary and the choice
//!    ([`choose`], [`relative_differences`]).
//!
//! docs/evaluation.md §Choice among tied relaxations has the rule, the command and its cost.

use crate::generate::{compiled_evaluator, monodromy_start_data, save_start_data};
use solver_gen::codegen::PRACTICAL_SOLVERS;
use solver_gen::counts::{self, ClassResult, Job};
use solver_gen::enumeration::{self, canonical_kept, Class};
use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::{relative_distance, MonodromyOptions};
use solver_gen::prior::Prior;
use solvers::evaluate::{self, Intrinsics, Options, Row};
use solvers::homotopy::{
    track_all, ParameterPath, Series, System, TrackerOptions, C64, DUPLICATE_TOL,
    SINGULAR_CONDITION_AT_NODES,
};
use solvers::online::{SolveError, Solver};
use solvers::scene::Layout;
use solvers::start_data::StartData;
use solvers::MinimalSolver;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[cfg(test)]
mod tests;

/// Arguments of `cargo xtask select`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Prior with an online solver: `ffuv0`, `fguv0` or `fguvs`.
    #[arg(long)]
    pub prior: String,
    /// Number of views M (the online solvers take 3).
    #[arg(long, default_value_t = 3)]
    pub views: usize,
    /// Parametrization of the intrinsics (the online solvers use `omega`).
    #[arg(long, default_value = "omega")]
    pub param: Parametrization,
    /// Synthetic scenes every tied solver is evaluated on (the same for all).
    #[arg(long, default_value_t = 20)]
    pub scenes: usize,
    /// Pixel noise σ of the scenes.
    #[arg(long, default_value_t = 1.0)]
    pub sigma: f64,
    /// Seed of the scenes and the noise (`solvers::evaluate`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Seed of the monodromy runs of classes without start data.
    #[arg(long, default_value_t = 1)]
    pub monodromy_seed: u64,
    /// Where the start data of classes without a practical solver are read and saved
    /// (`DIR/<prior>-<dropped>.ron`).
    #[arg(long, default_value = "start-data/select")]
    pub start_dir: PathBuf,
    /// Per-class result files of `cargo xtask tables --counts` (docs/formats.md).
    #[arg(long, default_value = "docs/tables/results")]
    pub results: PathBuf,
    /// Print a line on stderr after each batch of monodromy paths.
    #[arg(long)]
    pub progress: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Why a selection could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// An invalid prior, view count or relaxation (`solver_gen`'s message).
    #[error(transparent)]
    Input(#[from] solver_gen::Error),
    /// A valid prior without an online solver (`solvers::Prior`).
    #[error("prior {prior} has no online solver: select compares online solvers, which exist for ffuv0, fguv0 and fguvs (solvers::Prior)")]
    NoOnlineSolver { prior: String },
    /// A view count or parametrization the online solvers do not take.
    #[error("the online solvers take M = 3 views in the omega parametrization, not M = {views} ({param})")]
    Unsupported {
        views: usize,
        param: Parametrization,
    },
    /// The prior has no minimal problem with these views (the tables' ∞ rows).
    #[error("prior {prior} with M = {views} views ({param}) has no minimal relaxation")]
    NoMinimalClass {
        prior: String,
        views: usize,
        param: Parametrization,
    },
    /// A start-data or result file that cannot be read, or holds another relaxation.
    #[error("{path}: {message}")]
    File { path: String, message: String },
    /// Start data that could not be derived from another class's ([`derive_start_data`]).
    #[error("start data of {label} from {from}: {message}")]
    Derive {
        label: String,
        from: String,
        message: String,
    },
    /// A monodromy run that failed or whose start data could not be saved.
    #[error("monodromy of {label}: {message}")]
    Monodromy { label: String, message: String },
    /// Start data that do not fit the online solver.
    #[error(transparent)]
    Solver(#[from] SolveError),
    /// Bad evaluation options (e.g. a negative σ, no scenes).
    #[error(transparent)]
    Evaluation(#[from] solvers::Error),
    /// `--scenes 0` or a noise level that is not a non-negative number.
    #[error("{0}")]
    Options(String),
    /// No tied solver returned a candidate on any scene.
    #[error("no tied class has a candidate on any of the {scenes} scenes: nothing to choose from")]
    NoCandidate { scenes: usize },
}

/// A prior with an online solver, with its minimal classes (enumeration order).
#[derive(Clone, Debug)]
pub struct Problem {
    pub prior: Prior,
    pub online: solvers::Prior,
    pub views: usize,
    pub param: Parametrization,
    /// Points `N` of a minimal sample.
    pub points: usize,
    pub classes: Vec<Class>,
}

/// Checks the request (cheapest checks first) and enumerates the minimal classes.
pub fn problem(prior: &str, views: usize, param: Parametrization) -> Result<Problem, SelectError> {
    let parsed: Prior = prior.parse()?;
    let no_class = || SelectError::NoMinimalClass {
        prior: prior.to_string(),
        views,
        param,
    };
    let sizes = parsed.sizes(views)?.ok_or_else(no_class)?;
    let online = solvers::Prior::from_name(prior).ok_or_else(|| SelectError::NoOnlineSolver {
        prior: prior.to_string(),
    })?;
    if views != 3 || param != Parametrization::Omega {
        return Err(SelectError::Unsupported { views, param });
    }
    let classes = enumeration::classes(parsed, views, param)?;
    if classes.is_empty() {
        return Err(no_class());
    }
    Ok(Problem {
        prior: parsed,
        online,
        views,
        param,
        points: sizes.points,
        classes,
    })
}

impl Problem {
    /// The relaxation keeping `kept`.
    pub fn formulation(&self, kept: &[usize]) -> Result<Formulation, SelectError> {
        Ok(Formulation::new(
            self.prior,
            self.views,
            self.param,
            kept.to_vec(),
        )?)
    }

    /// `<prior>-<dropped,…>` of the relaxation keeping `kept`: the solver's name in the
    /// evaluation and the file stem of its start data in `DIR`.
    pub fn label(&self, kept: &[usize]) -> Result<String, SelectError> {
        let dropped = self.formulation(kept)?.dropped_names().join(",");
        Ok(format!(
            "{}-{dropped}",
            self.prior.to_string().replace('*', "-star")
        ))
    }

    /// Whether `data` holds start data of a relaxation in `class` (same prior, views,
    /// parametrization, and kept equations isomorphic to the class representative).
    pub fn holds(&self, class: &Class, data: &StartData) -> bool {
        data.prior == self.prior.to_string()
            && data.views == self.views
            && data.parametrization == self.param.to_string()
            && canonical_kept(self.prior, self.views, &data.kept)
                .is_ok_and(|c| c == class.representative_kept)
    }
}

/// Where a class's solution count comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum CountSource {
    /// A result file of `cargo xtask tables --counts` certified by the trace test.
    Certified(PathBuf),
    /// SM Table 6, where every class of the row has the same count (its class order is the
    /// SM's, not ours, so only a uniform row can be attributed).
    Published,
    /// The number of solutions in the class's start data (monodromy; a lower bound).
    StartData(PathBuf),
    /// An uncertified result file (monodromy stagnation; a lower bound).
    ResultFile(PathBuf),
}

impl CountSource {
    /// Whether the count is known complete (a certified file or the SM's published value).
    pub fn certified(&self) -> bool {
        matches!(self, CountSource::Certified(_) | CountSource::Published)
    }
}

impl std::fmt::Display for CountSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CountSource::Certified(p) => write!(f, "certified {}", p.display()),
            CountSource::Published => f.write_str("SM Table 6"),
            CountSource::StartData(p) => write!(f, "monodromy {} (uncertified)", p.display()),
            CountSource::ResultFile(p) => write!(f, "monodromy {} (uncertified)", p.display()),
        }
    }
}

/// The count of every class when SM Table 6 lists the row with one count for all its classes.
pub fn published_count(problem: &Problem) -> Result<Option<u64>, SelectError> {
    if problem.param != Parametrization::Omega {
        return Ok(None);
    }
    let rows = solver_gen::tables::published_class_counts()?;
    let row = rows
        .into_iter()
        .find(|(p, m, _)| *p == problem.prior && *m == problem.views);
    Ok(row.and_then(|(_, _, counts)| {
        let uniform =
            counts.len() == problem.classes.len() && counts.windows(2).all(|w| w[0] == w[1]);
        uniform.then(|| counts[0])
    }))
}

/// The result file of `class` under `results` (`cargo xtask tables --counts`), if there is one
/// for exactly this class representative.
pub fn result_file(
    problem: &Problem,
    class: &Class,
    results: &Path,
) -> Result<Option<(PathBuf, ClassResult)>, SelectError> {
    let Some(row) = counts::rows().into_iter().find(|r| {
        r.prior.prior() == problem.prior && r.views == problem.views && r.param() == problem.param
    }) else {
        return Ok(None);
    };
    let job = Job {
        row,
        class: class.index,
        kept: class.representative_kept.clone(),
        orbit_size: class.orbit_size,
        classes_in_row: problem.classes.len(),
    };
    let path = job.path(results);
    let found = counts::read_result(&path).map_err(|e| SelectError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(found
        .filter(|r| r.kept == class.representative_kept)
        .map(|r| (path, r)))
}

/// The count of `class` without running monodromy, in order of trust: a certified result
/// file, SM Table 6 (`published`, see [`published_count`]), its start data `start`, an
/// uncertified result file. `None`: only monodromy can tell.
pub fn count_of(
    problem: &Problem,
    class: &Class,
    results: &Path,
    published: Option<u64>,
    start: Option<&Located>,
) -> Result<Option<(u64, CountSource)>, SelectError> {
    let file = result_file(problem, class, results)?;
    if let Some((path, r)) = file.as_ref().filter(|(_, r)| r.certified) {
        return Ok(Some((r.solutions, CountSource::Certified(path.clone()))));
    }
    if let Some(c) = published {
        return Ok(Some((c, CountSource::Published)));
    }
    if let Some(s) = start {
        let count = s.data.solution_count as u64;
        return Ok(Some((count, CountSource::StartData(s.path.clone()))));
    }
    Ok(file.map(|(path, r)| (r.solutions, CountSource::ResultFile(path))))
}

/// The minimal count and the positions of the counts that reach it (all of them on a tie);
/// `None` for no counts.
pub fn tied(counts: &[u64]) -> Option<(u64, Vec<usize>)> {
    let min = *counts.iter().min()?;
    let at = (0..counts.len()).filter(|&i| counts[i] == min).collect();
    Some((min, at))
}

/// Start data of one class and where they are.
#[derive(Clone, Debug)]
pub struct Located {
    pub path: PathBuf,
    pub data: StartData,
}

/// The file of `class` in `dir`: `<prior>-<dropped,…>.ron`, named by the class representative.
pub fn dir_file(problem: &Problem, class: &Class, dir: &Path) -> Result<PathBuf, SelectError> {
    Ok(dir.join(format!(
        "{}.ron",
        problem.label(&class.representative_kept)?
    )))
}

fn load(path: &Path) -> Result<StartData, SelectError> {
    StartData::load(path).map_err(|e| SelectError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Start data of `class` on disk: `practical/<name>.ron` of a practical solver of the prior
/// (`codegen::PRACTICAL_SOLVERS`, e.g. `start-data/fguv0.ron`, the SM's class drop d12_45,
/// d13_45) when its relaxation and the file are in the class, else [`dir_file`]. A `DIR` file
/// that holds another relaxation is an error (it is never overwritten); a practical file that
/// does (stale) is passed over.
pub fn find_start_data(
    problem: &Problem,
    class: &Class,
    practical: &Path,
    dir: &Path,
) -> Result<Option<Located>, SelectError> {
    for spec in PRACTICAL_SOLVERS
        .iter()
        .filter(|s| s.prior == problem.prior.to_string() && s.views == problem.views)
    {
        let kept = spec.formulation()?.kept().to_vec();
        let path = practical.join(format!("{}.ron", spec.name));
        if canonical_kept(problem.prior, problem.views, &kept)? != class.representative_kept
            || !path.exists()
        {
            continue;
        }
        let data = load(&path)?;
        if problem.holds(class, &data) {
            return Ok(Some(Located { path, data }));
        }
    }
    let path = dir_file(problem, class, dir)?;
    if !path.exists() {
        return Ok(None);
    }
    let data = load(&path)?;
    if !problem.holds(class, &data) {
        return Err(SelectError::File {
            path: path.display().to_string(),
            message: format!(
                "holds start data of another relaxation ({} M = {} {}, dropped {}), not of class {}; move it away",
                data.prior,
                data.views,
                data.parametrization,
                data.dropped.join(","),
                class.index
            ),
        });
    }
    Ok(Some(Located { path, data }))
}

/// Monodromy of the class representative (docs/homotopy.md; ~20–30 min for a fguv0 class on
/// 2 cores), its start data saved atomically to [`dir_file`].
pub fn run_monodromy(
    problem: &Problem,
    class: &Class,
    dir: &Path,
    opts: &MonodromyOptions,
) -> Result<Located, SelectError> {
    let form = problem.formulation(&class.representative_kept)?;
    let label = problem.label(&class.representative_kept)?;
    let failed = |message: String| SelectError::Monodromy {
        label: label.clone(),
        message,
    };
    let mut data =
        monodromy_start_data(&form, &form.dropped_names(), opts, None).map_err(failed)?;
    data.name = label.clone();
    let path = dir_file(problem, class, dir)?;
    save_start_data(&data, &path).map_err(failed)?;
    Ok(Located { path, data })
}

/// Start data of `class` derived from those of another class of the same row, without
/// monodromy, saved atomically to [`dir_file`]. Valid only where the row has consistent data
/// (`Prior::consistent_data`; fguv0 M = 3): there every minimal relaxation contains the
/// component of the full, over-determined system through the genuine problem–solution pairs,
/// and monodromy from such a pair never leaves it (docs/tables/README.md §Two views, and
/// docs/evaluation.md §What the tie means), so all classes share one solution set at any node:
/// the source's start parameters and solutions, only the kept equations change.
///
/// Every solution is checked on the new relaxation with the tracker's own criteria, by a path
/// of length zero (`p₀ → p₀`): the start test (first Newton correction below
/// [`START_TOL`](solvers::homotopy::START_TOL)), then the endgame's refinement to
/// `FINAL_TOL` and its condition test at the monodromy nodes' threshold
/// ([`SINGULAR_CONDITION_AT_NODES`]), and
/// the refined point must be the one it started from (within [`DUPLICATE_TOL`] by the
/// monodromy's dedup distance, [`relative_distance`]). The refined points
/// are stored. Any solution that fails makes it an error: a partial set would silently lose
/// solutions, and the caller then runs monodromy instead.
pub fn derive_start_data(
    problem: &Problem,
    class: &Class,
    source: &Located,
    dir: &Path,
) -> Result<Located, SelectError> {
    let label = problem.label(&class.representative_kept)?;
    let failed = |message: String| SelectError::Derive {
        label: label.clone(),
        from: source.path.display().to_string(),
        message,
    };
    if problem.prior.consistent_data(problem.views)? != Some(true) {
        return Err(failed(format!(
            "{} M = {} has inconsistent data: its classes have different solutions",
            problem.prior, problem.views
        )));
    }
    let form = problem.formulation(&class.representative_kept)?;
    let src = &source.data;
    if src.solutions.iter().any(|x| x.len() != form.nvars())
        || src.start_parameters.len() != form.nparams()
    {
        return Err(failed("the sizes differ from the relaxation's".into()));
    }
    let p0 = src.start_parameters_c();
    let starts = src.solutions_c();
    let opts = TrackerOptions {
        singular_condition: SINGULAR_CONDITION_AT_NODES,
        ..TrackerOptions::default()
    };
    let (kept, dropped) = (form.kept().to_vec(), form.dropped_names());
    let ends = track_all(
        &Evaluator::of(form),
        &starts,
        &ParameterPath::segment(p0.clone(), p0),
        &opts,
    )
    .map_err(|e| failed(e.to_string()))?;
    let bad: Vec<String> = ends
        .iter()
        .zip(&starts)
        .enumerate()
        .filter(|(_, (r, x))| !r.is_success() || relative_distance(&r.x, x) > DUPLICATE_TOL)
        .map(|(i, (r, _))| format!("{i} ({:?}, condition {:.1e})", r.status, r.condition))
        .collect();
    if !bad.is_empty() {
        return Err(failed(format!(
            "{} of {} solutions are not regular solutions of the relaxation: {}",
            bad.len(),
            starts.len(),
            bad.iter().take(5).cloned().collect::<Vec<_>>().join(", ")
        )));
    }
    let data = StartData {
        generator_version: env!("CARGO_PKG_VERSION").to_string(),
        name: label.clone(),
        kept,
        dropped,
        solutions: ends
            .iter()
            .map(|r| r.x.iter().map(|z| (z.re, z.im)).collect())
            .collect(),
        ..src.clone()
    };
    let path = dir_file(problem, class, dir)?;
    save_start_data(&data, &path).map_err(failed)?;
    Ok(Located { path, data })
}

/// The system a class solver tracks on: the compiled generated module of exactly this
/// relaxation when there is one ([`compiled_evaluator`]), else the interpreted formulation.
#[derive(Clone)]
pub enum Evaluator {
    /// A module of `solvers::generated` (straight-line code).
    Compiled(&'static dyn System),
    /// `solver_gen`'s formulation, evaluated generically.
    Interpreted(Box<Formulation>),
}

impl Evaluator {
    /// The fastest evaluator of `form`.
    pub fn of(form: Formulation) -> Self {
        match compiled_evaluator(&form) {
            Some(sys) => Evaluator::Compiled(sys),
            None => Evaluator::Interpreted(Box::new(form)),
        }
    }

    fn system(&self) -> &dyn System {
        match self {
            Evaluator::Compiled(sys) => *sys,
            Evaluator::Interpreted(form) => form.as_ref(),
        }
    }
}

impl System for Evaluator {
    fn nvars(&self) -> usize {
        self.system().nvars()
    }
    fn nparams(&self) -> usize {
        self.system().nparams()
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        self.system().evaluate(x, p, f, jac)
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        self.system().evaluate_value(x, p, f)
    }
    fn evaluate_dp(&self, x: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]) {
        self.system().evaluate_dp(x, p, dp, out)
    }
    /// Forwarded, so that both evaluators keep the Padé predictor (docs/homotopy.md §Predictor).
    fn evaluate_series(&self, x: &[Series], p: &[Series], f: &mut [Series]) -> bool {
        self.system().evaluate_series(x, p, f)
    }
    /// Forwarded: the cheaper order-2 pass of the Padé predictor.
    fn evaluate_series2(&self, x: &[Series<3>], p: &[Series<3>], f: &mut [Series<3>]) -> bool {
        self.system().evaluate_series2(x, p, f)
    }
    /// Forwarded too: the double-double residuals (docs/homotopy.md §Extended precision).
    fn evaluate_value_extended(&self, x: &[C64], p: &[C64], f: &mut [C64]) -> bool {
        self.system().evaluate_value_extended(x, p, f)
    }
}

/// The online solver of the relaxation in `data` (its own kept equations), named `label`.
pub fn class_solver(
    problem: &Problem,
    label: &str,
    data: &StartData,
) -> Result<Box<dyn MinimalSolver>, SelectError> {
    fn boxed<const N: usize>(
        ev: Evaluator,
        label: &str,
        prior: solvers::Prior,
        data: &StartData,
    ) -> Result<Box<dyn MinimalSolver>, SelectError> {
        let s = Solver::<_, N>::from_start_data(ev, label.to_string(), prior, data)?;
        Ok(Box::new(s))
    }
    let ev = Evaluator::of(problem.formulation(&data.kept)?);
    match problem.points {
        5 => boxed::<5>(ev, label, problem.online, data),
        6 => boxed::<6>(ev, label, problem.online, data),
        _ => Err(SelectError::Unsupported {
            views: problem.views,
            param: problem.param,
        }),
    }
}

/// The evaluation of one tied class.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassSummary {
    pub class: usize,
    /// The evaluated relaxation's dropped equations, comma-separated.
    pub dropped: String,
    pub count: u64,
    pub source: CountSource,
    pub start_data: PathBuf,
    /// Solutions in the start data (paths per solve; below `count` when monodromy missed some).
    pub start_solutions: usize,
    pub stats: Statistics,
}

/// What the evaluation says about one solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Statistics {
    /// Mean and median `Re` (px) of the chosen candidates; NaN without any.
    pub mean_re: f64,
    pub median_re: f64,
    /// Mean `Re` over the common scenes ([`common_scenes`]): what the choice compares.
    pub common_mean_re: f64,
    pub median_delta_fg: f64,
    pub failures: usize,
    pub scenes: usize,
}

/// The scenes on which every solver of `labels` has a chosen candidate. Means over different
/// sets of scenes are not comparable: a solver that loses its candidate on a hard scene would
/// gain a lower mean from the loss (it happened in the reference run, docs/evaluation.md), so
/// the choice compares means over these scenes and reports the failures beside them.
pub fn common_scenes(rows: &[Row], labels: &[String]) -> Vec<usize> {
    let has = |label: &String, scene: usize| {
        rows.iter()
            .any(|r| r.solver == *label && r.scene == scene && r.metrics.is_some())
    };
    let mut scenes: Vec<usize> = rows.iter().map(|r| r.scene).collect();
    scenes.sort_unstable();
    scenes.dedup();
    scenes.retain(|&j| labels.iter().all(|l| has(l, j)));
    scenes
}

/// `Re` and `Δfg` statistics of the rows of solver `label` (module doc of `solvers::evaluate`:
/// the chosen candidate of each scene; scenes without one are only counted as failures), and
/// its mean `Re` over the scenes `common`.
pub fn statistics(rows: &[Row], label: &str, common: &[usize]) -> Statistics {
    let mine: Vec<&Row> = rows.iter().filter(|r| r.solver == label).collect();
    let re_of = |keep: &dyn Fn(&Row) -> bool| -> Vec<f64> {
        mine.iter()
            .filter(|r| keep(r))
            .filter_map(|r| r.metrics.map(|m| m.re))
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut re = re_of(&|_| true);
    let on_common = re_of(&|r| common.contains(&r.scene));
    let mut fg: Vec<f64> = mine
        .iter()
        .filter_map(|r| r.metrics.map(|m| m.delta_fg))
        .collect();
    Statistics {
        mean_re: mean(&re),
        median_re: evaluate::median(&mut re),
        common_mean_re: mean(&on_common),
        median_delta_fg: evaluate::median(&mut fg),
        failures: mine.iter().filter(|r| r.failed).count(),
        scenes: mine.len(),
    }
}

/// The SM §11.1 choice: the position of the least mean `Re` (over the common scenes). Means
/// that are not finite (a class without any candidate: NaN) never win; equal means go to the
/// first. `None` when no mean is finite.
pub fn choose(means: &[f64]) -> Option<usize> {
    means
        .iter()
        .enumerate()
        .filter(|(_, m)| m.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
}

/// Means within this relative distance of the least are a tie. The tied fguv0 classes compute
/// the same candidates with different straight-line programs (docs/evaluation.md §Choice among
/// tied relaxations), and their means agree to rounding (2.2e-13 measured); a difference in
/// accuracy between relaxations shows at the percent level, eleven orders above.
pub const MEAN_TIE_TOL: f64 = 1e-9;

/// [`choose`], with a tie of means ([`MEAN_TIE_TOL`]) broken by fewer failures (the only way
/// numerically equal relaxations differ), then by order.
pub fn choose_with_failures(means: &[f64], failures: &[usize]) -> Option<usize> {
    let best = means[choose(means)?];
    (0..means.len())
        .filter(|&i| means[i].is_finite() && means[i] - best <= MEAN_TIE_TOL * best.abs())
        .min_by_key(|&i| failures[i])
}

/// `(mean − best) / best` of every mean (0 for the best itself; NaN for a mean that is not
/// finite; 0 or ∞ when `best` is 0).
pub fn relative_differences(means: &[f64], best: f64) -> Vec<f64> {
    means
        .iter()
        .map(|&m| match (m.is_finite(), best == 0.0) {
            (false, _) => f64::NAN,
            (true, true) if m == 0.0 => 0.0,
            (true, true) => f64::INFINITY,
            (true, false) => (m - best) / best,
        })
        .collect()
}

/// The largest of the relative differences that are numbers (NaN when none is).
pub fn max_relative_difference(diffs: &[f64]) -> f64 {
    diffs
        .iter()
        .copied()
        .filter(|d| !d.is_nan())
        .reduce(f64::max)
        .unwrap_or(f64::NAN)
}

/// Everything `select` found.
#[derive(Clone, Debug)]
pub struct Report {
    pub prior: String,
    pub views: usize,
    pub param: Parametrization,
    pub scenes: usize,
    pub sigma: f64,
    pub seed: u64,
    /// Every class's count (class order) and where it came from.
    pub counts: Vec<(u64, CountSource)>,
    /// The minimal count.
    pub count: u64,
    /// Scenes on which every tied class has a candidate (the means compared).
    pub common_scenes: usize,
    pub classes: Vec<ClassSummary>,
    /// Position in `classes` of the chosen one.
    pub chosen: usize,
    pub relative: Vec<f64>,
}

impl Report {
    /// Whether every tied count is certified (else the tie rests on monodromy lower bounds).
    pub fn certified(&self) -> bool {
        self.classes.iter().all(|c| c.source.certified())
    }

    /// The JSON object of `--json`.
    pub fn json(&self) -> serde_json::Value {
        let classes: Vec<serde_json::Value> = self
            .classes
            .iter()
            .zip(&self.relative)
            .map(|(c, rel)| {
                serde_json::json!({
                    "class": c.class,
                    "dropped": c.dropped,
                    "count": c.count,
                    "count_source": c.source.to_string(),
                    "start_data": c.start_data.display().to_string(),
                    "start_solutions": c.start_solutions,
                    "mean_re": c.stats.mean_re,
                    "common_mean_re": c.stats.common_mean_re,
                    "median_re": c.stats.median_re,
                    "median_delta_fg": c.stats.median_delta_fg,
                    "failures": c.stats.failures,
                    "scenes": c.stats.scenes,
                    "relative_difference": rel,
                })
            })
            .collect();
        serde_json::json!({
            "prior": self.prior,
            "views": self.views,
            "param": self.param.to_string(),
            "sigma": self.sigma,
            "seed": self.seed,
            "count": self.count,
            "count_certified": self.certified(),
            "common_scenes": self.common_scenes,
            "classes": classes,
            "chosen": self.classes[self.chosen].dropped,
            "max_relative_difference": max_relative_difference(&self.relative),
        })
    }

    /// The short table of the default output.
    pub fn table(&self) -> String {
        let mut out = format!(
            "{} M = {} ({}): {} minimal classes, {} tied at {} solutions; {} scenes at σ = {} px (seed {})\n\n",
            self.prior,
            self.views,
            self.param,
            self.counts.len(),
            self.classes.len(),
            self.count,
            self.scenes,
            self.sigma,
            self.seed
        );
        out.push_str("| class | dropped | count | count from | start solutions | mean Re | median Re | common mean Re | median Δfg | failures | vs best |\n");
        out.push_str("|---:|---|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
        for (i, (c, rel)) in self.classes.iter().zip(&self.relative).enumerate() {
            let _ = writeln!(
                out,
                "| {}{} | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.3e} | {} / {} | {:+.2} % |",
                c.class,
                if i == self.chosen { " *" } else { "" },
                c.dropped,
                c.count,
                c.source,
                c.start_solutions,
                c.stats.mean_re,
                c.stats.median_re,
                c.stats.common_mean_re,
                c.stats.median_delta_fg,
                c.stats.failures,
                c.stats.scenes,
                100.0 * rel
            );
        }
        let tied: Vec<usize> = self.classes.iter().map(|c| c.class).collect();
        for (i, (n, source)) in self.counts.iter().enumerate() {
            if !tied.contains(&i) {
                let _ = writeln!(out, "class {i}: {n} solutions ({source}), not tied");
            }
        }
        if !self.certified() {
            out.push_str("note: some tied counts are monodromy counts (lower bounds, uncertified); the tie is only as good as they are\n");
        }
        let _ = writeln!(
            out,
            "chosen: {} (least mean Re over the {} scenes where every tied class has a candidate; the others within {:.2} %)",
            self.classes[self.chosen].dropped,
            self.common_scenes,
            100.0 * max_relative_difference(&self.relative)
        );
        out
    }
}

/// Where start data are read and written.
pub struct Paths {
    /// `start-data/` of the workspace (the practical solvers' files).
    pub practical: PathBuf,
    /// `--start-dir`.
    pub dir: PathBuf,
    /// `--results`.
    pub results: PathBuf,
}

/// The counts of the classes and the start data of the tied ones.
pub struct Tie {
    /// Every class's count and its source, class order.
    pub counts: Vec<(u64, CountSource)>,
    /// `(class index, start data)` of the classes of minimal count.
    pub tied: Vec<(usize, Located)>,
}

/// Steps 1–3 of the module doc: every class's count, the tied classes and their start data
/// (monodromy where nothing is on disk).
pub fn tied_start_data(
    problem: &Problem,
    paths: &Paths,
    opts: &MonodromyOptions,
) -> Result<Tie, SelectError> {
    let published = published_count(problem)?;
    let n = problem.classes.len();
    let mut counts = Vec::with_capacity(n);
    let mut starts = Vec::with_capacity(n);
    for class in &problem.classes {
        let mut start = find_start_data(problem, class, &paths.practical, &paths.dir)?;
        let count = match count_of(problem, class, &paths.results, published, start.as_ref())? {
            Some(c) => c,
            None => {
                eprintln!("class {} of {n}: no count, running monodromy", class.index);
                let s = run_monodromy(problem, class, &paths.dir, opts)?;
                let c = (
                    s.data.solution_count as u64,
                    CountSource::StartData(s.path.clone()),
                );
                start = Some(s);
                c
            }
        };
        counts.push(count);
        starts.push(start);
    }
    let values: Vec<u64> = counts.iter().map(|c| c.0).collect();
    let (_, at) = tied(&values).ok_or_else(|| SelectError::NoMinimalClass {
        prior: problem.prior.to_string(),
        views: problem.views,
        param: problem.param,
    })?;
    // Where the row has consistent data, a tied class without start data takes those of one
    // that has them (derive_start_data); monodromy only if none has, or the derivation fails.
    let source = at.iter().find_map(|&i| starts[i].clone());
    let consistent = problem.prior.consistent_data(problem.views)? == Some(true);
    let mut out = Vec::with_capacity(at.len());
    for i in at {
        let class = &problem.classes[i];
        let start = match (starts[i].take(), &source) {
            (Some(s), _) => s,
            (None, Some(src)) if consistent => {
                match derive_start_data(problem, class, src, &paths.dir) {
                    Ok(s) => {
                        eprintln!(
                            "class {i} of {n}: start data derived from {} (saved to {})",
                            src.path.display(),
                            s.path.display()
                        );
                        s
                    }
                    Err(e) => {
                        eprintln!("class {i} of {n}: {e}; running monodromy");
                        run_monodromy(problem, class, &paths.dir, opts)?
                    }
                }
            }
            (None, _) => {
                let path = dir_file(problem, class, &paths.dir)?;
                eprintln!(
                    "class {i} of {n}: no start data, running monodromy (saved to {})",
                    path.display()
                );
                run_monodromy(problem, class, &paths.dir, opts)?
            }
        };
        out.push((i, start));
    }
    Ok(Tie { counts, tied: out })
}

/// Steps 4–5: a solver per tied class, the evaluation on identical scenes and the choice.
pub fn evaluate_tied(problem: &Problem, tie: Tie, opts: &Options) -> Result<Report, SelectError> {
    let Tie { counts, tied } = tie;
    let mut labels = Vec::with_capacity(tied.len());
    let mut boxed = Vec::with_capacity(tied.len());
    for (_, s) in &tied {
        let label = problem.label(&s.data.kept)?;
        boxed.push(class_solver(problem, &label, &s.data)?);
        labels.push(label);
    }
    let solvers: Vec<&dyn MinimalSolver> = boxed.iter().map(|b| b.as_ref()).collect();
    let rows = evaluate::evaluate(&solvers, opts)?;
    let common = common_scenes(&rows, &labels);
    let mut classes = Vec::with_capacity(tied.len());
    for ((i, s), label) in tied.iter().zip(&labels) {
        classes.push(ClassSummary {
            class: *i,
            dropped: problem.formulation(&s.data.kept)?.dropped_names().join(","),
            count: counts[*i].0,
            source: counts[*i].1.clone(),
            start_data: s.path.clone(),
            start_solutions: s.data.solution_count,
            stats: statistics(&rows, label, &common),
        });
    }
    let means: Vec<f64> = classes.iter().map(|c| c.stats.common_mean_re).collect();
    let failures: Vec<usize> = classes.iter().map(|c| c.stats.failures).collect();
    let chosen = choose_with_failures(&means, &failures).ok_or(SelectError::NoCandidate {
        scenes: opts.scenes,
    })?;
    let count = classes[chosen].count;
    Ok(Report {
        prior: problem.prior.to_string(),
        views: problem.views,
        param: problem.param,
        scenes: opts.scenes,
        sigma: opts.sigmas[0],
        seed: opts.seed,
        counts,
        count,
        common_scenes: common.len(),
        relative: relative_differences(&means, means[chosen]),
        classes,
        chosen,
    })
}

/// The evaluation of `args` (general layout, the camera of the prior, SM §11.4), checked
/// before any monodromy runs.
pub fn evaluation_options(args: &Args) -> Result<Options, SelectError> {
    if args.scenes == 0 {
        return Err(SelectError::Options("--scenes must be at least 1".into()));
    }
    if !(args.sigma.is_finite() && args.sigma >= 0.0) {
        return Err(SelectError::Options(format!(
            "--sigma {} must be a non-negative number of pixels",
            args.sigma
        )));
    }
    Ok(Options {
        scenes: args.scenes,
        sigmas: vec![args.sigma],
        layout: Layout::General,
        intrinsics: Intrinsics::Matched,
        seed: args.seed,
    })
}

pub fn run(args: &Args) -> Result<(), SelectError> {
    let problem = problem(&args.prior, args.views, args.param)?;
    let eval = evaluation_options(args)?;
    let start = std::time::Instant::now();
    let opts = MonodromyOptions {
        seed: args.monodromy_seed,
        progress: args
            .progress
            .then(|| crate::monodromy::progress_printer(start)),
        ..Default::default()
    };
    let paths = Paths {
        practical: crate::generate::root().join("start-data"),
        dir: args.start_dir.clone(),
        results: args.results.clone(),
    };
    let tie = tied_start_data(&problem, &paths, &opts)?;
    eprintln!(
        "evaluating {} tied classes on {} scenes (σ = {} px); a fguv0 solve takes ~10 s on 2 cores",
        tie.tied.len(),
        args.scenes,
        args.sigma
    );
    let report = evaluate_tied(&problem, tie, &eval)?;
    eprintln!("done in {:.1} s", start.elapsed().as_secs_f64());
    if args.json {
        println!("{}", report.json());
    } else {
        print!("{}", report.table());
    }
    Ok(())
}
