//! `cargo xtask tables --counts` and `--merge`: certified solution counts of every minimal
//! class, sharded and resumable (solver_gen::counts), and the merged Tables 1, 4 and 5.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use solver_gen::counts::{self, Job, Outcome, Row, Shard};
use solver_gen::enumeration;
use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::MonodromyOptions;
use solver_gen::prior::Prior;
use std::io::IsTerminal;
use std::path::Path;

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

/// Monodromy of one class, certified by the trace test when `trace` (docs/homotopy.md).
///
/// An uncertified run that lost paths gets a second graph: a fresh node and fresh edges
/// (seed [`counts::second_seed`]) from the solutions found at the base. Failed paths can hide
/// solutions that are ill-conditioned at one node (docs/tables/README.md: `11uv0` M = 2 lost 4
/// of 48 this way); the count is the larger fibre of either graph, and the second graph's
/// paths are added to the record.
fn solve(job: &Job, seed: u64, trace: bool, stagnation_loops: usize) -> Result<Outcome, String> {
    let prior = job.row.prior.prior();
    let form = Formulation::new(prior, job.row.views, job.row.param(), job.kept.clone())
        .map_err(|e| e.to_string())?;
    let opts = MonodromyOptions {
        seed,
        stagnation_loops,
        ..Default::default()
    };
    let (result, report) = crate::generate::solve(&form, &opts, trace)?;
    let (mut solutions, mut paths, mut failed, mut conflicts) = (
        result.count(),
        result.paths_tracked,
        result.failed_paths,
        result.edge_conflicts,
    );
    if report.is_none() && result.failed_paths > 0 {
        let second = MonodromyOptions {
            seed: counts::second_seed(seed),
            ..opts
        };
        let more = crate::generate::extend(&form, &result.parameters, &result.solutions, &second)?;
        solutions = solutions.max(more.count());
        paths += more.paths_tracked;
        failed += more.failed_paths;
        conflicts += more.edge_conflicts;
    }
    Ok(Outcome {
        solutions: solutions as u64,
        certified: report.as_ref().is_some_and(|t| t.certifies()),
        trace_residual: report.map(|t| t.residual),
        paths_tracked: paths as u64,
        failed_paths: failed as u64,
        edge_conflicts: conflicts as u64,
        stagnation_loops,
    })
}

/// Runs shard `shard` of the selected jobs into `out`.
pub fn run_counts(
    sel: &Selection,
    shard: Shard,
    out: &Path,
    seed: u64,
    trace: bool,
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
    let ran = counts::run_shard(
        &jobs,
        shard,
        out,
        seed,
        |j, s| solve(j, s, trace, stagnation_loops),
        |done, total, job| {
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
