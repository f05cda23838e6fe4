//! Start check, endgame and failure policy (docs/homotopy.md §Endgame, §Re-runs).
//!
//! - **At infinity:** a path whose `‖x‖_∞` exceeds [`AT_INFINITY_NORM`] diverges. The unknowns of
//!   our systems are normalised intrinsics and depths of order 1–100 (formulation.md §1, SM §7),
//!   so growth by eight orders of magnitude is divergence, not a large solution; beyond it the
//!   condition of `∂F/∂x` grows with `‖x‖` and the remaining digits are meaningless.
//! - **Singular endpoints:** no power-series or Cauchy endgame (the online solvers keep only
//!   regular real solutions, and monodromy works at generic complex parameters whose solutions
//!   are regular). An endpoint is declared [`Singular`](PathStatus::Singular) when its condition
//!   number exceeds [`SINGULAR_CONDITION`], when Newton at `t = 1` does not converge to
//!   [`FINAL_TOL`], or when the step size collapses within [`ENDGAME_ZONE`] of `t = 1` (paths
//!   converging to a multiple root slow down geometrically as they approach it); a collapse
//!   there with `‖x‖_∞` past `√AT_INFINITY_NORM` is a path to infinity. A collapse before the
//!   zone is a failure ([`classify_stop`]).
//! - **Re-runs:** a failed path is tracked again from the start with [`careful`] settings, along
//!   a new random complex bend of relative size [`BEND_SCALE`].

use super::linear::{abs1, inverse_norm_inf, max_or_nan, norm_inf};
use super::predictor::Homotopy;
use super::tracker::{rel_norm, PathStatus, Precision, TrackerOptions};
use super::workspace::Workspace;
use super::{System, C64};

/// `‖x‖_∞` above which a path is at infinity (see the module documentation).
pub const AT_INFINITY_NORM: f64 = 1e8;
/// Scaled condition (see `diagnose`) above which an endpoint is singular: with unit roundoff
/// `1.1e-16` a condition of `1e10` leaves at most six correct relative digits, too few to tell a
/// root from a near-collision.
pub const SINGULAR_CONDITION: f64 = 1e10;
/// Scaled condition above which an endpoint at *generic complex* parameters (the nodes of
/// monodromy) counts as singular, in place of [`SINGULAR_CONDITION`]. There every solution is
/// regular: an endpoint rejected is a solution lost, not a degeneracy detected. Endpoints are
/// refined with double-double residuals, so Newton with the f64 Jacobian contracts at the rate
/// `≈ κ·ε` and reaches [`FINAL_TOL`] while `κ·ε ≪ 1`: at `1e14`, `κ·ε ≈ 1e-2`, well inside the
/// contraction factor `0.25` the refinement demands, while a point of a singular component
/// (Newton converging linearly at a rate near ½, or not at all) still fails it. Test
/// `roots_with_condition_1e12_are_resolved_with_extended_residuals`; measured on fguv0
/// (docs/homotopy.md §Endgame and singular policy): with `1e10`, seven of the 2313 solutions were
/// never accepted in five runs, a resumed run with `1e14` found five of them in one loop.
pub const SINGULAR_CONDITION_AT_NODES: f64 = 1e14;
/// Scaled condition up to which a converged refinement shows an endpoint *accurate*, however
/// ill-conditioned: `κ·u ≤ 1/4` with the unit roundoff `u = ε/2`. Newton with double-double
/// residuals and an f64 factorisation (backward error `~u` per entry, `Ĵ = J + ΔJ`) maps an
/// error `e` to the correction `(I + J⁻¹ΔJ)⁻¹e`, within a factor `1 ± κu` of `e`: at
/// `κu ≤ 1/4` (the refinement's contraction factor) a correction below `final_tol` bounds the
/// error by `4/3` of it; past `κu = 1` the perturbed factorisation may shrink the near-null
/// direction, and a small correction says nothing. For paths whose every endpoint is regular
/// and only accuracy matters (the trace test's witness paths, `solver_gen::trace_test`);
/// [`SINGULAR_CONDITION_AT_NODES`] keeps a 20× margin below it. Test
/// `endpoints_up_to_the_resolvable_condition_are_accurate`.
pub const RESOLVABLE_CONDITION: f64 = 0.25 / (f64::EPSILON / 2.0);
/// Relative Newton tolerance of the refinement at `t = 1` (and of the start check): a few ulps
/// times a moderate condition number.
pub const FINAL_TOL: f64 = 1e-13;
/// Newton is "converged" when it stops contracting below this relative correction: the rounding
/// floor `κ·ε` of a regular root with `κ ≤ 1e8` (and a singular root's linear convergence stops
/// contracting long before, at the first iteration).
pub const NEWTON_FLOOR: f64 = 1e-8;
/// Newton iterations of the refinement at the ends (quadratic convergence from `1e-9` needs two;
/// the rest absorb rounding noise before the contraction test stops it).
pub const FINAL_ITERS: usize = 6;
/// A start point whose first Newton correction exceeds this (relative) is not a start solution.
pub const START_TOL: f64 = 1e-6;
/// Width of the endgame zone: step-size collapse at `t > 1 − ENDGAME_ZONE` means a singular
/// endpoint (a regular path is trivially easy this close to its end).
pub const ENDGAME_ZONE: f64 = 1e-3;
/// Size of a re-run's random bend relative to `‖p₁ − p₀‖_∞`: the midpoint moves by a quarter of
/// it, enough to leave the neighbourhood of the trouble spot, small enough to keep the path short.
pub const BEND_SCALE: f64 = 0.5;

/// Whether the refinements and diagnoses at the ends use double-double residuals: always,
/// unless [`Precision::Double`] (docs/homotopy.md §Extended precision).
fn at_ends(opts: &TrackerOptions) -> bool {
    opts.precision != Precision::Double
}

/// Refines `ws.x` at `t = 0` by Newton and checks it is a regular start solution.
pub(crate) fn start_is_regular<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    opts: &TrackerOptions,
) -> bool {
    match refine(hom, ws, 0.0, opts) {
        Some((first, converged)) => converged && first <= START_TOL,
        None => false,
    }
}

/// Newton refinement of `ws.x` at `t` until the relative correction is below `final_tol` or
/// stops contracting. Returns `(first correction, converged)`, `None` if `∂F/∂x` is singular.
/// Converged means quadratic convergence down to `final_tol`, or down to the rounding floor
/// when that is reached first, provided it is below [`NEWTON_FLOOR`].
fn refine<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    t: f64,
    opts: &TrackerOptions,
) -> Option<(f64, bool)> {
    hom.params(t, &mut ws.p);
    let (mut first, mut prev) = (f64::INFINITY, f64::INFINITY);
    for it in 0..FINAL_ITERS {
        hom.evaluate(&ws.x, &ws.p, &mut ws.f, &mut ws.jac, at_ends(opts));
        ws.lu.factor(&mut ws.jac).ok()?;
        for v in ws.f.iter_mut() {
            *v = -*v;
        }
        ws.lu.solve(&ws.jac, &mut ws.f);
        let d = rel_norm(&ws.f, &ws.x);
        if !d.is_finite() {
            return Some((first, false));
        }
        if it == 0 {
            first = d;
        } else if d > opts.contraction * prev {
            // No more contraction: rounding noise at a regular root (keep the iterate, which
            // is as good as the noise allows) or linear convergence to a singular one.
            return Some((first, prev <= NEWTON_FLOOR));
        }
        for (x, &dx) in ws.x.iter_mut().zip(&ws.f) {
            *x += dx;
        }
        if d <= opts.final_tol {
            return Some((first, true));
        }
        prev = d;
    }
    Some((first, prev <= NEWTON_FLOOR))
}

/// The status of a path that reached `t = 1`: refine, then judge the condition.
pub(crate) fn finish<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    opts: &TrackerOptions,
) -> PathStatus {
    let converged = matches!(refine(hom, ws, 1.0, opts), Some((_, true)));
    if max_abs(&ws.x) > opts.at_infinity_norm {
        return PathStatus::AtInfinity;
    }
    let (_, _, condition) = diagnose(hom, ws, 1.0, opts);
    if converged && condition <= opts.singular_condition {
        PathStatus::Success
    } else {
        PathStatus::Singular
    }
}

/// The status of a path that stopped at `t < 1` with the step loop's `status`. Only within
/// [`ENDGAME_ZONE`] of `t = 1` is a stall a diagnosis of the endpoint: a path to infinity
/// (past `√at_infinity_norm`, half the orders of magnitude of divergence) or to a singular
/// root. Before it, the parameters are generic and the path has a regular continuation, so a
/// stall is a tracking failure whatever `‖x‖` is (until session 10 a large `‖x‖` anywhere made
/// it "at infinity", which hid paths that crawled at `t = 0.03`).
pub(crate) fn classify_stop<S: System + ?Sized>(
    _hom: &Homotopy<S>,
    ws: &Workspace,
    t: f64,
    status: PathStatus,
    opts: &TrackerOptions,
) -> PathStatus {
    match status {
        PathStatus::StepSizeUnderflow | PathStatus::MaxSteps if 1.0 - t < ENDGAME_ZONE => {
            if max_abs(&ws.x) > opts.at_infinity_norm.sqrt() {
                PathStatus::AtInfinity
            } else {
                PathStatus::Singular
            }
        }
        other => other,
    }
}

/// `(‖F‖_∞, relative Newton correction, κ)` at `(ws.x, t)` (the residual in double-double
/// unless `opts.precision` is [`Precision::Double`]), where `κ` is the ∞-condition
/// number of `R·(∂F/∂x)·C` with `C = diag(max(1, |x_j|))` (relative perturbations of large
/// unknowns) and `R` equilibrating the rows: the condition that governs the *relative* accuracy
/// of the endpoint, insensitive to the scaling of equations and unknowns (an unscaled κ would
/// flag regular but badly scaled solutions as singular).
pub(crate) fn diagnose<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    t: f64,
    opts: &TrackerOptions,
) -> (f64, f64, f64) {
    hom.params(t, &mut ws.p);
    hom.evaluate(&ws.x, &ws.p, &mut ws.f, &mut ws.jac, at_ends(opts));
    let residual = ws.f.iter().map(|&z| z.norm()).fold(0.0, max_or_nan);
    let n = ws.n;
    // Scale columns by max(1, |x_j|) and rows to unit ∞-norm; the Newton correction is solved
    // in the scaled variables and mapped back.
    for r in 0..n {
        for c in 0..n {
            ws.jac[r * n + c] *= abs1(ws.x[c]).max(1.0);
        }
        let row_norm = ws.jac[r * n..(r + 1) * n]
            .iter()
            .map(|&z| abs1(z))
            .sum::<f64>();
        if row_norm > 0.0 {
            let inv = 1.0 / row_norm;
            ws.jac[r * n..(r + 1) * n]
                .iter_mut()
                .for_each(|z| *z *= inv);
            ws.f[r] *= inv;
        }
    }
    let norm = norm_inf(&ws.jac, n);
    if ws.lu.factor(&mut ws.jac).is_err() {
        return (residual, f64::INFINITY, f64::INFINITY);
    }
    ws.lu.solve(&ws.jac, &mut ws.f);
    for (c, z) in ws.f.iter_mut().enumerate() {
        *z *= abs1(ws.x[c]).max(1.0);
    }
    let accuracy = rel_norm(&ws.f, &ws.x);
    let inv = inverse_norm_inf(&ws.jac, &mut ws.lu, &mut ws.col, &mut ws.rowsum);
    (residual, accuracy, norm * inv)
}

/// Settings of a re-run: a quarter of the step size, a predictor error target a hundred times
/// smaller (about 2.5× shorter steps by the `h⁵` model) and twice the step budget.
pub(crate) fn careful(opts: &TrackerOptions) -> TrackerOptions {
    TrackerOptions {
        initial_step: opts.initial_step * 0.25,
        max_step: opts.max_step * 0.25,
        predictor_error_target: opts.predictor_error_target * 1e-2,
        max_predictor_error: opts.max_predictor_error * 0.1,
        max_steps: opts.max_steps * 2,
        ..opts.clone()
    }
}

/// `‖x‖_∞` (in the `|re| + |im|` modulus).
pub(crate) fn max_abs(x: &[C64]) -> f64 {
    x.iter().map(|&z| abs1(z)).fold(0.0, max_or_nan)
}
