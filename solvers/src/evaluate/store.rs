//! Resumable, sharded evaluation runs (docs/evaluation.md §Long runs).
//!
//! A run of 1000 scenes per noise level with the depth solvers takes hours (a full fguv0 solve
//! is ~10–20 s), so its work is kept in a directory, one result file per *unit* — one solver on
//! one scene, at every noise level of the run — written atomically when the unit is done:
//!
//! ```text
//! DIR/run.json                          the run's options (layout, intrinsics, seed, σ list)
//! DIR/scenes/<solver>/scene_00042.csv   the rows of one unit, in the format of evaluation.csv
//! ```
//!
//! A rerun computes only the units without a file, so an interrupted run loses at most the
//! units in flight; shards (`index/count`: scenes `j ≡ index mod count`) are separate
//! processes writing disjoint files; and since scene `j` is the same in every run of a seed
//! (module [`super`]), a run extended to more scenes or more solvers keeps what it has. The
//! rows are those of [`super::evaluate`] bit for bit except the `seconds` column.

use super::{check, configs, ordered, parse_csv, unit_rows, Intrinsics, Options, Row};
use crate::error::Error;
use crate::ransac::MinimalSolver;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The file of a run's options.
pub const MANIFEST: &str = "run.json";

/// What every unit of a run shares; the scene count and the solvers may grow between reruns.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    layout: String,
    /// `[f, g, u, v, s]` of the common camera, `None` for matched intrinsics.
    common_intrinsics: Option<[f64; 5]>,
    seed: u64,
    sigmas: Vec<f64>,
}

impl Manifest {
    fn of(opts: &Options) -> Self {
        Manifest {
            layout: super::layout_name(opts.layout).to_string(),
            common_intrinsics: match opts.intrinsics {
                Intrinsics::Matched => None,
                Intrinsics::Common(k) => Some([k.f, k.g, k.u, k.v, k.s]),
            },
            seed: opts.seed,
            sigmas: opts.sigmas.clone(),
        }
    }
}

/// What [`evaluate_in`] did.
#[derive(Debug)]
pub struct Outcome {
    /// Units computed by this call, and units of its shard found done.
    pub computed: usize,
    pub reused: usize,
    /// Units of the whole run (all shards) still without a result file.
    pub missing: usize,
    /// All rows of the run, ordered as by [`super::evaluate`], once no unit is missing.
    pub rows: Option<Vec<Row>>,
}

/// The result file of `solver` on scene `index`.
pub fn unit_path(dir: &Path, solver: &str, index: usize) -> PathBuf {
    dir.join("scenes")
        .join(solver)
        .join(format!("scene_{index:05}.csv"))
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes the manifest of `opts` into `dir`, or checks that the one there is the same: units
/// of other options must not mix into one report.
fn claim(dir: &Path, opts: &Options) -> Result<(), Error> {
    let path = dir.join(MANIFEST);
    let ours = Manifest::of(opts);
    match std::fs::read_to_string(&path) {
        Ok(text) => {
            let theirs: Manifest = serde_json::from_str(&text).map_err(|e| {
                Error::Evaluation(format!("{}: not a run manifest ({e})", path.display()))
            })?;
            if theirs != ours {
                return Err(Error::Options(format!(
                    "{} holds a run with other options ({}); use another --out or remove it",
                    dir.display(),
                    serde_json::to_string(&theirs).expect("a manifest serialises")
                )));
            }
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            std::fs::create_dir_all(dir).map_err(io_error(dir))?;
            let text = serde_json::to_string_pretty(&ours).expect("a manifest serialises");
            crate::atomic::write(&path, &text)
        }
        Err(e) => Err(io_error(&path)(e)),
    }
}

/// The rows of a unit's result file, `None` if it has none yet; a file that is not the
/// unit's rows at the run's noise levels is an error naming it.
fn load(dir: &Path, solver: &str, index: usize, opts: &Options) -> Result<Option<Vec<Row>>, Error> {
    let path = unit_path(dir, solver, index);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_error(&path)(e)),
    };
    let corrupt = |why: String| {
        Error::Evaluation(format!(
            "{}: {why}; delete it to recompute the unit",
            path.display()
        ))
    };
    let rows = parse_csv(&text).map_err(corrupt)?;
    let sigmas: Vec<f64> = rows.iter().map(|r| r.sigma).collect();
    if sigmas != opts.sigmas
        || rows
            .iter()
            .any(|r| r.solver != solver || r.scene != index || r.layout != opts.layout)
    {
        return Err(corrupt(format!(
            "not the rows of {solver} on scene {index} at σ = {:?}",
            opts.sigmas
        )));
    }
    Ok(Some(rows))
}

/// [`super::evaluate`] in `dir` (module doc): computes the units of shard `index/count` that have no
/// result file (in parallel, each written atomically as soon as it is done; `on_unit` is called
/// after each with the units done so far and the shard's total), then assembles all rows if no
/// unit of the run is missing.
pub fn evaluate_in(
    solvers: &[&dyn MinimalSolver],
    opts: &Options,
    dir: &Path,
    (index, count): (usize, usize),
    on_unit: &(dyn Fn(usize, usize) + Sync),
) -> Result<Outcome, Error> {
    check(solvers, opts)?;
    if count == 0 || index >= count {
        return Err(Error::Options(format!(
            "shard {index}/{count}: need index < count"
        )));
    }
    let configs = configs(solvers, opts)?;
    claim(dir, opts)?;
    let shard: Vec<(usize, usize)> = (index..opts.scenes)
        .step_by(count)
        .flat_map(|j| (0..solvers.len()).map(move |s| (s, j)))
        .collect();
    let mut todo = Vec::new();
    for &(s, j) in &shard {
        if load(dir, solvers[s].name(), j, opts)?.is_none() {
            todo.push((s, j));
        }
    }
    let done = AtomicUsize::new(shard.len() - todo.len());
    todo.par_iter().try_for_each(|&(s, j)| {
        let rows = unit_rows(solvers[s], &configs[s], opts, j)?;
        let path = unit_path(dir, solvers[s].name(), j);
        let parent = path.parent().expect("a unit file has a directory");
        std::fs::create_dir_all(parent).map_err(io_error(parent))?;
        crate::atomic::write(&path, &super::csv(&rows))?;
        on_unit(done.fetch_add(1, Ordering::SeqCst) + 1, shard.len());
        Ok::<(), Error>(())
    })?;
    let mut rows = Vec::new();
    let mut missing = 0;
    for j in 0..opts.scenes {
        for solver in solvers {
            match load(dir, solver.name(), j, opts)? {
                Some(unit) => rows.extend(unit),
                None => missing += 1,
            }
        }
    }
    Ok(Outcome {
        computed: todo.len(),
        reused: shard.len() - todo.len(),
        missing,
        rows: (missing == 0).then(|| ordered(rows, solvers, opts)),
    })
}
