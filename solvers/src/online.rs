//! The online minimal solvers (issue 4): `N` image points in three views in, every real,
//! physically valid camera out (PoseLib-style), by tracking the stored start solutions of a
//! generated relaxation from its complex start parameters `p₀` to the measured points `p₁`.
//!
//! One [`Solver`] per generated module (`crate::generated`); the front ends
//! [`crate::ffuv0`], [`crate::fguv0`], [`crate::fguvs`] wrap it. A solve:
//!
//! 1. conditions the pixels (`camera::Normalisation`: image centre to 0, half the larger side to
//!    1; the priors of these solvers know nothing else, so SM §7 has nothing to remove);
//! 2. builds the real target parameters (view-major, the `x` then the `y` coordinates);
//! 3. tracks every start solution along the segment `p₀ → p₁` (`homotopy::track_all`; `p₀` is
//!    a generic complex point, so the segment avoids the discriminant with probability one; or
//!    along the arc of [`Passes::arc_height`] through complex `t`; with
//!    [`Passes::second_pass`], then once more along the other of the two);
//! 4. keeps the successful endpoints that are real ([`IMAG_TOL`]) with `w_f, w_g > 0` and all
//!    depths positive (cheirality; `λ_11 = 1` fixes the sign of the homogeneous depths);
//! 5. undoes the conditioning on `K` (`K = A⁻¹ K̃`; depths are unchanged) and recovers the poses
//!    (`pose::poses`, SM §11.2);
//! 6. attaches the residual `Re` of SM eq. (22) (`metrics::reprojection_error`), in pixels: the
//!    kept equations hold exactly, so `Re` measures how badly the data violate the dropped ones
//!    that the kept ones do not imply. (For fguv0 they imply both: the genuine solutions solve
//!    all 20 depth equations, docs/evaluation.md §Choice among tied relaxations, and `Re` is
//!    rounding; ffuv0 and fguvs drop equations that noisy data violate.)

use crate::camera::{GeometryError, ImageFrame, Intrinsics, KnownIntrinsics, Normalisation};
use crate::cameras::{Candidate, Prior, Track};
use crate::homotopy::{
    duplicates, passes, track_all_observed, track_passes, track_with, HomotopyError, ParameterPath,
    PathResult, PathStatus, System, TrackerOptions, Workspace, C64,
};
use crate::metrics::reprojection_error;
use crate::pose::{poses, Pose};
use crate::ransac::MinimalSolver;
use crate::start_data::StartData;
use nalgebra::{Matrix3, Point2};
use std::borrow::Cow;
use std::sync::Arc;

mod anchor;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/start_data.rs"));

    /// The embedded RON start data of solver `name`, if `start-data/<name>.ron` existed at
    /// build time (`solvers/build.rs`).
    pub(crate) fn ron(name: &str) -> Option<&'static str> {
        EMBEDDED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| *text)
    }
}

/// An endpoint is real when `max_j |Im x_j| ≤ IMAG_TOL · max(1, ‖x‖_∞)`.
///
/// The tracker refines endpoints by Newton to a relative correction of `FINAL_TOL = 1e-13`
/// (`homotopy::FINAL_TOL`), so a regular real root comes back with an imaginary part at the
/// rounding level `κ·ε`, below `1e-8` up to the condition `κ ≤ 1e8` that the tracker still
/// calls regular. A non-real root of a real system has its conjugate as another root at
/// distance `2|Im x|`; `1e-6` (also the default of HomotopyContinuation.jl's `real_solutions`)
/// accepts only conjugate pairs that are a near-double real root, whose real part is as good
/// a candidate as any (robust estimation scores it anyway).
pub const IMAG_TOL: f64 = 1e-6;

/// Why a solve could not be run (a solve that finds no camera is `Ok` with no solutions).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("no start data for solver {solver}: start-data/{solver}.ron was absent at build time; run `cargo xtask generate --solver {solver}` and rebuild")]
    MissingStartData { solver: String },
    #[error("start data of solver {solver}: {message}")]
    StartData { solver: String, message: String },
    #[error("view {view}, point {point}: coordinate is not finite")]
    NonFinite { view: usize, point: usize },
    /// A system whose sizes are not those of the solver's prior and point count.
    #[error("solver {solver}: {message}")]
    Shape { solver: String, message: String },
    #[error("solver {solver} needs {expected} tracks, got {found}")]
    SampleSize {
        solver: String,
        expected: usize,
        found: usize,
    },
    /// A [`Passes::arc_height`] that is not a finite number.
    #[error("arc height {0} is not a finite number")]
    ArcHeight(f64),
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Tracker(#[from] HomotopyError),
}

/// One real, physically valid solution.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution<const N: usize> {
    /// `f, g, u, v, s` in pixels.
    pub intrinsics: Intrinsics,
    /// `K = [[f, s, u], [0, g, v], [0, 0, 1]]`.
    pub k: Matrix3<f64>,
    /// Depths `λ_ip` (`depths[i][p]`, view `i`, point `p`), gauge `λ_11 = 1`.
    pub depths: [[f64; N]; 3],
    /// `R_i`, `C_i` (SM §11.2); view 1 is `R = I`, `C = 0`.
    pub poses: [Pose; 3],
    /// `Re`, SM eq. (22): mean reprojection error in views 2 and 3, pixels.
    pub residual: f64,
}

impl<const N: usize> Solution<N> {
    /// The cameras as the robust pipeline sees them.
    pub fn candidate(&self) -> Candidate {
        Candidate {
            k: self.k,
            r: self.poses.map(|p| p.r),
            c: self.poses.map(|p| p.c),
        }
    }
}

/// How the paths of one solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct StatusCounts {
    pub success: usize,
    pub at_infinity: usize,
    pub singular: usize,
    pub step_size_underflow: usize,
    pub max_steps: usize,
    pub invalid_start: usize,
}

impl StatusCounts {
    fn add(&mut self, status: PathStatus) {
        *match status {
            PathStatus::Success => &mut self.success,
            PathStatus::AtInfinity => &mut self.at_infinity,
            PathStatus::Singular => &mut self.singular,
            PathStatus::StepSizeUnderflow => &mut self.step_size_underflow,
            PathStatus::MaxSteps => &mut self.max_steps,
            PathStatus::InvalidStart => &mut self.invalid_start,
        } += 1;
    }

    /// Paths that ended in a failure status (`PathStatus::is_failure`).
    pub fn failures(&self) -> usize {
        self.step_size_underflow + self.max_steps + self.invalid_start
    }
}

/// Solutions and path statistics of one solve.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolveReport<const N: usize> {
    pub solutions: Vec<Solution<N>>,
    /// Paths tracked (the start solutions, twice with [`Passes::second_pass`]).
    pub paths: usize,
    /// Paths ending in a regular solution (`PathStatus::Success`) that no earlier path reached:
    /// the distinct solutions found (`homotopy::duplicates`).
    pub paths_succeeded: usize,
    /// Successful paths whose endpoint an earlier path had reached (a re-run along a new bend
    /// ending on a solution already found), left out of everything else.
    pub duplicates: usize,
    pub statuses: StatusCounts,
    /// Successful endpoints that are real ([`IMAG_TOL`]), before the physical filter.
    pub real: usize,
    /// Accepted predictor–corrector steps, summed over paths and attempts.
    pub steps: usize,
    /// Rejected steps, summed.
    pub rejected_steps: usize,
    /// Distinct solutions that only the second pass reached (0 without it).
    pub second_pass_found: usize,
}

/// Settings of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// Track the paths in parallel on the current rayon pool (`false`: on the calling thread).
    pub parallel: bool,
    /// The conditioning frame; `None`: the bounding box of the points of all three views.
    pub frame: Option<ImageFrame>,
    pub tracker: TrackerOptions,
    /// Which paths the solve tracks: one pass along the straight segment by default.
    pub passes: Passes,
}

impl Default for SolveOptions {
    /// Parallel, the points' own frame, and the default tracker with re-runs along other
    /// paths: a solve needs the set of solutions at the target, not which start reached which,
    /// so a failed path may be re-run along another parameter path, whose endpoint is a
    /// solution, and duplicates are dropped. The re-runs go through complex `t` on either side
    /// of the segment (`TrackerOptions::detour`, then `repair_detours`): measured on fguv0 at a
    /// random real target, 2273 distinct solutions of 2306 instead of 2259 with random bends,
    /// whose endpoints were mostly solutions other paths had reached (docs/homotopy.md
    /// §Re-runs). An arc (`Self::arc_height`) has no detours; its re-runs take random bends.
    fn default() -> Self {
        SolveOptions {
            parallel: true,
            frame: None,
            tracker: TrackerOptions {
                rerun_bend: true,
                detour: true,
                ..TrackerOptions::default()
            },
            passes: Passes::default(),
        }
    }
}

/// The passes of a solve ([`SolveOptions::passes`]), also set once for a [`Solver`] used
/// through [`MinimalSolver`] ([`Solver::with_passes`]): the solver variants of `registry`
/// (`fguv0+second-pass`, `fguv0+arc`) that `cargo xtask evaluate` runs side by side with the
/// default. The default is one pass along the segment.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Passes {
    /// Height `h` of the arc `τ(t) = t + i·h·t(1 − t)` of the complex `t`-line that the first
    /// pass takes from `p₀` to `p₁` ([`ParameterPath::arc`]); `0` (the default) takes the
    /// straight segment, with detours around failures. [`ARC_HEIGHT`](crate::homotopy::ARC_HEIGHT)
    /// is a fifth faster on SM §11.4 fguv0 scenes but missed the true solution more often: in 3
    /// of 280 consistent instances against 2 (docs/homotopy.md §The arc as the first pass).
    pub arc_height: f64,
    /// Track every start solution a second time, along the other of the two paths of
    /// [`passes`] (the straight segment after an arc, the arc of height
    /// [`ARC_HEIGHT`](crate::homotopy::ARC_HEIGHT) after the segment), and keep the endpoints
    /// the first pass did not reach (docs/homotopy.md §Second pass). Twice the cost; for users
    /// who want every solution the start data can give rather than speed. Off by default.
    pub second_pass: bool,
}

impl Passes {
    /// The variant suffix of the solver name: `+arc` for a first pass along the arc of height
    /// [`ARC_HEIGHT`](crate::homotopy::ARC_HEIGHT), `+arc=H` for another height, then
    /// `+second-pass`; empty for the default.
    pub fn suffix(&self) -> String {
        let arc = match self.arc_height {
            0.0 => String::new(),
            h if h == crate::homotopy::ARC_HEIGHT => "+arc".to_string(),
            h => format!("+arc={h}"),
        };
        let second = if self.second_pass { "+second-pass" } else { "" };
        arc + second
    }
}

/// Start parameters and solutions as the tracker wants them.
pub(crate) struct Start {
    parameters: Vec<C64>,
    solutions: Vec<Vec<C64>>,
}

impl std::fmt::Debug for Start {
    /// Sizes only: thousands of start solutions make an unreadable assertion message.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Start {{ {} parameters, {} solutions }}",
            self.parameters.len(),
            self.solutions.len()
        )
    }
}

impl Start {
    /// Checks that `data` belongs to `system` (sizes, name) and converts it.
    fn new<S: System>(data: &StartData, system: &S, name: &str) -> Result<Start, SolveError> {
        if data.name != name {
            return Err(SolveError::StartData {
                solver: name.to_string(),
                message: format!("the file is for solver {}", data.name),
            });
        }
        Start::sized(data, system, name)
    }

    /// Checks that the sizes of `data` are those of `system` and converts it (`name` only
    /// labels the error).
    fn sized<S: System>(data: &StartData, system: &S, name: &str) -> Result<Start, SolveError> {
        let bad = |message: String| SolveError::StartData {
            solver: name.to_string(),
            message,
        };
        if data.start_parameters.len() != system.nparams() || data.kept.len() != system.nvars() {
            return Err(bad(format!(
                "{} parameters and {} unknowns, the generated system has {} and {}",
                data.start_parameters.len(),
                data.kept.len(),
                system.nparams(),
                system.nvars()
            )));
        }
        if let Some(s) = data.solutions.iter().find(|s| s.len() != system.nvars()) {
            return Err(bad(format!(
                "a start solution has {} entries, the system has {} unknowns",
                s.len(),
                system.nvars()
            )));
        }
        Ok(Start {
            parameters: data.start_parameters_c(),
            solutions: data.solutions_c(),
        })
    }

    /// Parses embedded RON text.
    pub(crate) fn embedded<S: System>(system: &S, name: &str) -> Result<Start, SolveError> {
        let text = embedded::ron(name).ok_or_else(|| SolveError::MissingStartData {
            solver: name.to_string(),
        })?;
        let data = StartData::from_ron(text, &format!("start-data/{name}.ron")).map_err(|e| {
            SolveError::StartData {
                solver: name.to_string(),
                message: e.to_string(),
            }
        })?;
        Start::new(&data, system, name)
    }
}

/// A minimal solver for `N` points in three views, built from a generated system `S`.
#[derive(Clone, Debug)]
pub struct Solver<S: System, const N: usize> {
    system: S,
    name: Cow<'static, str>,
    prior: Prior,
    start: Arc<Start>,
    frame: Option<ImageFrame>,
    passes: Passes,
    /// The name with the [`Passes::suffix`] of a variant, `None` for the default passes.
    variant: Option<String>,
}

impl<S: System, const N: usize> Solver<S, N> {
    pub(crate) fn with_start(
        system: S,
        name: &'static str,
        prior: Prior,
        start: Arc<Start>,
    ) -> Self {
        debug_assert_eq!(system.nparams(), 6 * N);
        Solver {
            system,
            name: Cow::Borrowed(name),
            prior,
            start,
            frame: None,
            passes: Passes::default(),
            variant: None,
        }
    }

    /// A solver for any square relaxation of `prior` in three views with `N` points (ω
    /// parametrization, formulation.md §1 unknown and parameter layout), tracking the start
    /// data `data` on `system`, e.g. one of several tied relaxations compared on the same
    /// scenes (SM §11.1, `cargo xtask select`). `name` labels the solver (its rows in
    /// `evaluate::evaluate`); unlike [`Self::with_start_data`] it need not be `data.name`.
    ///
    /// Rejects a system whose sizes are not those of `prior` with `N` points (`6N` parameters,
    /// `free + 3N − 1` unknowns) and start data of another prior, view or point count,
    /// parametrization, or with other sizes than `system`.
    pub fn from_start_data(
        system: S,
        name: impl Into<Cow<'static, str>>,
        prior: Prior,
        data: &StartData,
    ) -> Result<Self, SolveError> {
        let name = name.into();
        let shape = |message: String| SolveError::Shape {
            solver: name.to_string(),
            message,
        };
        let unknowns = prior.free() + 3 * N - 1;
        if system.nparams() != 6 * N || system.nvars() != unknowns {
            return Err(shape(format!(
                "the system has {} parameters and {} unknowns; prior {} with {N} points in 3 \
                 views needs {} and {unknowns}",
                system.nparams(),
                system.nvars(),
                prior.name(),
                6 * N
            )));
        }
        let found = (
            data.prior.as_str(),
            data.views,
            data.points,
            data.parametrization.as_str(),
        );
        if found != (prior.name(), 3, N, "omega") {
            return Err(SolveError::StartData {
                solver: name.to_string(),
                message: format!(
                    "the data are for prior {} with M = {}, N = {} ({}), not {} with M = 3, N = {N} (omega)",
                    found.0,
                    found.1,
                    found.2,
                    found.3,
                    prior.name()
                ),
            });
        }
        let start = Arc::new(Start::sized(data, &system, &name)?);
        Ok(Solver {
            system,
            name,
            prior,
            start,
            frame: None,
            passes: Passes::default(),
            variant: None,
        })
    }

    /// The same solver with start data read at run time (e.g. a fresh `cargo xtask generate`).
    pub fn with_start_data(&self, data: &StartData) -> Result<Self, SolveError>
    where
        S: Clone,
    {
        Ok(Solver {
            start: Arc::new(Start::new(data, &self.system, &self.name)?),
            ..self.clone()
        })
    }

    /// The same solver conditioning by `frame` in [`MinimalSolver::solve`] (the robust pipeline
    /// conditions every sample by the frame of the whole image).
    pub fn with_frame(self, frame: ImageFrame) -> Self {
        Solver {
            frame: Some(frame),
            ..self
        }
    }

    /// The same solver tracking with `passes` in [`MinimalSolver::solve`]; its
    /// [`MinimalSolver::name`] gets the variant's [`Passes::suffix`].
    pub fn with_passes(self, passes: Passes) -> Self {
        let suffix = passes.suffix();
        Solver {
            passes,
            variant: (!suffix.is_empty()).then(|| format!("{}{suffix}", self.name)),
            ..self
        }
    }

    /// Number of start solutions (= paths per solve).
    pub fn paths(&self) -> usize {
        self.start.solutions.len()
    }

    /// Every real, physically valid solution for `points[view][point]` (pixels).
    pub fn solve(&self, points: &[[Point2<f64>; N]; 3]) -> Result<Vec<Solution<N>>, SolveError> {
        Ok(self.solve_with(points, &SolveOptions::default())?.solutions)
    }

    /// [`Self::solve`] with options and path statistics.
    pub fn solve_with(
        &self,
        points: &[[Point2<f64>; N]; 3],
        opts: &SolveOptions,
    ) -> Result<SolveReport<N>, SolveError> {
        self.solve_observed(points, opts, &|| {})
    }

    /// [`Self::solve_with`], calling `on_path` once as each of the [`Self::paths`] paths ends
    /// (from the thread that tracked it): a progress bar's tick for solves of minutes.
    pub fn solve_observed(
        &self,
        points: &[[Point2<f64>; N]; 3],
        opts: &SolveOptions,
        on_path: &(dyn Fn() + Sync),
    ) -> Result<SolveReport<N>, SolveError> {
        self.solve_pixels(&points.map(|v| v.map(|p| [p.x, p.y])), opts, on_path)
    }

    fn solve_pixels(
        &self,
        pixels: &[[[f64; 2]; N]; 3],
        opts: &SolveOptions,
        on_path: &(dyn Fn() + Sync),
    ) -> Result<SolveReport<N>, SolveError> {
        let Passes {
            arc_height,
            second_pass,
        } = opts.passes;
        if !arc_height.is_finite() {
            return Err(SolveError::ArcHeight(arc_height));
        }
        let norm = conditioning(pixels, opts)?;
        let target = target(&norm, pixels);
        let paths = passes(
            self.start.parameters.clone(),
            target,
            arc_height,
            second_pass,
        );
        let (ends, first) = track_passes(
            &self.system,
            &self.start.solutions,
            &paths,
            &opts.tracker,
            |path| self.track(path, opts, on_path),
        )?;
        Ok(self.report(&ends, first, &norm, pixels))
    }

    /// Every start solution tracked along `path`, in parallel or on this thread as `opts` say,
    /// calling `on_path` as each path ends.
    fn track(
        &self,
        path: &ParameterPath,
        opts: &SolveOptions,
        on_path: &(dyn Fn() + Sync),
    ) -> Result<Vec<PathResult>, HomotopyError> {
        let (system, starts) = (&self.system, &self.start.solutions);
        if opts.parallel {
            return track_all_observed(system, starts, path, &opts.tracker, on_path);
        }
        let mut ws = Workspace::new(system);
        starts
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let r = track_with(system, &mut ws, s, path, &opts.tracker, i as u64);
                on_path();
                r
            })
            .collect()
    }

    /// The candidate cameras of `solve` on a RANSAC sample (`sample[point][view]`), with the
    /// solver's frame; none for a sample of the wrong size or a solve that fails.
    fn candidates(
        &self,
        sample: &[Track],
        solve: impl FnOnce(&[[[f64; 2]; N]; 3], &SolveOptions) -> Result<SolveReport<N>, SolveError>,
    ) -> Vec<Candidate> {
        if sample.len() != N {
            return Vec::new();
        }
        let pixels: [[[f64; 2]; N]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|p| sample[p][i]));
        let opts = SolveOptions {
            frame: self.frame,
            passes: self.passes,
            ..SolveOptions::default()
        };
        solve(&pixels, &opts)
            .map(|r| r.solutions.iter().map(Solution::candidate).collect())
            .unwrap_or_default()
    }

    /// The report of the endpoints `ends` of a solve of `pixels` conditioned by `norm`:
    /// duplicates dropped, statuses counted, the real physical endpoints made solutions.
    fn report(
        &self,
        ends: &[PathResult],
        first_pass: usize,
        norm: &Normalisation,
        pixels: &[[[f64; 2]; N]; 3],
    ) -> SolveReport<N> {
        let dup = duplicates(ends);
        let mut report = SolveReport {
            solutions: Vec::new(),
            paths: ends.len(),
            paths_succeeded: 0,
            duplicates: dup.iter().filter(|&&d| d).count(),
            statuses: StatusCounts::default(),
            real: 0,
            steps: 0,
            rejected_steps: 0,
            second_pass_found: 0,
        };
        for (k, (end, &dup)) in ends.iter().zip(&dup).enumerate() {
            report.steps += end.steps;
            report.rejected_steps += end.rejected;
            if dup {
                continue;
            }
            report.statuses.add(end.status);
            if k >= first_pass && end.is_success() {
                report.second_pass_found += 1;
            }
            if let Some(x) = end.is_success().then(|| real_part(end)).flatten() {
                report.real += 1;
                if let Some(s) = self.physical(&x, norm, pixels) {
                    report.solutions.push(s);
                }
            }
        }
        report.paths_succeeded = report.statuses.success;
        report
    }

    /// The solution of the real endpoint `x` in pixels, if it is a real camera with positive
    /// depths and recoverable poses.
    fn physical(
        &self,
        x: &[f64],
        norm: &Normalisation,
        pixels: &[[[f64; 2]; N]; 3],
    ) -> Option<Solution<N>> {
        let [u, v, w_f, w_g, sigma] = omega_unknowns(self.prior, x);
        let conditioned = Intrinsics::from_omega(u, v, w_f, w_g, sigma).ok()?;
        let k = norm.denormalise_k(&conditioned.k());
        let intrinsics = Intrinsics::from_k(&k).ok()?;
        let depths = depths::<N>(&x[self.prior.free()..]);
        if !depths.iter().flatten().all(|&d| d > 0.0 && d.is_finite()) {
            return None;
        }
        let poses = poses(&k, &depths, pixels).ok()?;
        let residual = reprojection_error(&k, &depths, &poses, pixels);
        Some(Solution {
            intrinsics,
            k,
            depths,
            poses,
            residual,
        })
    }
}

/// The conditioning of a solve of `pixels` (`opts.frame`, or the points' bounding box); an
/// error for a coordinate that is not finite.
fn conditioning<const N: usize>(
    pixels: &[[[f64; 2]; N]; 3],
    opts: &SolveOptions,
) -> Result<Normalisation, SolveError> {
    for (view, row) in pixels.iter().enumerate() {
        if let Some(point) = row
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(SolveError::NonFinite { view, point });
        }
    }
    let frame = match opts.frame {
        Some(frame) => frame,
        None => ImageFrame::from_points(pixels.iter().flatten())?,
    };
    Ok(Normalisation::new(&KnownIntrinsics::default(), &frame)?)
}

/// `p₁`: the conditioned points, view-major, the `N` `x` coordinates then the `N` `y`
/// coordinates of each view (the parameter layout of `docs/formats.md`, start data).
fn target<const N: usize>(norm: &Normalisation, pixels: &[[[f64; 2]; N]; 3]) -> Vec<C64> {
    let mut p = vec![C64::new(0.0, 0.0); 6 * N];
    for (i, row) in pixels.iter().enumerate() {
        for (q, px) in row.iter().enumerate() {
            let [x, y] = norm.point(px);
            p[2 * N * i + q] = C64::new(x, 0.0);
            p[2 * N * i + N + q] = C64::new(y, 0.0);
        }
    }
    p
}

/// `Re x` if the endpoint is real ([`IMAG_TOL`]).
fn real_part(end: &PathResult) -> Option<Vec<f64>> {
    let scale = end.x.iter().map(|z| z.norm()).fold(1.0, f64::max);
    end.x
        .iter()
        .all(|z| z.im.abs() <= IMAG_TOL * scale)
        .then(|| end.x.iter().map(|z| z.re).collect())
}

/// `(u, v, w_f, w_g, σ)` from the leading unknowns of a solution (formulation.md §1 order: the
/// unknown intrinsics among `u, v, w_f, w_g, σ`); the prior supplies the rest (`w_g = w_f` for
/// square pixels, `σ = 0` for zero skew).
fn omega_unknowns(prior: Prior, x: &[f64]) -> [f64; 5] {
    match prior {
        Prior::Ffuv0 => [x[0], x[1], x[2], x[2], 0.0],
        Prior::Fguv0 => [x[0], x[1], x[2], x[3], 0.0],
        Prior::Fguvs => [x[0], x[1], x[2], x[3], x[4]],
    }
}

/// The leading unknowns of a solution from `(u, v, w_f, w_g, σ)` on the prior's variety: the
/// inverse of [`omega_unknowns`].
fn omega_unknowns_of(prior: Prior, w: &[f64; 5]) -> Vec<f64> {
    w[..prior.free()].to_vec()
}

/// The depths `λ_ip` from the depth unknowns `λ_12..λ_1N, λ_21..λ_2N, λ_31..λ_3N`, with
/// `λ_11 = 1`.
fn depths<const N: usize>(lambda: &[f64]) -> [[f64; N]; 3] {
    let mut out = [[0.0; N]; 3];
    out[0][0] = 1.0;
    let flat = out.iter_mut().flatten().skip(1);
    for (d, &l) in flat.zip(lambda) {
        *d = l;
    }
    out
}

impl<S: System + Clone, const N: usize> MinimalSolver for Solver<S, N> {
    fn name(&self) -> &str {
        self.variant.as_deref().unwrap_or(&self.name)
    }

    fn sample_size(&self) -> usize {
        N
    }

    fn prior(&self) -> Prior {
        self.prior
    }

    /// All candidates; none for a sample of the wrong size or one the solver cannot condition.
    fn solve(&self, sample: &[Track]) -> Vec<Candidate> {
        self.candidates(sample, |pixels, opts| {
            self.solve_pixels(pixels, opts, &|| {})
        })
    }

    fn anchored(&self) -> bool {
        true
    }

    /// The candidate that continues `model` (one path, [`Solver::solve_near`]); none for a
    /// sample of the wrong size or one the solver cannot condition.
    fn solve_near(&self, sample: &[Track], model: &Candidate) -> Option<Vec<Candidate>> {
        Some(self.candidates(sample, |pixels, opts| {
            self.solve_pixels_near(pixels, model, opts)
        }))
    }
}

/// Defines the front-end module `$name` of the generated system `generated::$name`.
macro_rules! front_end {
    ($(#[$doc:meta])* $name:ident, $prior:ident) => {
        $(#[$doc])*
        pub mod $name {
            use crate::generated::$name as generated;
            use crate::online::{SolveError, SolveOptions, SolveReport, Start};
            use nalgebra::Point2;
            use std::sync::{Arc, OnceLock};

            /// Number of points `N` of a minimal sample.
            pub const POINTS: usize = generated::POINTS;

            /// The solver type.
            pub type Solver = crate::online::Solver<generated::DepthEquations, POINTS>;
            /// One solution.
            pub type Solution = crate::online::Solution<POINTS>;

            /// The solver with the embedded start data (parsed once per process).
            pub fn solver() -> Result<Solver, SolveError> {
                static START: OnceLock<Result<Arc<Start>, SolveError>> = OnceLock::new();
                let start = START
                    .get_or_init(|| {
                        Start::embedded(&generated::DepthEquations, generated::NAME).map(Arc::new)
                    })
                    .clone()?;
                Ok(Solver::with_start(
                    generated::DepthEquations,
                    generated::NAME,
                    crate::cameras::Prior::$prior,
                    start,
                ))
            }

            /// Every real, physically valid solution for `points[view][point]` (pixels).
            pub fn solve(points: &[[Point2<f64>; POINTS]; 3]) -> Result<Vec<Solution>, SolveError> {
                solver()?.solve(points)
            }

            /// [`solve`] with options and path statistics.
            pub fn solve_with(
                points: &[[Point2<f64>; POINTS]; 3],
                opts: &SolveOptions,
            ) -> Result<SolveReport<POINTS>, SolveError> {
                solver()?.solve_with(points, opts)
            }
        }
    };
}
pub(crate) use front_end;

/// The names of the solvers with front ends.
pub const SOLVER_NAMES: [&str; 3] = ["ffuv0", "fguv0", "fguvs"];

/// The minimal sample size `N` of the solver called `name` (no start data needed).
pub fn sample_size(name: &str) -> Result<usize, crate::Error> {
    match name {
        "ffuv0" => Ok(crate::ffuv0::POINTS),
        "fguv0" => Ok(crate::fguv0::POINTS),
        "fguvs" => Ok(crate::fguvs::POINTS),
        _ => Err(crate::Error::UnknownSolver {
            name: name.to_string(),
            known: SOLVER_NAMES.join(", "),
        }),
    }
}

/// The solver called `name` behind the robust pipeline's interface, conditioning by `frame`
/// and tracking with `passes`.
pub fn minimal_solver(
    name: &str,
    frame: Option<ImageFrame>,
    passes: Passes,
) -> Result<Box<dyn MinimalSolver>, crate::Error> {
    sample_size(name)?;
    fn boxed<S: System + Clone + 'static, const N: usize>(
        s: Result<Solver<S, N>, SolveError>,
        frame: Option<ImageFrame>,
        passes: Passes,
    ) -> Result<Box<dyn MinimalSolver>, crate::Error> {
        let s = s?.with_passes(passes);
        Ok(Box::new(match frame {
            Some(f) => s.with_frame(f),
            None => s,
        }))
    }
    match name {
        "ffuv0" => boxed(crate::ffuv0::solver(), frame, passes),
        "fguv0" => boxed(crate::fguv0::solver(), frame, passes),
        _ => boxed(crate::fguvs::solver(), frame, passes),
    }
}

#[cfg(test)]
mod tests;
