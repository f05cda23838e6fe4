//! The online Kruppa solvers `kruppa8`, `kruppa7`, `kruppa6` (docs/kruppa.md §Online solve):
//! fundamental matrices by the method's front-end, the Kruppa relaxation solved by a parameter
//! homotopy from the embedded start data (`start-data/kruppa.ron`, found by monodromy), the
//! real positive-definite DIACs turned into `K`, and the cameras from the essential matrices
//! `E = Kᵀ F K` (HZ §9.6) with cheirality decided on the sample's tracks.
//!
//! **Candidates.** Every real positive-definite solution of every problem of the sample (one
//! triple for `kruppa8`, up to 27 for `kruppa7`, up to 3 for `kruppa6`) gives a candidate, as
//! PoseLib's minimal solvers return all their solutions; they are ordered by the relative
//! residual of the equation the relaxation dropped, which vanishes at a consistent triple
//! without noise, so the first candidate is the most plausible one and RANSAC scores them all.

use super::equations::{NPARAMS, NVARS};
use super::fundamental::svd3;
use super::system::KruppaSystem;
use super::{kruppa6, kruppa7, kruppa8, KruppaError, KruppaProblem};
use crate::cameras::{Candidate, Prior, Track};
use crate::homotopy::{track_all, ParameterPath, PathStatus, TrackerOptions, C64};
use crate::ransac::MinimalSolver;
use crate::start_data::StartData;
use nalgebra::{Matrix3, Vector3};
use std::sync::OnceLock;

/// The start data of [`KruppaSystem::default`], written by `cargo xtask generate-kruppa`.
const START_RON: &str = include_str!("../../../start-data/kruppa.ron");

/// A tracked endpoint counts as real when `|Im x_k| ≤ REAL_TOLERANCE · max(1, ‖x‖_∞)` for all
/// `k`. Endpoints are Newton-refined to `FINAL_TOL = 1e-13` relative and accepted only with
/// condition below `SINGULAR_CONDITION = 1e10`, so a real solution of the real target system
/// keeps an imaginary part of at most ~1e-13 times its condition; `√ε ≈ 1.5e-8` separates
/// that from genuinely complex pairs, whose imaginary parts are of the order of the solution
/// unless the pair is about to meet the real line (a near-double real root, where the real
/// part alone is as good an estimate as any).
pub const REAL_TOLERANCE: f64 = 1.5e-8;

/// The start parameters and solutions, parsed once.
struct Start {
    parameters: Vec<C64>,
    solutions: Vec<Vec<C64>>,
}

fn start() -> Result<&'static Start, KruppaError> {
    static START: OnceLock<Result<Start, KruppaError>> = OnceLock::new();
    START
        .get_or_init(|| {
            let data = StartData::from_ron(START_RON, "start-data/kruppa.ron")
                .map_err(|e| KruppaError::StartData(e.to_string()))?;
            let parameters = data.start_parameters_c();
            if parameters.len() != NPARAMS || data.solutions.iter().any(|s| s.len() != NVARS) {
                return Err(KruppaError::StartData(format!(
                    "start-data/kruppa.ron has {} parameters and solutions of {:?} unknowns, \
                     the Kruppa system {NPARAMS} and {NVARS}",
                    parameters.len(),
                    data.solutions.first().map(Vec::len)
                )));
            }
            Ok(Start {
                parameters,
                solutions: data.solutions_c(),
            })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// How the fundamental matrices are estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Normalised eight-point algorithm on each pair (8 tracks in a minimal sample).
    Eight,
    /// Seven-point algorithm on each pair, every combination (7 tracks).
    Seven,
    /// Six-point three-view projective reconstruction (6 tracks).
    Six,
}

impl Method {
    /// `kruppa8`, `kruppa7`, `kruppa6`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Eight => "kruppa8",
            Method::Seven => "kruppa7",
            Method::Six => "kruppa6",
        }
    }

    /// Parses `kruppa8`, `kruppa7`, `kruppa6`.
    pub fn from_name(name: &str) -> Option<Method> {
        [Method::Eight, Method::Seven, Method::Six]
            .into_iter()
            .find(|m| m.name() == name)
    }

    /// Tracks of a minimal sample.
    pub fn sample_size(self) -> usize {
        match self {
            Method::Eight => 8,
            Method::Seven => 7,
            Method::Six => 6,
        }
    }

    /// The Kruppa problems of a sample.
    pub fn problems(self, tracks: &[Track]) -> Result<Vec<KruppaProblem>, KruppaError> {
        match self {
            Method::Eight => kruppa8(tracks),
            Method::Seven => kruppa7(tracks),
            Method::Six => kruppa6(tracks),
        }
    }
}

/// One real positive-definite solution of a Kruppa problem.
#[derive(Clone, Debug, PartialEq)]
pub struct KruppaSolution {
    /// Index of the problem in the front-end's list.
    pub problem: usize,
    /// Pixel calibration, `K₃₃ = 1`.
    pub k: Matrix3<f64>,
    /// Relative residual of the dropped Kruppa equation.
    pub dropped_residual: f64,
}

/// A Kruppa baseline: front-end, homotopy from the embedded start data, pose recovery.
#[derive(Clone, Debug)]
pub struct KruppaSolver {
    method: Method,
    system: KruppaSystem,
    tracker: TrackerOptions,
    start: &'static Start,
}

impl std::fmt::Debug for Start {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Start({} solutions)", self.solutions.len())
    }
}

impl KruppaSolver {
    /// The solver of `method`; an error only if the embedded start data are unreadable.
    pub fn new(method: Method) -> Result<Self, KruppaError> {
        Ok(KruppaSolver {
            method,
            system: KruppaSystem::default(),
            tracker: TrackerOptions::default(),
            start: start()?,
        })
    }

    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of start solutions (paths per problem).
    pub fn start_solutions(&self) -> usize {
        self.start.solutions.len()
    }

    /// The real solutions of one problem whose DIAC is positive definite, with the residual of
    /// the dropped equation.
    pub fn solve_problem(
        &self,
        index: usize,
        problem: &KruppaProblem,
    ) -> Result<Vec<KruppaSolution>, KruppaError> {
        let path = ParameterPath::segment(
            self.start.parameters.clone(),
            problem.complex_parameters().to_vec(),
        );
        let ends = track_all(&self.system, &self.start.solutions, &path, &self.tracker)
            .map_err(|e| KruppaError::Homotopy(e.to_string()))?;
        let dropped = self.system.dropped();
        Ok(ends
            .iter()
            .filter(|r| r.status == PathStatus::Success)
            .filter_map(|r| real_part(&r.x))
            .filter_map(|x| {
                let k = problem.calibration(&x).ok()?;
                Some(KruppaSolution {
                    problem: index,
                    k: k / k[(2, 2)],
                    dropped_residual: problem.diac_residuals(&x)[dropped],
                })
            })
            .collect())
    }

    /// All real positive-definite solutions of all problems of a sample, ordered by the
    /// dropped-equation residual, with the problems.
    pub fn calibrations(
        &self,
        tracks: &[Track],
    ) -> Result<(Vec<KruppaProblem>, Vec<KruppaSolution>), KruppaError> {
        let problems = self.method.problems(tracks)?;
        let mut solutions = Vec::new();
        for (i, p) in problems.iter().enumerate() {
            solutions.extend(self.solve_problem(i, p)?);
        }
        solutions.sort_by(|a, b| a.dropped_residual.total_cmp(&b.dropped_residual));
        Ok((problems, solutions))
    }
}

/// The real part of `x` if it is real within [`REAL_TOLERANCE`].
fn real_part(x: &[C64]) -> Option<[f64; NVARS]> {
    let scale = x.iter().map(|z| z.norm()).fold(1.0, f64::max);
    x.iter()
        .all(|z| z.im.abs() <= REAL_TOLERANCE * scale)
        .then(|| std::array::from_fn(|k| x[k].re))
}

impl MinimalSolver for KruppaSolver {
    fn name(&self) -> &str {
        self.method.name()
    }
    fn sample_size(&self) -> usize {
        self.method.sample_size()
    }
    /// Kruppa's equations constrain all five intrinsics.
    fn prior(&self) -> Prior {
        Prior::Fguvs
    }
    fn solve(&self, sample: &[Track]) -> Vec<Candidate> {
        let Ok((problems, solutions)) = self.calibrations(sample) else {
            return Vec::new();
        };
        solutions
            .iter()
            .filter_map(|s| cameras(&problems[s.problem], &s.k, sample))
            .collect()
    }
}

/// Normalised rays `K⁻¹ (x, y, 1)` of every track in every view.
fn rays(k_inv: &Matrix3<f64>, tracks: &[Track]) -> Vec<[Vector3<f64>; 3]> {
    tracks
        .iter()
        .map(|t| std::array::from_fn(|v| k_inv * Vector3::new(t[v][0], t[v][1], 1.0)))
        .collect()
}

/// The two rotations and the unit translation direction of an essential matrix `E = [t]× R`
/// (HZ Result 9.19): `R = U W Vᵀ` or `U Wᵀ Vᵀ`, `t = ±u₃`, with `U, V` made proper.
fn essential_factors(e: &Matrix3<f64>) -> Option<([Matrix3<f64>; 2], Vector3<f64>)> {
    let d = svd3(e).ok()?;
    let proper = |m: Matrix3<f64>| if m.determinant() < 0.0 { -m } else { m };
    let (u, v) = (proper(d.u), proper(d.v));
    let w = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let t = u.column(2).into_owned();
    Some((
        [u * w * v.transpose(), u * w.transpose() * v.transpose()],
        t,
    ))
}

/// Depths `(λ_i, λ_j)` of `λ_j y_j = λ_i R y_i + t` in the least-squares sense.
fn two_view_depths(
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    yi: &Vector3<f64>,
    yj: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let a = r * yi;
    // normal equations of [a, −y_j] (λ_i, λ_j)ᵀ = −t
    let (aa, ab, bb) = (a.dot(&a), -a.dot(yj), yj.dot(yj));
    let (ra, rb) = (-a.dot(t), yj.dot(t));
    let det = aa * bb - ab * ab;
    if det.abs() <= f64::EPSILON * aa * bb {
        return None;
    }
    Some(((ra * bb - ab * rb) / det, (aa * rb - ab * ra) / det))
}

/// A relative pose `y_j ∝ R y_i + t` and the number of tracks it puts in front of both cameras.
struct Hypothesis {
    front: usize,
    r: Matrix3<f64>,
    t: Vector3<f64>,
}

impl Hypothesis {
    /// Keeps the hypothesis with more tracks in front (at least one).
    fn better(self, other: Option<Hypothesis>) -> Option<Hypothesis> {
        match other {
            Some(o) if o.front >= self.front => Some(o),
            _ if self.front == 0 => other,
            _ => Some(self),
        }
    }
}

/// `R₂, t₂` (‖t₂‖ = 1) from `E₁₂`: the factorisation with most tracks in front of both
/// cameras, and the points triangulated by it in the frame of camera 1.
fn second_view(
    e: &Matrix3<f64>,
    y: &[[Vector3<f64>; 3]],
) -> Option<(Hypothesis, Vec<Vector3<f64>>)> {
    let (rotations, t) = essential_factors(e)?;
    let mut best = None;
    for r in rotations {
        for t in [t, -t] {
            let front = y
                .iter()
                .filter_map(|y| two_view_depths(&r, &t, &y[0], &y[1]))
                .filter(|&(a, b)| a > 0.0 && b > 0.0)
                .count();
            best = Hypothesis { front, r, t }.better(best);
        }
    }
    let best = best?;
    let points = y
        .iter()
        .map(|y| y[0] * two_view_depths(&best.r, &best.t, &y[0], &y[1]).map_or(0.0, |d| d.0))
        .collect();
    Some((best, points))
}

/// `R₃, t₃` from `E₁₃` and the points: for each rotation, the scale `s` of `t₃ = s t̂₃` by
/// least squares on `y₃ × (R₃ X + s t̂₃) = 0`; the rotation with most points in front.
fn third_view(
    e: &Matrix3<f64>,
    y: &[[Vector3<f64>; 3]],
    points: &[Vector3<f64>],
) -> Option<Hypothesis> {
    let (rotations, direction) = essential_factors(e)?;
    let mut best = None;
    for r in rotations {
        let (mut num, mut den) = (0.0, 0.0);
        for (x, y) in points.iter().zip(y) {
            let a = y[2].cross(&direction);
            num -= a.dot(&y[2].cross(&(r * x)));
            den += a.dot(&a);
        }
        if den <= 0.0 || den.is_nan() {
            continue;
        }
        let t = direction * (num / den);
        let front = points.iter().filter(|x| (r * *x + t).z > 0.0).count();
        best = Hypothesis { front, r, t }.better(best);
    }
    best
}

/// The three cameras of the calibration `k` on `tracks` (at least eight, all inliers): the
/// fundamental matrices by the eight-point algorithm ([`super::kruppa8`]), then `cameras`.
/// `None` where the tracks or `k` are degenerate.
pub fn cameras_of_calibration(k: &Matrix3<f64>, tracks: &[Track]) -> Option<Candidate> {
    let problem = super::kruppa8(tracks).ok()?.pop()?;
    cameras(&problem, k, tracks)
}

/// The cameras of one calibration `K` of a problem, in the frame of camera 1 with
/// `‖C₂‖ = 1`: [`second_view`] from `E₁₂ = Kᵀ F₁₂ K`, then [`third_view`] from `E₁₃` (pixel
/// `F = Nᵀ F̃ N` for the normalised `F̃`). `None` when no factorisation puts a track in front
/// of the cameras.
fn cameras(problem: &KruppaProblem, k: &Matrix3<f64>, tracks: &[Track]) -> Option<Candidate> {
    let k_inv = k.try_inverse()?;
    let y = rays(&k_inv, tracks);
    let n = problem.normalisation;
    let essential =
        |pair: usize| k.transpose() * n.transpose() * problem.fundamentals[pair] * n * k;
    let (v2, points) = second_view(&essential(0), &y)?;
    let v3 = third_view(&essential(1), &y, &points)?;
    let centre = |h: &Hypothesis| -(h.r.transpose() * h.t);
    Some(Candidate {
        k: *k,
        r: [Matrix3::identity(), v2.r, v3.r],
        c: [Vector3::zeros(), centre(&v2), centre(&v3)],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{sample, Layout, SceneConfig};
    use crate::triangulate::Triangulator;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Required agreement of the recovered and the true `K` on noiseless data (issue 7):
    /// `‖K − K_true‖_F / ‖K_true‖_F`.
    const K_TOLERANCE: f64 = 1e-6;
    /// Largest squared reprojection error (px², summed over the views) of a sample track under
    /// the candidate whose `K` is the true one, noiseless: the cameras come from the same
    /// exact data, so only rounding (and the conditioning of the triangulation) remains.
    const REPROJECTION_TOLERANCE2: f64 = 1e-12;
    /// Residual of a start solution relative to `max(1, ‖x‖∞²)` (the equations are quadratic
    /// in `x`): the solutions were Newton-refined to 1e-13 relative; the RON text round-trips
    /// exactly.
    const START_RESIDUAL: f64 = 1e-10;

    fn scene_tracks<const N: usize>(
        layout: Layout,
        sigma: f64,
        seed: u64,
    ) -> (Matrix3<f64>, Vec<Track>) {
        let config = SceneConfig {
            layout,
            noise_sigma: sigma,
            ..SceneConfig::paper("fguvs").expect("fguvs is a paper solver")
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scene = sample::<N, _>(&config, &mut rng).expect("the paper configuration draws");
        let tracks = (0..N)
            .map(|p| std::array::from_fn(|v| scene.points[v][p]))
            .collect();
        (scene.k, tracks)
    }

    fn k_error(k: &Matrix3<f64>, truth: &Matrix3<f64>) -> f64 {
        (k - truth).norm() / truth.norm()
    }

    /// The candidate nearest to the truth and its relative `K` error.
    fn nearest<'a>(
        candidates: &'a [Candidate],
        truth: &Matrix3<f64>,
    ) -> Option<(&'a Candidate, f64)> {
        candidates
            .iter()
            .map(|c| (c, k_error(&c.k, truth)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    fn general_scene(method: Method, seed: u64) -> (Matrix3<f64>, Vec<Track>) {
        match method {
            Method::Eight => scene_tracks::<8>(Layout::General, 0.0, seed),
            Method::Seven => scene_tracks::<7>(Layout::General, 0.0, seed),
            Method::Six => scene_tracks::<6>(Layout::General, 0.0, seed),
        }
    }

    /// Noiseless general scenes: the true `K` is among the candidates of every solver, and
    /// that candidate's cameras reproject the sample (an independent check of the poses).
    #[test]
    fn noiseless_general_scenes_recover_the_true_calibration() {
        for method in [Method::Eight, Method::Seven, Method::Six] {
            let solver = KruppaSolver::new(method).unwrap();
            let (mut worst, mut total) = (0.0_f64, 0);
            for seed in 0..10 {
                let (k, tracks) = general_scene(method, 300 + seed);
                let candidates = solver.solve(&tracks);
                total += candidates.len();
                let (best, err) = nearest(&candidates, &k)
                    .unwrap_or_else(|| panic!("{}: no candidate, seed {seed}", method.name()));
                assert!(
                    err < K_TOLERANCE,
                    "{}, seed {seed}: K error {err:e}",
                    method.name()
                );
                let tri = Triangulator::new(best).unwrap();
                for t in &tracks {
                    let e = tri.triangulate(t).unwrap().squared_error();
                    assert!(
                        e < REPROJECTION_TOLERANCE2,
                        "{}: reprojection {e:e}",
                        method.name()
                    );
                }
                worst = worst.max(err);
            }
            println!(
                "{}: worst K error {worst:.1e}, {:.1} candidates per sample",
                method.name(),
                total as f64 / 10.0
            );
        }
    }

    /// On a consistent noiseless triple the dropped equation ranks the true solution first.
    #[test]
    fn the_dropped_equation_ranks_the_truth_first_for_kruppa6_and_kruppa8() {
        for method in [Method::Eight, Method::Six] {
            let solver = KruppaSolver::new(method).unwrap();
            for seed in 0..5 {
                let (k, tracks) = general_scene(method, 400 + seed);
                let (_, solutions) = solver.calibrations(&tracks).unwrap();
                let first = solutions
                    .first()
                    .expect("a real positive-definite solution");
                assert!(
                    k_error(&first.k, &k) < K_TOLERANCE,
                    "{} seed {seed}",
                    method.name()
                );
            }
        }
    }

    /// With pixel noise every solver runs and returns plausible cameras only (finite, upper
    /// triangular `K` with positive focal lengths).
    #[test]
    fn noisy_samples_give_plausible_candidates() {
        for method in [Method::Eight, Method::Seven, Method::Six] {
            let solver = KruppaSolver::new(method).unwrap();
            for seed in 0..5 {
                let (_, tracks) = match method {
                    Method::Eight => scene_tracks::<8>(Layout::General, 1.0, 500 + seed),
                    Method::Seven => scene_tracks::<7>(Layout::General, 1.0, 500 + seed),
                    Method::Six => scene_tracks::<6>(Layout::General, 1.0, 500 + seed),
                };
                for c in solver.solve(&tracks) {
                    assert!(c.is_plausible(), "{}: {c:?}", method.name());
                }
            }
        }
    }

    /// The embedded start solutions solve the relaxation at the start parameters.
    #[test]
    fn embedded_start_data_solve_the_system() {
        use crate::homotopy::System;
        let start = start().unwrap();
        let sys = KruppaSystem::default();
        for x in &start.solutions {
            let mut f = [C64::default(); NVARS];
            sys.evaluate_value(x, &start.parameters, &mut f);
            let scale = x.iter().map(|z| z.norm_sqr()).fold(1.0, f64::max);
            assert!(f.iter().all(|v| v.norm() < START_RESIDUAL * scale), "{f:?}");
        }
    }

    #[test]
    fn names_and_sizes() {
        for method in [Method::Eight, Method::Seven, Method::Six] {
            let solver = KruppaSolver::new(method).unwrap();
            assert_eq!(Method::from_name(solver.name()), Some(method));
            assert_eq!(solver.sample_size(), method.sample_size());
            assert!(solver.solve(&[]).is_empty());
        }
        assert_eq!(Method::from_name("kruppa5"), None);
    }

    /// Success rates (true `K` among the candidates within 1e-6 and 1e-2), candidates per
    /// sample and time per solve, on general and on Kruppa-degenerate noiseless scenes, and the
    /// median best `K` error with noise: `cargo test --release -p solvers kruppa_rates --
    /// --ignored --nocapture`. 200 scenes per setting, 50 for `kruppa7` (which tracks ~20
    /// problems per sample). Measures, does not assert.
    #[test]
    #[ignore]
    fn kruppa_rates() {
        for (layout, sigma) in [
            (Layout::General, 0.0),
            (Layout::KruppaDegenerate, 0.0),
            (Layout::General, 1.0),
        ] {
            for method in [Method::Eight, Method::Seven, Method::Six] {
                let solver = KruppaSolver::new(method).unwrap();
                let count: u64 = if method == Method::Seven { 50 } else { 200 };
                let scenes: Vec<_> = (0..count)
                    .map(|s| match method {
                        Method::Eight => scene_tracks::<8>(layout, sigma, 9000 + s),
                        Method::Seven => scene_tracks::<7>(layout, sigma, 9000 + s),
                        Method::Six => scene_tracks::<6>(layout, sigma, 9000 + s),
                    })
                    .collect();
                let t = std::time::Instant::now();
                let results: Vec<_> = scenes.iter().map(|(_, tr)| solver.solve(tr)).collect();
                let secs = t.elapsed().as_secs_f64() / count as f64;
                let mut errors: Vec<f64> = scenes
                    .iter()
                    .zip(&results)
                    .map(|((k, _), c)| nearest(c, k).map_or(f64::INFINITY, |b| b.1))
                    .collect();
                errors.sort_by(f64::total_cmp);
                let rate =
                    |tol: f64| errors.iter().filter(|&&e| e < tol).count() as f64 / count as f64;
                let candidates: usize = results.iter().map(Vec::len).sum();
                println!(
                    "{:?} σ={sigma} {} ({count} scenes): K within 1e-6 {:.1} %, within 1e-2 {:.1} %, none {:.1} %, median best error {:.2e}, {:.1} candidates, {:.2} ms per solve",
                    layout,
                    method.name(),
                    100.0 * rate(1e-6),
                    100.0 * rate(1e-2),
                    100.0 * results.iter().filter(|c| c.is_empty()).count() as f64 / count as f64,
                    errors[errors.len() / 2],
                    candidates as f64 / count as f64,
                    secs * 1e3
                );
            }
        }
    }

    /// Median best `K` error against the noise level and, for `kruppa8`, the number of tracks
    /// (50 scenes each): shows that the noise sensitivity of the minimal samples is that of
    /// the method (it shrinks with σ and with more tracks), not a defect of the solve.
    /// `cargo test --release -p solvers kruppa_noise -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn kruppa_noise_sensitivity() {
        const COUNT: u64 = 50;
        let median = |method: Method, draw: &dyn Fn(u64) -> (Matrix3<f64>, Vec<Track>)| {
            let solver = KruppaSolver::new(method).unwrap();
            let mut e: Vec<f64> = (0..COUNT)
                .map(|s| {
                    let (k, tracks) = draw(7000 + s);
                    nearest(&solver.solve(&tracks), &k).map_or(f64::INFINITY, |b| b.1)
                })
                .collect();
            e.sort_by(f64::total_cmp);
            e[e.len() / 2]
        };
        for sigma in [0.1, 1.0] {
            let m8 = median(Method::Eight, &|s| {
                scene_tracks::<8>(Layout::General, sigma, s)
            });
            let m6 = median(Method::Six, &|s| {
                scene_tracks::<6>(Layout::General, sigma, s)
            });
            let m100 = median(Method::Eight, &|s| {
                scene_tracks::<100>(Layout::General, sigma, s)
            });
            println!(
                "σ={sigma}: median best K error kruppa8 {m8:.2e}, kruppa6 {m6:.2e}, kruppa8 on 100 tracks {m100:.2e}"
            );
        }
    }
}
