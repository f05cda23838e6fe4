//! Predictor–corrector path tracking with adaptive step size (docs/homotopy.md §Tracker).
//!
//! One step from `t` to `t + h`: a Padé(2, 1) prediction from the Taylor coefficients of the
//! path, or an RK4 prediction for systems without series evaluation
//! ([`predictor`](super::predictor)), then at most [`MAX_CORRECTOR_ITERS`] Newton iterations at
//! `t + h`. The step is accepted when Newton
//! converges *and contracts*: the first correction `δ₀` (the predictor's local error) is at most
//! ten times the target in force (`MAX_PREDICTOR_ERROR / PREDICTOR_ERROR_TARGET`) and every
//! later correction is at most [`CONTRACTION`] times the previous one. This is the a-posteriori
//! form of the criterion of Timme (2021) §3: a prediction inside the region of quadratic Newton
//! convergence of the right path cannot be attracted to another path. The next step size aims
//! `δ₀` at the target `min(cap, θ/ω̂)` where the corrector estimated `ω` ([`Omega`],
//! [`NEWTON_THETA`]; cap [`PREDICTOR_ERROR_TARGET`], or [`RK4_TARGET_CAP`] for RK4) with the
//! error model of the predictor (`h⁴` for Padé(2, 1), `h⁵` for RK4). All norms are weighted per component: `max_j |v_j| / max(1, |x_j|)`.

use super::endgame;
use super::linear::{abs1, max_or_nan};
use super::path::ParameterPath;
use super::predictor::{pade, rk4, taylor, Homotopy};
use super::projective::Projective;
use super::workspace::Workspace;
use super::{HomotopyError, System, C64};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

/// Initial step size in `t`. Paths span `t ∈ [0, 1]`; the controller corrects a poor guess
/// within one or two steps, so this only needs to be reasonable.
pub const INITIAL_STEP: f64 = 0.05;
/// Largest step in `t`: at least 10 steps per path, so the predictor samples the path often
/// enough that nearby paths (monodromy with thousands of solutions) are not confused.
pub const MAX_STEP: f64 = 0.1;
/// Smallest step in `t` before the path is declared a step-size underflow (or classified by
/// the endgame near `t = 1`). At `1e-13` the increment of `t` is within a few ulps of 1.
pub const MIN_STEP: f64 = 1e-13;
/// Largest target of the relative predictor error `‖δ₀‖`; the target in force is
/// `min(PREDICTOR_ERROR_TARGET, θ/ω̂)` ([`NEWTON_THETA`]). Session 3 used a fixed 1e-4 (1e-3
/// let paths jump on `11000` M = 2 with RK4). With the contraction bound, a cap of 1e-3 takes
/// fguv0 solves from 404 to 247 steps per path (1.7× faster, 2131 instead of 2133 distinct
/// solutions); a cap of 1e-2 (178 steps) lets Kruppa monodromy paths jump to another component
/// (32 "solutions" instead of 18, caught by `kruppa::tests`). docs/homotopy.md §Tracker.
pub const PREDICTOR_ERROR_TARGET: f64 = 1e-3;
/// A relative first correction above ten times the target in force means the step was too
/// long: reject it, whatever Newton does next. (The ratio `MAX_PREDICTOR_ERROR /
/// PREDICTOR_ERROR_TARGET` is what the tracker uses.)
pub const MAX_PREDICTOR_ERROR: f64 = 1e-2;
/// Newton must shrink each correction at least by this factor (quadratic convergence from
/// `δ₀ ≤ 1e-2` gives far better; a slower rate means the iterate is not in the basin).
pub const CONTRACTION: f64 = 0.25;
/// Relative Newton tolerance during tracking: the path is followed to `1e-7`, far below the
/// separation of distinct paths (dedup uses 1e-6 after the final refinement to `FINAL_TOL`).
pub const CORRECTOR_TOL: f64 = 1e-7;
/// Newton iterations per step: from `δ₀` at the target `θ/ω̂` one iteration gives about
/// `θ·δ₀/2`, so reaching [`CORRECTOR_TOL`] from `δ₀` at ten times the cap takes three, and one
/// more confirms.
pub const MAX_CORRECTOR_ITERS: usize = 4;
/// `θ` of the Newton-contraction bound (Timme 2021, §3, in a-posteriori form): Newton from an
/// error `e` behaves as `‖δ₁‖ ≈ ω e²/2`; the estimate `ω̂ = 2‖δ₁‖/‖δ₀‖²` of the last accepted
/// step measures how close other paths are (its basin has radius ~`1/ω`), and the target
/// `θ/ω̂` keeps each prediction at a tenth of that radius: long steps where paths are far
/// apart, short ones near a near-collision.
pub const NEWTON_THETA: f64 = 0.1;
/// The cap of the target with the RK4 predictor: session 1 measured path jumps on `11000` M = 2
/// with RK4 at 1e-3, and session 4 found 1280 "solutions" instead of 640 on `11000` M = 3 with
/// RK4 at the Padé cap 1e-3; at 1e-4 (session 3's fixed target) both are right.
pub const RK4_TARGET_CAP: f64 = 1e-4;
/// Factor by which the predictor error target relaxes towards its cap after a step whose
/// corrector measured nothing about `ω` ([`Omega::Unknown`]: the first correction was within
/// [`CORRECTOR_TOL`]). The step size grows at most 2× per step anyway, so this only undoes a
/// target that an earlier near-collision had lowered, over a few steps. Measured on three
/// noiseless SM fguv0 scenes: doubling, resetting to the cap and no relaxation gave 315, 313
/// and 318 steps per path (docs/homotopy.md §Step size).
pub const TARGET_RELAXATION: f64 = 2.0;
/// The target before the first `ω̂` of a path is known (with `newton_theta > 0`): session 3's
/// fixed, safe target.
pub const FIRST_TARGET: f64 = 1e-4;
/// Steps (accepted and rejected) before [`PathStatus::MaxSteps`]: a regular path needs tens of
/// steps; divergent or singular ones approaching `t = 1` geometrically need a few hundred. The
/// count runs over all the affine attempts of a path, and each re-run doubles the limit
/// (`endgame::careful`), so re-run `k` may take `2^k·MAX_STEPS` minus what the earlier attempts
/// used (with the defaults: 2000, then up to 4000 − used, then 8000 − used); a projective
/// re-run starts counting afresh.
pub const MAX_STEPS: usize = 2000;
/// A Newton correction that fails to contract after one of at most this (relative) size is a
/// *stall*: from `1e-5` quadratic convergence would give `~ω·1e-10`, so a larger next correction
/// is the rounding floor of the residual (or a near-singular point), not a prediction outside
/// the basin; the tracker then switches to double-double residuals (docs/homotopy.md §Extended
/// precision). Measured on fguv0: with any non-contraction counting as a stall, 1500 of 2340
/// attempts switched and 60 % of the Newton iterations ran in double-double.
pub const STALL_LEVEL: f64 = 1e-5;
/// Re-runs of a failed path (docs/homotopy.md §Re-runs).
pub const RETRIES: usize = 2;

/// Which predictor the tracker uses (docs/homotopy.md §Predictor).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Predictor {
    /// Padé(2, 1) from Taylor coefficients (one LU factorisation per step) where the system
    /// evaluates on series ([`System::evaluate_series`]), else Runge–Kutta.
    Pade,
    /// Classical fourth-order Runge–Kutta (three fresh LU factorisations per step).
    RungeKutta,
}

impl Predictor {
    /// The predictor actually used for `system` (Padé needs series evaluation), probed once
    /// per tracked path (not per attempt) with the workspace's series buffers.
    fn resolve<S: System + ?Sized>(self, system: &S, ws: &mut Workspace) -> Predictor {
        match self {
            Predictor::Pade if system.evaluate_series(&ws.xser, &ws.pser, &mut ws.fser) => {
                Predictor::Pade
            }
            _ => Predictor::RungeKutta,
        }
    }

    /// Exponent of the local error model `δ₀ ∝ h^q`.
    fn error_order(self) -> f64 {
        match self {
            Predictor::Pade => 4.0,
            Predictor::RungeKutta => 5.0,
        }
    }
}

/// Where the tracker evaluates residuals in double-double arithmetic
/// ([`System::evaluate_value_extended`]; docs/homotopy.md §Extended precision).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// f64 residuals everywhere (the corrections stop at `κ·ε`).
    Double,
    /// f64 until Newton stalls on a good prediction (it stops contracting after a first
    /// correction within bounds: the rounding floor of the residual), then double-double for the
    /// rest of the attempt; double-double in the refinements at `t = 0` and `t = 1`.
    Adaptive,
    /// Double-double residuals in every Newton iteration.
    Extended,
}

/// Tracker settings; [`Default`] gives the documented constants above and those of
/// `endgame`.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerOptions {
    pub predictor: Predictor,
    pub initial_step: f64,
    pub max_step: f64,
    pub min_step: f64,
    pub predictor_error_target: f64,
    pub max_predictor_error: f64,
    pub contraction: f64,
    pub corrector_tol: f64,
    pub max_corrector_iters: usize,
    /// `θ` of the Newton-contraction bound on the predictor error target: the target is
    /// `min(predictor_error_target, θ / ω̂)` with `ω̂ = 2‖δ₁‖ / ‖δ₀‖²` measured by the last
    /// accepted corrector (docs/homotopy.md §Step size); `0` disables the bound.
    pub newton_theta: f64,
    pub max_steps: usize,
    /// Where residuals are evaluated in extended precision (systems that cannot are always
    /// evaluated in f64).
    pub precision: Precision,
    /// `‖x‖_∞` above which a path is declared at infinity.
    pub at_infinity_norm: f64,
    /// Scaled condition number above which an endpoint is declared singular.
    pub singular_condition: f64,
    /// Relative Newton tolerance of the final refinement at `t = 1`.
    pub final_tol: f64,
    /// Number of re-runs of a failed path, each more careful.
    pub retries: usize,
    /// Whether a re-run also takes a new random bend of the parameter path. Off by default: a
    /// different parameter path between the same ends may permute the solutions (monodromy),
    /// so a bent re-run can end on a solution another path already reached and lose its own —
    /// measured on fguv0, ~130 of 2303 solutions per solve (docs/homotopy.md §Re-runs). Only
    /// where any endpoint is as good as any other (monodromy edges) may it be on.
    pub rerun_bend: bool,
    /// Whether a re-run of a straight segment goes through complex `t` instead
    /// ([`ParameterPath::detour`]): side `+1` on the first re-run, `−1` on the second, then
    /// (with `rerun_bend`) random bends. Unlike a
    /// random bend, one of the two sides keeps the segment's homotopy class, and
    /// [`repair_detours`] tries the other side for a detoured path that ended on another path's
    /// solution (docs/homotopy.md §Re-runs). Takes precedence over `rerun_bend` on straight
    /// segments. A path that every attempt loses then takes the wide detours ([`track_with`],
    /// docs/homotopy.md §Wide detours).
    pub detour: bool,
    /// Seed of the re-run bends (combined with the path index: deterministic).
    pub seed: u64,
    /// Whether a failed path is tracked once more, with the same re-runs, in the
    /// multiprojective coordinates of the system's [`projective_groups`](System::projective_groups)
    /// ([`Projective`](super::Projective), docs/homotopy.md §Projective re-runs), along the
    /// same parameter path, so the endpoint is the one the affine path leads to: right after a
    /// first attempt that stops at infinity, otherwise after the affine re-runs.
    pub projective: bool,
    /// Whether a path that reaches `t = 1` and ends [`Singular`](PathStatus::Singular) is
    /// re-run like a failed one (the affine re-runs, then the projective one). Off by default:
    /// at real or special targets a singular endpoint is a diagnosis. On where every endpoint
    /// is regular and a singular verdict is a refinement that failed in these coordinates
    /// (the trace test's witness paths at generic complex slices; docs/homotopy.md §Singular
    /// witnesses re-run).
    pub rerun_singular: bool,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions {
            predictor: Predictor::Pade,
            initial_step: INITIAL_STEP,
            max_step: MAX_STEP,
            min_step: MIN_STEP,
            predictor_error_target: PREDICTOR_ERROR_TARGET,
            max_predictor_error: MAX_PREDICTOR_ERROR,
            contraction: CONTRACTION,
            corrector_tol: CORRECTOR_TOL,
            max_corrector_iters: MAX_CORRECTOR_ITERS,
            newton_theta: NEWTON_THETA,
            max_steps: MAX_STEPS,
            precision: Precision::Adaptive,
            at_infinity_norm: endgame::AT_INFINITY_NORM,
            singular_condition: endgame::SINGULAR_CONDITION,
            final_tol: endgame::FINAL_TOL,
            retries: RETRIES,
            rerun_bend: false,
            detour: false,
            seed: 0x5eed,
            projective: true,
            rerun_singular: false,
        }
    }
}

/// How a path ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum PathStatus {
    /// A regular solution at `t = 1`, refined by Newton to `final_tol`.
    Success,
    /// `‖x‖_∞` exceeded `at_infinity_norm`: the path diverges (a solution at infinity).
    AtInfinity,
    /// The endpoint is singular (condition above `singular_condition`, or Newton does not
    /// converge quadratically there); `x` is the best estimate.
    Singular,
    /// The step size fell below `min_step` before `t = 1` (a near-singularity on the path).
    StepSizeUnderflow,
    /// `max_steps` steps without reaching `t = 1`.
    MaxSteps,
    /// The start point is not a regular solution of `F(x; p₀) = 0`.
    InvalidStart,
}

impl PathStatus {
    /// `true` for the statuses that say nothing about the target (a tracking failure), as
    /// opposed to a diagnosis of the endpoint (success, at infinity, singular).
    pub fn is_failure(self) -> bool {
        matches!(
            self,
            PathStatus::StepSizeUnderflow | PathStatus::MaxSteps | PathStatus::InvalidStart
        )
    }
}

/// The end of one path and how it got there.
#[derive(Clone, Debug, PartialEq)]
pub struct PathResult {
    pub status: PathStatus,
    /// Endpoint (or the last point reached).
    pub x: Vec<C64>,
    /// The `t` reached.
    pub t: f64,
    /// Accepted steps, summed over attempts.
    pub steps: usize,
    /// Rejected steps, summed over attempts.
    pub rejected: usize,
    /// `‖F(x; p(t))‖_∞` at the end.
    pub residual: f64,
    /// Relative size of the last Newton correction (the accuracy of `x`).
    pub accuracy: f64,
    /// Scaled condition number of `∂F/∂x` at the end (row-equilibrated, columns scaled by
    /// `max(1, |x_j|)`; `∞` if exactly singular).
    pub condition: f64,
    /// Attempts made (1 + re-runs).
    pub attempts: usize,
    /// The side of the detour through complex `t` the last attempt took
    /// ([`ParameterPath::detour`]): `±1` a narrow one ([`TrackerOptions::detour`]), `±2` a wide
    /// one ([`track_with`]), `0` none.
    pub detour: i8,
}

impl PathResult {
    pub fn is_success(&self) -> bool {
        self.status == PathStatus::Success
    }

    /// A one-step result ending at `x` with `status` and perfect diagnostics: the fixture of
    /// tests of what is done with endpoints (dedup, real filter).
    #[cfg(test)]
    pub(crate) fn fixture(status: PathStatus, x: Vec<C64>) -> Self {
        PathResult {
            status,
            x,
            t: 1.0,
            steps: 1,
            rejected: 0,
            residual: 0.0,
            accuracy: 0.0,
            condition: 1.0,
            attempts: 1,
            detour: 0,
        }
    }
}

/// Weighted ∞-norm of `v` at the point `x`: `max_j |v_j| / max(1, |x_j|)`, each component
/// relative to its own size (HomotopyContinuation.jl's weighted norm).
pub(crate) fn rel_norm(v: &[C64], x: &[C64]) -> f64 {
    v.iter()
        .zip(x)
        .map(|(&d, &z)| abs1(d) / abs1(z).max(1.0))
        .fold(0.0, max_or_nan)
}

/// What a converged corrector tells about Newton's constant `ω` (`‖δ₁‖ ≤ ω‖δ₀‖²/2`, Timme
/// 2021 §3), from its first two corrections `δ₀, δ₁` (relative sizes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Omega {
    /// The first correction was already within [`CORRECTOR_TOL`]: no second one, nothing known.
    Unknown,
    /// The second correction was within the tolerance, so it may be the rounding floor of the
    /// residual rather than Newton's quadratic term: `ω̂ = 2‖δ₁‖/‖δ₀‖²` only bounds `ω` from
    /// above (at `δ₀ = 1e-7` a floor of `1e-8` reads as `ω̂ = 2e6`).
    AtMost(f64),
    /// A third correction was needed: `‖δ₁‖` above the tolerance is Newton's quadratic term,
    /// and `ω̂ = 2‖δ₁‖/‖δ₀‖²` estimates `ω`.
    Estimate(f64),
}

impl Omega {
    /// The predictor error target after this step, from the one in force: `min(cap, θ/ω̂)`
    /// for an estimate; an upper bound may raise the target to `θ/ω̂` but never lower it; with
    /// nothing known the target relaxes by [`TARGET_RELAXATION`] towards the cap. Until
    /// session 14 every `ω̂` set the target and an unknown one left it alone: one floor reading
    /// at `δ₀ ≈ 1e-7` pinned the target at `2e-8` for the rest of the path, since steps aimed
    /// there converge in one correction and measure nothing again (docs/homotopy.md §Step
    /// size).
    pub(crate) fn next_target(self, target: f64, cap: f64, theta: f64) -> f64 {
        if theta <= 0.0 {
            return cap;
        }
        match self {
            Omega::Estimate(w) => cap.min(theta / w),
            Omega::AtMost(w) => cap.min(target.max(theta / w)),
            Omega::Unknown => cap.min(TARGET_RELAXATION * target),
        }
    }
}

/// Outcome of the Newton corrector.
pub(crate) enum Correction {
    /// Converged; the relative size of the first correction (the predictor error) and what the
    /// corrections tell about `ω`.
    Converged { first: f64, omega: Omega },
    /// Rejected; the relative size of the first correction (∞ if it was not computed), and
    /// whether Newton *stalled*: the first correction was within bounds but a later one did not
    /// contract (the rounding floor of an f64 residual, or a near-singular point).
    Rejected { first: f64, stalled: bool },
}

impl Correction {
    fn rejected(first: f64) -> Self {
        Correction::Rejected {
            first,
            stalled: false,
        }
    }
}

/// Newton's method at `t` from `ws.xs`, in place, accepting only a contracting iteration.
/// With `extended` the residual is evaluated in double-double.
pub(crate) fn correct<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    t: f64,
    max_first: f64,
    extended: bool,
    opts: &TrackerOptions,
) -> Correction {
    hom.params(t, &mut ws.p);
    let (mut first, mut second, mut prev) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for it in 0..opts.max_corrector_iters {
        hom.evaluate(&ws.xs, &ws.p, &mut ws.f, &mut ws.jac, extended);
        if ws.lu.factor(&mut ws.jac).is_err() {
            return Correction::rejected(first);
        }
        for v in ws.f.iter_mut() {
            *v = -*v;
        }
        ws.lu.solve(&ws.jac, &mut ws.f);
        let d = rel_norm(&ws.f, &ws.xs);
        for (x, &dx) in ws.xs.iter_mut().zip(&ws.f) {
            *x += dx;
        }
        if !d.is_finite() {
            return Correction::rejected(first);
        }
        if it == 0 {
            first = d;
            if d > max_first {
                return Correction::rejected(first);
            }
        } else if d > opts.contraction * prev {
            return Correction::Rejected {
                first,
                stalled: prev <= STALL_LEVEL,
            };
        } else if it == 1 {
            second = d;
        }
        if d <= opts.corrector_tol {
            let w = 2.0 * second / (first * first);
            let omega = if !second.is_finite() {
                Omega::Unknown
            } else if second <= opts.corrector_tol {
                Omega::AtMost(w)
            } else {
                Omega::Estimate(w)
            };
            return Correction::Converged { first, omega };
        }
        prev = d;
    }
    Correction::rejected(first)
}

/// Counters of one attempt.
#[derive(Default)]
pub(crate) struct Counters {
    pub steps: usize,
    pub rejected: usize,
}

/// How one attempt of the step loop ended.
pub(crate) enum Loop {
    /// Reached `t = 1` (`ws.x` within corrector accuracy of the path).
    Reached,
    /// Stopped at `t` (`ws.x` is the last accepted point) with this status candidate.
    Stopped(f64, PathStatus),
}

/// The predictor–corrector loop from `(ws.x, 0)` to `t = 1` with `predictor` (resolved for
/// the system); `extendable` says the system evaluates residuals in double-double.
pub(crate) fn step_loop<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    opts: &TrackerOptions,
    predictor: Predictor,
    extendable: bool,
    counters: &mut Counters,
) -> Loop {
    // With Precision::Adaptive a stalled attempt stays in double-double to its end: switching
    // back to f64 after 64 / 16 / 4 accepted steps lost 7 / 16 / 27 fguv0 paths of 2303 for
    // 16–30 % less time (docs/homotopy.md §Extended precision).
    let mut extended = extendable && opts.precision == Precision::Extended;
    let may_switch = extendable && opts.precision == Precision::Adaptive;
    let exponent = 1.0 / predictor.error_order();
    let reject_ratio = opts.max_predictor_error / opts.predictor_error_target;
    let cap = match predictor {
        Predictor::Pade => opts.predictor_error_target,
        Predictor::RungeKutta => opts.predictor_error_target.min(RK4_TARGET_CAP),
    };
    let mut target = if opts.newton_theta > 0.0 {
        cap.min(FIRST_TARGET)
    } else {
        cap
    };
    let (mut t, mut h) = (0.0_f64, opts.initial_step);
    let mut k1_ready = false;
    while t < 1.0 {
        if counters.steps + counters.rejected >= opts.max_steps {
            return Loop::Stopped(t, PathStatus::MaxSteps);
        }
        h = h.min(opts.max_step).min(1.0 - t);
        let t_next = if h >= 1.0 - t { 1.0 } else { t + h };
        let predicted = match predictor {
            Predictor::Pade => {
                let coefficients = if k1_ready { Ok(()) } else { taylor(hom, ws, t) };
                coefficients.map(|()| pade(ws, t_next - t))
            }
            Predictor::RungeKutta => rk4(hom, ws, t, t_next - t, k1_ready),
        };
        // The derivatives at `(x, t)` survive a rejected step (nothing there changed) unless
        // computing them failed.
        k1_ready = predicted.is_ok();
        let outcome = match predicted {
            Ok(()) => correct(hom, ws, t_next, reject_ratio * target, extended, opts),
            Err(_) => Correction::rejected(f64::INFINITY),
        };
        match outcome {
            Correction::Converged { first, omega } => {
                counters.steps += 1;
                target = omega.next_target(target, cap, opts.newton_theta);
                t = t_next;
                ws.x.copy_from_slice(&ws.xs);
                k1_ready = false;
                let growth = if first > 0.0 {
                    0.9 * (target / first).powf(exponent)
                } else {
                    2.0
                };
                h *= growth.clamp(0.5, 2.0);
                if endgame::max_abs(&ws.x) > opts.at_infinity_norm {
                    return Loop::Stopped(t, PathStatus::AtInfinity);
                }
            }
            Correction::Rejected { stalled: true, .. } if may_switch && !extended => {
                // The rounding floor of the f64 residual: retry the same step with an exact
                // residual rather than shrink it (docs/homotopy.md §Extended precision).
                counters.rejected += 1;
                extended = true;
            }
            Correction::Rejected { first, .. } => {
                counters.rejected += 1;
                let shrink = if first.is_finite() && first > reject_ratio * target {
                    0.9 * (target / first).powf(exponent)
                } else {
                    0.5
                };
                h *= shrink.clamp(0.1, 0.5);
                if h < opts.min_step {
                    return Loop::Stopped(t, PathStatus::StepSizeUnderflow);
                }
            }
        }
    }
    Loop::Reached
}

/// One attempt along `path` with bend `bend`, from `start`.
fn attempt<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    start: &[C64],
    opts: &TrackerOptions,
    predictor: Predictor,
    extendable: bool,
    counters: &mut Counters,
) -> (PathStatus, f64) {
    ws.x.copy_from_slice(start);
    if !endgame::start_is_regular(hom, ws, opts) {
        return (PathStatus::InvalidStart, 0.0);
    }
    match step_loop(hom, ws, opts, predictor, extendable, counters) {
        Loop::Reached => (endgame::finish(hom, ws, opts), 1.0),
        Loop::Stopped(t, status) => (endgame::classify_stop(hom, ws, t, status, opts), t),
    }
}

/// Tracks one start solution along `path` with a caller-provided workspace; `index`
/// decorrelates the re-run bends of different paths. Allocates only the returned endpoint and,
/// for a re-run, its bend (and, for a projective re-run, its system and workspace).
///
/// The order of the re-runs (docs/homotopy.md §Re-runs): a first attempt that ends at infinity
/// is re-run in projective coordinates at once, and in affine coordinates (detours, bends) only
/// if that fails too; any other failed first attempt takes the affine re-runs first and the
/// projective one last.
///
/// With [`TrackerOptions::detour`], a path that all of these lose (a tracking failure) takes the
/// wide detours last (`track_wide`).
pub fn track_with<S: System + ?Sized>(
    system: &S,
    ws: &mut Workspace,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
    index: u64,
) -> Result<PathResult, HomotopyError> {
    check_sizes(system, ws, start, path)?;
    let r = track_near_segment(system, ws, start, path, opts, index)?;
    if opts.detour && lost_on_the_way(r.status) {
        return track_wide(system, ws, start, path, opts, index, r);
    }
    Ok(r)
}

/// The first attempt and the re-runs close to `path` of [`track_with`], in their order.
fn track_near_segment<S: System + ?Sized>(
    system: &S,
    ws: &mut Workspace,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
    index: u64,
) -> Result<PathResult, HomotopyError> {
    let first = track_affine(system, ws, start, path, opts, index, None)?;
    if !worth_rerunning(first.status, first.t, opts) {
        return Ok(first);
    }
    let projective_first = opts.projective && first.status == PathStatus::AtInfinity;
    let affine = if projective_first {
        first
    } else {
        track_affine(system, ws, start, path, opts, index, Some(&first))?
    };
    if !opts.projective || !worth_rerunning(affine.status, affine.t, opts) {
        return Ok(affine);
    }
    match track_projective(system, start, path, opts, index)? {
        Ok(r) => Ok(Work::of(&affine).added_to(r)),
        Err(spent) if projective_first => {
            let affine = track_affine(system, ws, start, path, opts, index, Some(&affine))?;
            Ok(spent.added_to(affine))
        }
        Err(spent) => Ok(spent.added_to(affine)),
    }
}

/// The last re-runs of a path that `failed` every other attempt of [`track_with`]: the
/// detours of height [`WIDE_DETOUR`](super::path::WIDE_DETOUR) through complex `t`, side `+2`
/// then `−2` ([`ParameterPath::detour`]), each a single attempt with the settings of a first
/// re-run ([`endgame::careful`]) and a step budget of its own. The first that does not fail is
/// the result; the work of all attempts is added up. Only paths lost otherwise take them, so
/// every other path is tracked exactly as before, and [`repair_detours`] undoes a wide detour
/// that took the wrong side like a narrow one (docs/homotopy.md §Wide detours).
fn track_wide<S: System + ?Sized>(
    system: &S,
    ws: &mut Workspace,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
    index: u64,
    failed: PathResult,
) -> Result<PathResult, HomotopyError> {
    let careful = endgame::careful(opts);
    let mut last = failed;
    for side in [2, -2] {
        let Some(wide) = path.detour(side) else {
            break;
        };
        let r = track_affine(system, ws, start, &wide, &careful, index, None)?;
        last = PathResult {
            detour: side,
            ..Work::of(&last).added_to(r)
        };
        if !last.status.is_failure() {
            break;
        }
    }
    Ok(last)
}

/// Whether `status` is a tracking failure on the way from a valid start (`MaxSteps`,
/// `StepSizeUnderflow`): another attempt may get through, where an invalid start stays invalid.
fn lost_on_the_way(status: PathStatus) -> bool {
    status.is_failure() && status != PathStatus::InvalidStart
}

/// Whether a path ending with `status` at `t` is re-run: a failure, a path at infinity (it
/// may only pass near infinity), or a singular stop before `t = 1` (at `t = 1` too with
/// [`TrackerOptions::rerun_singular`]).
fn worth_rerunning(status: PathStatus, t: f64, opts: &TrackerOptions) -> bool {
    lost_on_the_way(status)
        || status == PathStatus::AtInfinity
        || status == PathStatus::Singular && (t < 1.0 || opts.rerun_singular)
}

/// The work of a tracking run (steps, rejected steps, attempts), to add to the result of
/// another run of the same path.
#[derive(Clone, Copy, Default)]
struct Work {
    steps: usize,
    rejected: usize,
    attempts: usize,
}

impl Work {
    fn of(r: &PathResult) -> Self {
        Work {
            steps: r.steps,
            rejected: r.rejected,
            attempts: r.attempts,
        }
    }

    /// `r` with this work added.
    fn added_to(self, mut r: PathResult) -> PathResult {
        r.steps += self.steps;
        r.rejected += self.rejected;
        r.attempts += self.attempts;
        r
    }
}

/// The re-run of a path in the multiprojective coordinates of the system's groups
/// (docs/homotopy.md §Projective re-runs): its result, or only its work (`Err`) when there are
/// no groups or the re-run ends no better than a failure. A successful endpoint beyond
/// `at_infinity_norm` in affine coordinates is at infinity.
fn track_projective<S: System + ?Sized>(
    system: &S,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
    index: u64,
) -> Result<Result<PathResult, Work>, HomotopyError> {
    let groups = system.projective_groups();
    let none = Ok(Err(Work::default()));
    if groups.is_empty() {
        return none;
    }
    let Ok(proj) = Projective::new(system, &groups, start) else {
        return none;
    };
    let Ok(lifted) = proj.lift(start) else {
        return none;
    };
    let mut pws = Workspace::new(&proj);
    let mut r = track_affine(&proj, &mut pws, &lifted, path, opts, index, None)?;
    if worth_rerunning(r.status, r.t, opts) {
        r = track_affine(&proj, &mut pws, &lifted, path, opts, index, Some(&r))?;
    }
    if worth_rerunning(r.status, r.t, opts) {
        return Ok(Err(Work::of(&r)));
    }
    let x = proj.project(&r.x);
    let status = if r.status == PathStatus::Success && endgame::max_abs(&x) > opts.at_infinity_norm
    {
        PathStatus::AtInfinity
    } else {
        r.status
    };
    Ok(Ok(PathResult { status, x, ..r }))
}

/// The affine attempts of a path in the system's own coordinates: the first attempt alone
/// (`first = None`), or the re-runs after that `first` attempt failed.
fn track_affine<S: System + ?Sized>(
    system: &S,
    ws: &mut Workspace,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
    index: u64,
    first: Option<&PathResult>,
) -> Result<PathResult, HomotopyError> {
    let mut counters = Counters::default();
    let mut run = Rerun {
        opts: opts.clone(),
        path: None,
        side: 0,
    };
    let mut attempts = 0;
    if let Some(f) = first {
        if f.attempts > opts.retries {
            return Ok(f.clone());
        }
        (counters.steps, counters.rejected, attempts) = (f.steps, f.rejected, f.attempts);
        run.advance(path, opts, index, attempts);
    }
    let predictor = opts.predictor.resolve(system, ws);
    let extendable = system.evaluate_value_extended(start, &path.start, &mut ws.f);
    loop {
        attempts += 1;
        let hom = Homotopy::new(system, run.path.as_ref().unwrap_or(path));
        let (status, t) = attempt(
            &hom,
            ws,
            start,
            &run.opts,
            predictor,
            extendable,
            &mut counters,
        );
        if first.is_none() || !worth_rerunning(status, t, opts) || attempts > opts.retries {
            let mut r = result(&hom, ws, status, t, &counters, attempts, opts);
            r.detour = run.side;
            return Ok(r);
        }
        run.advance(path, opts, index, attempts);
    }
}

/// The settings of an attempt: its tracker options, its parameter path (`None`: the path
/// itself) and the side of its detour.
struct Rerun {
    opts: TrackerOptions,
    path: Option<ParameterPath>,
    side: i8,
}

impl Rerun {
    /// The settings of the re-run after `attempts` attempts: more careful, through complex `t`
    /// or along a new random bend only where allowed (docs/homotopy.md §Re-runs).
    fn advance(
        &mut self,
        path: &ParameterPath,
        opts: &TrackerOptions,
        index: u64,
        attempts: usize,
    ) {
        self.opts = endgame::careful(&self.opts);
        let side = if attempts == 1 { 1 } else { -1 };
        let detour = (opts.detour && attempts <= 2).then(|| path.detour(side));
        if let Some(detour) = detour.flatten() {
            self.side = side;
            self.path = Some(detour);
        } else if opts.rerun_bend {
            self.side = 0;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
                opts.seed ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ attempts as u64,
            );
            let bend = random_bend(path, &mut rng);
            self.path = Some(ParameterPath::bent(
                path.start.clone(),
                path.target.clone(),
                bend,
            ));
        }
    }
}

/// Relative distance under which two endpoints are the same solution (as
/// `solver_gen::monodromy::DEDUP_TOL`): endpoints are refined to `FINAL_TOL = 1e-13`, and
/// distinct regular solutions closer than 1e-6 would have condition numbers far above the
/// `SINGULAR_CONDITION = 1e10` that ends a path as singular.
pub const DUPLICATE_TOL: f64 = 1e-6;

/// Marks each successful result whose endpoint is within [`DUPLICATE_TOL`] (max-norm, relative
/// to `max(1, ‖x‖_∞)`) of an earlier successful endpoint. With bent re-runs
/// ([`TrackerOptions::rerun_bend`]) a re-run may end on a solution another path reached; a solve
/// reports each solution once.
pub fn duplicates(results: &[PathResult]) -> Vec<bool> {
    first_arrivals(results)
        .iter()
        .map(Option::is_some)
        .collect()
}

/// For each successful result whose endpoint an earlier one reached (within
/// [`DUPLICATE_TOL`]), the index of that earlier, first arrival; `None` otherwise.
fn first_arrivals(results: &[PathResult]) -> Vec<Option<usize>> {
    // Each endpoint's tolerance once, not once per pair.
    let tol: Vec<f64> = results.iter().map(|r| duplicate_tol(&r.x)).collect();
    let close = |i: usize, j: usize| within(&results[i].x, &results[j].x, tol[i]);
    let mut first: Vec<Option<usize>> = vec![None; results.len()];
    for i in (0..results.len()).filter(|&i| results[i].is_success()) {
        first[i] = (0..i).find(|&j| first[j].is_none() && results[j].is_success() && close(i, j));
    }
    first
}

/// The distance under which an endpoint near `x` is the same solution.
fn duplicate_tol(x: &[C64]) -> f64 {
    DUPLICATE_TOL * endgame::max_abs(x).max(1.0)
}

/// `‖a − b‖_∞ ≤ tol` (in the `|re| + |im|` modulus).
fn within(a: &[C64], b: &[C64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| abs1(x - y) <= tol)
}

/// Where two paths along the straight segment `path` ended on one solution and one of them had
/// been re-run through complex `t` ([`TrackerOptions::detour`]; nothing to do on other paths,
/// which have no detours), re-tracks that one (carefully,
/// once) along the detour of the other side, and keeps the new endpoint if it is a solution no
/// other path reached. The side that keeps the segment's homotopy class gives the solution the
/// straight segment leads to, so a detour on the wrong side costs one path, not a solution
/// (docs/homotopy.md §Re-runs). Returns the number of paths repaired.
pub fn repair_detours<S: System + ?Sized, V: AsRef<[C64]> + Sync>(
    system: &S,
    starts: &[V],
    path: &ParameterPath,
    opts: &TrackerOptions,
    results: &mut [PathResult],
) -> Result<usize, HomotopyError> {
    let once = TrackerOptions {
        retries: 0,
        ..endgame::careful(opts)
    };
    let mut ws = Workspace::new(system);
    let mut repaired = 0;
    for (i, first) in first_arrivals(results).into_iter().enumerate() {
        let Some(j) = first else { continue };
        let Some(k) = [i, j].into_iter().find(|&k| results[k].detour != 0) else {
            continue;
        };
        let Some(other) = path.detour(-results[k].detour) else {
            continue;
        };
        let mut r = track_with(system, &mut ws, starts[k].as_ref(), &other, &once, k as u64)?;
        let tol = duplicate_tol(&r.x);
        let new = r.is_success()
            && results
                .iter()
                .enumerate()
                .all(|(m, e)| m == k || !e.is_success() || !within(&r.x, &e.x, tol));
        if !new {
            continue;
        }
        let old = &results[k];
        r.detour = -old.detour;
        r.steps += old.steps;
        r.rejected += old.rejected;
        r.attempts += old.attempts;
        results[k] = r;
        repaired += 1;
    }
    Ok(repaired)
}

/// The passes of a solve along `paths` (`homotopy::passes`): each tracked by `track`, then,
/// with [`TrackerOptions::detour`], repaired by [`repair_detours`] (a no-op on paths without
/// detours). Returns the endpoints of all passes in order and how many the first pass gave.
pub fn track_passes<S: System + ?Sized, V: AsRef<[C64]> + Sync>(
    system: &S,
    starts: &[V],
    paths: &[ParameterPath],
    opts: &TrackerOptions,
    mut track: impl FnMut(&ParameterPath) -> Result<Vec<PathResult>, HomotopyError>,
) -> Result<(Vec<PathResult>, usize), HomotopyError> {
    let (mut ends, mut first) = (Vec::new(), 0);
    for (k, path) in paths.iter().enumerate() {
        let mut pass = track(path)?;
        if opts.detour {
            repair_detours(system, starts, path, opts, &mut pass)?;
        }
        ends.extend(pass);
        if k == 0 {
            first = ends.len();
        }
    }
    Ok((ends, first))
}

/// A random complex bend of size [`endgame::BEND_SCALE`] relative to the path length.
fn random_bend(path: &ParameterPath, rng: &mut impl Rng) -> Vec<C64> {
    let len = path
        .start
        .iter()
        .zip(&path.target)
        .map(|(&a, &b)| (b - a).norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    path.start
        .iter()
        .map(|_| {
            C64::from_polar(
                endgame::BEND_SCALE * len,
                rng.gen_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect()
}

fn result<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    status: PathStatus,
    t: f64,
    counters: &Counters,
    attempts: usize,
    opts: &TrackerOptions,
) -> PathResult {
    let (residual, accuracy, condition) = endgame::diagnose(hom, ws, t, opts);
    PathResult {
        status,
        x: ws.x.clone(),
        t,
        steps: counters.steps,
        rejected: counters.rejected,
        residual,
        accuracy,
        condition,
        attempts,
        detour: 0,
    }
}

fn check_sizes<S: System + ?Sized>(
    system: &S,
    ws: &Workspace,
    start: &[C64],
    path: &ParameterPath,
) -> Result<(), HomotopyError> {
    let (n, m) = (system.nvars(), system.nparams());
    let bad = |what: &'static str, found: usize, expected: usize| {
        Err(HomotopyError::Dimension {
            what,
            found,
            expected,
        })
    };
    if ws.n != n || ws.m != m {
        return bad("workspace unknowns", ws.n, n);
    }
    if start.len() != n {
        return bad("start solution", start.len(), n);
    }
    if path.start.len() != m {
        return bad("start parameters", path.start.len(), m);
    }
    if path.target.len() != m {
        return bad("target parameters", path.target.len(), m);
    }
    if let Some(b) = &path.bend {
        if b.len() != m {
            return bad("bend", b.len(), m);
        }
    }
    Ok(())
}

/// Tracks one start solution of `F(x; p₀) = 0` along `path` to `t = 1`.
pub fn track<S: System + ?Sized>(
    system: &S,
    start: &[C64],
    path: &ParameterPath,
    opts: &TrackerOptions,
) -> Result<PathResult, HomotopyError> {
    let mut ws = Workspace::new(system);
    track_with(system, &mut ws, start, path, opts, 0)
}

/// Tracks every start solution along `path` in parallel (rayon, one workspace per worker).
/// The output is in the order of `starts` and independent of the number of threads.
pub fn track_all<S: System + ?Sized, V: AsRef<[C64]> + Sync>(
    system: &S,
    starts: &[V],
    path: &ParameterPath,
    opts: &TrackerOptions,
) -> Result<Vec<PathResult>, HomotopyError> {
    track_all_observed(system, starts, path, opts, &|| {})
}

/// [`track_all`], calling `on_path` once as each path ends (from the worker that tracked it,
/// in no particular order): a progress bar's tick.
pub fn track_all_observed<S: System + ?Sized, V: AsRef<[C64]> + Sync>(
    system: &S,
    starts: &[V],
    path: &ParameterPath,
    opts: &TrackerOptions,
    on_path: &(dyn Fn() + Sync),
) -> Result<Vec<PathResult>, HomotopyError> {
    starts
        .par_iter()
        .enumerate()
        .map_init(
            || Workspace::new(system),
            |ws, (i, s)| {
                let r = track_with(system, ws, s.as_ref(), path, opts, i as u64);
                on_path();
                r
            },
        )
        .collect()
}
