//! `cargo xtask tables --counts`, `--merge` and `--inspect`: certified solution counts of every minimal
//! class, sharded and resumable (solver_gen::counts), and the merged Tables 1, 4 and 5.

use crate::generate;
use crate::saved::{self, SavedCertify};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use solver_gen::certify::certify_fibre;
use solver_gen::counts::{self, Clock, Job, Outcome, Row, Shard, Spent};
use solver_gen::enumeration;
use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::{
    GraphState, LoopCheckpointHook, MonodromyOptions, MonodromyResult, Progress, ProgressHook,
};
use solver_gen::prior::Prior;
use solver_gen::trace_test::{start_data_at, TraceOn, CERTIFY_ROUNDS};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Which rows a counts run takes.
pub struct Selection {
    pub priors: Vec<Prior>,
    pub views: Option<usize>,
    pub param: Option<Parametrization>,
    pub tables: Vec<u8>,
    /// Only the first class of each row whose classes share one solution set
    /// (`Prior::consistent_data`).
    pub representatives: bool,
}

impl Selection {
    fn takes(&self, row: &Row) -> bool {
        (self.priors.is_empty() || self.priors.contains(&row.prior.prior()))
            && self.views.is_none_or(|m| m == row.views)
            && self.param.is_none_or(|p| p == row.param())
            && (self.tables.is_empty() || self.tables.contains(&row.table))
    }
}

/// Every minimal class of the selected rows, in row order then class order.
pub fn jobs(sel: &Selection) -> Result<Vec<Job>, String> {
    let mut out = Vec::new();
    for row in counts::rows().into_iter().filter(|r| sel.takes(r)) {
        let prior = row.prior.prior();
        if prior.sizes(row.views).map_err(|e| e.to_string())?.is_none() {
            continue;
        }
        let classes =
            enumeration::classes(prior, row.views, row.param()).map_err(|e| e.to_string())?;
        let n = classes.len();
        let shared = prior
            .consistent_data(row.views)
            .map_err(|e| e.to_string())?
            == Some(true);
        let take = if sel.representatives && shared { 1 } else { n };
        out.extend(classes.into_iter().take(take).map(|c| Job {
            row,
            class: c.index,
            kept: c.representative_kept,
            orbit_size: c.orbit_size,
            classes_in_row: n,
        }));
    }
    Ok(out)
}

/// Seconds between two progress lines of a class in flight when stderr is not a terminal (a
/// batch log): often enough to see a multi-hour class advance, rarely enough to stay short.
const PROGRESS_INTERVAL: f64 = 60.0;

/// The checkpoint of a class in flight, beside its result file (`class_00003.partial.ron`;
/// the merge reads only `.json` files). Removed once the result is written.
pub fn partial_path(job: &Job, root: &Path) -> PathBuf {
    job.path(root).with_extension("partial.ron")
}

/// The exact state of a class in flight between two loops, beside its result file
/// (`class_00003.graph.ron`, [`SavedGraph`]). Removed once the result is written.
pub fn graph_path(job: &Job, root: &Path) -> PathBuf {
    job.path(root).with_extension("graph.ron")
}

/// The exact state of a certified class in flight, between two loops of its monodromy or of
/// its witness search (`class_00003.certify.ron`, [`SavedCertify`]). Removed once the result
/// is written.
pub fn certify_path(job: &Job, root: &Path) -> PathBuf {
    job.path(root).with_extension("certify.ron")
}

/// The last state of a certified class whose rounds all failed (`class_00003.continue.ron`, a
/// [`SavedCertify`] at `CertifyStage::Failed`): kept beside the uncertified result, so that
/// `--retry-uncertified --certify-rounds N` with `N` above the rounds run continues the class
/// instead of starting it over. Removed once the class's result is certified.
pub fn continue_path(job: &Job, root: &Path) -> PathBuf {
    job.path(root).with_extension("continue.ron")
}

/// `cargo xtask tables --inspect FILE`: the audit ([`solver_gen::audit`]) of the loop state
/// `FILE` (`ROOT/tableT/PRIOR_MM/class_N.graph.ron`, as [`graph_path`] names it), its class
/// found by enumerating the row for the depth flips of its formulation.
pub fn inspect(file: &Path, save_fibre: Option<&Path>) -> Result<(), String> {
    if !file.to_string_lossy().ends_with(".graph.ron") {
        return Err(format!(
            "{}: --inspect reads a loop state, class_N.graph.ron",
            file.display()
        ));
    }
    let saved =
        load_graph(file)?.ok_or_else(|| format!("{}: no such loop state", file.display()))?;
    let root = file.ancestors().nth(3).ok_or_else(|| {
        format!(
            "{}: not ROOT/tableT/PRIOR_MM/class_N.graph.ron",
            file.display()
        )
    })?;
    let not_a_class = || format!("{}: no class of any row has this file name", file.display());
    let row = counts::rows()
        .into_iter()
        .find(|r| Some(r.dir(root).as_path()) == file.parent())
        .ok_or_else(not_a_class)?;
    let sel = Selection {
        priors: vec![row.prior.prior()],
        views: Some(row.views),
        param: Some(row.param()),
        tables: vec![row.table],
        representatives: false,
    };
    let job = jobs(&sel)?
        .into_iter()
        .find(|j| graph_path(j, root) == file)
        .ok_or_else(not_a_class)?;
    let form = Formulation::new(
        job.row.prior.prior(),
        job.row.views,
        job.row.param(),
        job.kept,
    )
    .map_err(|e| e.to_string())?;
    let state = &saved.state;
    println!(
        "{}: {} edges, {} paths ({} failed), {} rejected jumps, {} edge conflicts, {} loops without a new solution",
        file.display(),
        state.edges,
        state.paths,
        state.failed,
        state.rejected,
        state.edge_conflicts,
        state.stagnant
    );
    let flips = form.depth_sign_symmetries();
    let fibres = state.fibres();
    // (certified solutions in the orbit, fibre index) of the fibre to save
    let mut best: Option<(usize, usize)> = None;
    for (k, ((name, (p, points)), f)) in ["base", "node"]
        .iter()
        .zip(&fibres)
        .zip(solver_gen::audit::audit(state, &flips))
        .enumerate()
    {
        let [q50, q90, q99, max] = f.norm_quantiles;
        println!(
            "{name}: {} solutions, {} in the seed's orbit; paired on k edges (k = 0, 1, …): {:?}; \
             ‖x‖ 50/90/99/100 %: {q50:.2e} {q90:.2e} {q99:.2e} {max:.2e}; closest two: {:.2e} \
             (dedup {:.0e}); mirrored under flips of views {}: {:?}",
            f.solutions,
            f.orbit(),
            f.paired_on,
            f.closest,
            solver_gen::monodromy::DEDUP_TOL,
            flip_names(flips.len()),
            f.mirrored
        );
        let c = certify_fibre(&form, p, points);
        let proven = c.isolated_among(&f.in_orbit);
        println!(
            "{name}: {} of {} solutions certified (Krawczyk), {} in pairwise disjoint boxes, {proven} \
             of them in the seed's orbit: the seed's component has at least {proven} regular \
             solutions here",
            c.certified, c.solutions, c.distinct
        );
        if best.is_none_or(|(b, _)| proven > b) {
            best = Some((proven, k));
        }
    }
    if let (Some(out), Some((_, k))) = (save_fibre, best) {
        let (p, points) = &fibres[k];
        let mut data = start_data_at(&form, &form.dropped_names(), state.seed, p, points, None);
        data.name = format!(
            "{}_M{}_class{}",
            job.row.prior.prior(),
            job.row.views,
            job.class
        );
        generate::save_start_data(&data, out)?;
        println!("{}: {} solutions written", out.display(), points.len());
    }
    Ok(())
}

/// The products of the depth flips in `audit`'s order: `2`, `3`, `2·3`, … (views 2, 3, …).
fn flip_names(flips: usize) -> String {
    (1..1usize << flips)
        .map(|mask| {
            (0..flips)
                .filter(|j| mask >> j & 1 == 1)
                .map(|j| (j + 2).to_string())
                .collect::<Vec<_>>()
                .join("·")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The saved state of a certified class to go on from: the run in flight ([`certify_path`]),
/// which must be of this run's slice and seed, else the end of an uncertified run
/// ([`continue_path`]) of the same slice and seed when `certify` allows more rounds than it
/// ran (otherwise the class starts afresh, and says so).
fn saved_certified(
    hooks: &Hooks,
    certify: &Certify,
    seed: u64,
) -> Result<Option<SavedCertify>, String> {
    if let Some(saved) = SavedCertify::load_for(&hooks.certify, &certify.on, seed)? {
        return Ok(Some(saved));
    }
    let path = &hooks.continued;
    Ok(saved::load::<SavedCertify>(path)?.filter(|s| {
        // A finished run's end: another slice or seed is a new run, not an error.
        let more = s.is_of(&certify.on, seed) && certify.rounds > s.state.rounds;
        if !more {
            eprintln!(
                "{}: the class ran {} rounds on {:?} with seed {}; starting afresh (the same \
                 slice and seed with --certify-rounds above {} continue it)",
                path.display(),
                s.state.rounds,
                s.on,
                s.state.monodromy.seed,
                s.state.rounds
            );
        }
        more
    }))
}

/// Totals of a finished first graph, kept while the second one runs.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct FirstGraph {
    count: usize,
    paths: usize,
    failed: usize,
    conflicts: usize,
}

/// The file of [`graph_path`]: the search's state after its last loop
/// ([`GraphState`], resumed by `Monodromy::from_state` as if it had not stopped), for a
/// second graph the first graph's totals, and the time spent on the class up to the save
/// (zero in files written before session 17).
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct SavedGraph {
    first: Option<FirstGraph>,
    state: GraphState,
    #[serde(default)]
    spent: Spent,
}

/// [`SavedGraph`] by reference, so that saving does not copy the state.
#[derive(serde::Serialize)]
struct SavedGraphRef<'a> {
    first: Option<FirstGraph>,
    state: &'a GraphState,
    spent: Spent,
}

fn save_graph(path: &Path, first: Option<FirstGraph>, state: &GraphState, spent: Spent) {
    let saved = SavedGraphRef {
        first,
        state,
        spent,
    };
    saved::save(path, &saved);
}

fn load_graph(path: &Path) -> Result<Option<SavedGraph>, String> {
    saved::load(path)
}

/// A hook that saves the state after each loop to `path`, with the time spent on the class:
/// `earlier` by the processes before this one, and this one's since `clock`.
fn graph_saver(
    path: &Path,
    first: Option<FirstGraph>,
    earlier: Spent,
    clock: Clock,
) -> LoopCheckpointHook {
    let path = path.to_path_buf();
    std::sync::Arc::new(move |state| save_graph(&path, first, state, earlier.plus_since(&clock)))
}

/// Where a class in flight reports: its checkpoint files and its progress hook.
struct Hooks {
    partial: PathBuf,
    graph: PathBuf,
    certify: PathBuf,
    continued: PathBuf,
    progress: ProgressHook,
}

/// A progress hook for `job`: the bar's message on a terminal, else a line on stderr at most
/// every [`PROGRESS_INTERVAL`] seconds.
fn progress_hook(job: &Job, bar: &ProgressBar) -> ProgressHook {
    let (bar, terminal) = (bar.clone(), std::io::stderr().is_terminal());
    let label = format!(
        "table {} {} M={} class {}",
        job.row.table,
        job.row.prior.prior(),
        job.row.views,
        job.class
    );
    let clock = std::time::Instant::now();
    let last = Mutex::new(f64::NEG_INFINITY);
    Arc::new(move |p: &Progress| {
        let now = clock.elapsed().as_secs_f64();
        if !terminal {
            let mut last = last.lock().unwrap_or_else(|e| e.into_inner());
            if now - *last < PROGRESS_INTERVAL {
                return;
            }
            *last = now;
        }
        let found = if p.witnesses {
            "trace test: witnesses"
        } else {
            "solutions"
        };
        let line = format!(
            "{label}: {} {found} at the base, {} at the node, {} paths ({} failed), {} loops, \
             {now:.0} s",
            p.at_base, p.at_node, p.paths, p.failed, p.loops
        );
        if terminal {
            bar.set_message(line);
        } else {
            eprintln!("{line}");
        }
    })
}

/// Monodromy of one class, certified by the trace test as `certify` says (docs/homotopy.md).
///
/// An uncertified run whose lost paths could hide solutions
/// ([`MonodromyResult::may_hide_solutions`](solver_gen::monodromy::MonodromyResult): two lost on
/// one edge, or one on every edge) gets a second graph: a fresh node and fresh edges (seed
/// [`counts::second_seed`]) from the solutions found at the base. Failed paths can hide
/// solutions that are ill-conditioned at one node (docs/tables/README.md: `11uv0` M = 2 lost 4
/// of 48 this way); the count is the larger fibre of either graph, and the second graph's
/// paths are added to the record. Until session 16 any failed path triggered it.
///
/// Without `certify`, the search saves two checkpoints. After each loop, its whole state
/// ([`graph_path`]): a class with one continues exactly where that loop ended (same graph,
/// same counters, nothing tracked twice), in the first graph or the second. And after every
/// batch that found new solutions, the solutions at the base ([`partial_path`]): a class with
/// only that one (killed during its first saturation) resumes from those solutions with the
/// same seed, so the same nodes, tracking its paths again. An interrupted class thus loses at
/// most one loop, not hours.
///
/// With `certify`, the run saves its whole state ([`certify_path`], [`CertifyState`]) after
/// each loop of the monodromy and of the trace test's witness search, and after each failed
/// round: a class with one goes on exactly as if it had not stopped (same seed and `--trace-on`
/// required), losing at most one loop and one pencil check.
fn solve(
    job: &Job,
    seed: u64,
    certify: Option<&Certify>,
    stagnation_loops: usize,
    hooks: Hooks,
) -> Result<Outcome, String> {
    let trace = certify.map(|c| &c.on);
    let prior = job.row.prior.prior();
    let form = Formulation::new(prior, job.row.views, job.row.param(), job.kept.clone())
        .map_err(|e| e.to_string())?;
    let name = format!("{}_M{}_class{}", prior, job.row.views, job.class);
    let clock = Clock::start();
    let saved = if trace.is_some() {
        None
    } else {
        load_graph(&hooks.graph)?
    };
    let saved_certify = match certify {
        Some(c) => saved_certified(&hooks, c, seed)?,
        None => None,
    };
    let earlier = saved
        .as_ref()
        .map(|s| s.spent)
        .or(saved_certify.as_ref().map(|s| s.spent))
        .unwrap_or_default();
    let opts = MonodromyOptions {
        seed,
        stagnation_loops,
        certify_rounds: certify.map_or(CERTIFY_ROUNDS, |c| c.rounds),
        progress: Some(hooks.progress.clone()),
        checkpoint: trace.is_none().then(|| {
            generate::checkpointer(&form, &form.dropped_names(), seed, &name, &hooks.partial)
        }),
        loop_checkpoint: trace
            .is_none()
            .then(|| graph_saver(&hooks.graph, None, earlier, clock)),
        certify_checkpoint: trace.map(|on| {
            saved::certify_saver(&hooks.certify, Some(&hooks.continued), on, earlier, clock)
        }),
        ..Default::default()
    };
    let second = |first: FirstGraph| MonodromyOptions {
        seed: counts::second_seed(seed),
        checkpoint: None,
        loop_checkpoint: trace
            .is_none()
            .then(|| graph_saver(&hooks.graph, Some(first), earlier, clock)),
        ..opts.clone()
    };
    if let Some(SavedGraph {
        first: Some(first),
        state,
        ..
    }) = &saved
    {
        eprintln!(
            "{name}: resuming the second graph after loop {} from {}",
            state.edges - 1,
            hooks.graph.display()
        );
        let more = generate::resume(&form, state, &second(*first))?;
        return Ok(outcome(
            &form,
            first,
            None,
            &more,
            stagnation_loops,
            earlier,
        ));
    }
    let (result, report) = if let (Some(s), Some(on)) = (&saved_certify, trace) {
        eprintln!(
            "{name}: resuming the certified run ({} failed rounds, {} solutions)",
            s.state.rounds,
            s.state.monodromy.solutions.len(),
        );
        let c = generate::resume_certified(&form, &s.state, on, &opts)?;
        (c.monodromy, Some(c.trace))
    } else if let Some(SavedGraph { state, .. }) = &saved {
        if state.seed != seed {
            return Err(format!(
                "{} is the state of seed {} and this class's seed is now {seed}: rerun with \
                 the --seed that wrote it, or remove it (and the .partial.ron) to start afresh",
                hooks.graph.display(),
                state.seed
            ));
        }
        eprintln!(
            "{name}: resuming after loop {} from {} ({} solutions)",
            state.edges - 1,
            hooks.graph.display(),
            state.solutions.len()
        );
        (generate::resume(&form, state, &opts)?, None)
    } else if trace.is_none() && hooks.partial.exists() {
        let saved = generate::load_start_data_of(&form, &hooks.partial)?;
        if saved.seed != seed {
            return Err(format!(
                "{} is a checkpoint of seed {} and this class's seed is now {seed}: rerun with \
                 the --seed that wrote it, or remove the file to start the class afresh",
                hooks.partial.display(),
                saved.seed
            ));
        }
        eprintln!(
            "{name}: resuming from {} ({} solutions)",
            hooks.partial.display(),
            saved.solution_count
        );
        let p0 = saved.start_parameters_c();
        (
            generate::extend(&form, &p0, &saved.solutions_c(), &opts)?,
            None,
        )
    } else {
        generate::solve(&form, &opts, trace)?
    };
    if let Some(t) = &report {
        eprintln!(
            "{name}: trace test on unknowns {:?}: residual {:.3e}, wide {:.3e} ({}), {} witnesses {}, separation \
             {:.3e}, {} pencil checks ({} pencil paths lost in the last run), {} stagnant slice loops, {} jumps, residuals of earlier rounds {:?}",
            t.coordinates,
            t.residual,
            t.wide_residual,
            if t.certifies() {
                "certified"
            } else {
                "not certified"
            },
            t.witnesses,
            t.tested_at(),
            t.separation,
            t.checks,
            t.lost,
            t.stagnant_loops,
            t.jumps,
            t.earlier_residuals
        );
    }
    let first = FirstGraph {
        count: result.count(),
        paths: result.paths_tracked,
        failed: result.failed_paths,
        conflicts: result.edge_conflicts,
    };
    if report.is_none() && result.may_hide_solutions() {
        let more = generate::extend(&form, &result.parameters, &result.solutions, &second(first))?;
        return Ok(outcome(
            &form,
            &first,
            Some(&result),
            &more,
            stagnation_loops,
            earlier,
        ));
    }
    Ok(Outcome {
        proven: Some(proven(&form, &result)),
        solutions: first.count as u64,
        certified: report.as_ref().is_some_and(|t| t.certifies()),
        trace_residual: report.as_ref().map(|t| t.residual),
        trace_residual_wide: report.as_ref().map(|t| t.wide_residual),
        trace_coordinates: report.map(|t| t.coordinates),
        paths_tracked: first.paths as u64,
        failed_paths: first.failed as u64,
        edge_conflicts: first.conflicts as u64,
        stagnation_loops,
        certify_rounds: certify.map(|c| c.rounds),
        earlier,
    })
}

/// The uncertified outcome of a first graph and a second one: the larger fibre, all paths;
/// the proven bound of the second graph's result, or of the first's (`first_result`, when it
/// is at hand: not after a resume) where that is larger.
fn outcome(
    form: &Formulation,
    first: &FirstGraph,
    first_result: Option<&MonodromyResult>,
    more: &MonodromyResult,
    stagnation_loops: usize,
    earlier: Spent,
) -> Outcome {
    let reported = match first_result {
        Some(r) if r.count() > more.count() => r,
        _ => more,
    };
    Outcome {
        proven: Some(proven(form, reported)),
        solutions: first.count.max(more.count()) as u64,
        certified: false,
        trace_residual: None,
        trace_residual_wide: None,
        trace_coordinates: None,
        paths_tracked: (first.paths + more.paths_tracked) as u64,
        failed_paths: (first.failed + more.failed_paths) as u64,
        edge_conflicts: (first.conflicts + more.edge_conflicts) as u64,
        stagnation_loops,
        certify_rounds: None,
        earlier,
    }
}

/// The Krawczyk lower bound of a search's count (docs/homotopy.md §Certified lower bounds):
/// the solutions of its larger fibre proven regular and pairwise distinct. It costs a few
/// milliseconds per solution, a small fraction of the monodromy that found them.
fn proven(form: &Formulation, result: &MonodromyResult) -> u64 {
    let (p, x) = if result.node_solutions.len() > result.solutions.len() {
        (&result.node_parameters, &result.node_solutions)
    } else {
        (&result.parameters, &result.solutions)
    };
    certify_fibre(form, p, x).distinct as u64
}

/// How a certifying run (`tables --counts --trace`) tests its classes.
pub struct Certify {
    /// Which existing results it keeps.
    pub finished: counts::Finished,
    /// The unknowns its trace tests slice and sum.
    pub on: TraceOn,
    /// Trace tests per class (`MonodromyOptions::certify_rounds`).
    pub rounds: usize,
}

/// Runs shard `shard` of the selected jobs into `out`: certified by the trace test as
/// `certify` says, plain counts when it is `None` (every existing result is kept).
pub fn run_counts(
    sel: &Selection,
    shard: Shard,
    out: &Path,
    seed: u64,
    certify: Option<&Certify>,
    stagnation_loops: usize,
) -> Result<(), String> {
    let jobs = jobs(sel)?;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} classes, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .map_err(|e| e.to_string())?,
    );
    let mut first = true;
    let finished = certify.map_or(counts::Finished::AnyResult, |c| c.finished);
    let ran = counts::run_shard_unless(
        &jobs,
        shard,
        out,
        seed,
        finished,
        |j, s| {
            let hooks = Hooks {
                partial: partial_path(j, out),
                graph: graph_path(j, out),
                certify: certify_path(j, out),
                continued: continue_path(j, out),
                progress: progress_hook(j, &bar),
            };
            solve(j, s, certify, stagnation_loops, hooks)
        },
        |done, total, job| {
            // The result is written: its checkpoints have served.
            let _ = std::fs::remove_file(partial_path(job, out));
            let _ = std::fs::remove_file(graph_path(job, out));
            let _ = std::fs::remove_file(certify_path(job, out));
            // An uncertified end keeps its last state for a run with more rounds.
            if counts::read_result(&job.path(out)).is_ok_and(|r| r.is_some_and(|r| r.certified)) {
                let _ = std::fs::remove_file(continue_path(job, out));
            }
            if first {
                bar.set_length(total as u64);
                first = false;
            }
            bar.set_position(done as u64);
            bar.set_message(format!(
                "(last: table {} {} M={} class {})",
                job.row.table,
                job.row.prior.prior(),
                job.row.views,
                job.class
            ));
        },
    )
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    eprintln!(
        "shard {}/{}: {ran} classes run now, {} in this shard, results in {}",
        shard.index,
        shard.count,
        shard.select(&jobs).count(),
        out.display()
    );
    Ok(())
}

/// The merged rows, with the class counts and balanced counts from the enumeration.
pub fn merge(dir: &Path) -> Result<Vec<counts::MergedRow>, String> {
    let mut cache = std::collections::HashMap::new();
    for row in counts::rows() {
        let prior = row.prior.prior();
        let key = (prior, row.views);
        if cache.contains_key(&key) {
            continue;
        }
        let value = match prior.sizes(row.views).map_err(|e| e.to_string())? {
            None => (0, 0),
            Some(_) => {
                let e = enumeration::enumerate(prior, row.views).map_err(|e| e.to_string())?;
                (e.classes.len(), e.balanced)
            }
        };
        cache.insert(key, value);
    }
    counts::merge(dir, |row| cache[&(row.prior.prior(), row.views)]).map_err(|e| e.to_string())
}
