//! The parameter path `p(t)`, `t ∈ [0, 1]`, of a parameter homotopy `F(x; p(t)) = 0`.
//!
//! `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b`: the straight segment of issue 3, optionally bent by
//! a complex vector `b` (the γ-trick in parameter space, docs/homotopy.md §γ). The bend keeps the
//! endpoints and moves the interior of the path off the real parameter locus, where the
//! discriminant has real codimension one; a random complex `b` avoids the discriminant (complex
//! codimension one, real codimension two) with probability one.

use super::{Series, C64};

/// Height of a detour through complex `t` ([`ParameterPath::detour`]): `|Im τ| ≤ DETOUR/4`.
/// Far above the distance of a singularity that stops a path (condition `1e12` and more, step
/// sizes collapsing), and well below the radius of convergence of a typical step's Taylor series
/// (steps of ~0.007 with a target error of 1e-3 put the nearest singularities at ~0.03), so that
/// the strip swept between the segment and the detour rarely holds another singularity.
pub const DETOUR: f64 = 0.02;

/// Height of a *wide* detour, the last re-runs of a path that every other attempt lost
/// (docs/homotopy.md §Wide detours): `|Im τ| ≤ WIDE_DETOUR/4`. On consistent fguv0 instances
/// the paths that fail every attempt stall near one `t` in every coordinate system, where the
/// path comes close to infinity, and a detour of height [`DETOUR`] is only `DETOUR·t(1 − t)`
/// away there (`6e-5` at `t = 0.997`); at five times the height they pass. Wider detours
/// enclose more singularities, so they permute more paths (a third of a solve's paths would
/// end on another path's solution with this height for all detours), which is why they come
/// last.
pub const WIDE_DETOUR: f64 = 0.1;

/// Height of the arc through complex `t` of a solve's *second pass* ([`ParameterPath::arc`],
/// `SolveOptions::second_pass`, docs/homotopy.md §Second pass): `|Im τ| ≤ ARC_HEIGHT/4`, three
/// times the wide detour's. The second pass tracks every start solution again along this arc
/// and keeps the endpoints no path of the first pass reached. Its homotopy class differs from
/// the segment's by every singularity of the strip in between, so a solution that the segment
/// leads to only through a near-singularity (as on two of 474 consistent fguv0 instances) is
/// reached from another start solution; measured there at heights `±0.3`, both sides found
/// the missed solution.
pub const ARC_HEIGHT: f64 = 0.3;

/// A (possibly bent) segment from `p₀` to `p₁` in parameter space.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterPath {
    /// Start parameters `p₀` (the start solutions solve `F(x; p₀) = 0`).
    pub start: Vec<C64>,
    /// Target parameters `p₁`.
    pub target: Vec<C64>,
    /// Bend `b` (same length), or `None` for the straight segment.
    pub bend: Option<Vec<C64>>,
}

impl ParameterPath {
    /// The straight segment `p(t) = (1 − t)·p₀ + t·p₁`.
    pub fn segment(start: Vec<C64>, target: Vec<C64>) -> Self {
        ParameterPath {
            start,
            target,
            bend: None,
        }
    }

    /// The bent segment `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b`.
    pub fn bent(start: Vec<C64>, target: Vec<C64>, bend: Vec<C64>) -> Self {
        ParameterPath {
            start,
            target,
            bend: Some(bend),
        }
    }

    /// The straight segment taken through complex `t`: `p(t) = p₀ + τ(t)·(p₁ − p₀)` with
    /// `τ(t) = t + i·σ·H·t(1 − t)`, i.e. the bend `i·σ·H·(p₁ − p₀)`, where `σ = signum(side)`
    /// and the height `H` is [`DETOUR`] for `side = ±1` and [`WIDE_DETOUR`] for `±2`; `None`
    /// for a bent path or another `side`. Side `σ` passes every singularity of the complex
    /// `t`-line (a branch point where two paths meet, a pole where one diverges) within `H/4`
    /// of the real segment on that side, so one of the two sides keeps the straight segment's
    /// homotopy class (docs/homotopy.md §Re-runs).
    pub fn detour(&self, side: i8) -> Option<Self> {
        let height = match side.abs() {
            1 => DETOUR,
            2 => WIDE_DETOUR,
            _ => return None,
        };
        if self.bend.is_some() {
            return None;
        }
        Some(self.arc(f64::from(side.signum()) * height))
    }

    /// The straight segment `p₀ → p₁` between this path's ends, taken along the arc `τ(t) = t
    /// + i·h·t(1 − t)` of the complex `t`-line (the bend `i·h·(p₁ − p₀)`; `h > 0` passes above
    /// the real segment, `h < 0` below, `|Im τ| ≤ |h|/4`).
    pub fn arc(&self, height: f64) -> Self {
        let lift = C64::new(0.0, height);
        let bend = self
            .start
            .iter()
            .zip(&self.target)
            .map(|(&a, &b)| (b - a) * lift)
            .collect();
        ParameterPath::bent(self.start.clone(), self.target.clone(), bend)
    }

    /// The reversed path (from `p₁` to `p₀`, same curve).
    pub fn reversed(&self) -> Self {
        ParameterPath {
            start: self.target.clone(),
            target: self.start.clone(),
            bend: self.bend.clone(),
        }
    }
}

/// `p(t)` into `out`, with the bend `bend` (the path's own or a re-run's).
pub(crate) fn point(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [C64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = point_at(path, bend, t, i);
    }
}

/// `dp/dt` into `out`: `p₁ − p₀ + (1 − 2t)·b`.
pub(crate) fn velocity(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [C64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = velocity_at(path, bend, t, i);
    }
}

/// The Taylor series of `s ↦ p(t + s)` into `out`: `p(t) + p'(t)·s − b·s²` (exact: the path is
/// quadratic in `t`).
pub(crate) fn series(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [Series]) {
    let zero = C64::new(0.0, 0.0);
    for (i, o) in out.iter_mut().enumerate() {
        let curvature = bend.map_or(zero, |b| -b[i]);
        *o = Series([
            point_at(path, bend, t, i),
            velocity_at(path, bend, t, i),
            curvature,
            zero,
        ]);
    }
}

/// Component `i` of `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b`.
fn point_at(path: &ParameterPath, bend: Option<&[C64]>, t: f64, i: usize) -> C64 {
    let p = path.start[i] * (1.0 - t) + path.target[i] * t;
    bend.map_or(p, |b| p + b[i] * (t * (1.0 - t)))
}

/// Component `i` of `dp/dt = p₁ − p₀ + (1 − 2t)·b`.
fn velocity_at(path: &ParameterPath, bend: Option<&[C64]>, t: f64, i: usize) -> C64 {
    let v = path.target[i] - path.start[i];
    bend.map_or(v, |b| v + b[i] * (1.0 - 2.0 * t))
}
