//! Solution counts of every minimal class, sharded and resumable (Tables 1, 4, 5; SM Table 6).
//!
//! The unit of work is one *job*: one minimal class of one table row. Each finished job is one
//! JSON file, `DIR/table<T>/<prior>_M<M>/class_<index>.json`, written atomically (temporary file,
//! then rename), so a rerun skips finished classes and an interrupted run loses at most the
//! classes in flight. Shards `i/n` take the jobs whose global index is `i mod n`: they are
//! independent and, since each job's seed is derived from its identity alone, deterministic.

use crate::formulation::Parametrization;
use crate::prior::{Prior, Skew};
use crate::tables::{
    published as published_rows, published_class_counts, Published as PublishedRow,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Version of the per-class result files.
pub const RESULT_VERSION: u32 = 1;

/// Consecutive loops without a new solution before a class's count is taken (the default of
/// `cargo xtask tables --counts`). Two-view monodromy groups are imprimitive and many loops act
/// trivially on their blocks: with `monodromy::STAGNATION_LOOPS` = 2, 2 of 26 `f1u00` M = 2
/// classes stopped at 6 and 12 of 18; with 6 all reached 18 (docs/tables/README.md). A large
/// class pays about `2 · count` paths per extra loop.
pub const COUNTS_STAGNATION_LOOPS: usize = 6;

/// One row of Table 1 (ω, the priors of Table 4), Table 4 (K) or Table 5 (ω, known skew).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Row {
    pub table: u8,
    pub prior: PriorKey,
    pub views: usize,
}

/// A prior as a sortable key (its name).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PriorKey([u8; 5]);

impl PriorKey {
    pub fn new(prior: Prior) -> Self {
        let s = prior.to_string();
        let mut b = [0u8; 5];
        b.copy_from_slice(s.as_bytes());
        PriorKey(b)
    }
    pub fn prior(&self) -> Prior {
        std::str::from_utf8(&self.0)
            .expect("prior names are ASCII")
            .parse()
            .expect("a key is made from a valid prior")
    }
    /// The name, safe in file names (`*` becomes `-star`).
    pub fn file_name(&self) -> String {
        self.prior().to_string().replace('*', "-star")
    }
}

impl Row {
    /// The parametrization the row's counts refer to.
    pub fn param(&self) -> Parametrization {
        if self.table == 4 {
            Parametrization::K
        } else {
            Parametrization::Omega
        }
    }
    /// The directory of the row's per-class files under `root`.
    pub fn dir(&self, root: &Path) -> PathBuf {
        root.join(format!("table{}", self.table)).join(format!(
            "{}_M{}",
            self.prior.file_name(),
            self.views
        ))
    }
}

/// All 180 rows in the SM's order: Table 1 (80), Table 4 (80), Table 5 (20).
pub fn rows() -> Vec<Row> {
    let published = published_rows().expect("the embedded tables parse (tested)");
    let (t4, t5): (Vec<_>, Vec<_>) = published.iter().partition(|r| r.table == 4);
    let mk = |table, r: &PublishedRow| Row {
        table,
        prior: PriorKey::new(r.prior),
        views: r.views,
    };
    t4.iter()
        .map(|r| mk(1, r))
        .chain(t4.iter().map(|r| mk(4, r)))
        .chain(t5.iter().map(|r| mk(5, r)))
        .collect()
}

/// One minimal class of one row.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub row: Row,
    /// Class index within the row (the enumeration's deterministic order).
    pub class: usize,
    /// Kept equations of the class's canonical representative.
    pub kept: Vec<usize>,
    /// Number of square subsystems in the class.
    pub orbit_size: usize,
    /// Number of minimal classes of the row.
    pub classes_in_row: usize,
}

impl Job {
    /// The job's seed: a function of `base` and of the job's identity only.
    pub fn seed(&self, base: u64) -> u64 {
        let mut h = base ^ 0x9E37_79B9_7F4A_7C15;
        for b in self
            .row
            .prior
            .0
            .iter()
            .copied()
            .chain([self.row.table, self.row.views as u8])
        {
            h = splitmix(h ^ u64::from(b));
        }
        splitmix(h ^ self.class as u64)
    }
    /// Where the job's result lives under `root`.
    pub fn path(&self, root: &Path) -> PathBuf {
        self.row
            .dir(root)
            .join(format!("class_{:05}.json", self.class))
    }
}

/// The seed of a job's second monodromy graph (see `xtask::counts`): a function of its seed.
pub fn second_seed(seed: u64) -> u64 {
    splitmix(seed ^ 0x5EC0_4D5E_ED00_0002)
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What the certified monodromy of one class produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub solutions: u64,
    /// The trace test certified the solution set complete (false: not run, or failed).
    pub certified: bool,
    /// Residual of the trace test, `None` when it did not run.
    pub trace_residual: Option<f64>,
    /// Its residual at the wide step (`trace_test::WIDE_TRACE_STEP`), `None` when it did not
    /// run.
    pub trace_residual_wide: Option<f64>,
    /// The unknowns the trace test sliced and summed (`TraceReport::coordinates`), `None`
    /// when it did not run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace_coordinates: Option<Vec<usize>>,
    pub paths_tracked: u64,
    /// Paths that did not end in a regular solution.
    pub failed_paths: u64,
    /// The monodromy's stopping rule: consecutive new loops without a new solution.
    pub stagnation_loops: usize,
    /// The certification rounds allowed (`MonodromyOptions::certify_rounds`), `None` when
    /// the trace test did not run.
    pub certify_rounds: Option<usize>,
    /// Path jumps onto known solutions detected (`MonodromyResult::edge_conflicts`).
    pub edge_conflicts: u64,
    /// Solutions of the reported fibre proven regular and pairwise distinct by the Krawczyk
    /// test (`solver_gen::certify`): a proven lower bound of the count.
    pub proven: Option<u64>,
    /// Time earlier processes spent on this class, when it resumed from their saved state;
    /// the result records it plus this process's time.
    pub earlier: Spent,
}

/// Wall-clock and CPU seconds spent on a class.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spent {
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
}

impl Spent {
    /// `self` plus the time since `clock`, read now.
    pub fn plus_since(self, clock: &Clock) -> Spent {
        Spent {
            wall_seconds: self.wall_seconds + clock.wall.elapsed().as_secs_f64(),
            cpu_seconds: self.cpu_seconds + cpu_seconds() - clock.cpu,
        }
    }
}

/// When a class started in this process: wall clock and process CPU time.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    wall: std::time::Instant,
    cpu: f64,
}

impl Clock {
    pub fn start() -> Self {
        Clock {
            wall: std::time::Instant::now(),
            cpu: cpu_seconds(),
        }
    }
}

/// The file written for one finished job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClassResult {
    pub version: u32,
    pub generator_version: String,
    pub table: u8,
    pub param: String,
    pub prior: String,
    pub views: usize,
    pub class: usize,
    pub classes_in_row: usize,
    pub kept: Vec<usize>,
    pub orbit_size: usize,
    pub seed: u64,
    pub solutions: u64,
    pub certified: bool,
    pub trace_residual: Option<f64>,
    /// The trace residual at the wide step (`trace_test::WIDE_TRACE_STEP`); `None` when the
    /// test did not run, and in files written before session 28, whose certificates rest on
    /// `trace_residual` alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace_residual_wide: Option<f64>,
    /// The unknowns the trace test sliced and summed (0-based, `TraceReport::coordinates`);
    /// `None` when it did not run, and in files written before session 29, whose tests used
    /// the unknown intrinsics (`trace_test::Slice::of`, plus a depth of view 1 where they did
    /// not separate the fibre).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trace_coordinates: Option<Vec<usize>>,
    pub paths_tracked: u64,
    /// The stopping rule of an uncertified count (`None` in files written before it was
    /// recorded, which used `monodromy::STAGNATION_LOOPS` = 2).
    #[serde(default)]
    pub stagnation_loops: Option<usize>,
    /// The certification rounds the trace test was allowed (`MonodromyOptions::certify_rounds`);
    /// `None` when it did not run, and in files written before session 32, which had
    /// `trace_test::CERTIFY_ROUNDS` = 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certify_rounds: Option<usize>,
    /// Paths that did not end in a regular solution (`None` in files written before it was
    /// recorded).
    #[serde(default)]
    pub failed_paths: Option<u64>,
    /// Path jumps onto known solutions detected, `monodromy::EdgeMaps` (`None` in files written before it was
    /// recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge_conflicts: Option<u64>,
    /// A proven lower bound of the count: the solutions of the reported fibre that the
    /// Krawczyk test proves regular and pairwise distinct (docs/homotopy.md §Certified lower
    /// bounds; `None` in files written before session 21).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proven: Option<u64>,
    /// Time spent on the class, summed over every process that worked on it when it resumed
    /// from a loop state (time before a resume from a `.partial.ron` checkpoint is not known).
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
}

/// Why a counts run or merge failed.
#[derive(Debug, thiserror::Error)]
pub enum CountsError {
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("malformed result file {path}: {message}")]
    Malformed { path: String, message: String },
    #[error("class {class} of {prior} M = {views}: {message}")]
    Solve {
        prior: String,
        views: usize,
        class: usize,
        message: String,
    },
    #[error("invalid shard `{0}`: write i/n with 0 ≤ i < n, e.g. 0/4")]
    Shard(String),
}

/// A shard `i/n`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = CountsError;
    fn from_str(s: &str) -> Result<Self, CountsError> {
        let bad = || CountsError::Shard(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };
    /// The jobs of this shard: every `count`-th job starting at `index`.
    pub fn select<'a>(&self, jobs: &'a [Job]) -> impl Iterator<Item = &'a Job> {
        jobs.iter().skip(self.index).step_by(self.count)
    }
}

/// Reads a finished job's result, `None` if it is not there yet.
pub fn read_result(path: &Path) -> Result<Option<ClassResult>, CountsError> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(CountsError::Read {
                path: path.display().to_string(),
                source,
            })
        }
    };
    let r: ClassResult = serde_json::from_str(&text).map_err(|e| CountsError::Malformed {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    if r.version != RESULT_VERSION {
        return Err(CountsError::Malformed {
            path: path.display().to_string(),
            message: format!("version {} (this build writes {RESULT_VERSION})", r.version),
        });
    }
    Ok(Some(r))
}

fn write_atomically(path: &Path, text: &str) -> Result<(), CountsError> {
    let err = |source| CountsError::Write {
        path: path.display().to_string(),
        source,
    };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    solvers::atomic::write_io(path, text).map_err(err)
}

/// CPU seconds used by this process so far (all threads).
fn cpu_seconds() -> f64 {
    // SAFETY: getrusage only writes into the zeroed struct we pass.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

/// Which existing result files a run leaves alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Finished {
    /// Every class with a result file (a count run).
    AnyResult,
    /// The classes whose result went through the trace test, passed or not (a certifying
    /// run redoes the stagnation-only counts and keeps the rest).
    TraceTested,
    /// The classes whose count is certified (a certifying run that also retries the failed
    /// trace tests, after a change to the test or with more effort).
    Certified,
}

impl Finished {
    fn covers(self, result: &ClassResult) -> bool {
        match self {
            Finished::AnyResult => true,
            Finished::TraceTested => result.trace_residual.is_some(),
            Finished::Certified => result.certified,
        }
    }
}

/// Runs the unfinished jobs of `shard` one after the other (each job parallelises inside),
/// writing one result file per job under `root`. `solve(job, seed)` runs the monodromy (certified or not);
/// `progress(done, total)` is called after each job. Returns the number of jobs run now.
pub fn run_shard<F, P>(
    jobs: &[Job],
    shard: Shard,
    root: &Path,
    base_seed: u64,
    solve: F,
    progress: P,
) -> Result<usize, CountsError>
where
    F: Fn(&Job, u64) -> Result<Outcome, String>,
    P: FnMut(usize, usize, &Job),
{
    run_shard_unless(
        jobs,
        shard,
        root,
        base_seed,
        Finished::AnyResult,
        solve,
        progress,
    )
}

/// [`run_shard`], skipping only the classes whose result is `finished`.
pub fn run_shard_unless<F, P>(
    jobs: &[Job],
    shard: Shard,
    root: &Path,
    base_seed: u64,
    finished: Finished,
    solve: F,
    mut progress: P,
) -> Result<usize, CountsError>
where
    F: Fn(&Job, u64) -> Result<Outcome, String>,
    P: FnMut(usize, usize, &Job),
{
    let mine: Vec<&Job> = shard.select(jobs).collect();
    let mut todo = Vec::new();
    for job in &mine {
        if !read_result(&job.path(root))?.is_some_and(|r| finished.covers(&r)) {
            todo.push(*job);
        }
    }
    let total = todo.len();
    for (done, job) in todo.into_iter().enumerate() {
        let seed = job.seed(base_seed);
        let clock = Clock::start();
        let outcome = solve(job, seed).map_err(|message| CountsError::Solve {
            prior: job.row.prior.prior().to_string(),
            views: job.row.views,
            class: job.class,
            message,
        })?;
        let spent = outcome.earlier.plus_since(&clock);
        let result = ClassResult {
            version: RESULT_VERSION,
            generator_version: env!("CARGO_PKG_VERSION").to_string(),
            table: job.row.table,
            param: job.row.param().to_string(),
            prior: job.row.prior.prior().to_string(),
            views: job.row.views,
            class: job.class,
            classes_in_row: job.classes_in_row,
            kept: job.kept.clone(),
            orbit_size: job.orbit_size,
            seed,
            solutions: outcome.solutions,
            certified: outcome.certified,
            trace_residual: outcome.trace_residual,
            trace_residual_wide: outcome.trace_residual_wide,
            trace_coordinates: outcome.trace_coordinates.clone(),
            paths_tracked: outcome.paths_tracked,
            stagnation_loops: Some(outcome.stagnation_loops),
            certify_rounds: outcome.certify_rounds,
            failed_paths: Some(outcome.failed_paths),
            edge_conflicts: Some(outcome.edge_conflicts),
            proven: outcome.proven,
            wall_seconds: spent.wall_seconds,
            cpu_seconds: spent.cpu_seconds,
        };
        let text = serde_json::to_string_pretty(&result).expect("results serialise");
        write_atomically(&job.path(root), &(text + "\n"))?;
        progress(done + 1, total, job);
    }
    Ok(total)
}

/// One merged row beside its published values.
#[derive(Clone, Debug, PartialEq)]
pub struct MergedRow {
    pub row: Row,
    pub points: Option<usize>,
    pub l: usize,
    /// Minimum and maximum count over the classes with a result; `None` if none has one, or ∞.
    pub min: Option<u64>,
    pub max: Option<u64>,
    pub balanced: u64,
    pub classes: usize,
    pub classes_done: usize,
    pub published_min: Published,
    pub published_max: Published,
    pub agree: Agreement,
}

/// A published value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Published {
    Count(u64),
    /// Marked with `*` in the SM.
    Approximate(u64),
    Infinite,
    /// Not published (Table 1 except the values of SM Table 6 and §9).
    Unknown,
}

/// Whether our row agrees with the published one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Agreement {
    /// Every class done and min/max equal the published values.
    Yes,
    /// Every class done and a certified count differs (explained in `docs/tables/`).
    No,
    /// The published value is approximate; ours is certified.
    Approximate,
    /// Nothing published: the value is ours.
    Ours,
    /// No minimal problem (∞), nothing to count; agrees with the published ∞.
    Infinite,
    /// Not every class is done yet.
    Pending,
    /// Every class has a count but not every count is certified: `Yes`, `No` or `Ours` on
    /// uncertified counts (monodromy stagnation only).
    Uncertified(UncertifiedAgreement),
}

/// The comparison of a row whose counts are not all certified.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UncertifiedAgreement {
    Yes,
    No,
    Ours,
}

impl Agreement {
    fn uncertified_if(self, uncertified: bool) -> Agreement {
        match (uncertified, self) {
            (true, Agreement::Yes) => Agreement::Uncertified(UncertifiedAgreement::Yes),
            (true, Agreement::No) => Agreement::Uncertified(UncertifiedAgreement::No),
            (true, Agreement::Ours | Agreement::Approximate) => {
                Agreement::Uncertified(UncertifiedAgreement::Ours)
            }
            (_, a) => a,
        }
    }
}

impl std::fmt::Display for Agreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Agreement::Yes => "yes",
            Agreement::No => "no",
            Agreement::Approximate => "approximate",
            Agreement::Ours => "ours",
            Agreement::Infinite => "inf",
            Agreement::Pending => "pending",
            Agreement::Uncertified(UncertifiedAgreement::Yes) => "yes-uncertified",
            Agreement::Uncertified(UncertifiedAgreement::No) => "no-uncertified",
            Agreement::Uncertified(UncertifiedAgreement::Ours) => "ours-uncertified",
        })
    }
}

impl std::fmt::Display for Published {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Published::Count(c) => write!(f, "{c}"),
            Published::Approximate(c) => write!(f, "{c}*"),
            Published::Infinite => f.write_str("inf"),
            Published::Unknown => Ok(()),
        }
    }
}

/// The published (min, max) of a row. Table 1 is known only through SM Table 6 (fguv0, fgu00,
/// fg000) and SM §9 (11000, M = 3: 640).
fn published(row: &Row) -> (Published, Published) {
    let prior = row.prior.prior();
    let all = published_rows().expect("the embedded tables parse (tested)");
    let pick = |table: u8| {
        all.iter()
            .find(|r| r.table == table && r.prior == prior && r.views == row.views)
    };
    let value = |v: Option<u64>, approx: bool| match (v, approx) {
        (Some(c), false) => Published::Count(c),
        (Some(c), true) => Published::Approximate(c),
        (None, _) => Published::Infinite,
    };
    match row.table {
        4 => match pick(4) {
            Some(r) => (value(r.min, r.approximate), value(r.max, r.approximate)),
            None => (Published::Unknown, Published::Unknown),
        },
        5 => match pick(5) {
            // Table 5 publishes the minimum only.
            Some(r) => (
                value(r.min, false),
                if r.min.is_none() {
                    Published::Infinite
                } else {
                    Published::Unknown
                },
            ),
            None => (Published::Unknown, Published::Unknown),
        },
        _ => {
            if let Some((_, _, counts)) = published_class_counts()
                .expect("the embedded table 6 parses (tested)")
                .into_iter()
                .find(|(p, m, _)| *p == prior && *m == row.views)
            {
                let (lo, hi) = (counts.iter().min().copied(), counts.iter().max().copied());
                return (value(lo, false), value(hi, false));
            }
            if prior.to_string() == "11000" && row.views == 3 {
                return (Published::Count(640), Published::Count(640));
            }
            match prior.sizes(row.views) {
                Ok(None) => (Published::Infinite, Published::Infinite),
                _ => (Published::Unknown, Published::Unknown),
            }
        }
    }
}

/// Reads every result file under `root` (a missing directory is an empty run).
pub fn read_all(root: &Path) -> Result<Vec<ClassResult>, CountsError> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = match std::fs::read_dir(&dir) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(source) => {
                return Err(CountsError::Read {
                    path: dir.display().to_string(),
                    source,
                })
            }
        };
        for entry in entries {
            let path = entry
                .map_err(|source| CountsError::Read {
                    path: dir.display().to_string(),
                    source,
                })?
                .path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "json") {
                out.extend(read_result(&path)?);
            }
        }
    }
    out.sort_by(|a, b| {
        (a.table, &a.prior, a.views, a.class).cmp(&(b.table, &b.prior, b.views, b.class))
    });
    Ok(out)
}

/// Assembles every row from the result files, beside the published values. `classes_of(row)`
/// gives the row's number of minimal classes and of balanced subsystems (from the enumeration).
pub fn merge<C>(root: &Path, classes_of: C) -> Result<Vec<MergedRow>, CountsError>
where
    C: Fn(&Row) -> (usize, u64),
{
    let results = read_all(root)?;
    let through_table1 = SignCertificates::of(&results);
    let mut by_row: BTreeMap<(u8, String, usize), Vec<ClassResult>> = BTreeMap::new();
    for r in results {
        by_row
            .entry((r.table, r.prior.clone(), r.views))
            .or_default()
            .push(r);
    }
    Ok(rows()
        .into_iter()
        .map(|row| {
            let prior = row.prior.prior();
            let key = (row.table, prior.to_string(), row.views);
            // Every result gives a count; only certified ones count as done, and a row with an
            // uncertified count says so in `agree`. With consistent data the classes share
            // their solutions, so one certified class certifies the row's count (and classes
            // that disagree with it refute the row).
            let all: &[ClassResult] = by_row.get(&key).map(Vec::as_slice).unwrap_or(&[]);
            let certified = all
                .iter()
                .filter(|r| {
                    r.certified
                        || (row.table == 4
                            && through_table1.certifies(r, prior.focal_sign_symmetries()))
                })
                .count();
            let (classes, balanced) = classes_of(&row);
            let (published_min, published_max) = published(&row);
            let sizes = prior.sizes(row.views).ok().flatten();
            let min = all.iter().map(|r| r.solutions).min();
            let max = all.iter().map(|r| r.solutions).max();
            // With consistent data every class has the same solutions (Prior::consistent_data),
            // so one class stands for the row, and classes that disagree refute a count.
            let shared = prior.consistent_data(row.views).ok().flatten() == Some(true);
            let counted = if shared && !all.is_empty() {
                classes
            } else {
                all.len()
            };
            let agree = if shared && min != max {
                Agreement::No
            } else {
                agreement(
                    sizes.is_none(),
                    counted,
                    classes,
                    (min, max),
                    (published_min, published_max),
                )
            }
            .uncertified_if(if shared {
                certified == 0
            } else {
                certified < all.len()
            });
            MergedRow {
                row,
                points: sizes.map(|s| s.points),
                l: prior.l(),
                min,
                max,
                balanced,
                classes,
                classes_done: certified,
                published_min,
                published_max,
                agree,
            }
        })
        .collect())
}

/// The certified Table 1 (ω) counts, by prior, views and kept equations, as certificates of
/// the Table 4 (K) counts of the same relaxations (docs/tables/README.md §Table 4 through
/// Table 1). The K system is the ω system composed with `ω = K⁻ᵀK⁻¹`, and `ω` fixes the
/// upper-triangular `K⁻¹` up to the `2^s` focal sign flips (`Prior::focal_sign_symmetries`);
/// a regular K solution maps to a regular ω solution (the K Jacobian is the ω Jacobian times
/// that of the map, so both factors are invertible). So a K relaxation has at most `2^s · c`
/// regular solutions when its ω twin has exactly `c`. A K
/// result with `2^s · c` solutions that the Krawczyk test proves regular and pairwise
/// distinct (`proven`) has therefore found them all.
struct SignCertificates(BTreeMap<(String, usize, Vec<usize>), u64>);

impl SignCertificates {
    fn of(results: &[ClassResult]) -> Self {
        SignCertificates(
            results
                .iter()
                .filter(|r| r.table == 1 && r.certified)
                .map(|r| ((r.prior.clone(), r.views, r.kept.clone()), r.solutions))
                .collect(),
        )
    }

    /// Whether `r`, a Table 4 result of a prior with `signs` focal sign symmetries, is
    /// certified by its Table 1 twin.
    fn certifies(&self, r: &ClassResult, signs: u32) -> bool {
        r.proven == Some(r.solutions)
            && self
                .0
                .get(&(r.prior.clone(), r.views, r.kept.clone()))
                .is_some_and(|&omega| omega << signs == r.solutions)
    }
}

fn agreement(
    infinite: bool,
    done: usize,
    classes: usize,
    ours: (Option<u64>, Option<u64>),
    published: (Published, Published),
) -> Agreement {
    if infinite {
        return Agreement::Infinite;
    }
    if done < classes {
        return Agreement::Pending;
    }
    let check = |o: Option<u64>, p: Published| match p {
        Published::Count(c) => Some(o == Some(c)),
        Published::Infinite => Some(false),
        Published::Approximate(_) | Published::Unknown => None,
    };
    let checks = [check(ours.0, published.0), check(ours.1, published.1)];
    if checks.contains(&Some(false)) {
        Agreement::No
    } else if checks.contains(&Some(true)) {
        Agreement::Yes
    } else if matches!(published.0, Published::Approximate(_)) {
        Agreement::Approximate
    } else {
        Agreement::Ours
    }
}

/// The CSV header of the merged tables (issue 5).
pub const CSV_HEADER: &str =
    "table,param,prior,M,N,L,min,max,balanced,classes,classes_done,published_min,published_max,agree";

fn opt(v: Option<impl std::fmt::Display>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

impl MergedRow {
    /// The row's fields in [`CSV_HEADER`] order; ∞ rows print `inf` for min and max.
    pub fn fields(&self) -> Vec<String> {
        let inf = self.points.is_none();
        let count = |v: Option<u64>| if inf { "inf".to_string() } else { opt(v) };
        vec![
            self.row.table.to_string(),
            self.row.param().to_string(),
            self.row.prior.prior().to_string(),
            self.row.views.to_string(),
            opt(self.points),
            self.l.to_string(),
            count(self.min),
            count(self.max),
            self.balanced.to_string(),
            self.classes.to_string(),
            self.classes_done.to_string(),
            self.published_min.to_string(),
            self.published_max.to_string(),
            self.agree.to_string(),
        ]
    }
}

/// The merged rows as CSV.
pub fn to_csv(rows: &[MergedRow]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        out.push_str(&r.fields().join(","));
        out.push('\n');
    }
    out
}

/// The merged rows as a markdown table, then the sign relation of Table 1 to Table 4
/// ([`sign_checks`]).
pub fn to_markdown(rows: &[MergedRow]) -> String {
    let cols: Vec<&str> = CSV_HEADER.split(',').collect();
    let mut out = format!("| {} |\n|{}\n", cols.join(" | "), "---|".repeat(cols.len()));
    for r in rows {
        out.push_str(&format!("| {} |\n", r.fields().join(" | ")));
    }
    let checks: Vec<SignCheck> = sign_checks(rows)
        .into_iter()
        .filter(|c| c.verdict != SignVerdict::Pending)
        .collect();
    if !checks.is_empty() {
        out.push_str(
            "\nTable 1 (ω) against Table 4 (K): K count = 2^s · ω count, s = unknown focal lengths\n\n\
             | prior | M | 2^s | Table 1 ours | × 2^s | Table 4 ours | Table 4 published | holds |\n\
             |---|---|---|---|---|---|---|---|\n",
        );
        for c in &checks {
            let range = |(lo, hi): (Option<u64>, Option<u64>)| match (lo, hi) {
                (Some(a), Some(b)) if a == b => a.to_string(),
                (Some(a), Some(b)) => format!("{a}–{b}"),
                _ => String::new(),
            };
            let factor = 1u64 << c.signs;
            out.push_str(&format!(
                "| {} | {} | {factor} | {} | {} | {} | {}{} | {} |\n",
                c.prior.prior(),
                c.views,
                range(c.omega),
                range((c.omega.0.map(|v| v * factor), c.omega.1.map(|v| v * factor))),
                range(c.k),
                c.published.0,
                if c.published.1 == c.published.0 {
                    String::new()
                } else {
                    format!("–{}", c.published.1)
                },
                c.verdict
            ));
        }
    }
    out
}

/// Table 1 (ω) against Table 4 (K) for one prior and number of views: every ω solution is
/// `2^s` K solutions ([`Prior::focal_sign_symmetries`]), so the K counts must be the ω counts
/// times `2^s` — checked against our Table 4 counts and the published ones.
#[derive(Clone, Debug, PartialEq)]
pub struct SignCheck {
    pub prior: PriorKey,
    pub views: usize,
    /// `s`, the number of independent sign symmetries.
    pub signs: u32,
    /// Our Table 1 minimum and maximum.
    pub omega: (Option<u64>, Option<u64>),
    /// Our Table 4 minimum and maximum (`None` while pending).
    pub k: (Option<u64>, Option<u64>),
    /// Table 4 as published.
    pub published: (Published, Published),
    pub verdict: SignVerdict,
}

/// Whether the sign relation holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignVerdict {
    /// `2^s ·` our Table 1 equals every Table 4 value available (ours, published).
    Holds,
    /// It differs from one of them.
    Fails,
    /// Table 1 is not done, or neither Table 4 value is available.
    Pending,
}

impl std::fmt::Display for SignVerdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SignVerdict::Holds => "yes",
            SignVerdict::Fails => "no",
            SignVerdict::Pending => "pending",
        })
    }
}

/// The sign relation of every (prior, M) row of Table 1 with a Table 4 partner.
pub fn sign_checks(rows: &[MergedRow]) -> Vec<SignCheck> {
    let done = |r: &MergedRow| !matches!(r.agree, Agreement::Pending | Agreement::Infinite);
    rows.iter()
        .filter(|r| r.row.table == 1)
        .filter_map(|t1| {
            let t4 = rows.iter().find(|r| {
                r.row.table == 4 && r.row.prior == t1.row.prior && r.row.views == t1.row.views
            })?;
            let signs = t1.row.prior.prior().focal_sign_symmetries();
            let omega = if done(t1) {
                (t1.min, t1.max)
            } else {
                (None, None)
            };
            let k = if done(t4) {
                (t4.min, t4.max)
            } else {
                (None, None)
            };
            let scaled = |v: Option<u64>| v.map(|v| v << signs);
            let mut verdict = SignVerdict::Pending;
            if omega.0.is_some() {
                let mut compared = Vec::new();
                if k.0.is_some() {
                    compared.push(k == (scaled(omega.0), scaled(omega.1)));
                }
                if let (Published::Count(lo), Published::Count(hi)) =
                    (t4.published_min, t4.published_max)
                {
                    compared.push((Some(lo), Some(hi)) == (scaled(omega.0), scaled(omega.1)));
                }
                if !compared.is_empty() {
                    verdict = if compared.iter().all(|&ok| ok) {
                        SignVerdict::Holds
                    } else {
                        SignVerdict::Fails
                    };
                }
            }
            Some(SignCheck {
                prior: t1.row.prior,
                views: t1.row.views,
                signs,
                omega,
                k,
                published: (t4.published_min, t4.published_max),
                verdict,
            })
        })
        .collect()
}

/// `true` for the rows whose prior has a known non-zero skew ratio (Table 5).
pub fn is_known_skew(row: &Row) -> bool {
    row.prior.prior().s == Skew::KnownNonzero
}

#[cfg(test)]
mod tests;
