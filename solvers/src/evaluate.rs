//! Synthetic evaluation of minimal solvers side by side (SM §11.3–§11.4, docs/evaluation.md).
//!
//! For every noise level `σ` and scene index `j` one scene of [`SCENE_POINTS`] tracks is drawn
//! ([`crate::scene`]); every solver gets the first `sample_size()` tracks of it, and its
//! candidates are judged on all [`SCENE_POINTS`] tracks.
//!
//! **Identical scenes.** Scene `j` is drawn from ChaCha8 stream `2j` of the run's seed (geometry,
//! noiseless) and its noise from stream `2j + 1`: a fixed vector `z` of standard normal draws,
//! scaled by `σ`. So every solver and every `σ` sees the same cameras, the same points (for the
//! same intrinsics) and the same noise directions, whatever the thread count.
//!
//! **Intrinsics.** [`Intrinsics::Matched`] follows SM Fig. 8: each solver sees the SM §11.4
//! intrinsics of its prior ([`SceneConfig::paper`] of `prior().name()`: `s = 0` for `fguv0`,
//! `f = g` for `ffuv0`, the general `fguvs` camera otherwise, e.g. for the Kruppa baselines).
//! The camera poses and the noise are then still shared, but the points (drawn through `K⁻¹`)
//! differ between priors. [`Intrinsics::Common`] gives every solver the very same scene (SM
//! Fig. 7).
//!
//! **Candidate choice** (what a user without ground truth would do): among the candidates that
//! are plausible cameras ([`Candidate::is_plausible`]: finite, upper-triangular `K`, positive
//! focal lengths), the one of least reprojection error `Re` over all the scene's tracks.
//! `Re` is SM eq. (22)/(23) with the depths `λ̂_ip` of the candidate: a [`Candidate`] carries
//! no depths, so each track is triangulated (DLT, [`Triangulator`]) with the candidate cameras
//! and `λ̂_1p` is its depth in camera 1; a track that triangulates at infinity or behind a
//! camera has an infinite error, so a candidate that does not put the points in front of the
//! cameras is never preferred to one that does. `Re_gt` (eq. (24)) uses the same `K̂`, `λ̂_1p`
//! with the ground-truth poses, both sets of poses in the gauge `R₁ = I, C₁ = 0, ‖C₂‖ = 1`.
//!
//! **Failure.** A scene fails for a solver when it has no plausible candidate of finite `Re`,
//! or when the chosen candidate is off by `Δfg >` [`FAILURE_DELTA_FG`].

mod plot;
pub mod store;
#[cfg(test)]
mod tests;

use crate::camera::Intrinsics as Camera;
use crate::cameras::{intrinsics_of, Candidate, Track};
use crate::error::Error;
use crate::metrics;
use crate::pose::Pose;
use crate::ransac::MinimalSolver;
use crate::scene::{self, Layout, Scene, SceneConfig};
use crate::triangulate::Triangulator;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Tracks per scene: the largest sample size of the known solvers (`kruppa8`). Solvers with
/// smaller samples see its first `N` tracks; all are judged on all of them.
pub const SCENE_POINTS: usize = 8;

/// A chosen candidate whose focal lengths are off by more than this relative error (SM eq. (21))
/// counts as a failure: a 50 % error in `f` and `g` is no calibration a user could start a
/// reconstruction from, while every working solver in SM Fig. 7/8 stays far below it up to
/// `σ = 2` px. The SM does not define failure; this is our choice (docs/evaluation.md).
pub const FAILURE_DELTA_FG: f64 = 0.5;

/// A returned candidate whose `K` is within this relative error of the true one (Frobenius
/// norm, both scaled to `K₃₃ = 1`) *is* the true `K`: the threshold of the noiseless check of
/// issue 4 ("every solver returns the true K with relative error ≤ 1e-6"). On the noiseless
/// runs of sessions 24–28 (docs/evaluation.md: 898 general fguv0 scenes, 16 fguvs and 4
/// ffuv0 degenerate ones) the closest candidate was at most 3.7e-10 off where the truth was
/// returned and 0.52 off in the one scene where it was not, so the count does not depend on
/// the exact value.
pub const TRUE_K_TOL: f64 = 1e-6;

/// The default noise levels, `0, 0.25, …, 2` px.
pub fn default_sigmas() -> Vec<f64> {
    (0..=8).map(|i| 0.25 * i as f64).collect()
}

/// Which calibration the scenes of each solver have.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Intrinsics {
    /// SM Fig. 8: the SM §11.4 camera matching each solver's prior.
    Matched,
    /// SM Fig. 7: one camera for all solvers.
    Common(Camera),
}

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Scenes per noise level.
    pub scenes: usize,
    /// Noise levels `σ`, pixels.
    pub sigmas: Vec<f64>,
    pub layout: Layout,
    pub intrinsics: Intrinsics,
    pub seed: u64,
}

impl Default for Options {
    /// SM §11.4: 1000 scenes, `σ = 0, 0.25, …, 2` px, general layout, matched intrinsics.
    fn default() -> Self {
        Options {
            scenes: 1000,
            sigmas: default_sigmas(),
            layout: Layout::General,
            intrinsics: Intrinsics::Matched,
            seed: 0,
        }
    }
}

/// The SM §11.3 errors of one chosen candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    pub delta_fg: f64,
    pub delta_uv: f64,
    pub delta_s: f64,
    /// Pixels.
    pub re: f64,
    /// Pixels.
    pub re_gt: f64,
    /// Degrees.
    pub eps_r: f64,
    /// Degrees; NaN when a centre has no direction.
    pub eps_c: f64,
}

impl Metrics {
    /// Names as in the CSV header and the figure file names.
    pub const NAMES: [&'static str; 7] = [
        "delta_fg", "delta_uv", "delta_s", "re", "re_gt", "eps_r", "eps_c",
    ];

    /// The values in the order of [`Metrics::NAMES`].
    pub fn values(&self) -> [f64; 7] {
        [
            self.delta_fg,
            self.delta_uv,
            self.delta_s,
            self.re,
            self.re_gt,
            self.eps_r,
            self.eps_c,
        ]
    }
}

/// One solver on one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub solver: String,
    pub layout: Layout,
    pub sigma: f64,
    pub scene: usize,
    pub failed: bool,
    /// The chosen candidate's errors, `None` when there was none.
    pub metrics: Option<Metrics>,
    /// Candidates returned by the solver (plausible or not).
    pub candidates: usize,
    /// The relative error of the candidate closest to the true `K` ([`closest_k`]), whether
    /// or not the choice picked it: `Some(∞)` without candidates, `None` in a row of a unit
    /// file written before session 24, which did not record it.
    pub closest_k: Option<f64>,
    /// Wall time of the solve (the only non-deterministic column).
    pub seconds: f64,
}

fn layout_name(layout: Layout) -> &'static str {
    match layout {
        Layout::General => "general",
        Layout::WideBaseline => "wide",
        Layout::KruppaDegenerate => "degenerate",
    }
}

/// The scene configuration a solver is evaluated on.
fn config(solver: &dyn MinimalSolver, opts: &Options) -> Result<SceneConfig, Error> {
    let mut cfg = SceneConfig::paper(solver.prior().name()).ok_or_else(|| {
        Error::Evaluation(format!(
            "no SM §11.4 scene for prior {}",
            solver.prior().name()
        ))
    })?;
    if let Intrinsics::Common(k) = opts.intrinsics {
        cfg.intrinsics = k;
    }
    cfg.layout = opts.layout;
    Ok(cfg)
}

/// The RNG of scene `index`: stream `2·index` (geometry) or `2·index + 1` (noise) of `seed`.
fn stream(seed: u64, index: usize, noise: bool) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(2 * index as u64 + u64::from(noise));
    rng
}

/// Scene `index` of the run, noiseless (`points == clean`).
pub(crate) fn clean_scene(
    cfg: &SceneConfig,
    seed: u64,
    index: usize,
) -> Result<Scene<SCENE_POINTS>, Error> {
    let cfg = SceneConfig {
        noise_sigma: 0.0,
        ..*cfg
    };
    scene::sample(&cfg, &mut stream(seed, index, false))
        .map_err(|e| Error::Evaluation(format!("scene {index}: {e}")))
}

/// The unit noise of scene `index`: `z[view][point][coordinate] ~ N(0, 1)`.
pub(crate) fn unit_noise(seed: u64, index: usize) -> [[[f64; 2]; SCENE_POINTS]; 3] {
    let mut rng = stream(seed, index, true);
    let mut z = [[[0.0; 2]; SCENE_POINTS]; 3];
    for v in z.iter_mut().flatten().flatten() {
        *v = StandardNormal.sample(&mut rng);
    }
    z
}

/// The scene with noise `σ z` added to its clean points.
pub(crate) fn noisy(
    scene: &Scene<SCENE_POINTS>,
    z: &[[[f64; 2]; SCENE_POINTS]; 3],
    sigma: f64,
) -> Scene<SCENE_POINTS> {
    let mut out = scene.clone();
    let noisy = out.points.iter_mut().flatten().flatten();
    let clean = scene.clean.iter().flatten().flatten();
    for ((x, c), z) in noisy.zip(clean).zip(z.iter().flatten().flatten()) {
        *x = c + sigma * z;
    }
    out
}

/// The scene's tracks, `[[x1, y1], [x2, y2], [x3, y3]]` per point.
pub(crate) fn tracks(scene: &Scene<SCENE_POINTS>) -> [Track; SCENE_POINTS] {
    std::array::from_fn(|p| std::array::from_fn(|i| scene.points[i][p]))
}

/// Poses in the gauge `R₁ = I, C₁ = 0, ‖C₂‖ = 1` (ground truth: `R₁ = I, C₁ = 0` already).
fn unit_baseline(poses: &[Pose; 3]) -> [Pose; 3] {
    let b = poses[1].c.norm();
    poses.map(|p| Pose { r: p.r, c: p.c / b })
}

/// The SM §11.3 errors of `candidate` on `scene` (module doc), `None` if the candidate has no
/// reference gauge or a singular `K`.
pub(crate) fn assess(candidate: &Candidate, scene: &Scene<SCENE_POINTS>) -> Option<Metrics> {
    let g = candidate.in_reference_gauge()?;
    let tri = Triangulator::new(&g)?;
    let est: [Pose; 3] = std::array::from_fn(|i| Pose {
        r: g.r[i],
        c: g.c[i],
    });
    let tracks = tracks(scene);
    let mut depths = [[f64::NAN; SCENE_POINTS]; 3];
    for (p, t) in tracks.iter().enumerate() {
        if let Some(x) = tri.point(t) {
            for (i, row) in depths.iter_mut().enumerate() {
                row[p] = g.camera_point(i, &x).z;
            }
        }
    }
    let gt = unit_baseline(&scene.poses);
    let [f, gg, u, v, s] = intrinsics_of(&g.k);
    let k_est = Camera { f, g: gg, u, v, s };
    Some(Metrics {
        delta_fg: metrics::delta_fg(&k_est, &scene.intrinsics),
        delta_uv: metrics::delta_uv(&k_est, &scene.intrinsics),
        delta_s: metrics::delta_s(&k_est, &scene.intrinsics),
        re: metrics::reprojection_error(&g.k, &depths, &est, &scene.points),
        re_gt: metrics::reprojection_error(&g.k, &depths, &gt, &scene.points),
        eps_r: metrics::rotation_error_deg(&est, &gt),
        eps_c: metrics::centre_error_deg(&est, &gt).unwrap_or(f64::NAN),
    })
}

/// The candidate a user would keep: plausible, least finite `Re` (module doc).
pub(crate) fn choose(candidates: &[Candidate], scene: &Scene<SCENE_POINTS>) -> Option<Metrics> {
    candidates
        .iter()
        .filter(|c| c.is_plausible())
        .filter_map(|c| assess(c, scene))
        .filter(|m| m.re.is_finite())
        .min_by(|a, b| a.re.total_cmp(&b.re))
}

/// `min ‖K̂ − K‖_F / ‖K‖_F` over the candidates' `K̂` (both scaled to `K₃₃ = 1`), `∞` for no
/// candidate: whether the solver returned the true `K` at all ([`TRUE_K_TOL`]), which on a
/// noiseless scene is the solver's correctness and independent of the choice among candidates.
pub fn closest_k(candidates: &[Candidate], truth: &nalgebra::Matrix3<f64>) -> f64 {
    let truth = truth / truth[(2, 2)];
    candidates
        .iter()
        .map(|c| (c.k / c.k[(2, 2)] - truth).norm() / truth.norm())
        .fold(f64::INFINITY, f64::min)
}

/// Runs one solver on one noisy scene: the chosen candidate's errors, the number of
/// candidates, [`closest_k`] and the solve's wall time.
fn run_one(
    solver: &dyn MinimalSolver,
    scene: &Scene<SCENE_POINTS>,
) -> (Option<Metrics>, usize, f64, f64) {
    let tracks = tracks(scene);
    let start = Instant::now();
    let candidates = solver.solve(&tracks[..solver.sample_size()]);
    let seconds = start.elapsed().as_secs_f64();
    let closest = closest_k(&candidates, &scene.k);
    (
        choose(&candidates, scene),
        candidates.len(),
        closest,
        seconds,
    )
}

fn check(solvers: &[&dyn MinimalSolver], opts: &Options) -> Result<(), Error> {
    if solvers.is_empty() || opts.scenes == 0 || opts.sigmas.is_empty() {
        return Err(Error::Options(
            "need at least one solver, one scene and one noise level".into(),
        ));
    }
    if let Some(s) = opts.sigmas.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(Error::Options(format!(
            "noise level σ = {s} must be a non-negative number of pixels"
        )));
    }
    if let Some(s) = solvers
        .iter()
        .find(|s| s.sample_size() == 0 || s.sample_size() > SCENE_POINTS)
    {
        return Err(Error::Options(format!(
            "solver {} needs {} tracks; scenes have {SCENE_POINTS}",
            s.name(),
            s.sample_size()
        )));
    }
    Ok(())
}

/// The scene configuration of every solver.
fn configs(solvers: &[&dyn MinimalSolver], opts: &Options) -> Result<Vec<SceneConfig>, Error> {
    solvers.iter().map(|s| config(*s, opts)).collect()
}

/// The rows of one solver on scene `index`, one per noise level of `opts`: the unit of work,
/// and of the result files of a resumable run ([`store`]).
fn unit_rows(
    solver: &dyn MinimalSolver,
    cfg: &SceneConfig,
    opts: &Options,
    index: usize,
) -> Result<Vec<Row>, Error> {
    let clean = clean_scene(cfg, opts.seed, index)?;
    let z = unit_noise(opts.seed, index);
    Ok(opts
        .sigmas
        .iter()
        .map(|&sigma| {
            let (metrics, candidates, closest, seconds) =
                run_one(solver, &noisy(&clean, &z, sigma));
            Row {
                solver: solver.name().to_string(),
                layout: opts.layout,
                sigma,
                scene: index,
                failed: !matches!(metrics, Some(m) if m.delta_fg <= FAILURE_DELTA_FG),
                metrics,
                candidates,
                closest_k: Some(closest),
                seconds,
            }
        })
        .collect())
}

/// `rows` ordered by solver (in the order of `solvers`), then `σ` (in the order of `opts`),
/// then scene.
fn ordered(mut rows: Vec<Row>, solvers: &[&dyn MinimalSolver], opts: &Options) -> Vec<Row> {
    let rank = |r: &Row| {
        let s = solvers.iter().position(|s| s.name() == r.solver);
        let l = opts.sigmas.iter().position(|&x| x == r.sigma);
        (s, l, r.scene)
    };
    rows.sort_by_key(rank);
    rows
}

/// Evaluates `solvers` on `opts.scenes` scenes per noise level (module doc). Rows are ordered by
/// solver, then `σ`, then scene; all but `seconds` are deterministic for a given seed.
/// Parallel over solvers and scenes (rayon). [`store::evaluate_in`] does the same work in
/// result files, resumably and in shards.
pub fn evaluate(solvers: &[&dyn MinimalSolver], opts: &Options) -> Result<Vec<Row>, Error> {
    check(solvers, opts)?;
    let configs = configs(solvers, opts)?;
    let units: Vec<(usize, usize)> = (0..opts.scenes)
        .flat_map(|j| (0..solvers.len()).map(move |s| (s, j)))
        .collect();
    let rows = units
        .par_iter()
        .map(|&(s, j)| unit_rows(solvers[s], &configs[s], opts, j))
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(ordered(rows.into_iter().flatten().collect(), solvers, opts))
}

/// The CSV header.
pub const CSV_HEADER: &str = "solver,layout,sigma,scene,failed,delta_fg,delta_uv,delta_s,re,re_gt,eps_r,eps_c,candidates,seconds,closest_k";

/// The header before session 24, without `closest_k`: such files (unit files of runs begun
/// earlier, committed reports) still parse, their rows with `closest_k: None`.
pub const CSV_HEADER_WITHOUT_CLOSEST_K: &str = "solver,layout,sigma,scene,failed,delta_fg,delta_uv,delta_s,re,re_gt,eps_r,eps_c,candidates,seconds";

/// The rows as CSV (header first; metrics empty when there was no candidate, `NaN` when
/// undefined, `closest_k` empty when not recorded and `inf` without candidates; full `f64`
/// round-trip precision).
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            r.solver,
            layout_name(r.layout),
            r.sigma,
            r.scene,
            u8::from(r.failed)
        );
        match &r.metrics {
            Some(m) => m.values().iter().for_each(|v| {
                let _ = write!(out, ",{v}");
            }),
            None => out.push_str(",,,,,,,"),
        }
        let _ = write!(out, ",{},{},", r.candidates, r.seconds);
        if let Some(c) = r.closest_k {
            let _ = write!(out, "{c}");
        }
        out.push('\n');
    }
    out
}

/// The inverse of [`csv`]: rows from its text (header first). The error says which line is
/// wrong and why.
pub fn parse_csv(text: &str) -> Result<Vec<Row>, String> {
    let mut lines = text.lines();
    let with_closest_k = match lines.next() {
        Some(CSV_HEADER) => true,
        Some(CSV_HEADER_WITHOUT_CLOSEST_K) => false,
        _ => return Err(format!("the first line is not the header `{CSV_HEADER}`")),
    };
    lines
        .enumerate()
        .map(|(i, line)| {
            parse_row(line, with_closest_k).map_err(|e| format!("line {}: {e}", i + 2))
        })
        .collect()
}

fn parse_row(line: &str, with_closest_k: bool) -> Result<Row, String> {
    let mut fields: Vec<&str> = line.split(',').collect();
    let expected = 14 + usize::from(with_closest_k);
    if fields.len() != expected {
        return Err(format!("{} fields, expected {expected}", fields.len()));
    }
    let closest = if with_closest_k { fields.pop() } else { None };
    let [solver, layout, sigma, scene, failed, metrics @ .., candidates, seconds] =
        fields.as_slice()
    else {
        return Err("too few fields".into());
    };
    let number = |name: &str, v: &str| -> Result<f64, String> {
        v.parse()
            .map_err(|_| format!("{name} `{v}` is not a number"))
    };
    let metrics = if metrics.iter().all(|v| v.is_empty()) {
        None
    } else {
        let mut m = [0.0; 7];
        for ((slot, name), v) in m.iter_mut().zip(Metrics::NAMES).zip(metrics) {
            *slot = number(name, v)?;
        }
        let [delta_fg, delta_uv, delta_s, re, re_gt, eps_r, eps_c] = m;
        Some(Metrics {
            delta_fg,
            delta_uv,
            delta_s,
            re,
            re_gt,
            eps_r,
            eps_c,
        })
    };
    Ok(Row {
        solver: solver.to_string(),
        layout: parse_layout(layout).ok_or_else(|| format!("unknown layout `{layout}`"))?,
        sigma: number("sigma", sigma)?,
        scene: scene
            .parse()
            .map_err(|_| format!("scene `{scene}` is not an index"))?,
        failed: match *failed {
            "0" => false,
            "1" => true,
            other => return Err(format!("failed `{other}` is not 0 or 1")),
        },
        metrics,
        candidates: candidates
            .parse()
            .map_err(|_| format!("candidates `{candidates}` is not a count"))?,
        seconds: number("seconds", seconds)?,
        closest_k: match closest {
            None | Some("") => None,
            Some(v) => Some(number("closest_k", v)?),
        },
    })
}

fn parse_layout(name: &str) -> Option<Layout> {
    [
        Layout::General,
        Layout::WideBaseline,
        Layout::KruppaDegenerate,
    ]
    .into_iter()
    .find(|&l| layout_name(l) == name)
}

/// Rows of one solver at one `σ`.
fn group<'a>(rows: &'a [Row], solver: &'a str, sigma: f64) -> impl Iterator<Item = &'a Row> {
    rows.iter()
        .filter(move |r| r.solver == solver && r.sigma == sigma)
}

/// Solver names and noise levels in order of first appearance.
fn axes(rows: &[Row]) -> (Vec<String>, Vec<f64>) {
    let mut solvers: Vec<String> = Vec::new();
    let mut sigmas: Vec<f64> = Vec::new();
    for r in rows {
        if !solvers.contains(&r.solver) {
            solvers.push(r.solver.clone());
        }
        if !sigmas.contains(&r.sigma) {
            sigmas.push(r.sigma);
        }
    }
    (solvers, sigmas)
}

/// Fraction of failed scenes of one solver at one `σ`.
fn failure_rate(rows: &[Row], solver: &str, sigma: f64) -> f64 {
    let (n, failed) =
        group(rows, solver, sigma).fold((0, 0), |(n, f), r| (n + 1, f + usize::from(r.failed)));
    failed as f64 / n.max(1) as f64
}

/// Median by linear interpolation (`NaN` for no data; sorts `values`).
pub fn median(values: &mut [f64]) -> f64 {
    plot::quantile(values, 0.5)
}

/// Noise levels of the summary's `Δfg` table (issue 7): those of the run among these.
pub const SUMMARY_SIGMAS: [f64; 3] = [0.5, 1.0, 2.0];

/// Markdown tables for docs/evaluation.md: the median `Δfg` per solver at `σ = 0.5, 1, 2` px
/// (those of the run; all of them if none is), over the scenes with a chosen candidate, and the
/// failure rate per solver and `σ`.
pub fn summary(rows: &[Row]) -> String {
    let (solvers, sigmas) = axes(rows);
    let mut shown: Vec<f64> = SUMMARY_SIGMAS
        .into_iter()
        .filter(|s| sigmas.contains(s))
        .collect();
    if shown.is_empty() {
        shown = sigmas.clone();
    }
    let header = |title: &str, cols: &[f64]| {
        let mut h = format!("| {title} |");
        cols.iter().for_each(|s| {
            let _ = write!(h, " σ = {s} |");
        });
        h.push_str("\n|---|");
        h.push_str(&"---:|".repeat(cols.len()));
        h.push('\n');
        h
    };
    let mut out = header("median Δfg", &shown);
    for s in &solvers {
        let _ = write!(out, "| {s} |");
        for &sigma in &shown {
            let mut v: Vec<f64> = group(rows, s, sigma)
                .filter_map(|r| r.metrics.map(|m| m.delta_fg))
                .collect();
            let _ = write!(out, " {:.3e} |", median(&mut v));
        }
        out.push('\n');
    }
    out.push('\n');
    out.push_str(&header("failure rate", &sigmas));
    for s in &solvers {
        let _ = write!(out, "| {s} |");
        for &sigma in &sigmas {
            let _ = write!(out, " {:.1} % |", 100.0 * failure_rate(rows, s, sigma));
        }
        out.push('\n');
    }
    if sigmas.contains(&0.0) {
        out.push('\n');
        out.push_str(&true_k_table(rows, &solvers));
    }
    out
}

/// The noiseless check of issue 4 per solver: in how many `σ = 0` scenes a candidate is the
/// true `K` ([`TRUE_K_TOL`]), whichever the choice picked, and the worst [`closest_k`]; rows
/// of older unit files, which did not record it, are counted apart.
fn true_k_table(rows: &[Row], solvers: &[String]) -> String {
    let mut out = format!(
        "| σ = 0 | true K returned (closest candidate ≤ {TRUE_K_TOL:e}) | worst closest candidate | not recorded |\n|---|---:|---:|---:|\n"
    );
    for s in solvers {
        let recorded: Vec<f64> = group(rows, s, 0.0).filter_map(|r| r.closest_k).collect();
        let unrecorded = group(rows, s, 0.0).count() - recorded.len();
        let found = recorded.iter().filter(|&&c| c <= TRUE_K_TOL).count();
        // NaN when nothing is recorded: `f64::max` keeps the other operand of a NaN.
        let worst = recorded.iter().copied().fold(f64::NAN, f64::max);
        let _ = writeln!(
            out,
            "| {s} | {found} of {} | {worst:.1e} | {unrecorded} |",
            recorded.len()
        );
    }
    out
}

/// Writes `evaluation.csv`, one box-plot SVG per metric (`<metric>.svg`) and
/// `failure_rate.svg` into `dir` (created if needed), each file atomically. Returns the paths.
pub fn write_report(rows: &[Row], dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let io = |source| Error::Io {
        path: dir.display().to_string(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let (solvers, sigmas) = axes(rows);
    let mut files = vec![(PathBuf::from("evaluation.csv"), csv(rows))];
    for (m, name) in Metrics::NAMES.iter().enumerate() {
        let data: Vec<Vec<Vec<f64>>> = solvers
            .iter()
            .map(|s| {
                sigmas
                    .iter()
                    .map(|&sigma| {
                        group(rows, s, sigma)
                            .filter_map(|r| r.metrics.map(|x| x.values()[m]))
                            .filter(|v| v.is_finite())
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let svg = plot::boxes(name, &solvers, &sigmas, &data)?;
        files.push((PathBuf::from(format!("{name}.svg")), svg));
    }
    let rates: Vec<Vec<f64>> = solvers
        .iter()
        .map(|s| sigmas.iter().map(|&x| failure_rate(rows, s, x)).collect())
        .collect();
    files.push((
        PathBuf::from("failure_rate.svg"),
        plot::failure_rates(&solvers, &sigmas, &rates)?,
    ));
    files
        .into_iter()
        .map(|(name, text)| {
            let path = dir.join(name);
            crate::atomic::write(&path, &text)?;
            Ok(path)
        })
        .collect()
}
